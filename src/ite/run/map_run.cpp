#include "ite/run/map_run.hpp"

#include <chrono>
#include <deque>
#include <fstream>
#include <optional>
#include <string_view>
#include <utility>

#include <fmt/core.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <toml++/toml.h>

#include "ite/core/atomic_file.hpp"
#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/file_lock.hpp"
#include "ite/core/parallel.hpp"
#include "ite/io/csv.hpp"

namespace ite::run {

namespace {

const std::vector<std::string> kStatsColumns{
    "generation", "evaluations", "batch_size", "invalid",  "new",       "improved", "elites",
    "coverage",   "best",        "mean",       "qd_score", "elapsed_s", "cpu_s"};

std::string stats_row(const qd::GenerationStats& g, double elapsed_s, double cpu_s) {
  io::CsvRow row;
  row.add(g.generation).add(g.num_evaluations).add(g.batch_size).add(g.num_invalid);
  row.add(g.num_new).add(g.num_improved).add(g.archive.num_elites);
  row.fixed(g.archive.coverage, 6).fixed(g.archive.best_fitness, 6);
  row.fixed(g.archive.mean_fitness, 6).fixed(g.archive.qd_score, 4);
  row.fixed(elapsed_s, 3).fixed(cpu_s, 3);
  ITE_CHECK(row.size() == kStatsColumns.size(), "stats_row: a row of the stats.csv's width");
  return row.text();
}

/// CPU time (user + system, all threads) of this process so far, s
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(u.ru_utime) + seconds(u.ru_stime);
}

/// The stats rows of a run directory up to (and including) `generations` (io::CsvTable: the
/// columns by name), with the wall and CPU time of the last one. Runs written before the cpu_s
/// column get an empty cpu_s (and count CPU time from 0 on resume, as do rows whose cpu_s is
/// empty). No stats.csv (or an empty one): no rows.
std::vector<std::string> read_stats_rows(const std::filesystem::path& path,
                                         std::uint64_t generations,
                                         double& elapsed_s,
                                         double& cpu_s) {
  std::vector<std::string> rows;
  std::error_code ec;
  if (std::filesystem::file_size(path, ec) == 0 || ec) {
    return rows;
  }
  const io::CsvTable csv = io::CsvTable::read_file(path, "the stats.csv of `ite map`");
  const std::size_t c_wall = csv.column("elapsed_s");
  const std::optional<std::size_t> c_cpu = csv.find("cpu_s");
  for (const io::CsvRecord& r : csv.records()) {
    if (rows.size() >= generations) {
      break;
    }
    elapsed_s = r.number(c_wall);
    if (c_cpu && !r.field(*c_cpu).empty()) {
      cpu_s = r.number(*c_cpu);
    }
    std::vector<std::string> fields;
    for (std::size_t k = 0; k < r.size(); ++k) {
      fields.push_back(r.field(k));
    }
    if (!c_cpu) {
      fields.emplace_back();  // the cpu_s column, empty
    }
    rows.push_back(io::csv_record(fields));
  }
  return rows;
}

/// Locks the run folder `dir` for this process (DIR/.ite.lock), so that two runs never write
/// one folder, then removes the temporaries that killed runs left in it (`.map.toml.tmp.PID`
/// etc. of dead PIDs). A folder that does not exist is not locked (nothing can be resumed from
/// it). @throws ite::IoError naming the other process when it holds the lock
FileLock lock_run_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    return {};
  }
  FileLock lock = FileLock::acquire(dir / ".ite.lock", "the run folder " + dir.string());
  // only the files a run writes, only of processes that are gone
  (void)remove_stale_temporaries(dir, [](std::string_view name) {
    return name == "map.toml" || name == "stats.csv" || name == "config.toml"
           || (name.starts_with("map.") && name.ends_with(".bin"));
  });
  return lock;
}

void require_checkpoint(const io::MapFile& map, const std::filesystem::path& dir) {
  if (!map.rng_state) {
    throw IoError(
        fmt::format("{}: the map has no checkpoint state (not written by ite map?)", dir.string()));
  }
}

void require_first_checkpoint(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(dir / "config.toml", ec)
      && !std::filesystem::exists(dir / "map.toml", ec)) {
    throw IoError(
        fmt::format("{}: the run was stopped before its first checkpoint (a "
                    "config.toml but no map.toml): there is nothing to resume; start "
                    "it again with the command that started it (ite map ... --out {}; "
                    "its settings are in {})",
                    dir.string(), dir.string(), (dir / "config.toml").string()));
  }
}

qd::MapElitesState state_of_checkpoint(const io::MapFile& map) {
  qd::MapElitesState state;
  state.elites = map.elites;
  state.rng_state = *map.rng_state;
  state.num_evaluations = map.info.num_evaluations;
  state.num_generations = map.info.num_generations;
  state.emitter_state = map.emitter_state.value_or("");
  return state;
}

}  // namespace

struct MapRun::Impl {
  std::filesystem::path dir;
  MapSettings settings;
  FileLock lock;  ///< held from before the checkpoint is read until the run ends
  qd::CellSpace cells;
  std::unique_ptr<qd::MapElites> me;
  bool resumed{false};
  std::vector<std::string> rows;  ///< stats.csv, without its header
  double last_elapsed_s{0.0};     ///< of the last row (the next rows count from it)
  double last_cpu_s{0.0};

  Impl(std::filesystem::path d, MapSettings s, FileLock l, qd::CellSpace c)
      : dir(std::move(d)), settings(std::move(s)), lock(std::move(l)), cells(std::move(c)) {}

  void start(const qd::MapElitesState* state) {
    me = std::make_unique<qd::MapElites>(settings.map_elites, cells, settings.make_emitter());
    if (state != nullptr) {
      me->restore_state(*state);
    }
  }

  [[nodiscard]] io::MapFile map_of(const qd::MapElitesState& state) const {
    io::MapInfo info = settings.info;
    info.num_evaluations = state.num_evaluations;
    info.num_generations = state.num_generations;
    qd::Archive archive(cells, settings.map_elites.archive);
    for (const qd::Elite& e : state.elites) {
      archive.restore(e);
    }
    io::MapFile map = io::map_from_archive(archive, info);
    map.genome_dim = settings.genome_dim;
    map.rng_state = state.rng_state;
    if (!state.emitter_state.empty()) {
      map.emitter_state = state.emitter_state;
    }
    return map;
  }

  /// stats.csv, then the map (whose payload names the evaluations), both atomically
  void save(const qd::MapElitesState& state) const {
    std::string csv = io::csv_record(kStatsColumns);
    for (const auto& r : rows) {
      csv += r;
    }
    write_file_atomically(dir / "stats.csv", csv);
    io::write_map(dir, map_of(state));
  }
};

MapRun::MapRun(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

MapRun::MapRun(MapRun&&) noexcept = default;
MapRun& MapRun::operator=(MapRun&&) noexcept = default;
MapRun::~MapRun() = default;

MapRun MapRun::create(const std::filesystem::path& dir, const Robot& robot, int threads) {
  MapSettings settings = robot.map_settings();
  // lock the folder, then check that no other run started in it
  std::filesystem::create_directories(dir);
  FileLock lock = lock_run_dir(dir);
  require_new_run_dir(dir);
  qd::CellSpace cells = settings.make_cells(resolve_num_threads(threads));
  auto impl = std::make_unique<Impl>(dir, std::move(settings), std::move(lock), std::move(cells));
  impl->start(nullptr);
  write_file_atomically(dir / "config.toml", impl->settings.config_toml);
  return MapRun(std::move(impl));
}

MapRun MapRun::resume(const std::filesystem::path& dir, const Robot& robot) {
  MapSettings settings = robot.map_settings();
  FileLock lock = lock_run_dir(dir);
  require_first_checkpoint(dir);
  const io::MapFile map = io::read_map(dir);
  if (!map.elites.empty()) {
    robot.check_map(map, "--resume " + dir.string());
  } else if (map.info.robot != robot.name()) {
    // a checkpoint of the first generation may hold no elite yet
    throw ConfigError(fmt::format("--resume {}: a run of the {} robot, not of {}", dir.string(),
                                  map.info.robot, robot.name()));
  }
  require_checkpoint(map, dir);
  auto impl = std::make_unique<Impl>(dir, std::move(settings), std::move(lock), map.cells);
  const qd::MapElitesState state = state_of_checkpoint(map);
  impl->start(&state);
  impl->resumed = true;
  impl->rows = read_stats_rows(dir / "stats.csv", state.num_generations, impl->last_elapsed_s,
                               impl->last_cpu_s);
  return MapRun(std::move(impl));
}

bool MapRun::run(std::uint64_t budget,
                 const BatchEvaluate& evaluate,
                 const MapProgressFn& progress,
                 const std::atomic<bool>* stop) {
  Impl& r = *impl_;
  if (budget == 0) {
    budget = r.settings.evaluations;
  }
  if (budget == 0) {
    throw ConfigError(
        "MapRun::run: no evaluation budget (give one, or the robot's map "
        "evaluations)");
  }
  qd::MapElites& me = *r.me;
  // wall and CPU time of this process (all its threads), counted on from the last row
  const double elapsed_offset = r.last_elapsed_s;
  const double cpu_offset = r.last_cpu_s;
  const double cpu_start = process_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  // (wall s, evaluations) after the last generations, for the progress rate
  std::deque<std::pair<double, std::uint64_t>> recent{{0.0, me.num_evaluations()}};
  std::vector<qd::Evaluation> evaluations;
  while (me.num_evaluations() < budget) {
    // the state before this generation: what a checkpoint holds if the batch is interrupted
    const std::string rng_before = me.rng().state();
    const std::string emitter_before = me.emitter().state();
    const qd::Batch batch = me.ask(budget - me.num_evaluations());
    evaluations.assign(batch.size(), qd::Evaluation{});
    evaluate(batch.genomes, evaluations);
    if (stop != nullptr && stop->load()) {
      qd::MapElitesState state;
      state.rng_state = rng_before;
      state.emitter_state = emitter_before;
      state.num_evaluations = batch.first_evaluation_index;
      state.num_generations = me.num_generations();
      me.archive().for_each_elite([&](const qd::Elite& e) { state.elites.push_back(e); });
      r.save(state);
      r.start(&state);  // as resumed from that checkpoint (the batch is dropped)
      return false;
    }
    (void)me.tell(batch, evaluations);
    const qd::GenerationStats& g = me.history().back();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.last_elapsed_s = elapsed_offset + wall_s;
    r.last_cpu_s = cpu_offset + process_cpu_s() - cpu_start;
    r.rows.push_back(stats_row(g, r.last_elapsed_s, r.last_cpu_s));
    const bool last = me.num_evaluations() >= budget;
    const bool checkpoint =
        me.num_generations() % static_cast<std::uint64_t>(r.settings.checkpoint_every) == 0 || last;
    if (checkpoint) {
      r.save(me.state());
    }
    if (progress) {
      MapProgress p;
      p.evaluations = me.num_evaluations();
      p.budget = budget;
      p.generation = me.num_generations();
      p.stats = g.archive;
      p.wall_s = wall_s;
      recent.emplace_back(wall_s, me.num_evaluations());
      if (recent.size() > kProgressRateWindow + 1) {
        recent.pop_front();
      }
      p.evals_per_s = static_cast<double>(me.num_evaluations() - recent.front().second) /
                      (wall_s - recent.front().first);
      p.eta_s = static_cast<double>(budget - me.num_evaluations()) / p.evals_per_s;
      p.checkpoint = checkpoint;
      progress(p);
    }
  }
  return true;
}

const std::filesystem::path& MapRun::dir() const {
  return impl_->dir;
}

const qd::MapElites& MapRun::map_elites() const {
  return *impl_->me;
}

const MapSettings& MapRun::settings() const {
  return impl_->settings;
}

std::uint64_t MapRun::evaluations() const {
  return impl_->me->num_evaluations();
}

bool MapRun::resumed() const {
  return impl_->resumed;
}

io::MapFile MapRun::map() const {
  return impl_->map_of(impl_->me->state());
}

BatchEvaluate thread_pool_evaluate(const Robot& robot, int threads, const std::atomic<bool>* stop) {
  auto pool = std::make_shared<WorkerPool<qd::Evaluator>>(
      threads, [&robot] { return robot.make_evaluator(); });
  return [pool, stop](const std::vector<std::vector<double>>& genomes,
                      std::vector<qd::Evaluation>& out) {
    out.resize(genomes.size());
    pool->run(
        genomes.size(), [&](qd::Evaluator& e, std::size_t i) { out[i] = e.evaluate(genomes[i]); },
        stop);
  };
}

RobotSpec robot_spec_of_run(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "config.toml";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw IoError(fmt::format("{}: cannot open the config file", path.string()));
  }
  RobotSpec spec;
  try {
    const toml::table root = toml::parse_file(path.string());
    spec.name = root["map"]["robot"].value_or(std::string("hexapod"));
  } catch (const toml::parse_error& e) {
    throw ConfigError(
        fmt::format("{}:{}: {}", path.string(), e.source().begin.line, e.description()));
  }
  spec.config = path;
  return spec;
}

void require_new_run_dir(const std::filesystem::path& dir) {
  if (std::filesystem::exists(dir / "map.toml")) {
    throw ConfigError(
        fmt::format("--out {}: already holds a map; continue it with --resume {} "
                    "or choose another directory",
                    dir.string(), dir.string()));
  }
}

void require_no_map(const std::filesystem::path& dir, const std::string& command) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name == "map.toml" || (name.starts_with("map.") && name.ends_with(".bin"))) {
      throw ConfigError(
          fmt::format("ite map {} --out {}: the folder already holds a map ({}), "
                      "which would be replaced; choose a new folder",
                      command, dir.string(), name));
    }
  }
}

io::MapFile read_checkpoint(const std::filesystem::path& dir) {
  require_first_checkpoint(dir);
  io::MapFile map = io::read_map(dir);
  require_checkpoint(map, dir);
  return map;
}

}  // namespace ite::run
