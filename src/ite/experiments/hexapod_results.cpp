#include "ite/experiments/hexapod_results.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/io/csv.hpp"

namespace ite::experiments {

namespace fs = std::filesystem;

namespace {

constexpr const char* kRawHeader =
    "condition,method,map,replicate,slope_deg,trials,stopped,best_observed,best_measured,"
    "reference,compute_s,curve\n";

}  // namespace

const char* raw_header() { return kRawHeader; }

std::string raw_row(const CellResult& r) {
  std::string curve;
  for (std::size_t k = 0; k < r.curve.size(); ++k) {
    curve += fmt::format("{}{:.4f}", k > 0 ? ";" : "", r.curve[k]);
  }
  io::CsvRow row;
  row.add(r.condition).add(r.method).add(r.map_index).add(r.replicate).add(r.slope_deg);
  row.add(r.trials).add(r.stopped).fixed(r.best_observed, 6).fixed(r.best_measured, 6);
  row.fixed(r.reference, 6).fixed(r.compute_s, 6).add(curve);
  return row.text();
}

std::vector<CellResult> read_raw(const fs::path& path) {
  std::vector<CellResult> rows;
  std::ifstream in(path);
  if (!in) {
    return rows;
  }
  std::string line;
  std::getline(in, line);
  if (line + "\n" != kRawHeader) {
    throw ConfigError(fmt::format("{}: not the raw results of ite experiment (header '{}')",
                                  path.string(), line));
  }
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) {
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) {
      f.push_back(v);
    }
    if (line.back() == ',') {
      f.emplace_back();
    }
    if (f.size() != 12) {
      throw ConfigError(fmt::format("{}:{}: {} fields, expected 12 (a damaged file? delete it to "
                                    "start over)",
                                    path.string(), line_no, f.size()));
    }
    try {
      CellResult r;
      r.condition = f[0];
      r.method = f[1];
      r.map_index = std::stoul(f[2]);
      r.replicate = std::stoi(f[3]);
      r.slope_deg = std::stod(f[4]);
      r.trials = std::stoi(f[5]);
      r.stopped = f[6] == "1";
      r.best_observed = std::stod(f[7]);
      r.best_measured = std::stod(f[8]);
      r.reference = std::stod(f[9]);
      r.compute_s = std::stod(f[10]);
      std::stringstream cs(f[11]);
      for (std::string v; std::getline(cs, v, ';');) {
        r.curve.push_back(std::stod(v));
      }
      rows.push_back(std::move(r));
    } catch (const std::exception&) {
      throw ConfigError(fmt::format("{}:{}: a value is not a number ('{}')", path.string(),
                                    line_no, line));
    }
  }
  return rows;
}

// ---- one adaptation ----------------------------------------------------------------------------

std::string cell_key(const CellResult& result) {
  return cell_key(result.condition, result.method, result.map_index, result.replicate);
}

void write_raw(const fs::path& path, const Plan& plan, const std::vector<Cell>& cells,
               const std::vector<CellResult>& rows) {
  std::map<std::string, std::size_t> order;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Cell& c = cells[i];
    order[cell_key(plan.conditions[c.condition].name, plan.methods[c.method], c.map_index,
                   c.replicate)] = i;
  }
  const auto rank = [&](const CellResult* r) {
    const auto it = order.find(cell_key(*r));
    return it == order.end() ? cells.size() : it->second;
  };
  std::vector<const CellResult*> sorted;
  for (const CellResult& r : rows) {
    sorted.push_back(&r);
  }
  std::stable_sort(sorted.begin(), sorted.end(),
                   [&](const CellResult* a, const CellResult* b) { return rank(a) < rank(b); });
  std::string text = kRawHeader;
  for (const CellResult* r : sorted) {
    text += raw_row(*r);
  }
  write_file_atomically(path, text);
}

}  // namespace ite::experiments
