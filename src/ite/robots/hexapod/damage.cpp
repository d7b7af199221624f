#include "ite/robots/hexapod/damage.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fmt/format.h>

#include "ite/core/error.hpp"
#include "ite/robots/hexapod/controller.hpp"

namespace ite::robots::hexapod {

namespace {

constexpr std::string_view kExpected =
    "expected missing:L, shortened:L[:FACTOR], unpowered:L or repaired:L with L in 0..5";

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = s.find(sep, start);
    parts.push_back(s.substr(start, pos == std::string_view::npos ? pos : pos - start));
    if (pos == std::string_view::npos) {
      return parts;
    }
    start = pos + 1;
  }
}

int parse_leg(std::string_view text, std::string_view spec) {
  int leg = -1;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, leg);
  if (ec != std::errc() || ptr != end || leg < 0 || leg >= kNumLegs) {
    throw ConfigError(fmt::format("--damage '{}': leg '{}' is not a leg index, expected an "
                                  "integer in 0..5",
                                  spec, text));
  }
  return leg;
}

double parse_factor(std::string_view text, std::string_view spec) {
  double f = 0.0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, f);
  if (ec != std::errc() || ptr != end || !std::isfinite(f) || f <= 0.0 || f > 1.0) {
    throw ConfigError(fmt::format("--damage '{}': factor '{}' is invalid, expected a number in "
                                  "(0, 1] (the tibia length factor)",
                                  spec, text));
  }
  return f;
}

std::string_view kind_name(LegDamage::Kind kind) {
  switch (kind) {
    case LegDamage::Kind::kMissing:
      return "missing";
    case LegDamage::Kind::kShortened:
      return "shortened";
    case LegDamage::Kind::kUnpowered:
      return "unpowered";
    case LegDamage::Kind::kRepaired:
      return "repaired";
  }
  return "?";
}

}  // namespace

std::vector<LegDamage> parse_damage(std::string_view spec) {
  std::vector<LegDamage> out;
  if (spec.empty()) {
    throw ConfigError(fmt::format("--damage '': empty value, {}", kExpected));
  }
  for (std::string_view item : split(spec, ',')) {
    const auto fields = split(item, ':');
    const std::string_view kind = fields[0];
    LegDamage d;
    if (kind == "missing") {
      d.kind = LegDamage::Kind::kMissing;
    } else if (kind == "shortened") {
      d.kind = LegDamage::Kind::kShortened;
    } else if (kind == "unpowered") {
      d.kind = LegDamage::Kind::kUnpowered;
    } else if (kind == "repaired") {
      d.kind = LegDamage::Kind::kRepaired;
    } else {
      throw ConfigError(
          fmt::format("--damage '{}': unknown damage kind '{}', {}", spec, kind, kExpected));
    }
    const std::size_t max_fields = (d.kind == LegDamage::Kind::kShortened) ? 3 : 2;
    if (fields.size() < 2 || fields.size() > max_fields) {
      throw ConfigError(fmt::format("--damage '{}': '{}' has {} field(s), {}", spec, item,
                                    fields.size(), kExpected));
    }
    d.leg = parse_leg(fields[1], spec);
    if (fields.size() == 3) {
      d.factor = parse_factor(fields[2], spec);
    }
    out.push_back(d);
  }
  return out;
}

Damage parse_damages(const std::vector<std::string>& specs) {
  Damage damage;
  for (const std::string& s : specs) {
    for (const LegDamage& d : parse_damage(s)) {
      damage.legs.push_back(d);
    }
  }
  damage.validate();
  return damage;
}

bool Damage::is_missing(int leg) const {
  return std::any_of(legs.begin(), legs.end(), [leg](const LegDamage& d) {
    return d.leg == leg && d.kind == LegDamage::Kind::kMissing;
  });
}

std::vector<int> Damage::missing_legs() const {
  std::vector<int> out;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (is_missing(leg)) {
      out.push_back(leg);
    }
  }
  return out;
}

std::string Damage::to_string() const {
  if (legs.empty()) {
    return "intact";
  }
  std::string s;
  for (const LegDamage& d : legs) {
    if (!s.empty()) {
      s += ',';
    }
    s += fmt::format("{}:{}", kind_name(d.kind), d.leg);
    if (d.kind == LegDamage::Kind::kShortened) {
      s += fmt::format(":{}", d.factor);
    }
  }
  return s;
}

void Damage::validate() const {
  for (const LegDamage& d : legs) {
    if (d.leg < 0 || d.leg >= kNumLegs) {
      throw ConfigError(fmt::format("damage: leg {} is out of range, expected 0..5", d.leg));
    }
    if (d.kind == LegDamage::Kind::kShortened
        && (!std::isfinite(d.factor) || d.factor <= 0.0 || d.factor > 1.0)) {
      throw ConfigError(fmt::format("damage: shortened:{} has factor {}, expected (0, 1]", d.leg,
                                    d.factor));
    }
    if (d.kind != LegDamage::Kind::kMissing && is_missing(d.leg)) {
      throw ConfigError(fmt::format("damage: leg {} is missing and also {}; a missing leg takes "
                                    "no other damage",
                                    d.leg, kind_name(d.kind)));
    }
  }
}

}  // namespace ite::robots::hexapod
