#include "ite/core/genome_text.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <unistd.h>

#include "ite/core/error.hpp"

namespace ite {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

const GenomeText kThree{.genome_dim = 3, .what = "joint commands in [0, 1]"};
const GenomeText kArchive{.genome_dim = 2, .prefixed_dim = 4, .what = "parameters"};

std::filesystem::path write_temp(const std::string& name, const std::string& content) {
  const auto path = std::filesystem::temp_directory_path() / ("ite_genome_text_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << content;
  return path;
}

TEST(GenomeTextTest, NumbersAreSeparatedByWhitespaceOrCommas) {
  EXPECT_EQ(parse_genome_text("0 0.5,1", "x", kThree), (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(parse_genome_text(" .25\t1e-1 ,, 1.\r\n", "x", kThree),
            (std::vector<double>{0.25, 0.1, 1.0}));
}

TEST(GenomeTextTest, ThePrefixedLayoutKeepsTheLastGenes) {
  // the first two values are not genes and may be any number
  EXPECT_EQ(parse_genome_text("-3 7.5 0.25 1", "x", kArchive), (std::vector<double>{0.25, 1.0}));
  EXPECT_EQ(parse_genome_text("0.5 0", "x", kArchive), (std::vector<double>{0.5, 0.0}));
  EXPECT_THAT([] { (void)parse_genome_text("1 1 1", "x", kArchive); },
              ThrowsMessage<ConfigError>(HasSubstr("x: found 3 numbers, expected 2 parameters")));
}

TEST(GenomeTextTest, BadTextNamesTheSourceTheValueAndTheExpectation) {
  EXPECT_THAT([] { (void)parse_genome_text("0.5 0.5", "--params", kThree); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("--params: found 2 numbers, expected 3 joint commands in [0, 1]")));
  EXPECT_THAT([] { (void)parse_genome_text("0.5 0x1p-1 0.5", "f:2", kThree); },
              ThrowsMessage<ConfigError>(HasSubstr("f:2: value 2 ('0x1p-1') is not a number")));
  EXPECT_THAT([] { (void)parse_genome_text("0.5 0.5 nan", "f", kThree); },
              ThrowsMessage<ConfigError>(HasSubstr("value 3 ('nan') is not a number")));
  EXPECT_THAT([] { (void)parse_genome_text("0.5 1.5 0", "f", kThree); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("f: parameter p1 = '1.5', expected a number in [0, 1]")));
  EXPECT_THAT([] { (void)parse_genome_text("9 9 -0.1 0", "f", kArchive); },
              ThrowsMessage<ConfigError>(HasSubstr("parameter p0 = '-0.1'")));
}

TEST(GenomeTextTest, FilesStripCommentsAnywhereAndKeepLineNumbers) {
  const auto path = write_temp("ok.txt",
                               "# header\n\n0 0 0  # the first\n   # indented\n1,1,1#tight\n");
  const std::vector<GenomeLine> lines = read_genome_file(path, kThree);
  ASSERT_EQ(lines.size(), 2U);
  EXPECT_EQ(lines[0].line, 3);
  EXPECT_EQ(lines[0].genome, (std::vector<double>{0.0, 0.0, 0.0}));
  EXPECT_EQ(lines[1].line, 5);
  EXPECT_EQ(lines[1].genome, (std::vector<double>{1.0, 1.0, 1.0}));
  std::filesystem::remove(path);
}

TEST(GenomeTextTest, FileErrorsNameThePathAndTheLine) {
  const auto bad = write_temp("bad.txt", "0 0 0\n0 2 0 # two\n");
  EXPECT_THAT([&] { (void)read_genome_file(bad, kThree); },
              ThrowsMessage<ConfigError>(HasSubstr(bad.string() + ":2: parameter p1 = '2'")));
  std::filesystem::remove(bad);
  EXPECT_THAT([] { (void)read_genome_file("/nonexistent/params.txt", kThree); },
              ThrowsMessage<IoError>(
                  HasSubstr("/nonexistent/params.txt: cannot open the parameters file")));
  const auto empty = write_temp("empty.txt", "# nothing\n\n  # at all\n");
  EXPECT_THAT([&] { (void)read_genome_file(empty, kThree); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "no controllers (every line is blank or a comment), expected one controller "
                  "of 3 numbers per line")));
  std::filesystem::remove(empty);
}

}  // namespace
}  // namespace ite
