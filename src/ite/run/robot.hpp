#pragma once

// The robot seam of the run layer: one robot kind in one condition (damage, slope, physics,
// trial variant). A robot says what a map of it is and gives one evaluator per thread; the map
// run (run/map_run.hpp), the adaptation loop (run/adaptation.hpp) and the experiments drive it
// without knowing which robot it is. Robots implement it in their own folders
// (src/ite/robots/NAME/robot.hpp); `ite::robots::make_robot` (src/ite/robots/registry.hpp) is
// the one place that turns a name into a robot.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/policy_gradient.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/error.hpp"
#include "ite/io/map_io.hpp"
#include "ite/qd/archive.hpp"
#include "ite/qd/emitter.hpp"
#include "ite/qd/evaluator.hpp"
#include "ite/qd/map_elites.hpp"

namespace ite::run {

/// Which robot, in which condition: what `robots::make_robot` builds. Every field has the
/// robot's own default when left empty; a field that does not apply to the robot is an error
/// (ite::ConfigError naming it), never ignored.
struct RobotSpec {
  /// "hexapod", "arm" or "mjcf:FILE.xml"
  std::string name{"hexapod"};
  /// the map configuration (TOML) overlaying the robot's defaults: the hexapod's and the arm's
  /// map config (configs/map_hexapod.toml), the MJCF robot config (default FILE.toml beside
  /// FILE.xml); a run directory's `config.toml` when resuming. Empty: the defaults.
  std::filesystem::path config;
  /// damages in the robot's grammar (hexapod: missing:L, shortened:L[:F], unpowered:L,
  /// repaired:L; arm: stuck:J[:DEG], offset:J:DEG; MJCF: missing:BODY, unpowered:ACTUATOR);
  /// when given, they replace the config's
  std::vector<std::string> damages;
  std::optional<double> slope_deg;  ///< ground slope in degrees, replaces the config's
  std::string physics;              ///< "ode" | "mujoco"; empty: the config's (robot default)
  /// "map": the map-creation trial (the 2015 map simulator); "adaptation": the trial the
  /// damaged robot runs when adapting (hexapod: the adaptation simulator; arm: reaching
  /// `target`). Empty: the robot's default for what it is used for (map for map runs).
  std::string variant;
  std::string descriptor;                ///< the behaviour descriptor; empty: the config's
  std::optional<std::uint64_t> seed;     ///< the map run's seed; replaces the config's
  /// the map run's budget (total evaluations, `--evals`); replaces the config's, and is what
  /// MapSettings::evaluations and the resolved config.toml say
  std::optional<std::uint64_t> evaluations;
  /// generations between checkpoints (`--checkpoint-every`); replaces the config's
  std::optional<int> checkpoint_every;
  std::vector<double> target;            ///< arm, adaptation variant: the point to reach (m)
};

/// What a map run of a robot is: everything `MapRun` needs besides the evaluations.
struct MapSettings {
  std::size_t genome_dim{0};
  std::size_t descriptor_dim{0};
  /// the cells of a new run; `threads` may be used to build them (a CVT); a resumed run takes
  /// the checkpoint's
  std::function<qd::CellSpace(int threads)> make_cells;
  /// a new emitter with the configured settings (its state comes from the checkpoint on resume)
  std::function<std::unique_ptr<qd::Emitter>()> make_emitter;
  qd::MapElitesConfig map_elites{};  ///< seed included
  std::uint64_t evaluations{0};      ///< the configured budget; 0: it must be given to the run
  int checkpoint_every{10};          ///< generations between checkpoints
  io::MapInfo info;                  ///< the map header (the counters are filled in by the run)
  std::string config_toml;           ///< the resolved configuration, DIR/config.toml
  std::string fitness_unit{"m"};     ///< of the progress line
  int fitness_decimals{2};
};

/// How a robot is adapted: the adapters' settings for it (the paper's for the hexapod; the
/// arm's kernel and stop rule, ITE_SPEC.md "Robotic arm"). `max_trials` is set by the caller.
struct AdaptationSettings {
  adapt::MboaConfig mboa{};
  adapt::BoParamsConfig bo_params{};
  adapt::PolicyGradientConfig policy_gradient{};
  /// the policy-gradient baseline's start (the hexapod's reference gait, as in the paper);
  /// empty for a robot without a reference controller (an MJCF robot): the map's best entry
  std::vector<double> start;
  /// the observation model of simulated adaptation when the user does not choose one:
  /// "paper" (the 2015 experiments' N(0.95, 0.1²) factor, the hexapod) or "none"
  std::string default_noise{"none"};
  std::string performance_unit{"m"};
  /// the robot adapted, in words, for the header line of `ite adapt`: "the hexapod (missing:3,
  /// slope 0 deg)", "mjcf:quadruped.xml (intact)"
  std::string subject;
  /// the map adapted with when none is given: the name of a shipped map (DATA/maps/NAME, e.g.
  /// "hexapod_duty"); empty: a map must be given
  std::string default_map;
};

/// What `ite adapt` asks of a robot with an adaptation session of its own
/// (`Robot::adaptation_session`): the flags as given; the robot refuses (ite::ConfigError naming
/// them) those that do not apply to it.
struct AdaptationRequest {
  std::filesystem::path map;          ///< the map (the robot's default map when none was given)
  std::vector<std::string> damages;   ///< in the robot's damage grammar
  std::string damage_set;             ///< a named set of damage conditions (the arm's "paper")
  std::string target;                 ///< the arm's target, "X,Y" in m; empty: its default
  std::string method{"ite"};
  int trials{0};                      ///< 0: the robot's default budget
  std::uint64_t seed{1};
  bool json{false};                   ///< the outcome as JSON on stdout
  std::filesystem::path trace;        ///< every trial to this CSV, as it happens
  double slope_deg{0.0};              ///< given where it may not apply: refused
  bool external{false};               ///< a physical robot's session (`--external`, `--resume`)
  std::string noise;                  ///< the observation model as given; empty: none given
  /// the progress lines (stderr); empty: quiet
  std::function<void(const std::string& line)> log;
};

/// What `ite eval` asks of a robot: which controllers, in which condition, on what, and how to
/// report them. The robot refuses (ite::ConfigError naming them) what does not apply to it, with
/// the messages of `ite eval`.
struct EvalRequest {
  bool reference{false};              ///< the robot's reference controller (`--reference`)
  std::string params;                 ///< one controller as text (`--params`)
  std::filesystem::path params_file;  ///< one controller per line (`--params-file`)
  std::vector<std::string> damages;   ///< in the robot's damage grammar (`--damage`)
  double slope_deg{0.0};              ///< the ground's slope, in [-20, 20] degrees
  std::string variant{"map"};         ///< the hexapod's trial: "map" | "adaptation"
  std::string physics{"ode"};         ///< "ode" | "mujoco"
  double dt_s{0.0};                   ///< the physics step (s); 0: the robot's
  int euler_axes{1};                  ///< the hexapod's ODE servo motor rows: 1 or 3
  std::filesystem::path telemetry;    ///< one trial's signals to this CSV (the hexapod's)
  int threads{0};                     ///< worker threads; 0: all cores
  bool json{false};                   ///< one JSON object per controller, else a table
  /// progress, as controllers finish: (done, total); may be empty
  std::function<void(std::size_t done, std::size_t total)> on_done;
};

/// What `ite eval` prints of an `EvalRequest`.
struct EvalReport {
  std::string text;                   ///< stdout: JSON lines, or the robot's header and table
  std::size_t evaluations{0};
  int threads{1};                     ///< the threads that ran them
  /// the physics steps of all trials, for `--bench`; none: the robot has no timing report
  std::optional<long> physics_steps;
};

/// What `ite render` asks of a robot: a video of one trial of one controller, drawn frame by
/// frame. Fields left at their "not given" value take the robot's defaults; the robot refuses
/// (ite::ConfigError naming them) those that do not apply to it.
struct RenderRequest {
  bool reference{false};              ///< the robot's reference controller
  std::string params;                 ///< one controller as text
  std::filesystem::path map;          ///< or an entry of this map
  long long entry{-1};                ///< the map entry (0-based)
  std::vector<std::string> damages;   ///< in the robot's damage grammar
  double slope_deg{0.0};
  std::string variant;                ///< the trial; empty: not given
  std::string physics;                ///< empty: not given
  std::optional<double> duration_s;   ///< the trial's length (s); none: not given
  int width{640};                     ///< pixels
  int height{480};
  double fps{30.0};                   ///< frames per second of the video
  std::filesystem::path out;          ///< the video file, for the progress line
  /// the progress lines (stderr); empty: quiet
  std::function<void(const std::string& line)> log;
};

/// One frame of a rendered trial: RGB, 3 bytes a pixel, the top row first.
struct Image {
  int width{0};
  int height{0};
  std::vector<std::uint8_t> rgb;
};

/// One robot kind in one condition. Immutable once built and safe to share between threads:
/// the shared model (MuJoCo's mjModel, the hexapod's RobotModel) is built once, and
/// `make_evaluator()` gives each thread its own mutable simulation.
class Robot {
 public:
  Robot() = default;
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;
  Robot(Robot&&) = delete;
  Robot& operator=(Robot&&) = delete;
  virtual ~Robot() = default;

  /// "hexapod", "arm", "mjcf:FILE.xml": the `robot` of its maps' headers
  [[nodiscard]] virtual std::string name() const = 0;
  /// the condition in words: "intact", "missing leg 3, slope 10 deg"
  [[nodiscard]] virtual std::string condition() const = 0;
  /// what runs, for progress lines: "hexapod on ODE 0.16.2 (intact)"
  [[nodiscard]] virtual std::string description() const = 0;

  [[nodiscard]] virtual std::size_t genome_dim() const = 0;
  [[nodiscard]] virtual std::size_t descriptor_dim() const = 0;

  /// A new evaluator (one per thread) of this robot's trial (its `variant`): fitness (the
  /// map's fitness, or the adaptation's performance), descriptor, valid.
  [[nodiscard]] virtual std::unique_ptr<qd::Evaluator> make_evaluator() const = 0;

  /// What a map of this robot is (map variant).
  /// @throws ite::ConfigError when the robot was built for adaptation only
  [[nodiscard]] virtual MapSettings map_settings() const = 0;

  /// @param where names the map at the start of the message: its path, or the flag and path
  ///        that gave it (e.g. "--map maps/arm"; MapRun::resume gives "--resume DIR")
  /// @throws ite::ConfigError "WHERE: ..." when `map` is not a map of this robot (another
  ///         robot, other genome or descriptor sizes, no entries)
  virtual void check_map(const io::MapFile& map, const std::string& where) const = 0;

  /// The adapters' search space on `map`: its entries with their prior mean (the map's fitness
  /// for the hexapod; −‖descriptor − target‖ for the arm).
  [[nodiscard]] virtual adapt::Repertoire repertoire(const io::MapFile& map) const = 0;

  [[nodiscard]] virtual AdaptationSettings adaptation_settings() const = 0;

  /// `ite eval`: evaluates the controllers `request` gives, in the request's condition (its
  /// damages and slope, over this robot's), and reports them. A robot without an `ite eval`
  /// report keeps this default.
  /// @throws ite::ConfigError on a field that does not apply, a bad controller, damage or file
  /// `ite adapt` on a robot that runs its own session (the arm: a target to reach, the paper's
  /// damage set, its trace and report): runs it and returns what goes to stdout. The default,
  /// for robots adapted by the common loop (make_evaluator with variant "adaptation" through
  /// run_adaptation), returns nothing.
  /// @throws ite::ConfigError on a field that does not apply or a bad value
  [[nodiscard]] virtual std::optional<std::string> adaptation_session(
      const AdaptationRequest& request) const {
    (void)request;
    return std::nullopt;
  }

  /// `ite render`: simulates the request's trial and passes its frames, in order, to `frame`.
  /// @returns the trial's outcome in words, for the last line ("1.23 m", "0.40 m (died: ...)")
  /// @throws ite::ConfigError for a bad request, or (this default) a robot `ite render` cannot
  ///         draw; ite::SimError when rendering fails; what `frame` throws
  [[nodiscard]] virtual std::string render_trial(
      const RenderRequest& request, const std::function<void(Image frame)>& frame) const {
    (void)request;
    (void)frame;
    throw ConfigError("--robot '" + name() +
                      "': ite render draws the hexapod or an MJCF robot (mjcf:FILE.xml)");
  }

  /// The performance of the robot's reference controller in this condition (the hexapod's
  /// tripod gait on the adaptation trial), reported beside an adaptation; none without one.
  [[nodiscard]] virtual std::optional<double> reference_performance() const {
    return std::nullopt;
  }

  [[nodiscard]] virtual EvalReport evaluate_controllers(const EvalRequest& request) const {
    (void)request;
    throw ConfigError("--robot " + name() + ": ite eval has no report for this robot");
  }
};

}  // namespace ite::run
