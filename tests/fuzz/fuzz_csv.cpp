// libFuzzer target: the CSV layer (io/csv: stats.csv, traces, raw.csv, the plots' data). Any input
// is a table or an ite::Error. A table's every record has the header's field count; its fields
// written back with csv_quoted/csv_record and split again are the same fields.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "ite/core/error.hpp"
#include "ite/io/csv.hpp"

namespace {

void require(bool ok) {
  if (!ok) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const ite::io::CsvTable table = ite::io::CsvTable::parse(text, "fuzz.csv", "a table");
    const std::size_t width = table.header().size();
    for (const ite::io::CsvRecord& record : table.records()) {
      require(record.size() == width);
      require(record.line() >= 2);
      std::vector<std::string> quoted;
      for (std::size_t c = 0; c < record.size(); ++c) {
        quoted.push_back(ite::io::csv_quoted(record.field(c)));
        try {
          (void)record.number(c, c % 2 == 0);
          (void)record.integer(c);
        } catch (const ite::Error&) {
          // a field that is not a number is refused with its line and column
        }
      }
      std::string line = ite::io::csv_record(quoted);
      require(!line.empty() && line.back() == '\n');
      line.pop_back();
      // quoted fields that hold no line break come back as they were
      bool has_newline = false;
      for (std::size_t c = 0; c < record.size(); ++c) {
        has_newline = has_newline || record.field(c).find_first_of("\r\n") != std::string::npos;
      }
      if (!has_newline) {
        const auto again = ite::io::split_csv_line(line);
        require(again.has_value() && again->size() == record.size());
        for (std::size_t c = 0; c < record.size(); ++c) {
          require((*again)[c] == record.field(c));
        }
      }
    }
    for (const std::string& name : table.header()) {
      require(table.find(name).has_value());
    }
  } catch (const ite::Error&) {
    // a refusal naming the source, line and expectation
  }
  return 0;
}
