#include "ite/robots/arm/map_config.hpp"

#include <string>

#include <fmt/core.h>

#include "ite/core/error.hpp"
#include "ite/io/toml_config.hpp"

namespace ite::robots::arm {

ArmMapConfig::ArmMapConfig() {
  map_elites.num_random_init = 400;
  map_elites.batch_size = 400;
  map_elites.archive.qd_score_offset = -3.0;  // fitness >= -(pi/2)^2: rad^2
}

void ArmMapConfig::validate() const {
  (void)grid_config(cells_per_dim);
  if (checkpoint_every < 1) {
    throw ConfigError(
        fmt::format("arm map config: map.checkpoint_every = {}, expected an "
                    "integer >= 1 (generations)",
                    checkpoint_every));
  }
  map_elites.validate();
  polynomial.validate();
}

namespace {

/// The one field list of an arm map config (configs/map_arm.toml): defaults are ArmMapConfig's.
template <typename Archive>
void visit_fields(Archive& a, ArmMapConfig& c) {
  std::string robot = "arm";
  a.table("map", [&](Archive& m) {
    m.field("robot", robot, {.choices = {"arm"}, .note = "this is ite map --robot arm"});
    m.field("evaluations", c.evaluations);
    m.field("seed", c.seed);
    m.field("cells_per_dim", c.cells_per_dim);
    m.field("checkpoint_every", c.checkpoint_every);
  });
  a.table("map_elites", [&](Archive& m) {
    m.field("num_random_init", c.map_elites.num_random_init);
    m.field("batch_size", c.map_elites.batch_size);
  });
  a.table("emitter", [&](Archive& e) {
    e.field("eta", c.polynomial.eta);
    e.field("mutation_rate", c.polynomial.mutation_rate);
  });
}

}  // namespace

std::string ArmMapConfig::to_toml() const {
  return io::write_toml(
      *this, [](io::TomlWriter& w, ArmMapConfig& c) { visit_fields(w, c); },
      "# ite map --robot arm: resolved configuration (docs/arm.md)\n");
}

void load_arm_map_config(const std::filesystem::path& path, ArmMapConfig& c) {
  io::read_toml_file(path, c, [](io::TomlReader& r, ArmMapConfig& config) {
    visit_fields(r, config);
  });
  try {
    c.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", path.string(), e.what()));
  }
}

}  // namespace ite::robots::arm
