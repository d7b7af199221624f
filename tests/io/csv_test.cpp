#include "ite/io/csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>
#include <unistd.h>

#include "ite/core/error.hpp"

namespace ite::io {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

constexpr const char* kWhat = "a test table (a,b,...)";

CsvTable table(const std::string& text) {
  return CsvTable::parse(text, "t.csv", kWhat);
}

TEST(CsvTest, ColumnsAreFoundByNameAndRecordsKeepTheirLines) {
  const CsvTable t = table("gen,best,name\n1,0.5,a\n\n2,-1e-3,b\r\n");
  EXPECT_EQ(t.header(), (std::vector<std::string>{"gen", "best", "name"}));
  EXPECT_EQ(t.column("best"), 1U);
  EXPECT_EQ(t.find("worst"), std::nullopt);
  ASSERT_EQ(t.records().size(), 2U);
  EXPECT_EQ(t.records()[0].line(), 2);
  EXPECT_EQ(t.records()[1].line(), 4);  // the blank line is skipped, not renumbered
  EXPECT_EQ(t.records()[1].integer(0), 2);
  EXPECT_EQ(t.records()[1].number(1), -1e-3);
  EXPECT_EQ(t.records()[1].field(2), "b");  // the '\r' of a Windows line end is dropped
}

TEST(CsvTest, QuotedFieldsMayHoldCommasAndQuotes) {
  EXPECT_EQ(split_csv_line("\"a, b\",\"say \"\"hi\"\"\",,x,"),
            (std::vector<std::string>{"a, b", "say \"hi\"", "", "x", ""}));
  EXPECT_EQ(split_csv_line("\"open"), std::nullopt);
  // what csv_quoted writes reads back
  const std::string text = "multi(bandit: iso_line, \"cma\")";
  EXPECT_EQ(split_csv_line(csv_quoted(text) + ",1"), (std::vector<std::string>{text, "1"}));
  const std::vector<std::string> fields{"1", csv_quoted("a,b"), "2.5"};
  EXPECT_EQ(csv_record(fields), "1,\"a,b\",2.5\n");
}

TEST(CsvTest, BadTablesNameTheFileTheLineAndTheExpectation) {
  EXPECT_THAT([] { (void)table(""); },
              ThrowsMessage<ConfigError>(HasSubstr("t.csv: empty file, expected " +
                                                   std::string(kWhat))));
  EXPECT_THAT([] { (void)table("a,b\n1,2\n1,2,3\n"); },
              ThrowsMessage<IoError>(HasSubstr("t.csv:3: 3 fields, expected 2 as in the header")));
  EXPECT_THAT([] { (void)table("a,b\n1,\"2\n"); },
              ThrowsMessage<IoError>(HasSubstr("t.csv:2: a quote is not closed")));
  EXPECT_THAT([] { (void)table("a,b\n1,2\n").column("c"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("t.csv: no 'c' column, expected " + std::string(kWhat))));
  EXPECT_THAT([] { (void)CsvTable::read_file("/nonexistent/stats.csv", kWhat); },
              ThrowsMessage<IoError>(HasSubstr("/nonexistent/stats.csv: cannot read a test")));
}

TEST(CsvTest, NumbersFollowTheOneGrammarAndNonFiniteOnesOnlyWhenAsked) {
  const CsvTable t = table("a,b,c,d\nx,nan,0x1p-1,1.5\n");
  const CsvRecord& r = t.records()[0];
  EXPECT_THAT([&] { (void)r.number(0); },
              ThrowsMessage<IoError>(HasSubstr("t.csv:2: column 'a' is 'x', expected a number")));
  EXPECT_THAT([&] { (void)r.number(1); },
              ThrowsMessage<IoError>(HasSubstr("column 'b' is 'nan', expected a number")));
  EXPECT_TRUE(std::isnan(r.number(1, /*allow_non_finite=*/true)));
  EXPECT_THAT([&] { (void)r.number(2); }, ThrowsMessage<IoError>(HasSubstr("'0x1p-1'")));
  EXPECT_THAT([&] { (void)r.integer(3); },
              ThrowsMessage<IoError>(HasSubstr("column 'd' is '1.5', expected an integer")));
  const CsvTable ints = table("i\n-7\n9223372036854775807\n9223372036854775808\n-\n");
  EXPECT_EQ(ints.records()[0].integer(0), -7);
  EXPECT_EQ(ints.records()[1].integer(0), 9223372036854775807);
  EXPECT_THROW((void)ints.records()[2].integer(0), IoError);
  EXPECT_THROW((void)ints.records()[3].integer(0), IoError);
}

TEST(CsvTest, FilesReadAsTheirText) {
  const auto path = std::filesystem::temp_directory_path() / ("ite_csv_test_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(path) << "generation,cpu_s\n1,\n2,0.5\n";
  const CsvTable t = CsvTable::read_file(path, kWhat);
  EXPECT_EQ(t.source(), path.string());
  ASSERT_EQ(t.records().size(), 2U);
  EXPECT_EQ(t.records()[0].field(1), "");  // a resumed run's empty cpu_s
  EXPECT_EQ(t.records()[1].number(1), 0.5);
  std::filesystem::remove(path);
}

TEST(CsvWriterTest, WrittenTablesReadBackToTheSameFieldsAndNumbers) {
  // the reader is the independent check of the writer: every field and number comes back
  CsvWriter w({"name", "trial", "x", "fixed", "general", "ok"}, "a test table");
  const std::vector<double> xs{0.1, 1.0 / 3.0, -2.5e-300, 12345678.9};
  for (std::size_t k = 0; k < xs.size(); ++k) {
    CsvRow row;
    row.quoted(k == 0 ? "a, \"b\"" : "plain").add(static_cast<long>(k) - 1).add(xs[k]);
    row.fixed(xs[k], 3).general(xs[k], 4).add(k % 2 == 0);
    w.write(row);
  }
  EXPECT_EQ(w.num_rows(), xs.size());
  EXPECT_EQ(w.header(), "name,trial,x,fixed,general,ok\n");
  const CsvTable t = table(w.text());
  ASSERT_EQ(t.records().size(), xs.size());
  EXPECT_EQ(t.records()[0].field(0), "a, \"b\"");
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const CsvRecord& r = t.records()[k];
    EXPECT_EQ(r.integer(t.column("trial")), static_cast<long>(k) - 1);
    EXPECT_EQ(r.number(t.column("x")), xs[k]) << "the shortest text reads back exactly";
    EXPECT_NEAR(r.number(t.column("fixed")), xs[k], 0.0005);
    EXPECT_NEAR(r.number(t.column("general")), xs[k], std::abs(xs[k]) * 1e-3);
    EXPECT_EQ(r.integer(t.column("ok")), k % 2 == 0 ? 1 : 0);
  }
  EXPECT_EQ(t.records()[0].field(t.column("fixed")), "0.100");
  EXPECT_EQ(t.records()[1].field(0), "plain");
  CsvRow text;
  text.add("stuck:5:45,weak:2:0.5").add("plain").add("a \"b\"");
  EXPECT_EQ(text.text(), "\"stuck:5:45,weak:2:0.5\",plain,\"a \"\"b\"\"\"\n")
      << "text is quoted only when it must be";
  EXPECT_EQ(t.records()[3].field(t.column("general")), "1.235e+07");
}

TEST(CsvWriterTest, ARowOfAnotherWidthThanTheHeaderIsRefused) {
  CsvWriter w({"a", "b"}, "the trace of a test");
  CsvRow narrow;
  narrow.add(1);
  EXPECT_THAT([&] { w.write(narrow); },
              ThrowsMessage<std::logic_error>(
                  HasSubstr("the trace of a test: a row of 1 fields, expected 2 as in the header")));
  CsvRow wide;
  wide.add_all(std::vector<double>{1.0, 2.0, 3.0});
  EXPECT_THROW(w.write(wide), std::logic_error);
  EXPECT_EQ(w.num_rows(), 0U);
  EXPECT_EQ(w.text(), "a,b\n") << "nothing of a refused row is written";
}

}  // namespace
}  // namespace ite::io
