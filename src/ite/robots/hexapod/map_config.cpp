#include "ite/robots/hexapod/map_config.hpp"

#include <cmath>
#include <fmt/format.h>

#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/io/toml_config.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/descriptor.hpp"
#include "ite/sim/physics.hpp"

namespace ite::robots::hexapod {

MapRunConfig::MapRunConfig() {
  // the hexapod's displacement can be negative: the QD score counts from -1 m
  map_elites.archive.qd_score_offset = -1.0;
}

void MapRunConfig::validate() const {
  const auto fail = [](const std::string& field, const std::string& value,
                       const std::string& expected) {
    throw ConfigError(fmt::format("map config: {} = {}, expected {}", field, value, expected));
  };
  if (robot != "hexapod") {
    throw ConfigError(fmt::format("map config: [map] robot = '{}', but this is a run of the "
                                  "hexapod (ite map without --robot, or --robot hexapod); run "
                                  "that config with --robot {}",
                                  quote_for_message(robot), quote_for_message(robot)));
  }
  (void)sim::parse_physics(physics, "map config: physics");
  if (physics == "mujoco" && evaluation.dt_s != EvalConfig{}.dt_s) {
    fail("evaluation.dt_s", fmt::format("{}", evaluation.dt_s),
         "0.015 with physics mujoco (the control step; MuJoCo's own step is 5 ms)");
  }
  try {
    (void)descriptor_spec(descriptor);
  } catch (const ConfigError& e) {
    fail("descriptor", descriptor, std::string("a known descriptor: ") + e.what());
  }
  if (checkpoint_every < 1) {
    fail("checkpoint_every", std::to_string(checkpoint_every), "an integer >= 1 (generations)");
  }
  if (cells != "grid" && cells != "cvt") {
    fail("map.cells", cells, "'grid' or 'cvt'");
  }
  if (cells == "cvt" && (cvt_cells < 1 || cvt_samples < cvt_cells)) {
    fail("map.cvt_samples", std::to_string(cvt_samples),
         fmt::format("at least map.cvt_cells = {} (and cvt_cells >= 1)", cvt_cells));
  }
  emitter.validate();
  if (!std::isfinite(slope_deg) || slope_deg < -20.0 || slope_deg > 20.0) {
    fail("evaluation.slope_deg", fmt::format("{}", slope_deg), "degrees in [-20, 20]");
  }
  map_elites.validate();
  evaluation.validate();
  (void)parse_damages(damage);
}

namespace {

/// The one field list of the hexapod's map config (configs/map_hexapod.toml): defaults are
/// MapRunConfig's; `dt_s` is the evaluation's control step, applied with `with_time_step`.
template <typename Archive>
void visit_fields(Archive& a, MapRunConfig& c, double& dt_s) {
  a.table("map", [&](Archive& m) {
    m.field("robot", c.robot);
    m.field("physics", c.physics);
    m.field("descriptor", c.descriptor);
    m.field("evaluations", c.evaluations);
    m.field("seed", c.seed);
    m.field("checkpoint_every", c.checkpoint_every);
    m.field("cells", c.cells);
    m.field("cvt_cells", c.cvt_cells);
    m.field("cvt_samples", c.cvt_samples);
  });
  a.table("map_elites", [&](Archive& m) {
    m.field("num_random_init", c.map_elites.num_random_init);
    m.field("batch_size", c.map_elites.batch_size);
  });
  a.table("archive", [&](Archive& r) {
    r.choice("insertion_rule", c.map_elites.archive.insertion_rule,
             {{"paper", qd::InsertionRule::kPaper}, {"elitist", qd::InsertionRule::kElitist}});
    r.field("epsilon", c.map_elites.archive.epsilon);
    r.field("qd_score_offset", c.map_elites.archive.qd_score_offset);
  });
  a.table("emitter", [&](Archive& e) { qd::visit_fields(e, c.emitter); });
  a.table("evaluation", [&](Archive& v) {
    v.choice("variant", c.evaluation.variant,
             {{"map", EvalConfig::Variant::kMapCreation},
              {"adaptation", EvalConfig::Variant::kAdaptation}});
    v.field("duration_s", c.evaluation.duration_s);
    v.field("dt_s", dt_s);
    v.field("slope_deg", c.slope_deg);
    v.field("damage", c.damage);
  });
}

}  // namespace

std::string MapRunConfig::to_toml() const {
  double dt_s = evaluation.dt_s;
  return io::write_toml(
      *this, [&](io::TomlWriter& w, MapRunConfig& c) { visit_fields(w, c, dt_s); },
      "# ite map: resolved configuration (defaults = Cully et al. 2015)\n");
}

void load_map_config(const std::filesystem::path& path, MapRunConfig& c) {
  double dt = c.evaluation.dt_s;
  io::read_toml_file(path, c, [&](io::TomlReader& r, MapRunConfig& config) {
    visit_fields(r, config, dt);
  });
  const std::string where = path.string();
  // every check of the settings names the file they come from
  try {
    if (dt != c.evaluation.dt_s) {
      c.evaluation = c.evaluation.with_time_step(dt);
    }
    c.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", where, e.what()));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: {}", where, e.what()));
  }
}

}  // namespace ite::robots::hexapod
