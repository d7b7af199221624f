#include "ite/experiments/arm_experiment.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>

#include <fmt/format.h>

#include "ite/adapt/repertoire.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/rng.hpp"
#include "ite/core/version.hpp"
#include "ite/io/csv.hpp"
#include "ite/robots/registry.hpp"

namespace ite::experiments {

namespace fs = std::filesystem;
namespace arm = ite::robots::arm;
using Json = nlohmann::ordered_json;

namespace {

const std::vector<std::string> kRawColumns{
    "condition_index", "condition", "replicate",         "method",
    "target_x_m",      "target_y_m", "success",          "trials_to_success",
    "distance_after_trials_m",       "trials"};
constexpr const char* kRawWhat = "a cell of ite experiment arm (condition_index,condition,...)";

// the median as the experiment has always computed it (the mean of the middle two)
double median(std::vector<double> v) {
  if (v.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

io::CsvRow row_of(int condition, const std::string& name, int replicate, const ArmCellRow& row,
                  int trials) {
  io::CsvRow r;
  r.add(condition).quoted(name).add(replicate).add(row.method).add(row.target.x_m);
  r.add(row.target.y_m).add(row.trials_to_success > 0).add(row.trials_to_success);
  r.add(row.final_distance_m).add(trials);
  return r;
}

// the table of a finished cell file (its two rows: ite, then bo), or nothing when it is
// missing or incomplete
std::optional<io::CsvTable> read_cell(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return std::nullopt;
  }
  io::CsvTable table = io::CsvTable::read_file(path, kRawWhat);
  if (table.records().size() != 2) {
    return std::nullopt;
  }
  return table;
}

struct Cell {
  int condition{0};
  int replicate{0};
  fs::path path;
};

// the settings a resumed run must share (the replicate count may grow)
void check_or_write_manifest(const ArmExperimentOptions& opt, std::uint64_t fingerprint) {
  Json manifest;
  manifest["experiment"] = "arm";
  manifest["trials"] = opt.trials;
  manifest["seed"] = opt.seed;
  manifest["map_fingerprint"] = fmt::format("{:016x}", fingerprint);
  const fs::path path = opt.dir / "experiment.json";
  if (fs::exists(path)) {
    std::ifstream in(path);
    Json old;
    try {
      old = Json::parse(in);
    } catch (const nlohmann::json::exception&) {
      throw IoError(fmt::format("{}: not JSON", path.string()));
    }
    for (const char* key : {"experiment", "trials", "seed", "map_fingerprint"}) {
      if (!old.contains(key) || old[key] != manifest[key]) {
        throw ConfigError(
            fmt::format("--out {}: holds an experiment with {} = {}, this run has "
                        "{}; choose another directory (or the same settings to "
                        "resume)",
                        opt.dir.string(), key, old.contains(key) ? old[key].dump() : "(missing)",
                        manifest[key].dump()));
      }
    }
  } else {
    fs::create_directories(opt.dir / "cells");
    write_file_atomically(path, manifest.dump(2) + "\n");
  }
  fs::create_directories(opt.dir / "cells");
}

}  // namespace

std::uint64_t arm_cell_seed(std::uint64_t seed, int condition, int replicate) {
  return Rng::splitmix64(Rng::splitmix64(seed)
                         ^ (static_cast<std::uint64_t>(condition) << 32U
                            | static_cast<std::uint64_t>(replicate)));
}

std::vector<ArmCellRow> run_arm_cell(const io::MapFile& map, const arm::Damage& damage,
                                     std::uint64_t cell_seed, int trials) {
  const arm::Point target = arm::experiment_target(damage, cell_seed);
  const adapt::Repertoire repertoire = arm::target_repertoire(map.elites, target);
  std::vector<ArmCellRow> rows;
  for (const arm::Method method : {arm::Method::kIte, arm::Method::kBo}) {
    const arm::RunResult r =
        arm::run_adaptation(method, &repertoire, damage, target, cell_seed, trials);
    rows.push_back(ArmCellRow{.method = arm::method_name(method),
                              .target = target,
                              .trials_to_success = r.trials_to_success,
                              .final_distance_m = r.best_distance_m.back()});
  }
  return rows;
}

struct ArmExperiment::Impl {
  ArmExperimentOptions options;
  io::MapFile map;
  std::vector<arm::DamageCondition> conditions;
  std::vector<Cell> cells;
  std::vector<std::size_t> pending;
};

ArmExperiment::ArmExperiment(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ArmExperiment::ArmExperiment(ArmExperiment&&) noexcept = default;
ArmExperiment& ArmExperiment::operator=(ArmExperiment&&) noexcept = default;
ArmExperiment::~ArmExperiment() = default;

ArmExperiment ArmExperiment::open(const ArmExperimentOptions& options) {
  ITE_CHECK(options.replicates >= 1 && options.trials >= 1,
            fmt::format("ArmExperiment: {} replicates and {} trials, expected >= 1 each",
                        options.replicates, options.trials));
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->map = io::read_map(options.map);
  // the arm's own check of its maps
  run::RobotSpec spec;
  spec.name = "arm";
  spec.variant = "adaptation";
  robots::make_robot(spec)->check_map(impl->map, "--map " + options.map.string());
  check_or_write_manifest(options, adapt::Repertoire::from_elites(impl->map.elites).fingerprint());
  impl->conditions = arm::paper_damage_set();
  for (int c = 0; c < static_cast<int>(impl->conditions.size()); ++c) {
    for (int r = 0; r < options.replicates; ++r) {
      Cell cell{c, r, options.dir / "cells" / fmt::format("c{:02d}_r{:04d}.csv", c, r)};
      if (!read_cell(cell.path)) {
        impl->pending.push_back(impl->cells.size());
      }
      impl->cells.push_back(std::move(cell));
    }
  }
  return ArmExperiment(std::move(impl));
}

const ArmExperimentOptions& ArmExperiment::options() const { return impl_->options; }
const io::MapFile& ArmExperiment::map() const { return impl_->map; }
const std::vector<arm::DamageCondition>& ArmExperiment::conditions() const {
  return impl_->conditions;
}
std::size_t ArmExperiment::num_cells() const { return impl_->cells.size(); }
std::size_t ArmExperiment::num_pending() const { return impl_->pending.size(); }

void ArmExperiment::run(int threads,
                        const std::function<void(std::size_t done, std::size_t total)>& progress,
                        const std::atomic<bool>* stop) {
  const Impl& x = *impl_;
  std::size_t num_done = 0;
  std::mutex mutex;
  std::vector<bool> finished(x.pending.size(), false);
  parallel_for_each_index(
      x.pending.size(), threads, [] { return std::make_unique<int>(0); },
      [&](int& /*state*/, std::size_t k) {
        if (stop != nullptr && stop->load()) {
          return;
        }
        const Cell& cell = x.cells[x.pending[k]];
        const arm::DamageCondition& condition =
            x.conditions[static_cast<std::size_t>(cell.condition)];
        io::CsvWriter table(kRawColumns, cell.path.string());
        for (const ArmCellRow& row :
             run_arm_cell(x.map, condition.damage,
                          arm_cell_seed(x.options.seed, cell.condition, cell.replicate),
                          x.options.trials)) {
          table.write(row_of(cell.condition, condition.name, cell.replicate, row,
                             x.options.trials));
        }
        write_file_atomically(cell.path, table.text());
        const std::lock_guard<std::mutex> lock(mutex);
        finished[k] = true;
        ++num_done;
        if (progress) {
          progress(num_done, x.pending.size());
        }
      });
  // what is left for a later call
  std::vector<std::size_t> left;
  for (std::size_t k = 0; k < x.pending.size(); ++k) {
    if (!finished[k]) {
      left.push_back(x.pending[k]);
    }
  }
  impl_->pending = std::move(left);
}

ArmSummary ArmExperiment::summarise() const {
  const Impl& x = *impl_;
  const ArmExperimentOptions& opt = x.options;
  io::CsvWriter raw(kRawColumns, (opt.dir / "raw.csv").string());

  struct Stats {
    std::vector<double> trials;    // failures count as trials + 1
    std::vector<double> distance;  // after all trials
    int successes{0};
  };

  std::vector<std::array<Stats, 2>> per_condition(x.conditions.size());
  std::array<Stats, 2> overall;
  for (const Cell& cell : x.cells) {
    const std::optional<io::CsvTable> table = read_cell(cell.path);
    if (!table) {
      throw IoError(fmt::format("{}: missing or incomplete cell file", cell.path.string()));
    }
    const std::size_t c_method = table->column("method");
    const std::size_t c_success = table->column("success");
    const std::size_t c_trials = table->column("trials_to_success");
    const std::size_t c_distance = table->column("distance_after_trials_m");
    for (const io::CsvRecord& record : table->records()) {
      io::CsvRow row;  // as the cell has it (the condition's name in quotes)
      for (std::size_t k = 0; k < record.size(); ++k) {
        if (k == 1) {
          row.quoted(record.field(k));
        } else {
          row.add(record.field(k));
        }
      }
      raw.write(row);
      const int m = record.field(c_method) == "ite" ? 0 : 1;
      const bool success = record.integer(c_success) == 1;
      const double trials =
          success ? static_cast<double>(record.integer(c_trials)) : opt.trials + 1.0;
      const double distance = record.number(c_distance);
      for (Stats* s : {&per_condition[static_cast<std::size_t>(cell.condition)][m], &overall[m]}) {
        s->trials.push_back(trials);
        s->distance.push_back(distance);
        s->successes += static_cast<int>(success);
      }
    }
  }
  write_file_atomically(opt.dir / "raw.csv", raw.text());
  io::CsvWriter summary({"condition_index", "condition", "replicates", "ite_success_rate",
                         "bo_success_rate", "ite_median_trials", "bo_median_trials",
                         "ite_median_distance_m", "bo_median_distance_m"},
                        (opt.dir / "summary.csv").string());
  for (std::size_t c = 0; c < x.conditions.size(); ++c) {
    const auto& s = per_condition[c];
    io::CsvRow row;
    row.add(c).quoted(x.conditions[c].name).add(opt.replicates);
    row.add(s[0].successes / static_cast<double>(opt.replicates));
    row.add(s[1].successes / static_cast<double>(opt.replicates));
    row.add(median(s[0].trials)).add(median(s[1].trials));
    row.add(median(s[0].distance)).add(median(s[1].distance));
    summary.write(row);
  }
  write_file_atomically(opt.dir / "summary.csv", summary.text());
  const double n = static_cast<double>(x.cells.size());
  Json j;
  j["conditions"] = x.conditions.size();
  j["replicates"] = opt.replicates;
  j["ite_success_rate"] = overall[0].successes / n;
  j["bo_success_rate"] = overall[1].successes / n;
  j["ite_median_trials"] = median(overall[0].trials);
  j["bo_median_trials"] = median(overall[1].trials);
  j["ite_median_distance_m"] = median(overall[0].distance);
  j["bo_median_distance_m"] = median(overall[1].distance);
  j["trials"] = opt.trials;
  j["seed"] = opt.seed;
  j["map"] = opt.map.string();
  j["out"] = opt.dir.string();
  j["code_version"] = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  write_file_atomically(opt.dir / "summary.json", j.dump(2) + "\n");
  return {.json = std::move(j),
          .ite_successes = overall[0].successes,
          .bo_successes = overall[1].successes,
          .num_runs = x.cells.size()};
}

}  // namespace ite::experiments
