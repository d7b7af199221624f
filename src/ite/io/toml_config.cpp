#include "ite/io/toml_config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite::io {

namespace {

const toml::table& table_of(const void* p) {
  return *static_cast<const toml::table*>(p);
}

/// a TOML value as the file writes it, for messages
std::string toml_text(const toml::node& node) {
  std::ostringstream out;
  node.visit([&](const auto& v) { out << v; });
  return quote_for_message(out.str());
}

std::string with_note(std::string expected, const FieldSpec& spec) {
  if (!spec.note.empty()) {
    expected += fmt::format(" ({})", spec.note);
  }
  return expected;
}

/// "'a', 'b' or 'c'"
std::string one_of(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::size_t k = 0; k < names.size(); ++k) {
    out += k == 0 ? "" : (k + 1 == names.size() ? " or " : ", ");
    out += fmt::format("'{}'", names[k]);
  }
  return out;
}

/// "a number", "a number in [0, 1]", "a number >= 0"
std::string real_expectation(const FieldSpec& spec) {
  if (spec.min && spec.max) {
    return fmt::format("a number in [{}, {}]", *spec.min, *spec.max);
  }
  if (spec.min) {
    return fmt::format("a number >= {}", *spec.min);
  }
  if (spec.max) {
    return fmt::format("a number <= {}", *spec.max);
  }
  return "a number";
}

const toml::table kEmpty;

}  // namespace

// --- TomlDocument ---------------------------------------------------------------------------

TomlDocument TomlDocument::parse_file(const std::filesystem::path& path) {
  try {
    auto root = std::make_shared<const toml::table>(toml::parse_file(path.string()));
    return {std::move(root), path.string()};
  } catch (const toml::parse_error& e) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw IoError(fmt::format("{}: cannot open the config file", path.string()));
    }
    throw ConfigError(
        fmt::format("{}:{}: {}", path.string(), e.source().begin.line, e.description()));
  }
}

TomlDocument TomlDocument::parse(std::string_view text, std::string source) {
  try {
    auto root = std::make_shared<const toml::table>(toml::parse(text, source));
    return {std::move(root), std::move(source)};
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}: {}", source, e.source().begin.line, e.description()));
  }
}

TomlReader TomlDocument::reader() const {
  return {root_, root_.get(), source_, ""};
}

// --- TomlReader -----------------------------------------------------------------------------

TomlReader::TomlReader(std::shared_ptr<const void> root,
                       const void* table,
                       std::string source,
                       std::string section)
    : root_(std::move(root)),
      table_(table),
      source_(std::move(source)),
      section_(std::move(section)) {}

std::string TomlReader::full_key(std::string_view key) const {
  return section_.empty() ? std::string(key) : fmt::format("{}.{}", section_, key);
}

void TomlReader::seen(std::string_view key) {
  seen_.emplace_back(key);
}

bool TomlReader::has(std::string_view key) const {
  return table_of(table_).get(key) != nullptr;
}

void TomlReader::fail(std::string_view key, std::string_view expected) const {
  const toml::node* n = table_of(table_).get(key);
  if (n == nullptr) {
    throw ConfigError(fmt::format("{}: {}: expected {}", source_, full_key(key), expected));
  }
  throw ConfigError(fmt::format("{}:{}: {} = {}, expected {}", source_, n->source().begin.line,
                                full_key(key), toml_text(*n), expected));
}

void TomlReader::finish() const {
  for (const auto& [k, v] : table_of(table_)) {
    if (std::find(seen_.begin(), seen_.end(), k.str()) != seen_.end()) {
      continue;
    }
    std::vector<std::string> known = seen_;
    std::sort(known.begin(), known.end());
    known.erase(std::unique(known.begin(), known.end()), known.end());
    std::string list;
    for (const std::string& name : known) {
      list += (list.empty() ? "" : ", ") + name;
    }
    throw ConfigError(fmt::format("{}:{}: unknown {} '{}' (known: {})", source_,
                                  v.source().begin.line, v.is_table() ? "section" : "key",
                                  full_key(k.str()), list));
  }
}

bool TomlReader::read_bool(std::string_view key, bool& value, const FieldSpec& spec) const {
  const toml::node* n = table_of(table_).get(key);
  if (n == nullptr) {
    if (spec.required) {
      fail(key, with_note("true or false (required)", spec));
    }
    return false;
  }
  const auto v = n->value_exact<bool>();
  if (!v) {
    fail(key, with_note("true or false", spec));
  }
  value = *v;
  return true;
}

bool TomlReader::read_string(std::string_view key,
                             std::string& value,
                             const FieldSpec& spec) const {
  const std::vector<std::string_view> choices(spec.choices.begin(), spec.choices.end());
  const std::string expected = choices.empty() ? "a string" : one_of(choices);
  const toml::node* n = table_of(table_).get(key);
  if (n == nullptr) {
    if (spec.required) {
      fail(key, with_note(expected + " (required)", spec));
    }
    return false;
  }
  const auto v = n->value_exact<std::string>();
  if (!v) {
    fail(key, with_note(expected, spec));
  }
  if (!choices.empty() && std::find(choices.begin(), choices.end(), *v) == choices.end()) {
    fail(key, with_note(expected, spec));
  }
  value = *v;
  return true;
}

void TomlReader::fail_choice(std::string_view key,
                             const std::vector<std::string_view>& names,
                             const FieldSpec& spec) const {
  fail(key, with_note(one_of(names), spec));
}

bool TomlReader::read_real(std::string_view key, double& value, const FieldSpec& spec) const {
  const toml::node* n = table_of(table_).get(key);
  if (n == nullptr) {
    if (spec.required) {
      fail(key, with_note(real_expectation(spec) + " (required)", spec));
    }
    return false;
  }
  const auto v = n->value<double>();  // an integer reads as its double
  if (!v) {
    fail(key, with_note(real_expectation(spec), spec));
  }
  if ((spec.min && !(*v >= *spec.min)) || (spec.max && !(*v <= *spec.max))) {
    fail(key, with_note(real_expectation(spec), spec));
  }
  value = *v;
  return true;
}

bool TomlReader::read_integer(std::string_view key,
                              std::int64_t& value,
                              const FieldSpec& spec,
                              std::int64_t type_min,
                              std::int64_t type_max) const {
  std::int64_t lo = 0;
  std::int64_t hi = type_max;
  if (spec.min) {
    lo = std::max(type_min, static_cast<std::int64_t>(std::ceil(*spec.min)));
  }
  if (spec.max) {
    hi = std::min(type_max, static_cast<std::int64_t>(std::floor(*spec.max)));
  }
  const std::string range = fmt::format("an integer in {}..{}", lo, hi);
  const toml::node* n = table_of(table_).get(key);
  if (n == nullptr) {
    if (spec.required) {
      fail(key, with_note(range + " (required)", spec));
    }
    return false;
  }
  const auto v = n->value_exact<std::int64_t>();
  if (!v || *v < lo || *v > hi) {
    // below a lower bound that is all the field says: "an integer >= 1"
    const bool only_min = spec.min && !spec.max && v && *v < lo;
    fail(key, with_note(only_min ? fmt::format("an integer >= {}", lo) : range, spec));
  }
  value = *v;
  return true;
}

template <typename T>
bool TomlReader::read_array(std::string_view key,
                            std::vector<T>& value,
                            const FieldSpec& spec) const {
  constexpr bool kReals = std::is_same_v<T, double>;
  const std::string noun = kReals ? "numbers" : "strings";
  const std::string what = spec.count > 0 ? fmt::format("an array of {} {}", spec.count, noun)
                                          : "an array of " + noun;
  const toml::node* n = table_of(table_).get(key);
  if (n == nullptr) {
    if (spec.required) {
      fail(key, with_note(what + " (required)", spec));
    }
    return false;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr) {
    fail(key, with_note(what, spec));
  }
  std::vector<T> out;
  for (const toml::node& e : *a) {
    // a number may be written as an integer; a string must be a string
    const std::optional<T> v = kReals ? e.value<T>() : e.value_exact<T>();
    if (!v) {
      fail(key, with_note(what, spec));
    }
    if constexpr (kReals) {
      if ((spec.min && !(*v >= *spec.min)) || (spec.max && !(*v <= *spec.max))) {
        fail(key, with_note(what + " each " + real_expectation(spec).substr(9), spec));
      }
    }
    out.push_back(*v);
  }
  if (spec.count > 0 && out.size() != spec.count) {
    fail(key, with_note(fmt::format("{} (got {})", what, out.size()), spec));
  }
  value = std::move(out);
  return true;
}

bool TomlReader::read_reals(std::string_view key,
                            std::vector<double>& value,
                            const FieldSpec& spec) const {
  return read_array(key, value, spec);
}

bool TomlReader::read_strings(std::string_view key,
                              std::vector<std::string>& value,
                              const FieldSpec& spec) const {
  return read_array(key, value, spec);
}

TomlReader TomlReader::child_table(std::string_view key) const {
  const toml::node* n = table_of(table_).get(key);
  const toml::table* t = &kEmpty;
  if (n != nullptr) {
    t = n->as_table();
    if (t == nullptr) {
      fail(key, fmt::format("a table ([{}])", full_key(key)));
    }
  }
  return {root_, t, source_, full_key(key)};
}

std::optional<std::size_t> TomlReader::array_of_tables_size(std::string_view key,
                                                            const FieldSpec& spec) const {
  const std::string what = fmt::format("an array of tables ([[{}]])", full_key(key));
  const toml::node* n = table_of(table_).get(key);
  if (n == nullptr) {
    if (spec.required) {
      fail(key, with_note(what + " (required)", spec));
    }
    return std::nullopt;
  }
  const toml::array* a = n->as_array();
  if (a == nullptr || (!a->empty() && !a->is_array_of_tables())) {
    fail(key, with_note(what, spec));
  }
  return a->size();
}

TomlReader TomlReader::element_table(std::string_view key, std::size_t index) const {
  const toml::array& a = *table_of(table_).get(key)->as_array();
  return {root_, a.get(index)->as_table(), source_, fmt::format("{}[{}]", full_key(key), index)};
}

// --- TomlWriter -----------------------------------------------------------------------------

struct TomlWriter::Impl {
  toml::table table;
};

TomlWriter::TomlWriter() : impl_(std::make_unique<Impl>()) {}

TomlWriter::~TomlWriter() = default;

TomlWriter::TomlWriter(TomlWriter&&) noexcept = default;

TomlWriter& TomlWriter::operator=(TomlWriter&&) noexcept = default;

void TomlWriter::write_bool(std::string_view key, bool value) {
  impl_->table.insert_or_assign(key, value);
}

void TomlWriter::write_string(std::string_view key, const std::string& value) {
  impl_->table.insert_or_assign(key, value);
}

void TomlWriter::write_real(std::string_view key, double value) {
  impl_->table.insert_or_assign(key, value);
}

void TomlWriter::write_integer(std::string_view key, std::int64_t value) {
  impl_->table.insert_or_assign(key, value);
}

void TomlWriter::write_reals(std::string_view key, const std::vector<double>& value) {
  toml::array a;
  for (const double v : value) {
    a.push_back(v);
  }
  impl_->table.insert_or_assign(key, std::move(a));
}

void TomlWriter::write_strings(std::string_view key, const std::vector<std::string>& value) {
  toml::array a;
  for (const std::string& v : value) {
    a.push_back(v);
  }
  impl_->table.insert_or_assign(key, std::move(a));
}

void TomlWriter::insert_table(std::string_view key, TomlWriter child) {
  impl_->table.insert_or_assign(key, std::move(child.impl_->table));
}

void TomlWriter::insert_tables(std::string_view key, std::vector<TomlWriter> children) {
  if (children.empty()) {
    return;  // no [[key]] tables: nothing to write (reads back as none)
  }
  toml::array a;
  for (TomlWriter& c : children) {
    a.push_back(std::move(c.impl_->table));
  }
  impl_->table.insert_or_assign(key, std::move(a));
}

std::string TomlWriter::str(std::string_view header) const {
  std::ostringstream s;
  s << header << impl_->table << "\n";
  return s.str();
}

}  // namespace ite::io
