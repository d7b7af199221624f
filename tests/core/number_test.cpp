// The one number grammar and comment rule of every text input (issue 17, items 15-16).
#include "ite/core/number.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "ite/core/error.hpp"

namespace ite {
namespace {

TEST(NumberTest, DecimalRealsAreAccepted) {
  EXPECT_EQ(parse_real("0.5"), 0.5);
  EXPECT_EQ(parse_real("-2"), -2.0);
  EXPECT_EQ(parse_real("+2"), 2.0);
  EXPECT_EQ(parse_real("1."), 1.0);
  EXPECT_EQ(parse_real(".25"), 0.25);
  EXPECT_EQ(parse_real("1e3"), 1000.0);
  EXPECT_EQ(parse_real("-1.5E-2"), -0.015);
  EXPECT_EQ(parse_real("0.1"), 0.1);  // the nearest double, as from_chars and strtod give
}

TEST(NumberTest, TheSmallestDenormalIsAcceptedAndBeyondADoubleIsNot) {
  EXPECT_EQ(parse_real("4.9e-324"), std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(parse_real("2.2250738585072014e-308"), std::numeric_limits<double>::min());
  EXPECT_EQ(parse_real("1.7976931348623157e308"), std::numeric_limits<double>::max());
  EXPECT_FALSE(parse_real("1e309"));
  EXPECT_FALSE(parse_real("1e-400"));
  EXPECT_EQ(parse_real("0e-400"), 0.0);
}

TEST(NumberTest, HexInfNanSpacesAndCutTokensAreRefused) {
  for (const std::string& bad :
       {std::string("0x1p-1"), std::string("0x10"), std::string("inf"), std::string("-inf"),
        std::string("nan"), std::string("NaN"), std::string(""), std::string(" 1"),
        std::string("1 "), std::string("1,5"), std::string("1e"), std::string("e5"),
        std::string("."), std::string("-"), std::string("1.2.3"), std::string("0.5\0junk", 9),
        std::string("--1"), std::string("1e+")}) {
    EXPECT_FALSE(parse_real(bad)) << bad;
  }
}

TEST(NumberTest, UnsignedIntegersAreDigitsThatFitIn64Bits) {
  EXPECT_EQ(parse_unsigned("0"), 0u);
  EXPECT_EQ(parse_unsigned("18446744073709551615"), std::numeric_limits<std::uint64_t>::max());
  for (const char* bad : {"-1", "+1", "18446744073709551616", "", "0x10", "1.0", " 1", "1e3"}) {
    EXPECT_FALSE(parse_unsigned(bad)) << bad;
  }
}

TEST(NumberTest, AHashStartsACommentAnywhere) {
  EXPECT_EQ(strip_comment("0.5 0.5 # the rest"), "0.5 0.5 ");
  EXPECT_EQ(strip_comment("# a whole line"), "");
  EXPECT_EQ(strip_comment("no comment"), "no comment");
}

TEST(NumberTest, LongAndBinaryTextIsCutForMessages) {
  EXPECT_EQ(quote_for_message("short"), "short");
  const std::string big(1 << 20, 'x');
  const std::string quoted = quote_for_message(big);
  EXPECT_LT(quoted.size(), 100u);
  EXPECT_NE(quoted.find("(1048576 bytes)"), std::string::npos);
  EXPECT_EQ(quote_for_message(std::string("a\0b\n", 4)), "a\\x00b\\x0a");
}

TEST(NumberTest, MessagesWriteTheShortestTextThatReadsBack) {
  EXPECT_EQ(format_number(0.4), "0.4");
  EXPECT_EQ(format_number(-0.1), "-0.1");
  EXPECT_EQ(format_number(-3.0), "-3");
  EXPECT_EQ(format_number(1e-12), "1e-12");
  EXPECT_EQ(format_number(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(format_number(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_number(-std::numeric_limits<double>::infinity()), "-inf");
  for (const double v : {0.1 + 0.2, 1.0 / 3.0, 6.02214076e23, -4.9e-324, 2.2250738585072014e-308}) {
    EXPECT_EQ(parse_real(format_number(v)), v) << format_number(v);
  }
}

TEST(NumberTest, RequireNamesTheConfigTheFieldTheValueAndTheExpectation) {
  EXPECT_NO_THROW(require(true, "world config", "slope_rad", 9.0, "a value in [-pi/4, pi/4]"));
  try {
    require(false, "world config", "slope_rad", 0.9, "a value in [-pi/4, pi/4]");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "world config: slope_rad = 0.9, expected a value in [-pi/4, pi/4]");
  }
}

}  // namespace
}  // namespace ite
