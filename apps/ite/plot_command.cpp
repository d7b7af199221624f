// `ite plot`: figures of maps, adaptations and map runs. The numbers are prepared here (maps
// read and checked, adaptations replayed through M-BOA); python/ite_plot/*.py draws them with
// matplotlib.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fmt/core.h>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

#include "apps/ite/arm_commands.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/python_figures.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/io/csv.hpp"
#include "ite/io/map_io.hpp"
#include "ite/qd/cvt.hpp"
#include "ite/qd/grid.hpp"
#include "ite/robots/arm/adaptation.hpp"
#include "ite/run/run_stats.hpp"

namespace ite::app {

namespace {

namespace fs = std::filesystem;

/// A scratch folder for the numbers handed to the figure scripts, removed on scope exit.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "ite_plot.XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw IoError(fmt::format("cannot create a temporary folder {}", pattern));
    }
    path_ = pattern;
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string join(const std::vector<std::int64_t>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    s += fmt::format("{}{}", i > 0 ? "," : "", v[i]);
  }
  return s;
}

/// The per-entry coordinates the figures place a map entry at: the grid's multi-index (cells),
/// or for a CVT the raw descriptor (scatter).
struct Layout {
  bool grid{false};
  std::vector<std::int64_t> cells_per_dim;  ///< grid only
  std::size_t num_dims{0};
};

Layout layout_of(const io::MapFile& map) {
  Layout l;
  if (const auto* g = std::get_if<qd::Grid>(&map.cells)) {
    l.grid = true;
    for (int n : g->config().cells_per_dim) {
      l.cells_per_dim.push_back(n);
    }
    l.num_dims = g->num_dims();
  } else {
    l.num_dims = std::get<qd::Cvt>(map.cells).num_dims();
  }
  return l;
}

/// Adds the columns c0..c{D-1} of an entry: grid coordinates, or the raw descriptor for a CVT.
void add_coords(io::CsvRow& row, const io::MapFile& map, const qd::Elite& e) {
  if (const auto* g = std::get_if<qd::Grid>(&map.cells)) {
    for (const std::int64_t m : g->multi_index(e.cell_index)) {
      row.add(m);
    }
  } else {
    for (const double d : e.descriptor) {
      row.general(d, 6);
    }
  }
}

/// {before..., c0, ..., c{D-1}, after...}
std::vector<std::string> columns_with_coords(std::vector<std::string> before,
                                             std::size_t num_dims,
                                             const std::vector<std::string>& after) {
  for (std::size_t i = 0; i < num_dims; ++i) {
    before.push_back(fmt::format("c{}", i));
  }
  before.insert(before.end(), after.begin(), after.end());
  return before;
}

std::vector<std::string> layout_args(const Layout& l) {
  std::vector<std::string> a{"--layout", l.grid ? "grid" : "scatter"};
  if (l.grid) {
    a.push_back("--cells-per-dim");
    a.push_back(join(l.cells_per_dim));
  }
  return a;
}

std::string map_title(const io::MapFile& map, const std::string& path) {
  return fmt::format("{} map ({} descriptor, {}), {} evaluations, {} entries", map.info.robot,
                     map.info.descriptor, map.info.damage, map.info.num_evaluations,
                     map.elites.size()) +
         (path.empty() ? "" : "\n" + path);
}

void check_out_file(const std::string& out, const char* flag) {
  const std::string ext = fs::path(out).extension().string();
  if (ext != ".png" && ext != ".svg" && ext != ".pdf") {
    throw ConfigError(fmt::format("{} {}: expected a file ending in .png, .svg or .pdf", flag, out));
  }
}

// ---- ite plot map -----------------------------------------------------------------------------

struct PlotMapOptions {
  std::string map;
  std::string out{"map.png"};
};

void run_plot_map(const PlotMapOptions& opt) {
  check_out_file(opt.out, "--out");
  const io::MapFile map = io::read_map(opt.map);
  if (map.elites.empty()) {
    throw ConfigError(fmt::format("{}: the map has no entries to plot", opt.map));
  }
  const Layout layout = layout_of(map);
  io::CsvWriter csv(columns_with_coords({"cell"}, layout.num_dims, {"fitness"}), "map.csv");
  for (const qd::Elite& e : map.elites) {
    io::CsvRow row;
    row.add(e.cell_index);
    add_coords(row, map, e);
    csv.write(row.general(e.fitness, 6));
  }
  const ScratchDir scratch;
  const fs::path data = scratch.path() / "map.csv";
  write_file_atomically(data, csv.text());
  std::int64_t num_cells = 0;
  std::visit([&](const auto& c) { num_cells = c.num_cells(); }, map.cells);
  std::vector<std::string> args{"--csv", data.string(), "--out", opt.out, "--title",
                                map_title(map, opt.map), "--robot", map.info.robot,
                                "--num-cells", std::to_string(num_cells)};
  const std::vector<std::string> l = layout_args(layout);
  args.insert(args.end(), l.begin(), l.end());
  const auto* grid = std::get_if<qd::Grid>(&map.cells);
  if (grid != nullptr && grid->num_dims() == 2) {  // a heat map in descriptor units
    const qd::GridConfig& gc = grid->config();
    args.push_back(fmt::format("--bounds={},{},{},{}", gc.lower[0], gc.upper[0], gc.lower[1],
                               gc.upper[1]));
  } else if (const auto* g = grid) {  // nested blocks: label the outer ones with bin centres
    for (std::size_t dim = 0; dim < std::min<std::size_t>(2, g->num_dims()); ++dim) {
      std::string labels;
      for (int b = 0; b < g->config().cells_per_dim[dim]; ++b) {
        std::vector<std::int64_t> m(g->num_dims(), 0);
        m[dim] = b;
        labels += fmt::format("{}{:.2g}", b > 0 ? "," : "", g->cell_centre(g->flat_index(m))[dim]);
      }
      args.push_back(fmt::format("{}={}", dim == 0 ? "--x-labels" : "--y-labels", labels));
    }
  }
  run_figure_script("map.py", args);
  fmt::print("ite plot map: {} ({} entries) -> {}\n", opt.map, map.elites.size(), opt.out);
}

// ---- ite plot adapt ---------------------------------------------------------------------------

struct PlotAdaptOptions {
  std::string trace;
  std::string map;
  std::string out{"adapt_plots"};
};

struct TraceRow {
  int trial{0};
  std::int64_t entry{-1};
  std::int64_t cell{-1};
  double observed{0.0};
  std::optional<double> predicted_mean;  ///< μ at the entry before the trial, when recorded
  std::optional<std::array<double, 2>> target;  ///< the arm's target (x, y) in m
};

/// Reads the `ite adapt --trace` CSV: the columns trial, entry, cell and observed by name.
std::vector<TraceRow> read_trace(const std::string& path) {
  const io::CsvTable csv = io::CsvTable::read_file(
      path, "an `ite adapt --trace` CSV (trial,entry,cell,...,observed,...)");
  const std::size_t c_trial = csv.column("trial");
  const std::size_t c_entry = csv.column("entry");
  const std::size_t c_cell = csv.column("cell");
  // the hexapod's trace has `observed`; the arm's has the distance to its target instead
  const bool arm = !csv.find("observed") && csv.find("distance_m") && csv.find("target_x_m");
  const std::size_t c_obs = csv.column(arm ? "distance_m" : "observed");
  const std::size_t c_tx = arm ? csv.column("target_x_m") : 0;
  const std::size_t c_ty = arm ? csv.column("target_y_m") : 0;
  const std::optional<std::size_t> c_pred = csv.find("predicted_mean");
  std::vector<TraceRow> rows;
  for (const io::CsvRecord& f : csv.records()) {
    TraceRow r;
    r.trial = static_cast<int>(f.integer(c_trial));
    r.entry = f.integer(c_entry);
    r.cell = f.integer(c_cell);
    const double obs = f.number(c_obs, /*allow_non_finite=*/true);
    r.observed = arm ? -obs : obs;  // performance = -distance
    if (arm) {
      r.target = std::array<double, 2>{f.number(c_tx), f.number(c_ty)};
    }
    if (c_pred) {
      r.predicted_mean = f.number(*c_pred, /*allow_non_finite=*/true);
    }
    if (r.trial != static_cast<int>(rows.size()) + 1) {
      throw ConfigError(fmt::format("{}:{}: trial {}, expected {} (trials in order from 1)",
                                    path, f.line(), r.trial, rows.size() + 1));
    }
    if (!std::isfinite(r.observed)) {
      throw ConfigError(fmt::format("{}:{}: observed value '{}' is not finite", path, f.line(),
                                    f.field(c_obs)));
    }
    rows.push_back(r);
  }
  if (rows.empty()) {
    throw ConfigError(fmt::format("{}: no trials in the trace", path));
  }
  return rows;
}

/// @throws ite::ConfigError when a trial of the trace tested no entry of the map
void check_trace_entries(const PlotAdaptOptions& opt, const std::vector<TraceRow>& trace,
                         const io::MapFile& map, const std::string& map_path) {
  for (const TraceRow& r : trace) {
    if (r.entry < 0) {
      throw ConfigError(fmt::format(
          "{}: trial {} tested no map entry (a bo-params or policy-gradient trace); ite plot "
          "adapt draws adaptations over a map",
          opt.trace, r.trial));
    }
    if (static_cast<std::size_t>(r.entry) >= map.elites.size() ||
        map.elites[static_cast<std::size_t>(r.entry)].cell_index != r.cell) {
      throw ConfigError(fmt::format("{}: trial {} tested entry {} in cell {}, which is not an "
                                    "entry of the map {} (pass the map the adaptation used with "
                                    "--map)",
                                    opt.trace, r.trial, r.entry, r.cell, map_path));
    }
  }
}

/// Replays the trace's observations through M-BOA: the posterior mean over the map's entries
/// before the first trial and after each.
std::vector<std::vector<double>> replay_means(const PlotAdaptOptions& opt,
                                              const std::vector<TraceRow>& trace,
                                              const io::MapFile& map, const std::string& map_path,
                                              bool arm) {
  // the hexapod's M-BOA: the map's fitness as prior; the arm's: -distance to its target
  const adapt::Repertoire repertoire =
      arm ? robots::arm::target_repertoire(
                map.elites, robots::arm::Point{(*trace.front().target)[0],
                                               (*trace.front().target)[1]})
          : adapt::Repertoire::from_elites(map.elites);
  adapt::MboaConfig config = arm ? robots::arm::mboa_config() : adapt::MboaConfig{};
  config.max_trials = static_cast<int>(trace.size());
  adapt::Mboa mboa(repertoire, config);
  const std::size_t n = map.elites.size();
  std::vector<std::vector<double>> means;
  means.emplace_back(mboa.mean().data(), mboa.mean().data() + n);
  for (const TraceRow& r : trace) {
    const adapt::Proposal p = mboa.propose_entry(r.entry);
    // the replay must be the adaptation that made the trace: same map, same M-BOA
    if (r.predicted_mean && !(std::abs(p.mean - *r.predicted_mean) <=
                              1e-9 * std::max(1.0, std::abs(p.mean)))) {
      throw ConfigError(fmt::format(
          "{}: trial {} recorded a predicted mean of {}, M-BOA replayed over {} predicts {}: the "
          "trace was not made by `ite adapt --method ite` with this map (pass its map with --map)",
          opt.trace, r.trial, *r.predicted_mean, map_path, p.mean));
    }
    mboa.observe(r.observed);
    means.emplace_back(mboa.mean().data(), mboa.mean().data() + n);
  }
  return means;
}

void run_plot_adapt(const PlotAdaptOptions& opt) {
  const std::vector<TraceRow> trace = read_trace(opt.trace);
  const std::string map_path =
      !opt.map.empty() ? opt.map : (trace.front().target ? default_arm_map() : default_map_path());
  const io::MapFile map = io::read_map(map_path);
  const bool arm = map.info.robot == "arm";
  if (arm != trace.front().target.has_value()) {
    throw ConfigError(fmt::format("{}: a trace of the {} with a map of the {} ({})", opt.trace,
                                  trace.front().target ? "arm" : "hexapod", map.info.robot,
                                  map_path));
  }
  check_trace_entries(opt, trace, map, map_path);
  const std::vector<std::vector<double>> means = replay_means(opt, trace, map, map_path, arm);
  const std::size_t n = map.elites.size();
  const Layout layout = layout_of(map);
  std::vector<std::string> mean_columns;
  for (std::size_t k = 0; k < means.size(); ++k) {
    mean_columns.push_back(fmt::format("mean{}", k));
  }
  io::CsvWriter csv(columns_with_coords({"entry"}, layout.num_dims, mean_columns), "means.csv");
  for (std::size_t i = 0; i < n; ++i) {
    io::CsvRow row;
    row.add(i);
    add_coords(row, map, map.elites[i]);
    for (const std::vector<double>& m : means) {
      row.general(m[i], 5);
    }
    csv.write(row);
  }
  io::CsvWriter tested(columns_with_coords({"trial", "entry"}, layout.num_dims, {"observed"}),
                       "tested.csv");
  for (const TraceRow& r : trace) {
    io::CsvRow row;
    row.add(r.trial).add(r.entry);
    add_coords(row, map, map.elites[static_cast<std::size_t>(r.entry)]);
    tested.write(row.general(r.observed, 6));
  }
  const ScratchDir scratch;
  write_file_atomically(scratch.path() / "means.csv", csv.text());
  write_file_atomically(scratch.path() / "tested.csv", tested.text());
  fs::create_directories(opt.out);
  std::vector<std::string> args{"--means", (scratch.path() / "means.csv").string(), "--tested",
                                (scratch.path() / "tested.csv").string(), "--out-dir", opt.out,
                                "--title", fmt::format("{} ({} trials)", opt.trace, trace.size())};
  const std::vector<std::string> l = layout_args(layout);
  args.insert(args.end(), l.begin(), l.end());
  run_figure_script("adapt.py", args);
  fmt::print("ite plot adapt: {} trials over {} -> {}/predicted.png, "
             "{}/predicted_normalised.png (and .svg)\n",
             trace.size(), map_path, opt.out, opt.out);
}

// ---- ite plot progress ------------------------------------------------------------------------

struct PlotProgressOptions {
  std::string run_dir;
  std::string out;
};

void run_plot_progress(const PlotProgressOptions& opt) {
  const fs::path stats = fs::path(opt.run_dir) / "stats.csv";
  if (!fs::is_regular_file(stats)) {
    throw IoError(fmt::format("{}: no stats.csv (expected the run directory of `ite map`)",
                              opt.run_dir));
  }
  const std::string out = opt.out.empty() ? (fs::path(opt.run_dir) / "progress.png").string()
                                          : opt.out;
  check_out_file(out, "--out");
  run_figure_script("progress.py", {"--stats", stats.string(), "--out", out, "--title",
                                    fmt::format("ite map run {}", opt.run_dir)});
  fmt::print("ite plot progress: {} -> {}\n", stats.string(), out);
}

// ---- ite plot compare -------------------------------------------------------------------------

struct PlotCompareOptions {
  std::vector<std::string> run_dirs;
  std::vector<std::string> labels;  ///< NAME=DIR
  std::string group{"name"};        ///< name | emitter
  std::string out{"compare.png"};
  bool paper{false};
  /// table rows at these budgets (each run's last row at or before N); empty: the last rows
  std::vector<std::int64_t> at;
};

/// One `ite map` run as the comparison sees it: its stats and header, and its legend group.
struct CompareRun : run::MapRunStats {
  explicit CompareRun(run::MapRunStats stats) : run::MapRunStats(std::move(stats)) {}
  std::string group;  ///< the legend label its seeds share
};

/// True when `inner` is `outer` or inside it (both made absolute and normal).
bool is_inside(const fs::path& inner, const fs::path& outer) {
  const fs::path a = fs::weakly_canonical(fs::absolute(inner));
  const fs::path b = fs::weakly_canonical(fs::absolute(outer));
  auto ai = a.begin();
  for (auto bi = b.begin(); bi != b.end(); ++bi, ++ai) {
    if (bi->empty()) {
      continue;  // a trailing separator
    }
    if (ai == a.end() || *ai != *bi) {
      return false;
    }
  }
  return true;
}

/// The runs compared, each once, none holding one of the outputs.
std::vector<CompareRun> read_compare_runs(const PlotCompareOptions& opt,
                                          const std::vector<std::string>& figures,
                                          const std::string& table) {
  std::vector<CompareRun> runs;
  for (const std::string& dir : opt.run_dirs) {
    for (const CompareRun& r : runs) {
      if (fs::weakly_canonical(fs::absolute(r.dir)) == fs::weakly_canonical(fs::absolute(dir))) {
        throw ConfigError(fmt::format("{}: given twice (as {} and {})", dir, r.dir.string(), dir));
      }
    }
    runs.emplace_back(run::read_map_run_stats(dir));
  }
  for (const CompareRun& r : runs) {
    std::vector<std::string> outputs = figures;
    outputs.push_back(table);
    for (const std::string& f : outputs) {
      if (is_inside(f, r.dir)) {
        throw ConfigError(fmt::format("--out {}: writes {} inside the run directory {}; write "
                                      "the comparison elsewhere",
                                      opt.out, f, r.dir.string()));
      }
    }
  }
  return runs;
}

/// Each run's group: the directory name without its seed suffix, or the emitter; --label
/// overrides. With --paper, every run must be the hexapod's.
void assign_groups(const PlotCompareOptions& opt, std::vector<CompareRun>& runs) {
  if (opt.group != "name" && opt.group != "emitter") {
    throw ConfigError(fmt::format("--group {}: expected name or emitter", opt.group));
  }
  for (CompareRun& r : runs) {
    r.group = opt.group == "emitter" ? r.emitter : run::seed_group_name(r.name);
  }
  for (const std::string& l : opt.labels) {
    const std::size_t eq = l.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == l.size()) {
      throw ConfigError(fmt::format("--label {}: expected NAME=DIR", l));
    }
    const fs::path dir = fs::weakly_canonical(fs::absolute(l.substr(eq + 1)));
    bool found = false;
    for (CompareRun& r : runs) {
      if (fs::weakly_canonical(fs::absolute(r.dir)) == dir) {
        r.group = l.substr(0, eq);
        found = true;
      }
    }
    if (!found) {
      throw ConfigError(fmt::format("--label {}: {} is not one of the runs compared",
                                    l, l.substr(eq + 1)));
    }
  }
  if (opt.paper) {
    for (const CompareRun& r : runs) {
      if (r.robot != "hexapod") {
        throw ConfigError(fmt::format("--paper: {} is a map of the {}; the paper's numbers are "
                                      "the hexapod's",
                                      r.dir.string(), r.robot));
      }
    }
  }

}

/// The notes under the figure (and on stdout); `any_cpu`: whether a run has CPU times.
std::vector<std::string> compare_notes(const std::vector<CompareRun>& runs, bool any_cpu) {
  std::vector<std::string> notes;
  for (const CompareRun& r : runs) {
    if (r.cpu_s.empty()) {
      notes.push_back(fmt::format("{}: {}{}", r.name, r.no_cpu_reason,
                                  any_cpu ? ", not in the CPU-time row" : ""));
    }
    if (r.offset_source == "default") {
      notes.push_back(fmt::format("{}: no qd_score_offset in map.toml or config.toml, took {}",
                                  r.name, r.qd_score_offset));
    }
  }
  if (!any_cpu) {
    notes.push_back("no run has cpu_s: the bottom row is against wall-clock time (elapsed_s)");
  }

  return notes;
}

/// Every stats row of every run, for the figure script.
std::string compare_data_csv(const std::vector<CompareRun>& runs, bool any_cpu) {
  // text fields in quotes (a group or emitter may hold commas)
  io::CsvWriter data({"group", "run", "evaluations", "coverage_pct", "fitness_sum", "best",
                      "hours"},
                     "the data of ite plot compare");
  for (const CompareRun& r : runs) {
    for (std::size_t i = 0; i < r.evaluations.size(); ++i) {
      const double s = any_cpu ? (r.cpu_s.empty() ? std::nan("") : r.cpu_s[i]) : r.elapsed_s[i];
      io::CsvRow row;
      row.quoted(r.group).quoted(r.dir.string()).add(r.evaluations[i]).general(100.0 * r.coverage[i], 6);
      row.general(r.fitness_sum(i), 8).general(r.best[i], 8);
      if (std::isnan(s)) {
        row.add("");
      } else {
        row.general(s / 3600.0, 6);
      }
      data.write(row);
    }
  }
  return data.text();
}

/// Prints the table (each run's last stats row, or with `at` its row at each budget) and
/// returns it as the CSV beside the figure; `notes` gets a line per run that has not reached a
/// budget (the table's notes: printed, not drawn under the figure).
std::string print_compare_table(const std::vector<CompareRun>& runs,
                                const std::vector<std::int64_t>& at,
                                std::vector<std::string>& notes) {
  io::CsvWriter csv({"at_evaluations", "run", "run_dir", "group", "emitter", "generation",
                     "evaluations", "elites", "coverage_pct", "fitness_sum", "best", "qd_score",
                     "qd_score_offset", "cpu_h", "wall_h"},
                    "the table of ite plot compare");
  std::size_t width = 3;
  for (const CompareRun& r : runs) {
    width = std::max(width, r.dir.string().size());
  }
  const auto print_row = [&](const CompareRun& r, std::size_t i, const std::string& at_text) {
    const std::string cpu_h = r.cpu_s.empty() ? "" : fmt::format("{:.4f}", r.cpu_s[i] / 3600.0);
    io::CsvRow row;
    row.add(at_text);
    row.quoted(r.name).quoted(r.dir.string()).quoted(r.group).quoted(r.emitter).add(r.generations[i]);
    row.add(r.evaluations[i]).add(r.elites[i]).fixed(100.0 * r.coverage[i], 6);
    row.fixed(r.fitness_sum(i), 4).fixed(r.best[i], 6).fixed(r.qd_score[i], 4);
    row.add(r.qd_score_offset).add(cpu_h).fixed(r.elapsed_s[i] / 3600.0, 4);
    csv.write(row);
    fmt::print("{:<{}} {:>12} {:>8.1f}% {:>12.1f} {:>7.4g} {:>9}  {}\n", r.dir.string(), width,
               r.evaluations[i], 100.0 * r.coverage[i], r.fitness_sum(i), r.best[i],
               cpu_h.empty() ? "-" : fmt::format("{:.3f}", r.cpu_s[i] / 3600.0), r.group);
  };
  const auto header = [&] {
    fmt::print("{:<{}} {:>12} {:>9} {:>12} {:>7} {:>9}  {}\n", "run", width, "evaluations",
               "coverage", "fitness sum", "best", "CPU h", "group");
  };
  if (at.empty()) {
    header();
    for (const CompareRun& r : runs) {
      print_row(r, r.evaluations.size() - 1, "");
    }
    return csv.text();
  }
  for (const std::int64_t n : at) {
    fmt::print("at {} evaluations (each run's last stats row at or before):\n", n);
    header();
    for (const CompareRun& r : runs) {
      if (const std::optional<std::size_t> i = r.row_at(n)) {
        print_row(r, *i, std::to_string(n));
      } else {
        notes.push_back(fmt::format("{}: has not reached {} evaluations (its last stats row: {}), "
                                    "not in the table at {}",
                                    r.name, n, r.evaluations.back(), n));
      }
    }
  }
  return csv.text();
}

void run_plot_compare(const PlotCompareOptions& opt) {
  check_out_file(opt.out, "--out");
  const fs::path out(opt.out);
  // the figure as PNG and SVG (and the --out format, if another), the table beside it
  std::vector<std::string> figures{fs::path(out).replace_extension(".png").string(),
                                   fs::path(out).replace_extension(".svg").string()};
  if (out.extension() == ".pdf") {
    figures.push_back(out.string());
  }
  const std::string table = fs::path(out).replace_extension(".csv").string();

  std::vector<CompareRun> runs = read_compare_runs(opt, figures, table);
  assign_groups(opt, runs);
  // the CPU-time row: runs with a complete cpu_s; if none has one, wall-clock time for all
  const bool any_cpu = std::any_of(runs.begin(), runs.end(),
                                   [](const CompareRun& r) { return !r.cpu_s.empty(); });
  for (const std::int64_t n : opt.at) {
    if (n < 1) {
      throw ConfigError(fmt::format("--at {}: expected a number of evaluations >= 1", n));
    }
  }
  const std::vector<std::string> notes = compare_notes(runs, any_cpu);
  const std::string data = compare_data_csv(runs, any_cpu);
  std::vector<std::string> table_notes;
  const std::string csv = print_compare_table(runs, opt.at, table_notes);
  for (const std::string& n : table_notes) {
    fmt::print("note: {}\n", n);
  }
  for (const std::string& n : notes) {
    fmt::print("note: {}\n", n);
  }
  const ScratchDir scratch;
  const fs::path data_path = scratch.path() / "runs.csv";
  write_file_atomically(data_path, data);
  std::vector<std::string> args{"--data", data_path.string(), "--time",
                                any_cpu ? "cpu" : "wall"};
  for (const std::string& f : figures) {
    args.push_back("--out");
    args.push_back(f);
  }
  for (const std::string& n : notes) {
    args.push_back("--note");
    args.push_back(n);
  }
  if (opt.paper) {
    args.push_back("--paper");
  }
  if (std::all_of(runs.begin(), runs.end(),
                  [](const CompareRun& r) { return r.robot == "hexapod"; })) {
    args.push_back("--fitness-unit=m");  // the hexapod's fitness: distance walked
  }
  run_figure_script("compare.py", args);
  write_file_atomically(table, csv);
  std::string written;
  for (const std::string& f : figures) {
    written += f + ", ";
  }
  fmt::print("ite plot compare: {} run{} -> {}{}\n", runs.size(), runs.size() == 1 ? "" : "s",
             written, table);
}

}  // namespace

void add_plot_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "plot", "Figures (PNG/SVG/PDF, matplotlib): maps, adaptations, map-run progress, comparisons "
              "of map runs");
  cmd->require_subcommand(1);

  auto map_opt = std::make_shared<PlotMapOptions>();
  CLI::App* m = cmd->add_subcommand(
      "map", "The map coloured by fitness: a 6-D grid as nested 2-D grids (Fig. 4 of the paper), "
             "a 2-D grid as a heat map, a CVT as a scatter of its first two descriptor values");
  m->add_option("map", map_opt->map, "map directory or its map.toml")->required();
  m->add_option("--out", map_opt->out, "figure file (.png, .svg or .pdf)")->capture_default_str();
  m->callback([map_opt] { run_plot_map(*map_opt); });

  auto adapt_opt = std::make_shared<PlotAdaptOptions>();
  CLI::App* a = cmd->add_subcommand(
      "adapt", "The predicted performance over the map after each trial of an adaptation, with "
               "the tested entries and arrows between them (Extended Data Fig. 5/6)");
  a->add_option("trace", adapt_opt->trace, "the CSV of `ite adapt --trace`")->required();
  a->add_option("--map", adapt_opt->map,
                "the map the adaptation used (default: the shipped hexapod or arm map)");
  a->add_option("--out", adapt_opt->out, "output folder")->capture_default_str();
  a->callback([adapt_opt] { run_plot_adapt(*adapt_opt); });

  auto prog_opt = std::make_shared<PlotProgressOptions>();
  CLI::App* p = cmd->add_subcommand(
      "progress", "Coverage, QD-score and best fitness against evaluations of an `ite map` run");
  p->add_option("run_dir", prog_opt->run_dir, "the run directory (with stats.csv)")->required();
  p->add_option("--out", prog_opt->out, "figure file (default RUN_DIR/progress.png)");
  p->callback([prog_opt] { run_plot_progress(*prog_opt); });

  auto cmp_opt = std::make_shared<PlotCompareOptions>();
  CLI::App* c = cmd->add_subcommand(
      "compare", "Several `ite map` runs in one figure: coverage, fitness sum over the elites and "
                 "best fitness against evaluations and against CPU time; seeds of a group as "
                 "median and min-max range; the last rows as a table (stdout and FILE.csv)");
  c->add_option("run_dirs", cmp_opt->run_dirs, "run directories (each with stats.csv)")
      ->required();
  c->add_option("--out", cmp_opt->out,
                "figure file: FILE.png and FILE.svg are written (also FILE.pdf when given), and "
                "the table as FILE.csv")
      ->capture_default_str();
  c->add_option("--group", cmp_opt->group,
                "group runs (seeds) by the directory name without its _sN suffix (name) or by the "
                "emitter the run's header records (emitter)")
      ->capture_default_str();
  c->add_option("--label", cmp_opt->labels,
                "NAME=DIR: put run DIR in the group NAME (repeatable; overrides --group)");
  c->add_flag("--paper", cmp_opt->paper,
              "reference lines: the paper's hexapod maps at 40 M evaluations (coverage 84 %, best "
              "2.1-2.3 m, fitness sum 16,000-16,350)");
  c->add_option("--at", cmp_opt->at,
                "N: tabulate each run at N evaluations (its last stats row at or before N; runs "
                "that have not reached N are left out with a note) instead of its last row; "
                "repeatable, one block of the table each");
  c->callback([cmp_opt] { run_plot_compare(*cmp_opt); });
}

}  // namespace ite::app
