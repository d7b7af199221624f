#pragma once

// A user's own legged robot from MJCF ("mjcf:FILE.xml", docs/mujoco.md "Your own robot") behind
// the run layer's robot seam (run/robot.hpp): its robot config (FILE.toml beside the MJCF by
// default), its damage grammar (missing:BODY, unpowered:ACTUATOR), its map runs (duty factors
// of its feet, the paper's MAP-Elites) and their resume checks.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ite/robots/mjcf/model.hpp"
#include "ite/robots/mjcf/robot_config.hpp"
#include "ite/run/robot.hpp"

namespace ite::robots::mjcf {

/// Reads the robot config of the robot `robot` ("mjcf:FILE.xml"; its MJCF replaces the config's
/// `model`): `robot_config`, or FILE.toml beside FILE.xml when it is empty.
/// @throws ite::ConfigError "--robot ROBOT: no robot config PATH (give --robot-config
///         FILE.toml)" when there is none, and as `load_robot_config`
[[nodiscard]] MjcfRobotConfig load_robot_config_of(const std::string& robot,
                                                   const std::filesystem::path& robot_config);

/// Applies `--damage` values of an MJCF robot (each one value or a comma-separated list):
/// missing:BODY (the body and everything below it removed) and unpowered:ACTUATOR.
/// @throws ite::ConfigError "--damage 'VALUE': expected missing:BODY ... or
///         unpowered:ACTUATOR ... for an MJCF robot"
void apply_damages(MjcfRobotConfig& config, const std::vector<std::string>& damages);

/// @returns "missing fr_thigh, unpowered fl_hip, slope 10 deg", or "intact"
[[nodiscard]] std::string condition_of(const MjcfRobotConfig& config);

/// @returns the FNV-1a hash (64 bits) of a file's bytes, as 16 hex digits
/// @throws ite::IoError when the file cannot be read
[[nodiscard]] std::string file_fingerprint(const std::filesystem::path& path);

/// The resolved config of an MJCF robot's map run (DIR/config.toml): what a resumed run is
/// rebuilt from, with the fingerprints of the MJCF and of the robot config it started with.
struct MjcfMapRunConfig {
  std::string robot;                   ///< "mjcf:FILE.xml" as given
  std::filesystem::path robot_config;  ///< absolute
  std::uint64_t evaluations{0};
  std::uint64_t seed{1};
  int checkpoint_every{10};
  std::string model_fingerprint;
  std::string config_fingerprint;

  [[nodiscard]] std::string to_toml() const;
};

/// @returns whether `path` is a map run's config (a `[map]` table), not a robot config
/// @throws ite::ConfigError (file and line) when it is not TOML
[[nodiscard]] bool is_map_run_config(const std::filesystem::path& path);

/// @throws ite::ConfigError naming the file and key when a key is missing or wrong
[[nodiscard]] MjcfMapRunConfig load_map_run_config(const std::filesystem::path& path);

/// A user's MJCF robot in one condition (damaged, on its slope), on MuJoCo. The model is
/// compiled once on construction and shared by the evaluators; each evaluator settles the
/// robot once.
class MjcfRobot final : public run::Robot {
 public:
  /// @param spec name "mjcf:FILE.xml"; `config` the robot config (default FILE.toml beside
  ///        FILE.xml) or a map run's DIR/config.toml (resuming: the robot config it names, which
  ///        must not have changed since, nor the MJCF); damages and slope_deg (in [-20, 20]
  ///        degrees) as the damage grammar; seed, evaluations, checkpoint_every for map runs;
  ///        physics "" or "mujoco", descriptor "" or "duty", variant "", "map" or "adaptation"
  ///        (one trial); no target
  /// @throws ite::ConfigError naming the file, field, value and expectation (and, resuming,
  ///         "ite map --resume DIR: FILE changed since the run started ..."); ite::IoError /
  ///         ite::SimError when the MJCF cannot be read or compiled
  explicit MjcfRobot(const run::RobotSpec& spec);

  [[nodiscard]] std::string name() const override { return run_.robot; }
  /// "missing fr_thigh, slope 10 deg", or "intact"
  [[nodiscard]] std::string condition() const override { return condition_; }
  /// "mjcf:FILE.xml on MuJoCo 2.2.2 (6 signal groups, 4 feet)"
  [[nodiscard]] std::string description() const override;

  [[nodiscard]] std::size_t genome_dim() const override;
  [[nodiscard]] std::size_t descriptor_dim() const override;

  /// an `MjcfEvaluator` (it settles the robot once)
  [[nodiscard]] std::unique_ptr<qd::Evaluator> make_evaluator() const override;

  /// 5 duty-factor bins per foot (rounded), the paper's sampled emitter and MAP-Elites
  /// settings, physics "mujoco"; config_toml is the run config with the fingerprints
  [[nodiscard]] run::MapSettings map_settings() const override;

  /// @throws ite::ConfigError "WHERE: N parameters per controller, the robot's config has M (3
  ///         per signal group)", "WHERE: descriptors of N values, the robot's config has M
  ///         feet", or "WHERE: the map has no entries"
  void check_map(const io::MapFile& map, const std::string& where) const override;

  /// the map's entries, prior = their fitness
  /// @throws std::invalid_argument as `adapt::Repertoire::from_elites`
  [[nodiscard]] adapt::Repertoire repertoire(const io::MapFile& map) const override;

  /// M-BOA and the baselines with the paper's settings over this robot's genome; no start for
  /// the policy gradient (the map's best entry), no observation noise by default and no shipped
  /// map
  [[nodiscard]] run::AdaptationSettings adaptation_settings() const override;

  /// `ite eval --robot mjcf:...`: the controllers of `--params` or `--params-file` on this robot
  /// with the request's damages and slope (when given), on `threads` threads; one line (or
  /// JSON object) each, after a header line. The hexapod's fields are refused.
  [[nodiscard]] run::EvalReport evaluate_controllers(
      const run::EvalRequest& request) const override;

  /// `ite render --robot mjcf:...`: `--params` or a map entry on this robot with the request's
  /// damages, slope and duration (default: the robot config's), as MuJoCo simulates it (its own
  /// geoms and floor, sim::render::ModelRenderer), the camera following the base body.
  [[nodiscard]] std::string render_trial(
      const run::RenderRequest& request,
      const std::function<void(run::Image)>& frame) const override;

  /// the compiled robot (its config with the damage applied)
  [[nodiscard]] const MjcfModel& model() const { return *model_; }
  /// the map run config (for a robot not built from one: what a new run would write)
  [[nodiscard]] const MjcfMapRunConfig& run_config() const { return run_; }

 private:
  run::RobotSpec spec_;  ///< what it was built from
  MjcfMapRunConfig run_;
  std::unique_ptr<MjcfModel> model_;
  std::string condition_;
};

}  // namespace ite::robots::mjcf
