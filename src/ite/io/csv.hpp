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
#include <type_traits>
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

/// One record being written: fields are added in column order, numbers formatted as ite
/// writes them (integers in decimal, reals as the shortest text that reads back as the same
/// double unless a precision is asked, booleans as 1 / 0).
class CsvRow {
 public:
  /// text as is, or in quotes (`csv_quoted`) when it holds a comma, a quote or a line end
  CsvRow& add(std::string_view text);
  CsvRow& add(const char* text) { return add(std::string_view(text)); }
  CsvRow& add(const std::string& text) { return add(std::string_view(text)); }
  /// text in quotes (`csv_quoted`) always
  CsvRow& quoted(std::string_view text);
  CsvRow& add(bool value) { return add(std::string_view(value ? "1" : "0")); }
  CsvRow& add(double value);
  template <class Int>
    requires(std::is_integral_v<Int> && !std::is_same_v<Int, bool>)
  CsvRow& add(Int value) {
    fields_.push_back(std::to_string(value));
    return *this;
  }
  /// each value with add(double)
  CsvRow& add_all(std::span<const double> values);
  /// a real with `decimals` digits after the point ("{:.Nf}")
  CsvRow& fixed(double value, int decimals);
  /// a real with `digits` significant digits ("{:.Ng}")
  CsvRow& general(double value, int digits);

  [[nodiscard]] std::size_t size() const { return fields_.size(); }
  [[nodiscard]] const std::vector<std::string>& fields() const { return fields_; }
  /// @returns csv_record(fields())
  [[nodiscard]] std::string text() const;

 private:
  std::vector<std::string> fields_;
};

/// A CSV table being written: its header, then rows of the header's width (a row of another
/// width is a programming error: std::logic_error naming both widths and the table).
class CsvWriter {
 public:
  /// @param name names the table in messages ("the trace of ite adapt")
  CsvWriter(std::vector<std::string> columns, std::string name);

  /// appends a row
  /// @throws std::logic_error if its width is not the header's
  CsvWriter& write(const CsvRow& row);

  [[nodiscard]] const std::vector<std::string>& columns() const { return columns_; }
  [[nodiscard]] std::size_t num_rows() const { return num_rows_; }
  /// @returns the header line (ended by a newline)
  [[nodiscard]] std::string header() const { return csv_record(columns_); }
  /// @returns the whole table so far: the header line, then the rows
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  std::vector<std::string> columns_;
  std::string name_;
  std::string text_;
  std::size_t num_rows_{0};
};

}  // namespace ite::io
