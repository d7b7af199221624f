#include "ite/robots/hexapod/damage.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"

namespace ite::robots::hexapod {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

TEST(DamageTest, ParsesEveryKindAndCombinations) {
  const Damage d = parse_damages({"missing:1", "shortened:3", "unpowered:2,repaired:5",
                                  "shortened:4:0.75"});
  ASSERT_EQ(d.legs.size(), 5u);
  EXPECT_EQ(d.legs[0].kind, LegDamage::Kind::kMissing);
  EXPECT_EQ(d.legs[0].leg, 1);
  EXPECT_EQ(d.legs[1].kind, LegDamage::Kind::kShortened);
  EXPECT_DOUBLE_EQ(d.legs[1].factor, 0.5);
  EXPECT_EQ(d.legs[2].kind, LegDamage::Kind::kUnpowered);
  EXPECT_EQ(d.legs[3].kind, LegDamage::Kind::kRepaired);
  EXPECT_EQ(d.legs[3].leg, 5);
  EXPECT_DOUBLE_EQ(d.legs[4].factor, 0.75);
  EXPECT_TRUE(d.is_missing(1));
  EXPECT_FALSE(d.is_missing(3));
  EXPECT_EQ(d.missing_legs(), std::vector<int>{1});
  EXPECT_EQ(d.to_string(), "missing:1,shortened:3:0.5,unpowered:2,repaired:5,shortened:4:0.75");
  EXPECT_EQ(Damage{}.to_string(), "intact");
}

TEST(DamageTest, BadSpecsGiveClearErrors) {
  EXPECT_THAT([] { (void)parse_damage("missing:7"); },
              ThrowsMessage<ConfigError>(HasSubstr("leg '7' is not a leg index")));
  EXPECT_THAT([] { (void)parse_damage("shortened:2:-1"); },
              ThrowsMessage<ConfigError>(HasSubstr("factor '-1' is invalid")));
  EXPECT_THAT([] { (void)parse_damage("broken:2"); },
              ThrowsMessage<ConfigError>(HasSubstr("unknown damage kind 'broken'")));
  EXPECT_THAT([] { (void)parse_damage("missing"); },
              ThrowsMessage<ConfigError>(HasSubstr("has 1 field(s)")));
  EXPECT_THAT([] { (void)parse_damage("missing:1:0.5"); },
              ThrowsMessage<ConfigError>(HasSubstr("has 3 field(s)")));
  EXPECT_THAT([] { (void)parse_damage("missing:x"); },
              ThrowsMessage<ConfigError>(HasSubstr("leg 'x'")));
  EXPECT_THAT([] { (void)parse_damage(""); },
              ThrowsMessage<ConfigError>(HasSubstr("empty value")));
  EXPECT_THAT([] { (void)parse_damages({"missing:2", "unpowered:2"}); },
              ThrowsMessage<ConfigError>(HasSubstr("leg 2 is missing and also unpowered")));
}

}  // namespace
}  // namespace ite::robots::hexapod
