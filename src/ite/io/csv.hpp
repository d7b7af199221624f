#pragma once

// The one CSV layer of ite's tables (stats.csv, adaptation traces, experiments' raw.csv, the
// plots' data): a header row naming the columns, then one record per line; fields are separated
// by commas and may be quoted ("a, b", with "" for a quote, RFC 4180). Readers find columns by
// name, so files with more columns (or in another order) still read.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ite::io {

namespace detail {
struct CsvHeader;
}  // namespace detail

/// One record of a `CsvTable`, with its line for messages.
class CsvRecord {
 public:
  /// @returns the line of the file the record is on (1-based; the header is line 1)
  [[nodiscard]] int line() const { return line_; }

  [[nodiscard]] std::size_t size() const { return fields_.size(); }

  /// @returns the text of a field (quotes removed)
  [[nodiscard]] const std::string& field(std::size_t column) const { return fields_.at(column); }

  /// A field as a real number in the grammar of `ite::parse_real` (no hex; finite), or also
  /// "nan", "inf" and "-inf" (as ite writes them) when `allow_non_finite`.
  /// @throws ite::IoError "SOURCE:LINE: column 'NAME' is 'TEXT', expected a number"
  [[nodiscard]] double number(std::size_t column, bool allow_non_finite = false) const;

  /// A field as a decimal integer (an optional '-' then digits) that fits in 64 bits.
  /// @throws ite::IoError "SOURCE:LINE: column 'NAME' is 'TEXT', expected an integer"
  [[nodiscard]] std::int64_t integer(std::size_t column) const;

 private:
  friend class CsvTable;
  CsvRecord(std::shared_ptr<const detail::CsvHeader> header,
            int line,
            std::vector<std::string> fields)
      : header_(std::move(header)), line_(line), fields_(std::move(fields)) {}

  [[noreturn]] void fail(std::size_t column, std::string_view expected) const;

  std::shared_ptr<const detail::CsvHeader> header_;
  int line_{0};
  std::vector<std::string> fields_;
};

/// A CSV file read whole: its header and its records (blank lines skipped; a trailing '\r' is
/// dropped, so files with Windows line ends read too).
class CsvTable {
 public:
  /// @param what says what the file should be, for messages ("the stats.csv of `ite map`
  ///        (generation,evaluations,...)")
  /// @throws ite::IoError "PATH: cannot read WHAT"; ite::ConfigError "PATH: empty file,
  ///         expected WHAT"; ite::IoError "PATH:LINE: N fields, expected M as in the header" and
  ///         on an unterminated quote
  [[nodiscard]] static CsvTable read_file(const std::filesystem::path& path, std::string what);

  /// The same from text; `source` names it in messages.
  [[nodiscard]] static CsvTable parse(std::string_view text, std::string source, std::string what);

  /// @returns the file (or source) the table came from
  [[nodiscard]] const std::string& source() const;

  [[nodiscard]] const std::vector<std::string>& header() const;

  /// @returns the index of the first column called `name`, if any
  [[nodiscard]] std::optional<std::size_t> find(std::string_view name) const;

  /// @returns the index of the column `name`
  /// @throws ite::ConfigError "SOURCE: no 'NAME' column, expected WHAT"
  [[nodiscard]] std::size_t column(std::string_view name) const;

  [[nodiscard]] const std::vector<CsvRecord>& records() const { return records_; }

 private:
  CsvTable(std::shared_ptr<const detail::CsvHeader> header, std::vector<CsvRecord> records)
      : header_(std::move(header)), records_(std::move(records)) {}

  std::shared_ptr<const detail::CsvHeader> header_;
  std::vector<CsvRecord> records_;
};

/// Splits one CSV line into its fields (a trailing comma ends with an empty field; quoted
/// fields lose their quotes, "" stands for a quote).
/// @returns nothing when a quote is not closed
[[nodiscard]] std::optional<std::vector<std::string>> split_csv_line(std::string_view line);

/// @returns `text` in double quotes, each quote doubled: a field that may hold commas
[[nodiscard]] std::string csv_quoted(std::string_view text);

/// @returns the fields joined by commas, ended by a newline (fields written as given: format
///          numbers, quote text with `csv_quoted`)
[[nodiscard]] std::string csv_record(std::span<const std::string> fields);

}  // namespace ite::io
