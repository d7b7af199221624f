#include "ite/qd/archive.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/format.hpp"

namespace ite::qd {


void ArchiveConfig::validate() const {
  if (!std::isfinite(epsilon) || epsilon < 0.0) {
    throw ConfigError("archive.epsilon = " + format_number(epsilon)
                      + ", expected a finite value >= 0");
  }
  if (!std::isfinite(qd_score_offset)) {
    throw ConfigError("archive.qd_score_offset = " + format_number(qd_score_offset)
                      + ", expected a finite value");
  }
  if (insertion_rule != InsertionRule::kPaper && insertion_rule != InsertionRule::kElitist) {
    throw ConfigError("archive.insertion_rule = " + std::to_string(static_cast<int>(insertion_rule))
                      + ", expected kPaper or kElitist");
  }
}

Archive::Archive(CellSpace cells, ArchiveConfig config)
    : cells_(std::move(cells)), config_(config) {
  config_.validate();
  num_cells_ = std::visit([](const auto& c) { return c.num_cells(); }, cells_);
  const auto n = static_cast<std::size_t>(num_cells_);
  elites_.resize(n);
  filled_.assign(n, 0);
  fitness_.assign(n, 0.0);
  fenwick_.assign(n + 1, 0);
  fenwick_top_ = 1;
  while (fenwick_top_ * 2 <= num_cells_) {
    fenwick_top_ *= 2;
  }
}

std::size_t Archive::num_dims() const {
  return std::visit([](const auto& c) { return c.num_dims(); }, cells_);
}

std::optional<std::int64_t> Archive::index_of(std::span<const double> descriptor) const {
  return std::visit([&](const auto& c) { return c.index_of(descriptor); }, cells_);
}

std::vector<double> Archive::cell_centre(std::int64_t cell_index) const {
  return std::visit([&](const auto& c) { return c.cell_centre(cell_index); }, cells_);
}

double Archive::squared_distance_to_centre(std::int64_t cell_index,
                                           std::span<const double> point) const {
  return std::visit([&](const auto& c) { return c.squared_distance_to_centre(cell_index, point); },
                    cells_);
}

void Archive::check_genome(std::size_t size, const char* where) const {
  ITE_CHECK(size > 0, std::string(where) + ": empty genome");
  ITE_CHECK(genome_dim_ == 0 || size == genome_dim_,
            std::string(where) + ": genome has " + std::to_string(size) + " entries, expected "
                + std::to_string(genome_dim_) + " (the size of the archive's genomes)");
}

void Archive::store(std::int64_t cell_index,
                    std::span<const double> genome,
                    double fitness,
                    std::span<const double> descriptor,
                    std::uint64_t evaluation_index) {
  const auto c = static_cast<std::size_t>(cell_index);
  Elite& slot = elites_[c];
  // assign() reuses the slot's capacity: no allocation once the cell has held an elite
  slot.genome.assign(genome.begin(), genome.end());
  slot.fitness = fitness;
  fitness_[c] = fitness;
  slot.descriptor.assign(descriptor.begin(), descriptor.end());
  slot.cell_index = cell_index;
  slot.evaluation_index = evaluation_index;
  genome_dim_ = genome.size();
  if (filled_[c] == 0) {
    filled_[c] = 1;
    ++num_elites_;
    for (std::size_t i = c + 1; i < fenwick_.size(); i += i & (~i + 1)) {
      ++fenwick_[i];
    }
  }
}

AddStatus Archive::add(std::span<const double> genome,
                       double fitness,
                       std::span<const double> descriptor,
                       std::uint64_t evaluation_index) {
  return offer(genome, fitness, descriptor, evaluation_index).status;
}

AddOutcome Archive::offer(std::span<const double> genome,
                          double fitness,
                          std::span<const double> descriptor,
                          std::uint64_t evaluation_index) {
  check_genome(genome.size(), "Archive::add");
  AddOutcome out;
  out.cell_index = index_of(descriptor);
  if (!out.cell_index) {
    return out;
  }
  const std::int64_t cell = *out.cell_index;
  const auto c = static_cast<std::size_t>(cell);
  if (filled_[c] != 0) {
    out.previous_fitness = elites_[c].fitness;
  }
  if (!std::isfinite(fitness)) {
    return out;
  }
  if (filled_[c] == 0) {
    store(cell, genome, fitness, descriptor, evaluation_index);
    out.status = AddStatus::kNew;
    return out;
  }
  const Elite& current = elites_[c];
  bool replace = false;
  if (config_.insertion_rule == InsertionRule::kElitist) {
    replace = fitness > current.fitness;
  } else if (fitness - current.fitness > config_.epsilon) {
    replace = true;
  } else if (std::abs(fitness - current.fitness) <= config_.epsilon) {
    // within epsilon: the more central descriptor wins (sferes2's _dist_center comparison)
    replace = squared_distance_to_centre(cell, descriptor)
              < squared_distance_to_centre(cell, current.descriptor);
  }
  if (replace) {
    store(cell, genome, fitness, descriptor, evaluation_index);
    out.status = AddStatus::kImproved;
  }
  return out;
}

void Archive::restore(const Elite& elite) {
  check_genome(elite.genome.size(), "Archive::restore");
  ITE_CHECK(elite.cell_index >= 0 && elite.cell_index < num_cells_,
            "Archive::restore: cell index " + std::to_string(elite.cell_index)
                + " out of range, expected [0, " + std::to_string(num_cells_) + ")");
  ITE_CHECK(std::isfinite(elite.fitness),
            "Archive::restore: fitness " + format_number(elite.fitness) + " of cell "
                + std::to_string(elite.cell_index) + ", expected a finite value");
  const std::optional<std::int64_t> cell = index_of(elite.descriptor);
  ITE_CHECK(cell.has_value() && *cell == elite.cell_index,
            "Archive::restore: the descriptor of the elite of cell "
                + std::to_string(elite.cell_index) + " belongs to cell "
                + (cell ? std::to_string(*cell) : std::string("none (not finite)"))
                + "; expected the same cell (was the map made with other cells?)");
  store(elite.cell_index, elite.genome, elite.fitness, elite.descriptor, elite.evaluation_index);
}

void Archive::clear() {
  for (Elite& e : elites_) {
    e = Elite{};
  }
  std::fill(filled_.begin(), filled_.end(), std::uint8_t{0});
  std::fill(fitness_.begin(), fitness_.end(), 0.0);
  std::fill(fenwick_.begin(), fenwick_.end(), std::int64_t{0});
  num_elites_ = 0;
  genome_dim_ = 0;
}

const Elite* Archive::elite(std::int64_t cell_index) const {
  ITE_CHECK(cell_index >= 0 && cell_index < num_cells_,
            "Archive::elite: cell index " + std::to_string(cell_index)
                + " out of range, expected [0, " + std::to_string(num_cells_) + ")");
  const auto c = static_cast<std::size_t>(cell_index);
  return filled_[c] != 0 ? &elites_[c] : nullptr;
}

std::vector<std::int64_t> Archive::filled_cells() const {
  // branch-free compaction: every cell index is written, the write position advances only past
  // filled cells (n never exceeds num_elites_, so a write lands at most one past the filled
  // count, hence the extra slot)
  std::vector<std::int64_t> cells(static_cast<std::size_t>(num_elites_) + 1);
  std::size_t n = 0;
  for (std::size_t c = 0; c < filled_.size(); ++c) {
    cells[n] = static_cast<std::int64_t>(c);
    n += filled_[c];
  }
  cells.resize(static_cast<std::size_t>(num_elites_));
  return cells;
}

const Elite& Archive::sample_elite(Rng& rng) const {
  ITE_CHECK(num_elites_ > 0, "Archive::sample_elite: the archive is empty");
  // the k-th filled cell (0-based) in cell order, by descending the Fenwick tree
  auto remaining =
      static_cast<std::int64_t>(rng.uniform_int(static_cast<std::uint64_t>(num_elites_)));
  std::size_t pos = 0;
  for (auto step = static_cast<std::size_t>(fenwick_top_); step > 0; step >>= 1U) {
    const std::size_t next = pos + step;
    if (next < fenwick_.size() && fenwick_[next] <= remaining) {
      pos = next;
      remaining -= fenwick_[next];
    }
  }
  // pos filled cells precede 1-based position pos + 1, i.e. cell pos
  return elites_[pos];
}

ArchiveStats Archive::stats(bool with_median) const {
  ArchiveStats s;
  s.num_elites = num_elites_;
  s.coverage = coverage();
  if (num_elites_ == 0) {
    return s;
  }
  // four interleaved partial sums over the cells in index order, combined as (0+1)+(2+3): a
  // fixed order (bit-identical for a restored archive) without one long chain of dependent
  // additions; the selects keep the loop free of branches
  constexpr std::size_t kLanes = 4;
  std::array<double, kLanes> sum{};
  std::array<double, kLanes> qd{};
  std::array<double, kLanes> best{};
  best.fill(-std::numeric_limits<double>::infinity());
  const auto add_cell = [&](std::size_t cell, std::size_t lane) {
    const bool filled = filled_[cell] != 0;
    const double f = fitness_[cell];  // 0 when empty
    sum[lane] += f;
    qd[lane] += filled ? f - config_.qd_score_offset : 0.0;
    best[lane] = filled ? std::max(best[lane], f) : best[lane];
  };
  const std::size_t n = fitness_.size();
  std::size_t c = 0;
  for (; c + kLanes <= n; c += kLanes) {
    for (std::size_t l = 0; l < kLanes; ++l) {
      add_cell(c + l, l);
    }
  }
  for (; c < n; ++c) {
    add_cell(c, 0);  // the last num_cells % 4 cells, into lane 0
  }
  const double qd_score = (qd[0] + qd[1]) + (qd[2] + qd[3]);
  s.best_fitness = std::max(std::max(best[0], best[1]), std::max(best[2], best[3]));
  s.mean_fitness = ((sum[0] + sum[1]) + (sum[2] + sum[3])) / static_cast<double>(num_elites_);
  s.qd_score = qd_score;
  if (with_median) {
    std::vector<double> values;
    values.reserve(static_cast<std::size_t>(num_elites_));
    for (std::size_t k = 0; k < fitness_.size(); ++k) {
      if (filled_[k] != 0) {
        values.push_back(fitness_[k]);
      }
    }
    s.median_fitness = median_in_place(values);
  }
  return s;
}

}  // namespace ite::qd
