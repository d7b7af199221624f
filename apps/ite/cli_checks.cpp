#include "apps/ite/cli_checks.hpp"

#include <fstream>
#include <system_error>

#include <fmt/core.h>

#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/core/parallel.hpp"

namespace ite::app {

namespace {

namespace fs = std::filesystem;

/// the canonical form of a path that may not exist yet (its existing prefix resolved)
fs::path canonical_or_weak(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p) : c;
}

bool is_ite_map_header(const fs::path& header) {
  std::ifstream in(header, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.find("ite-map") != std::string::npos;
}

bool is_map_folder_name(const std::string& name) {
  return name == "map.toml" || name == "config.toml" || name == "stats.csv"
         || (name.starts_with("map.") && name.ends_with(".bin"));
}

}  // namespace

CLI::Validator unsigned_flag(std::uint64_t min, std::uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        const std::optional<std::uint64_t> n = parse_unsigned(text);
        if (!n || *n < min || *n > max) {
          return fmt::format("'{}': expected an integer in {}..{}", quote_for_message(text), min,
                             max);
        }
        return {};
      },
      fmt::format("{}..{}", min, max), "integer");
}

CLI::Validator real_flag(double min, double max, bool min_open, const std::string& what) {
  return CLI::Validator(
      [min, max, min_open, what](std::string& text) -> std::string {
        const std::optional<double> x = parse_real(text);
        if (!x || *x > max || (min_open ? *x <= min : *x < min)) {
          return fmt::format("'{}': expected {} in {}{}, {}] (a decimal number: no hex, no inf)",
                             quote_for_message(text), what, min_open ? "(" : "[", min, max);
        }
        return {};
      },
      fmt::format("{}{}, {}]", min_open ? "(" : "[", min, max), "real");
}

CLI::Validator non_empty_flag() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.find_first_not_of(" \t") == std::string::npos ? "'': expected a value" : "";
      },
      "", "non-empty");
}

CLI::Validator threads_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const int max = max_num_threads();
        const std::optional<std::uint64_t> n = parse_unsigned(text);
        if (!n || *n > static_cast<std::uint64_t>(max)) {
          return fmt::format(
              "'{}': expected 0 (all {} hardware threads) or 1..{} ({} x the "
              "hardware threads)",
              quote_for_message(text), hardware_threads(), max, kMaxThreadsPerHardwareThread);
        }
        return {};
      },
      "0..MAX", "threads");
}

void check_trials_for_method(int trials, const std::string& method) {
  const bool gp =
      method == "ite" || method == "bo-noprior" || method == "bo-params" || method == "bo";
  if (gp && trials > kMaxGpTrials) {
    throw ConfigError(
        fmt::format("--trials {}: --method {} keeps a Gaussian process of every "
                    "trial (n^2 numbers): expected 1..{} trials (random and "
                    "policy-gradient take up to 100000)",
                    trials, method, kMaxGpTrials));
  }
}

bool is_map_folder_file(const fs::path& path) {
  const fs::path p = canonical_or_weak(path);
  if (!is_map_folder_name(p.filename().string())) {
    return false;
  }
  std::error_code ec;
  const fs::path header = p.parent_path() / "map.toml";
  return fs::is_regular_file(header, ec) && is_ite_map_header(header);
}

void refuse_overwriting_inputs(const fs::path& out,
                               const std::string& flag,
                               const std::vector<fs::path>& inputs) {
  const fs::path target = canonical_or_weak(out);
  std::error_code ec;
  for (const fs::path& input : inputs) {
    const fs::path in = canonical_or_weak(input);
    // a map given as its folder or its map.toml: every file of the folder is an input
    const fs::path folder = fs::is_directory(in, ec)      ? in
                            : in.filename() == "map.toml" ? in.parent_path()
                                                          : fs::path();
    if (target == in
        || (!folder.empty() && target.parent_path() == folder
            && is_map_folder_name(target.filename().string()))) {
      throw ConfigError(fmt::format(
          "{} {}: is {} (an input of this command); choose another file", flag, out.string(),
          target == in ? input.string() : "a file of the map " + folder.string()));
    }
  }
  if (is_map_folder_file(target)) {
    throw ConfigError(fmt::format("{} {}: is a file of the map in {}; choose another file", flag,
                                  out.string(), target.parent_path().string()));
  }
}

}  // namespace ite::app
