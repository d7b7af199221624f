// MboaState's JSON form (see mboa.hpp) and its files.
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>
#include <variant>

#include <nlohmann/json.hpp>

#include "ite/adapt/format.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"

namespace ite::adapt {
namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kFormatName = "ite.mboa_state";
constexpr const char* kMatern52 = "matern52";
constexpr const char* kSquaredExponential = "squared_exponential";

[[noreturn]] void field_error(const std::string& field, const std::string& problem) {
  throw IoError("MboaState: field '" + field + "': " + problem);
}

std::string type_name(const Json& value) {
  return value.type_name();
}

// the object at `field`, with exactly the keys `keys` (and perhaps some of `optional_keys`)
const Json& object_with_keys(const Json& value,
                             const std::string& field,
                             std::initializer_list<const char*> keys,
                             std::initializer_list<const char*> optional_keys = {}) {
  if (!value.is_object()) {
    field_error(field, std::string("expected an object, got ") + type_name(value));
  }
  for (const char* key : keys) {
    if (!value.contains(key)) {
      field_error(field.empty() ? key : field + "." + key, "missing");
    }
  }
  for (const auto& item : value.items()) {
    bool known = false;
    for (const char* key : keys) {
      known = known || item.key() == key;
    }
    for (const char* key : optional_keys) {
      known = known || item.key() == key;
    }
    if (!known) {
      field_error(field.empty() ? item.key() : field + "." + item.key(), "unknown key");
    }
  }
  return value;
}

std::string child(const std::string& field, const char* key) {
  return field.empty() ? std::string(key) : field + "." + key;
}

double number_at(const Json& object, const std::string& field, const char* key) {
  const Json& value = object.at(key);
  if (!value.is_number()) {
    field_error(child(field, key), std::string("expected a number, got ") + type_name(value));
  }
  return value.get<double>();
}

std::int64_t integer_at(const Json& object, const std::string& field, const char* key) {
  const Json& value = object.at(key);
  if (value.is_number_unsigned()) {
    const auto unsigned_value = value.get<std::uint64_t>();
    if (unsigned_value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      field_error(child(field, key), "integer " + std::to_string(unsigned_value)
                                         + " out of range, expected at most 2^63 - 1");
    }
    return static_cast<std::int64_t>(unsigned_value);
  }
  if (!value.is_number_integer()) {
    std::string got = type_name(value);
    if (value.is_number()) {
      got += ' ';
      got += value.dump();
    }
    field_error(child(field, key), "expected an integer, got " + got);
  }
  return value.get<std::int64_t>();
}

std::string string_at(const Json& object, const std::string& field, const char* key) {
  const Json& value = object.at(key);
  if (!value.is_string()) {
    field_error(child(field, key), std::string("expected a string, got ") + type_name(value));
  }
  return value.get<std::string>();
}

Json kernel_to_json(const gp::Kernel& kernel) {
  return std::visit(
      [](const auto& k) {
        using K = std::decay_t<decltype(k)>;
        Json out = Json::object();
        out["type"] = std::is_same_v<K, gp::Matern52> ? kMatern52 : kSquaredExponential;
        out["length_scale"] = k.length_scale;
        out["signal_variance"] = k.signal_variance;
        return out;
      },
      kernel);
}

gp::Kernel kernel_from_json(const Json& value, const std::string& field) {
  object_with_keys(value, field, {"type", "length_scale", "signal_variance"});
  const std::string type = string_at(value, field, "type");
  const double length_scale = number_at(value, field, "length_scale");
  const double signal_variance = number_at(value, field, "signal_variance");
  if (type == kMatern52) {
    return gp::Matern52{.length_scale = length_scale, .signal_variance = signal_variance};
  }
  if (type == kSquaredExponential) {
    return gp::SquaredExponential{.length_scale = length_scale, .signal_variance = signal_variance};
  }
  field_error(child(field, "type"), "\"" + type + "\", expected \"" + kMatern52 + "\" or \""
                                        + kSquaredExponential + "\"");
}

}  // namespace

std::string MboaState::to_json() const {
  Json root = Json::object();
  root["format"] = kFormatName;
  root["format_version"] = kFormatVersion;
  Json config_json = Json::object();
  config_json["ucb_kappa"] = config.ucb_kappa;
  config_json["stop_ratio"] = config.stop_ratio;
  config_json["max_trials"] = config.max_trials;
  config_json["noise_variance"] = config.noise_variance;
  config_json["kernel"] = kernel_to_json(config.kernel);
  if (config.stop_value) {
    config_json["stop_value"] = *config.stop_value;
  }
  root["config"] = std::move(config_json);
  Json repertoire = Json::object();
  repertoire["num_entries"] = num_entries;
  repertoire["fingerprint"] = detail::format_hex64(repertoire_fingerprint);
  root["repertoire"] = std::move(repertoire);
  Json list = Json::array();
  for (const MboaObservation& observation : observations) {
    Json item = Json::object();
    item["entry_index"] = observation.entry_index;
    item["cell_index"] = observation.cell_index;
    item["value"] = observation.value;
    list.push_back(std::move(item));
  }
  root["observations"] = std::move(list);
  return root.dump();
}

MboaState MboaState::from_json(std::string_view text) {
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& error) {
    throw IoError(std::string("MboaState: not valid JSON: ") + error.what());
  }
  object_with_keys(root, "", {"format", "format_version", "config", "repertoire", "observations"});
  const std::string format = string_at(root, "", "format");
  if (format != kFormatName) {
    field_error("format", "\"" + format + "\", expected \"" + kFormatName + "\"");
  }
  const std::int64_t version = integer_at(root, "", "format_version");
  if (version != kFormatVersion) {
    field_error("format_version", std::to_string(version) + ", this build reads version "
                                      + std::to_string(kFormatVersion)
                                      + (version > kFormatVersion ? " (a newer format)" : ""));
  }

  MboaState state;
  const Json& config_json = object_with_keys(
      root.at("config"), "config",
      {"ucb_kappa", "stop_ratio", "max_trials", "noise_variance", "kernel"}, {"stop_value"});
  state.config.ucb_kappa = number_at(config_json, "config", "ucb_kappa");
  state.config.stop_ratio = number_at(config_json, "config", "stop_ratio");
  const std::int64_t max_trials = integer_at(config_json, "config", "max_trials");
  if (max_trials < 1 || max_trials > std::numeric_limits<int>::max()) {
    field_error("config.max_trials", std::to_string(max_trials) + ", expected in [1, "
                                         + std::to_string(std::numeric_limits<int>::max()) + "]");
  }
  state.config.max_trials = static_cast<int>(max_trials);
  state.config.noise_variance = number_at(config_json, "config", "noise_variance");
  state.config.kernel = kernel_from_json(config_json.at("kernel"), "config.kernel");
  if (config_json.contains("stop_value")) {
    state.config.stop_value = number_at(config_json, "config", "stop_value");
  }
  try {
    state.config.validate();
  } catch (const ConfigError& error) {
    throw ConfigError(std::string("MboaState: config: ") + error.what());
  }

  const Json& repertoire =
      object_with_keys(root.at("repertoire"), "repertoire", {"num_entries", "fingerprint"});
  state.num_entries = integer_at(repertoire, "repertoire", "num_entries");
  if (state.num_entries < 1) {
    field_error("repertoire.num_entries", std::to_string(state.num_entries) + ", expected >= 1");
  }
  const std::string fingerprint = string_at(repertoire, "repertoire", "fingerprint");
  const std::optional<std::uint64_t> parsed = detail::parse_hex64(fingerprint);
  if (!parsed) {
    field_error("repertoire.fingerprint", "\"" + fingerprint + "\", expected 16 hex digits");
  }
  state.repertoire_fingerprint = *parsed;

  const Json& list = root.at("observations");
  if (!list.is_array()) {
    field_error("observations", std::string("expected an array, got ") + type_name(list));
  }
  state.observations.reserve(list.size());
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::string field = "observations[" + std::to_string(k) + "]";
    const Json& item = object_with_keys(list[k], field, {"entry_index", "cell_index", "value"});
    MboaObservation observation{.entry_index = integer_at(item, field, "entry_index"),
                                .cell_index = integer_at(item, field, "cell_index"),
                                .value = number_at(item, field, "value")};
    if (observation.entry_index < 0 || observation.entry_index >= state.num_entries) {
      field_error(field + ".entry_index",
                  std::to_string(observation.entry_index) + ", expected in [0, "
                      + std::to_string(state.num_entries) + ") (repertoire.num_entries)");
    }
    state.observations.push_back(observation);
  }
  return state;
}

void save_state(const std::filesystem::path& path, const MboaState& state) {
  write_file_atomically(path, state.to_json() + "\n");
}

MboaState load_state(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw IoError(path.string() + ": cannot open the M-BOA state for reading");
  }
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) {
    throw IoError(path.string() + ": error while reading the M-BOA state");
  }
  try {
    return MboaState::from_json(content.str());
  } catch (const ConfigError& error) {
    throw ConfigError(path.string() + ": " + error.what());
  } catch (const IoError& error) {
    throw IoError(path.string() + ": " + error.what());
  }
}

}  // namespace ite::adapt
