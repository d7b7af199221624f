#include "ite/robots/mjcf/robot_config.hpp"

#include <array>
#include <optional>

#include <fmt/format.h>

#include "ite/core/error.hpp"
#include "ite/io/toml_config.hpp"

namespace ite::robots::mjcf {

namespace {

/// The one field list of a robot config (docs/mujoco.md, "Your own robot"): defaults are
/// `MjcfRobotConfig`'s, `model` is the MJCF as written (relative to the config file).
template <typename Archive>
void visit_fields(Archive& a, MjcfRobotConfig& c, std::string& model,
                  bool model_required) {
  a.field("model", model, {.required = model_required, .note = "the MJCF file"});
  a.field("base_body", c.base_body, {.required = true});
  a.field("forward_axis", c.forward_axis);
  a.field("feet", c.feet, {.required = true, .note = "the feet's geom names"});
  a.field("ground_geom", c.ground_geom);
  a.field("duration_s", c.duration_s);
  a.field("control_dt_s", c.control_dt_s);
  a.field("settle_s", c.settle_s);
  a.tables(
      "signal", c.signals,
      [](Archive& s, SignalGroup& g, std::size_t index) {
        if (g.name.empty()) {
          g.name = fmt::format("signal {}", index);
        }
        s.field("name", g.name);
        s.field("actuators", g.actuators, {.required = true});
        s.field("signs", g.signs);
        std::optional<std::array<double, 2>> range;
        if (g.ctrl_lower < g.ctrl_upper) {
          range = std::array<double, 2>{g.ctrl_lower, g.ctrl_upper};
        }
        s.field("ctrl_range", range, {.note = "[lower, upper]"});
        if (range) {
          if constexpr (Archive::kReads) {
            if (!((*range)[0] < (*range)[1])) {
              s.fail("ctrl_range", "[lower, upper] with lower < upper");
            }
          }
          g.ctrl_lower = (*range)[0];
          g.ctrl_upper = (*range)[1];
        }
      },
      {.required = true});
}

}  // namespace

std::filesystem::path parse_robot_flag(std::string_view value) {
  constexpr std::string_view kPrefix = "mjcf:";
  if (value.substr(0, kPrefix.size()) != kPrefix || value.size() == kPrefix.size()) {
    throw ConfigError(fmt::format("--robot '{}': expected hexapod or mjcf:FILE.xml", value));
  }
  return std::filesystem::path(std::string(value.substr(kPrefix.size())));
}

MjcfRobotConfig load_robot_config(const std::filesystem::path& path,
                                               const std::filesystem::path& model_override) {
  MjcfRobotConfig c;
  c.source = path.string();
  std::string model;
  io::read_toml_file(path, c, [&](io::TomlReader& r, MjcfRobotConfig& config) {
    visit_fields(r, config, model, model_override.empty());
  });
  c.model_path = !model_override.empty() ? model_override : path.parent_path() / model;
  return c;
}

std::string robot_config_to_toml(const MjcfRobotConfig& config) {
  std::string model = config.model_path.string();
  return io::write_toml(
      config,
      [&](io::TomlWriter& w, MjcfRobotConfig& c) {
        visit_fields(w, c, model, true);
      },
      "# ite: an MJCF robot's config (docs/mujoco.md, \"Your own robot\")\n");
}

}  // namespace ite::robots::mjcf
