// ite._ite: the library's robots (robots::make_robot) with their batch evaluation, and MapRun,
// the checkpointed, resumable map run of a robot.

#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl/filesystem.h>

#include "bindings/common.hpp"
#include "ite/core/error.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/map_run.hpp"
#include "ite/run/run_stats.hpp"

namespace ite::python {

// ---- Robot ----

Robot::Robot(run::RobotSpec spec) : spec_(std::move(spec)), robot_(robots::make_robot(spec_)) {}

py::tuple Robot::evaluate(const DoubleArray& genomes, int threads) {
  if (threads < 0) {
    throw py::value_error("Robot.evaluate: threads = " + std::to_string(threads) +
                          ", expected >= 0 (0: all cores)");
  }
  const std::size_t g = robot_->genome_dim();
  const std::size_t d = robot_->descriptor_dim();
  // values are checked by the robot's own evaluator, with its message
  const auto rows = rows_of(genomes, g, std::nullopt, "Robot.evaluate: genomes", true);
  const std::size_t n = rows.size();
  std::vector<qd::Evaluation> out(n);
  std::vector<std::exception_ptr> errors(n);
  if (n > 0) {
    const py::gil_scoped_release release;
    if (!pool_ || pool_threads_ != threads) {
      pool_.reset();
      pool_ = std::make_unique<WorkerPool<qd::Evaluator>>(
          threads, [this] { return robot_->make_evaluator(); });
      pool_threads_ = threads;
    }
    pool_->run(n, [&](qd::Evaluator& e, std::size_t i) {
      try {
        out[i] = e.evaluate(rows[i]);
      } catch (...) {
        errors[i] = std::current_exception();  // the first bad row is reported, whatever the threads
      }
    });
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!errors[i]) {
      continue;
    }
    try {
      std::rethrow_exception(errors[i]);
    } catch (const std::invalid_argument& e) {
      throw py::value_error("Robot.evaluate: genomes[" + std::to_string(i) + "]: " + e.what());
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  py::array_t<double> fitness(static_cast<py::ssize_t>(n));
  py::array_t<double> descriptors({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(d)});
  py::array_t<bool> valid(static_cast<py::ssize_t>(n));
  py::list reasons;
  double* dp = descriptors.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const qd::Evaluation& e = out[i];
    valid.mutable_data()[i] = e.valid;
    fitness.mutable_data()[i] = e.valid ? e.fitness : nan;
    for (std::size_t j = 0; j < d; ++j) {
      dp[i * d + j] = e.valid && j < e.descriptor.size() ? e.descriptor[j] : nan;
    }
    reasons.append(e.reason);
  }
  return py::make_tuple(fitness, descriptors, valid, reasons);
}

namespace {

// the map header of a robot's map runs, or None for a robot built for adaptation only
py::object map_header(const run::Robot& robot) {
  run::MapSettings s;
  try {
    s = robot.map_settings();
  } catch (const ConfigError&) {
    return py::none();
  }
  py::dict d;
  put_map_info(d, s.info);
  d["seed"] = s.map_elites.seed;
  d["batch_size"] = s.map_elites.batch_size;
  d["evaluations"] = s.evaluations;
  d["checkpoint_every"] = s.checkpoint_every;
  return d;
}

py::dict robot_info(const Robot& r) {
  const run::Robot& robot = r.get();
  py::dict d;
  d["name"] = robot.name();
  d["condition"] = robot.condition();
  d["description"] = robot.description();
  d["genome_dim"] = robot.genome_dim();
  d["descriptor_dim"] = robot.descriptor_dim();
  d["variant"] = r.spec().variant;
  const run::AdaptationSettings a = robot.adaptation_settings();
  d["default_noise"] = a.default_noise;
  d["default_map"] = a.default_map;
  d["performance_unit"] = a.performance_unit;
  d["map"] = map_header(robot);
  return d;
}

/// ite.MapRun: run::MapRun with the Python robot object it borrows kept alive.
class MapRun {
 public:
  MapRun(run::MapRun run, py::object robot) : run_(std::move(run)), robot_(std::move(robot)) {}

  static MapRun create(const std::filesystem::path& dir, const py::object& robot, int threads) {
    const Robot& r = robot.cast<const Robot&>();
    std::optional<run::MapRun> made;
    {
      const py::gil_scoped_release release;
      made.emplace(run::MapRun::create(dir, r.get(), threads));
    }
    return MapRun(std::move(*made), robot);
  }

  static MapRun resume(const std::filesystem::path& dir, std::optional<std::uint64_t> evaluations,
                       std::optional<int> checkpoint_every) {
    run::RobotSpec spec = run::robot_spec_of_run(dir);
    spec.evaluations = evaluations;
    spec.checkpoint_every = checkpoint_every;
    py::object robot = py::cast(Robot(std::move(spec)));
    const Robot& r = robot.cast<const Robot&>();
    std::optional<run::MapRun> made;
    {
      const py::gil_scoped_release release;
      made.emplace(run::MapRun::resume(dir, r.get()));
    }
    return MapRun(std::move(*made), robot);
  }

  // the budget reached: true; Ctrl-C (or an exception in progress) stops the run after a
  // checkpoint of the complete generations, then raises
  bool run(std::optional<std::uint64_t> evaluations, int threads, const py::object& progress) {
    run::MapRun& r = get();
    std::atomic<bool> stop{false};
    std::optional<py::error_already_set> pending;
    const run::MapProgressFn on_progress = [&](const run::MapProgress& p) {
      const py::gil_scoped_acquire gil;
      try {
        if (PyErr_CheckSignals() != 0) {
          throw py::error_already_set();
        }
        if (!progress.is_none()) {
          py::dict d;
          d["evaluations"] = p.evaluations;
          d["budget"] = p.budget;
          d["generation"] = p.generation;
          d["stats"] = stats_dict(p.stats);
          d["wall_s"] = p.wall_s;
          d["evals_per_s"] = p.evals_per_s;
          d["eta_s"] = p.eta_s;
          d["checkpoint"] = p.checkpoint;
          progress(d);
        }
      } catch (py::error_already_set& e) {
        pending.emplace(std::move(e));
        stop = true;
      }
    };
    const Robot& robot = robot_.cast<const Robot&>();
    bool done = false;
    {
      const py::gil_scoped_release release;
      const run::BatchEvaluate evaluate = run::thread_pool_evaluate(robot.get(), threads, &stop);
      done = r.run(evaluations.value_or(0), evaluate, on_progress, &stop);
    }
    if (pending) {
      throw std::move(*pending);
    }
    return done;
  }

  Map map() const {
    const run::MapRun& r = get();
    io::MapFile f;
    {
      const py::gil_scoped_release release;
      f = r.map();
    }
    return Map(std::move(f));
  }

  void close() { run_.reset(); }

  [[nodiscard]] run::MapRun& get() {
    if (!run_) {
      throw py::value_error("MapRun: closed");
    }
    return *run_;
  }
  [[nodiscard]] const run::MapRun& get() const {
    if (!run_) {
      throw py::value_error("MapRun: closed");
    }
    return *run_;
  }
  [[nodiscard]] const py::object& robot() const { return robot_; }
  [[nodiscard]] bool closed() const { return !run_.has_value(); }

 private:
  std::optional<run::MapRun> run_;
  py::object robot_;
};

run::RobotSpec robot_spec(const std::string& name, const py::object& damage,
                          std::optional<double> slope_deg, const std::string& physics,
                          const std::string& variant, const std::string& descriptor,
                          std::optional<std::uint64_t> seed,
                          std::optional<std::uint64_t> evaluations,
                          std::optional<int> checkpoint_every,
                          const std::optional<std::filesystem::path>& config,
                          const std::vector<double>& target) {
  run::RobotSpec spec;
  spec.name = name;
  if (py::isinstance<py::str>(damage)) {
    spec.damages = {damage.cast<std::string>()};
  } else if (!damage.is_none()) {
    spec.damages = damage.cast<std::vector<std::string>>();
  }
  spec.slope_deg = slope_deg;
  spec.physics = physics;
  spec.variant = variant;
  spec.descriptor = descriptor;
  spec.seed = seed;
  spec.evaluations = evaluations;
  spec.checkpoint_every = checkpoint_every;
  if (config) {
    spec.config = *config;
  }
  spec.target = target;
  return spec;
}

}  // namespace

void bind_robots(py::module_& m) {
  py::class_<Robot>(m, "Robot", R"(A robot of the library in one condition (ite.make_robot).

robot.evaluate(genomes, threads=1) evaluates the rows of an (n, genome_dim) array on the robot's
trial (its variant) and returns (fitness, descriptors, valid): NaN fitness and descriptor where
not valid. The thread count does not change the results. Evaluators are kept between calls.)")
      .def("_evaluate", &Robot::evaluate, py::arg("genomes"), py::arg("threads") = 1)
      .def_property_readonly("name", [](const Robot& r) { return r.get().name(); })
      .def_property_readonly("condition", [](const Robot& r) { return r.get().condition(); },
                             "The damage in words ('intact', 'missing:3').")
      .def_property_readonly("description", [](const Robot& r) { return r.get().description(); })
      .def_property_readonly("genome_dim", [](const Robot& r) { return r.get().genome_dim(); })
      .def_property_readonly("descriptor_dim", [](const Robot& r) { return r.get().descriptor_dim(); })
      .def_property_readonly("info", &robot_info,
                             "name, condition, genome and descriptor sizes, the adaptation "
                             "defaults, and the header of its maps (None for an adaptation-only "
                             "robot) as a dict.")
      .def_property_readonly("reference_performance",
                             [](const Robot& r) { return r.get().reference_performance(); },
                             "The reference controller's performance on this trial (the "
                             "hexapod's tripod gait), or None.")
      .def("check_map",
           [](const Robot& r, const Map& map, const std::string& where) {
             r.get().check_map(map.file(), where);
           },
           py::arg("map"), py::arg("where") = "map",
           "Raises ite.ConfigError when the map is not one of this robot.")
      .def("__repr__", [](const Robot& r) {
        return "ite.Robot('" + r.get().description() + "', genome_dim=" +
               std::to_string(r.get().genome_dim()) + ", descriptor_dim=" +
               std::to_string(r.get().descriptor_dim()) + ")";
      });

  m.def(
      "make_robot",
      [](const std::string& name, const py::object& damage, std::optional<double> slope_deg,
         const std::string& physics, const std::string& variant, const std::string& descriptor,
         std::optional<std::uint64_t> seed, std::optional<std::uint64_t> evaluations,
         std::optional<int> checkpoint_every, const std::optional<std::filesystem::path>& config,
         const std::vector<double>& target) {
        run::RobotSpec spec = robot_spec(name, damage, slope_deg, physics, variant, descriptor,
                                         seed, evaluations, checkpoint_every, config, target);
        const py::gil_scoped_release release;  // the hexapod settles its model
        return Robot(std::move(spec));
      },
      py::arg("name") = "hexapod", py::kw_only(), py::arg("damage") = py::none(),
      py::arg("slope_deg") = py::none(), py::arg("physics") = "", py::arg("variant") = "",
      py::arg("descriptor") = "", py::arg("seed") = py::none(),
      py::arg("evaluations") = py::none(), py::arg("checkpoint_every") = py::none(),
      py::arg("config") = py::none(), py::arg("target") = std::vector<double>{},
      R"(A robot of the library (robots::make_robot, the fields of run::RobotSpec).

name: "hexapod", "arm" or "mjcf:FILE.xml"; damage: a str or a list in the robot's grammar
(hexapod: missing:L, shortened:L[:F], unpowered:L, repaired:L; arm: stuck:J[:DEG], offset:J:DEG);
slope_deg; physics "ode" | "mujoco"; variant "map" (the map-creation trial) | "adaptation";
descriptor; seed, evaluations, checkpoint_every (of its map runs); config: a TOML file over the
robot's defaults (configs/map_hexapod.toml, FILE.toml for an MJCF robot); target: the arm's
point to reach (adaptation variant). Empty/None: the robot's default. Raises ite.ConfigError
with the library's message for a bad value or a field that does not apply.)");

  m.def("robot_names", &robots::robot_names, "The robot names make_robot takes in this build.");

  py::class_<run::MapRunStats>(m, "MapRunStats", R"(The progress of a map run as its folder records it (ite.read_map_run_stats).

name, emitter, robot, qd_score_offset (and offset_source: 'map.toml', 'config.toml' or
'default'); history: one record per generation of stats.csv (generation, evaluations, elites,
coverage, best, mean, qd_score, fitness_sum = qd_score + elites * qd_score_offset, elapsed_s,
cpu_s: NaN when the file has no complete cpu_s column, no_cpu_reason says why); row_at(n): the
index of the last record with at most n evaluations, None when the run has not reached n.)")
      .def_property_readonly("dir", [](const run::MapRunStats& s) { return s.dir; })
      .def_readonly("name", &run::MapRunStats::name)
      .def_readonly("emitter", &run::MapRunStats::emitter)
      .def_readonly("robot", &run::MapRunStats::robot)
      .def_readonly("qd_score_offset", &run::MapRunStats::qd_score_offset)
      .def_readonly("offset_source", &run::MapRunStats::offset_source)
      .def_readonly("no_cpu_reason", &run::MapRunStats::no_cpu_reason)
      .def("row_at", &run::MapRunStats::row_at, py::arg("evaluations"))
      .def("_history_columns",
           [](const run::MapRunStats& s) {
             py::dict d;
             const auto ints = [](const std::vector<std::int64_t>& v) {
               return py::array_t<std::int64_t>(static_cast<py::ssize_t>(v.size()), v.data());
             };
             std::vector<double> fitness_sum(s.size());
             for (std::size_t i = 0; i < s.size(); ++i) {
               fitness_sum[i] = s.fitness_sum(i);
             }
             const std::vector<double> cpu_s =
                 s.cpu_s.empty() ? std::vector<double>(s.size(), std::nan("")) : s.cpu_s;
             d["generation"] = ints(s.generations);
             d["evaluations"] = ints(s.evaluations);
             d["elites"] = ints(s.elites);
             d["coverage"] = vector_array(s.coverage);
             d["best"] = vector_array(s.best);
             d["mean"] = vector_array(s.mean);
             d["qd_score"] = vector_array(s.qd_score);
             d["fitness_sum"] = vector_array(fitness_sum);
             d["elapsed_s"] = vector_array(s.elapsed_s);
             d["cpu_s"] = vector_array(cpu_s);
             return d;
           })
      .def("__len__", &run::MapRunStats::size)
      .def("__repr__", [](const run::MapRunStats& s) {
        return "ite.MapRunStats('" + s.dir.string() + "', " + std::to_string(s.size()) +
               " generations, evaluations=" + std::to_string(s.evaluations.back()) + ")";
      });

  m.def("read_map_run_stats", &run::read_map_run_stats, py::arg("dir"),
        "Reads DIR/stats.csv and the run's header (DIR/map.toml, else DIR/config.toml) as an "
        "ite.MapRunStats; a run still going (or stopped before its first checkpoint) reads too. "
        "Raises ite.ConfigError / ite.IoError naming the file (and line and column).");

  py::class_<MapRun>(m, "MapRun", R"(A checkpointed, resumable MAP-Elites run of a robot in a folder.

MapRun.create(out_dir, robot, threads=0) starts one (out_dir must not hold a map), or
MapRun.resume(dir) continues one (the robot from DIR/config.toml); run.run(evaluations,
threads=0) runs until that many evaluations in all (None: the configured budget), writing the
map and stats.csv at every checkpoint, as ite map does. Ctrl-C stops it after a checkpoint of
the complete generations (then raises KeyboardInterrupt); resuming gives the same map as an
uninterrupted run. The folder is locked until close() (or the end of a with block).)")
      .def_static("_create", &MapRun::create, py::arg("out_dir"), py::arg("robot"),
                  py::arg("threads") = 0)
      .def_static("resume", &MapRun::resume, py::arg("dir"), py::kw_only(),
                  py::arg("evaluations") = py::none(), py::arg("checkpoint_every") = py::none(),
                  "Continues the run in dir; evaluations, checkpoint_every replace its config's.")
      .def("run", &MapRun::run, py::arg("evaluations") = py::none(), py::arg("threads") = 0,
           py::arg("progress") = py::none(),
           "Runs until `evaluations` in all (None: the configured budget) on `threads` threads "
           "(0: all cores) without the GIL; progress(dict) after every generation. Returns True "
           "when the budget is reached.")
      .def_property_readonly("map", &MapRun::map, "The map as it would be written now (an ite.Map).")
      .def_property_readonly("robot", &MapRun::robot)
      .def_property_readonly("dir", [](const MapRun& r) { return r.get().dir(); })
      .def_property_readonly("evaluations", [](const MapRun& r) { return r.get().evaluations(); })
      .def_property_readonly("budget", [](const MapRun& r) { return r.get().settings().evaluations; },
                             "The configured budget (0: none).")
      .def_property_readonly("resumed", [](const MapRun& r) { return r.get().resumed(); })
      .def_property_readonly("closed", &MapRun::closed)
      .def("stats", [](const MapRun& r) { return stats_dict(r.get().map_elites().archive().stats()); })
      .def("close", &MapRun::close, "Releases the run and the folder's lock.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](MapRun& r, const py::args&) { r.close(); })
      .def("__repr__", [](const MapRun& r) {
        if (r.closed()) {
          return std::string("ite.MapRun(closed)");
        }
        return "ite.MapRun('" + r.get().dir().string() + "', evaluations=" +
               std::to_string(r.get().evaluations()) + ")";
      });
}

}  // namespace ite::python
