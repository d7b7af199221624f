#pragma once

// The one TOML layer of every config of ite (robot configs, map configs): a config lists each of
// its fields once, in a function template over an archive (Drake's `Serialize` pattern),
//
//     template <typename Archive>
//     void visit_fields(Archive& a, ArmMapConfig& c) {
//       a.table("map", [&](Archive& m) {
//         m.field("seed", c.seed);
//         m.field("checkpoint_every", c.checkpoint_every, {.min = 1, .note = "generations"});
//       });
//     }
//
// and that one list serves the defaults (the struct's initialisers), loading and its checks
// (`TomlReader`: types, ranges, choices, required keys, unknown keys) and `to_toml`
// (`TomlWriter`). Checks that relate several fields stay in the config's `validate()`.
#include <array>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace ite::io {

namespace detail {
template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};
}  // namespace detail

/// What a field accepts beyond its type, listed with the field.
struct FieldSpec {
  /// the key must be present (otherwise a missing key keeps the default)
  bool required{false};
  /// inclusive bounds of a number or integer. Integers are in 0..(the type's maximum, at most
  /// 2^63 - 1) unless `min`/`max` say otherwise (a negative `min` needs a signed type).
  std::optional<double> min{};
  std::optional<double> max{};
  /// the only values a string may take (empty: any)
  std::initializer_list<std::string_view> choices{};
  /// an array must have exactly this many elements (0: any)
  std::size_t count{0};
  /// appended to the expectation in messages, e.g. "generations" in
  /// "expected an integer >= 1 (generations)"
  std::string_view note{};
};

/// Reads the fields of one TOML table (a file's root, a section or an element of an array of
/// tables) into a config. Every error is an `ite::ConfigError` naming the file, the line, the
/// key (with its section: `emitter.children[0].sigma0`), the value as written and what was
/// expected: "map.toml:3: map.seed = -1, expected an integer in 0..9223372036854775807".
/// A key that is not present keeps the config's value (its default).
class TomlReader {
 public:
  static constexpr bool kReads = true;

  /// @param key the field's name in this table
  /// @param value a bool, std::string, double, any integer type, std::vector<double>,
  ///        std::vector<std::string>, std::array<double, N>, or a std::optional of one of these
  ///        (set when the key is present; written only when it holds a value)
  /// @throws ite::ConfigError on a wrong type, a value out of `spec`, or a missing required key
  template <typename T>
  void field(std::string_view key, T& value, const FieldSpec& spec = {}) {
    seen(key);
    if constexpr (detail::IsOptional<T>::value) {
      if (has(key)) {
        typename T::value_type v{};
        field(key, v, spec);
        value = std::move(v);
      } else if (spec.required) {
        fail(key, "a value (required)");
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      read_bool(key, value, spec);
    } else if constexpr (std::is_same_v<T, std::string>) {
      read_string(key, value, spec);
    } else if constexpr (std::is_floating_point_v<T>) {
      double v = static_cast<double>(value);
      read_real(key, v, spec);
      value = static_cast<T>(v);
    } else if constexpr (std::is_integral_v<T>) {
      constexpr auto kTypeMax = static_cast<std::uint64_t>(std::numeric_limits<T>::max());
      constexpr std::uint64_t kInt64Max = std::numeric_limits<std::int64_t>::max();
      constexpr auto kMax = static_cast<std::int64_t>(kTypeMax < kInt64Max ? kTypeMax : kInt64Max);
      constexpr std::int64_t kMin =
          std::is_signed_v<T> ? static_cast<std::int64_t>(std::numeric_limits<T>::min()) : 0;
      std::int64_t v = 0;
      if (read_integer(key, v, spec, kMin, kMax)) {
        value = static_cast<T>(v);
      }
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      read_reals(key, value, spec);
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      read_strings(key, value, spec);
    } else {
      static_assert(std::is_same_v<T, std::array<double, std::tuple_size_v<T>>>,
                    "TomlReader::field: unsupported type");
      FieldSpec exact = spec;
      exact.count = std::tuple_size_v<T>;
      std::vector<double> v;
      read_reals(key, v, exact);
      if (!v.empty()) {
        for (std::size_t k = 0; k < v.size(); ++k) {
          value[k] = v[k];
        }
      }
    }
  }

  /// A field stored as an enum and written as one of `names`.
  /// @throws ite::ConfigError "KEY = 'x', expected 'a' or 'b'"
  template <typename E>
  void choice(std::string_view key,
              E& value,
              std::initializer_list<std::pair<std::string_view, E>> names,
              const FieldSpec& spec = {}) {
    seen(key);
    std::string name;
    if (!read_string(key, name, spec)) {
      return;
    }
    for (const auto& [n, e] : names) {
      if (n == name) {
        value = e;
        return;
      }
    }
    std::vector<std::string_view> all;
    for (const auto& [n, e] : names) {
      all.push_back(n);
    }
    fail_choice(key, all, spec);
  }

  /// A section: `visit(TomlReader&)` reads its fields (an absent section reads as an empty one,
  /// so its required keys are still reported); its unknown keys are refused afterwards.
  template <typename F>
  void table(std::string_view key, F&& visit) {
    seen(key);
    TomlReader child = child_table(key);
    visit(child);
    child.finish();
  }

  /// An array of tables (`[[key]]`): `items` is replaced by one `T{}` per element, each read by
  /// `visit(TomlReader&, T&, std::size_t index)`; messages name the element `key[index]`.
  /// Absent: `items` is kept (or an error if `spec.required`).
  template <typename T, typename F>
  void tables(std::string_view key, std::vector<T>& items, F&& visit, const FieldSpec& spec = {}) {
    seen(key);
    const std::optional<std::size_t> n = array_of_tables_size(key, spec);
    if (!n) {
      return;
    }
    items.clear();
    for (std::size_t k = 0; k < *n; ++k) {
      TomlReader child = element_table(key, k);
      T item{};
      visit(child, item, k);
      child.finish();
      items.push_back(std::move(item));
    }
  }

  /// Refuses the keys of this table that no field, choice or table named.
  /// @throws ite::ConfigError "FILE:LINE: unknown key 'SECTION.KEY' (known: ...)"
  void finish() const;

  /// Fails on `key` of this table with "FILE:LINE: KEY = VALUE, expected EXPECTED" (the line and
  /// value of the key as written; "FILE: KEY: expected EXPECTED" if it is absent): for checks
  /// that the field list makes after reading.
  [[noreturn]] void fail(std::string_view key, std::string_view expected) const;

  /// @returns whether this table has `key`
  [[nodiscard]] bool has(std::string_view key) const;

  /// @returns the file this table came from, for messages
  [[nodiscard]] const std::string& source() const { return source_; }

  /// @returns `key` with this table's section, as messages name it ("emitter.children[0].eta")
  [[nodiscard]] std::string full_key(std::string_view key) const;

 private:
  friend class TomlDocument;
  TomlReader(std::shared_ptr<const void> root,
             const void* table,
             std::string source,
             std::string section);

  void seen(std::string_view key);
  bool read_bool(std::string_view key, bool& value, const FieldSpec& spec) const;
  bool read_string(std::string_view key, std::string& value, const FieldSpec& spec) const;
  bool read_real(std::string_view key, double& value, const FieldSpec& spec) const;
  bool read_integer(std::string_view key,
                    std::int64_t& value,
                    const FieldSpec& spec,
                    std::int64_t type_min,
                    std::int64_t type_max) const;
  template <typename T>
  bool read_array(std::string_view key, std::vector<T>& value, const FieldSpec& spec) const;
  bool read_reals(std::string_view key, std::vector<double>& value, const FieldSpec& spec) const;
  bool read_strings(std::string_view key,
                    std::vector<std::string>& value,
                    const FieldSpec& spec) const;
  [[noreturn]] void fail_choice(std::string_view key,
                                const std::vector<std::string_view>& names,
                                const FieldSpec& spec) const;
  [[nodiscard]] TomlReader child_table(std::string_view key) const;
  [[nodiscard]] std::optional<std::size_t> array_of_tables_size(std::string_view key,
                                                                const FieldSpec& spec) const;
  [[nodiscard]] TomlReader element_table(std::string_view key, std::size_t index) const;

  std::shared_ptr<const void> root_;  ///< keeps the parsed document alive
  const void* table_{nullptr};        ///< a toml::table inside it (or an empty one)
  std::string source_;
  std::string section_;  ///< "" at the root, "map", "emitter.children[0]"
  std::vector<std::string> seen_;
};

/// A parsed TOML file (or text): the root of `TomlReader`s.
class TomlDocument {
 public:
  /// @throws ite::IoError "FILE: cannot open the config file" when it cannot be read;
  ///         ite::ConfigError "FILE:LINE: <toml's description>" on a syntax error
  [[nodiscard]] static TomlDocument parse_file(const std::filesystem::path& path);

  /// @param source names the text in messages (a file name)
  /// @throws ite::ConfigError "SOURCE:LINE: <toml's description>" on a syntax error
  [[nodiscard]] static TomlDocument parse(std::string_view text, std::string source);

  /// @returns a reader of the root table
  [[nodiscard]] TomlReader reader() const;

 private:
  TomlDocument(std::shared_ptr<const void> root, std::string source)
      : root_(std::move(root)), source_(std::move(source)) {}

  std::shared_ptr<const void> root_;
  std::string source_;
};

/// Writes a config's fields as TOML (the same field list as `TomlReader`): `to_toml()`.
/// Keys come out in toml++'s order (sorted, values before sub-tables).
class TomlWriter {
 public:
  static constexpr bool kReads = false;

  TomlWriter();
  ~TomlWriter();
  TomlWriter(TomlWriter&&) noexcept;
  TomlWriter& operator=(TomlWriter&&) noexcept;
  TomlWriter(const TomlWriter&) = delete;
  TomlWriter& operator=(const TomlWriter&) = delete;

  /// Writes `value` (the types of `TomlReader::field`; integers as TOML integers).
  template <typename T>
  void field(std::string_view key, const T& value, const FieldSpec& spec = {}) {
    if constexpr (detail::IsOptional<T>::value) {
      if (value) {
        field(key, *value, spec);
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      write_bool(key, value);
    } else if constexpr (std::is_same_v<T, std::string>) {
      write_string(key, value);
    } else if constexpr (std::is_floating_point_v<T>) {
      write_real(key, static_cast<double>(value));
    } else if constexpr (std::is_integral_v<T>) {
      write_integer(key, static_cast<std::int64_t>(value));
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      write_reals(key, value);
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      write_strings(key, value);
    } else {
      write_reals(key, std::vector<double>(value.begin(), value.end()));
    }
  }

  /// Writes the name of `value` among `names`.
  template <typename E>
  void choice(std::string_view key,
              const E& value,
              std::initializer_list<std::pair<std::string_view, E>> names,
              const FieldSpec& /*spec*/ = {}) {
    for (const auto& [n, e] : names) {
      if (e == value) {
        write_string(key, std::string(n));
        return;
      }
    }
    write_string(key, "");
  }

  /// A section written by `visit(TomlWriter&)`.
  template <typename F>
  void table(std::string_view key, F&& visit) {
    TomlWriter child;
    visit(child);
    insert_table(key, std::move(child));
  }

  /// An array of tables, one per item, each written by `visit(TomlWriter&, T&, index)` (`T` is
  /// taken by non-const reference so that one field list serves reading and writing). No items:
  /// nothing is written.
  template <typename T, typename F>
  void tables(std::string_view key,
              std::vector<T>& items,
              F&& visit,
              const FieldSpec& /*spec*/ = {}) {
    std::vector<TomlWriter> children;
    for (std::size_t k = 0; k < items.size(); ++k) {
      TomlWriter child;
      visit(child, items[k], k);
      children.push_back(std::move(child));
    }
    insert_tables(key, std::move(children));
  }

  /// @returns `header` (e.g. "# ite map: resolved configuration\n") followed by the TOML text
  ///          and a newline
  [[nodiscard]] std::string str(std::string_view header = {}) const;

 private:
  void write_bool(std::string_view key, bool value);
  void write_string(std::string_view key, const std::string& value);
  void write_real(std::string_view key, double value);
  void write_integer(std::string_view key, std::int64_t value);
  void write_reals(std::string_view key, const std::vector<double>& value);
  void write_strings(std::string_view key, const std::vector<std::string>& value);
  void insert_table(std::string_view key, TomlWriter child);
  void insert_tables(std::string_view key, std::vector<TomlWriter> children);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Overlays the TOML file at `path` on `config` through its field list
/// `visit_fields(TomlReader&, Config&)`, refusing unknown keys at the root.
/// @throws ite::IoError, ite::ConfigError as `TomlDocument::parse_file` and `TomlReader`
template <typename Config, typename Visit>
void read_toml_file(const std::filesystem::path& path, Config& config, Visit&& visit_fields) {
  const TomlDocument doc = TomlDocument::parse_file(path);
  TomlReader r = doc.reader();
  visit_fields(r, config);
  r.finish();
}

/// The TOML text of `config` through its field list `visit_fields(TomlWriter&, Config&)`.
template <typename Config, typename Visit>
[[nodiscard]] std::string write_toml(const Config& config,
                                     Visit&& visit_fields,
                                     std::string_view header = {}) {
  TomlWriter w;
  Config copy = config;  // the field list takes a non-const config (it also reads)
  visit_fields(w, copy);
  return w.str(header);
}

}  // namespace ite::io
