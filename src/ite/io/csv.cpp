#include "ite/io/csv.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite::io {

namespace detail {

struct CsvHeader {
  std::string source;
  std::string what;
  std::vector<std::string> names;
};

}  // namespace detail

// --- records --------------------------------------------------------------------------------

void CsvRecord::fail(std::size_t column, std::string_view expected) const {
  throw IoError(fmt::format("{}:{}: column '{}' is '{}', expected {}", header_->source, line_,
                            column < header_->names.size() ? header_->names[column] : "?",
                            quote_for_message(field(column)), expected));
}

double CsvRecord::number(std::size_t column, bool allow_non_finite) const {
  const std::string& text = field(column);
  if (const std::optional<double> v = parse_real(text)) {
    return *v;
  }
  if (allow_non_finite) {
    if (text == "nan" || text == "-nan") {
      return std::numeric_limits<double>::quiet_NaN();
    }
    if (text == "inf" || text == "-inf") {
      return text[0] == '-' ? -std::numeric_limits<double>::infinity()
                            : std::numeric_limits<double>::infinity();
    }
  }
  fail(column, "a number");
}

std::int64_t CsvRecord::integer(std::size_t column) const {
  const std::string& text = field(column);
  std::int64_t value = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const bool digits_only =
      !text.empty() && std::all_of(text.begin() + (text[0] == '-' ? 1 : 0), text.end(),
                                   [](char c) { return c >= '0' && c <= '9'; });
  const std::from_chars_result r = std::from_chars(first, last, value);
  if (!digits_only || text == "-" || r.ec != std::errc() || r.ptr != last) {
    fail(column, "an integer");
  }
  return value;
}

// --- lines ----------------------------------------------------------------------------------

std::optional<std::vector<std::string>> split_csv_line(std::string_view line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
    } else {
      field += c;
    }
  }
  if (quoted) {
    return std::nullopt;
  }
  fields.push_back(std::move(field));
  return fields;
}

std::string csv_quoted(std::string_view text) {
  std::string q = "\"";
  for (const char c : text) {
    q += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return q + "\"";
}

std::string csv_record(std::span<const std::string> fields) {
  std::string out;
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (k > 0) {
      out += ',';
    }
    out += fields[k];
  }
  out += '\n';
  return out;
}

// --- writing ---------------------------------------------------------------------------------

CsvRow& CsvRow::add(std::string_view text) {
  if (text.find_first_of(",\"\r\n") != std::string_view::npos) {
    return quoted(text);
  }
  fields_.emplace_back(text);
  return *this;
}

CsvRow& CsvRow::quoted(std::string_view text) {
  fields_.push_back(csv_quoted(text));
  return *this;
}

CsvRow& CsvRow::add(double value) {
  fields_.push_back(fmt::format("{}", value));
  return *this;
}

CsvRow& CsvRow::add_all(std::span<const double> values) {
  for (const double v : values) {
    add(v);
  }
  return *this;
}

CsvRow& CsvRow::fixed(double value, int decimals) {
  fields_.push_back(fmt::format("{:.{}f}", value, decimals));
  return *this;
}

CsvRow& CsvRow::general(double value, int digits) {
  fields_.push_back(fmt::format("{:.{}g}", value, digits));
  return *this;
}

std::string CsvRow::text() const { return csv_record(fields_); }

CsvWriter::CsvWriter(std::vector<std::string> columns, std::string name)
    : columns_(std::move(columns)), name_(std::move(name)), text_(csv_record(columns_)) {}

CsvWriter& CsvWriter::write(const CsvRow& row) {
  if (row.size() != columns_.size()) {
    throw std::logic_error(fmt::format("{}: a row of {} fields, expected {} as in the header",
                                       name_, row.size(), columns_.size()));
  }
  text_ += row.text();
  ++num_rows_;
  return *this;
}

// --- tables ---------------------------------------------------------------------------------

CsvTable CsvTable::read_file(const std::filesystem::path& path, std::string what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw IoError(fmt::format("{}: cannot read {}", path.string(), what));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw IoError(fmt::format("{}: read error", path.string()));
  }
  return parse(text.str(), path.string(), std::move(what));
}

CsvTable CsvTable::parse(std::string_view text, std::string source, std::string what) {
  auto header = std::make_shared<detail::CsvHeader>();
  header->source = std::move(source);
  header->what = std::move(what);
  std::vector<CsvRecord> records;
  int line_no = 0;
  bool have_header = false;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    if (have_header && line.empty()) {
      continue;
    }
    std::optional<std::vector<std::string>> fields = split_csv_line(line);
    if (!fields) {
      throw IoError(fmt::format("{}:{}: a quote is not closed", header->source, line_no));
    }
    if (!have_header) {
      header->names = std::move(*fields);
      have_header = true;
      continue;
    }
    if (fields->size() != header->names.size()) {
      throw IoError(fmt::format("{}:{}: {} fields, expected {} as in the header",
                                header->source, line_no, fields->size(), header->names.size()));
    }
    records.push_back(CsvRecord(header, line_no, std::move(*fields)));
  }
  if (!have_header) {
    throw ConfigError(fmt::format("{}: empty file, expected {}", header->source, header->what));
  }
  return {std::move(header), std::move(records)};
}

const std::string& CsvTable::source() const {
  return header_->source;
}

const std::vector<std::string>& CsvTable::header() const {
  return header_->names;
}

std::optional<std::size_t> CsvTable::find(std::string_view name) const {
  const auto& names = header_->names;
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    return std::nullopt;
  }
  return static_cast<std::size_t>(it - names.begin());
}

std::size_t CsvTable::column(std::string_view name) const {
  if (const std::optional<std::size_t> c = find(name)) {
    return *c;
  }
  throw ConfigError(
      fmt::format("{}: no '{}' column, expected {}", header_->source, name, header_->what));
}

}  // namespace ite::io
