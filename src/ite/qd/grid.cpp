#include "ite/qd/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/qd/format.hpp"

namespace ite::qd {


void GridConfig::validate() const {
  const std::size_t dims = cells_per_dim.size();
  if (dims == 0) {
    throw ConfigError("grid.cells_per_dim: empty, expected at least one dimension");
  }
  if (lower.size() != dims || upper.size() != dims) {
    throw ConfigError("grid: cells_per_dim has " + std::to_string(dims) + " entries, lower "
                      + std::to_string(lower.size()) + " and upper " + std::to_string(upper.size())
                      + "; expected the same number");
  }
  const int min_cells = binning == BinningMode::kRound ? 2 : 1;
  std::int64_t total = 1;
  for (std::size_t k = 0; k < dims; ++k) {
    const std::string at = detail::subscript(k);
    if (cells_per_dim[k] < min_cells) {
      throw ConfigError("grid.cells_per_dim" + at + " = " + std::to_string(cells_per_dim[k])
                        + ", expected >= " + std::to_string(min_cells)
                        + (binning == BinningMode::kRound ? " with binning kRound" : ""));
    }
    if (!std::isfinite(lower[k]) || !std::isfinite(upper[k]) || !(lower[k] < upper[k])) {
      throw ConfigError(detail::bounds_message("grid", k, lower[k], upper[k]));
    }
    total *= cells_per_dim[k];
    if (total > Grid::kMaxCells) {
      throw ConfigError("grid.cells_per_dim: more than " + std::to_string(Grid::kMaxCells)
                        + " cells in total; expected a grid the archive can store densely");
    }
  }
}

Grid::Grid(GridConfig config) : config_(std::move(config)) {
  config_.validate();
  const std::size_t dims = num_dims();
  strides_.assign(dims, 1);
  for (std::size_t k = dims - 1; k > 0; --k) {
    strides_[k - 1] = strides_[k] * config_.cells_per_dim[k];
  }
  num_cells_ = strides_[0] * config_.cells_per_dim[0];
}

Grid Grid::hexapod_duty() {
  constexpr int kNumLegs = 6;
  constexpr int kCellsPerLeg = 5;
  return Grid(GridConfig{.cells_per_dim = std::vector<int>(kNumLegs, kCellsPerLeg),
                         .lower = std::vector<double>(kNumLegs, 0.0),
                         .upper = std::vector<double>(kNumLegs, 1.0),
                         .binning = BinningMode::kRound});
}

std::optional<std::int64_t> Grid::index_of(std::span<const double> descriptor) const {
  ITE_CHECK(descriptor.size() == num_dims(),
            "Grid::index_of: descriptor has " + std::to_string(descriptor.size())
                + " entries, expected " + std::to_string(num_dims()));
  std::int64_t flat = 0;
  for (std::size_t k = 0; k < descriptor.size(); ++k) {
    const double d = descriptor[k];
    if (!std::isfinite(d)) {
      return std::nullopt;
    }
    const double lo = config_.lower[k];
    const double hi = config_.upper[k];
    const double t = (std::clamp(d, lo, hi) - lo) / (hi - lo);
    const std::int64_t n = config_.cells_per_dim[k];
    std::int64_t bin = 0;
    if (config_.binning == BinningMode::kRound) {
      bin = static_cast<std::int64_t>(std::round(t * static_cast<double>(n - 1)));
    } else {
      bin = static_cast<std::int64_t>(std::floor(t * static_cast<double>(n)));
    }
    // t in [0, 1] keeps bin in [0, n] (n only for kUniform at d == upper)
    bin = std::clamp<std::int64_t>(bin, 0, n - 1);
    flat += bin * strides_[k];
  }
  return flat;
}

double Grid::centre_along(std::size_t dim, std::int64_t bin) const {
  const double lo = config_.lower[dim];
  const double hi = config_.upper[dim];
  const auto n = static_cast<double>(config_.cells_per_dim[dim]);
  const auto i = static_cast<double>(bin);
  if (config_.binning == BinningMode::kRound) {
    return lo + i * (hi - lo) / (n - 1.0);
  }
  return lo + (i + 0.5) * (hi - lo) / n;
}

void Grid::check_cell_index(std::int64_t cell_index, const char* where) const {
  ITE_CHECK(cell_index >= 0 && cell_index < num_cells_,
            std::string(where) + ": cell index " + std::to_string(cell_index)
                + " out of range, expected [0, " + std::to_string(num_cells_) + ")");
}

std::vector<double> Grid::cell_centre(std::int64_t cell_index) const {
  check_cell_index(cell_index, "Grid::cell_centre");
  std::vector<double> centre(num_dims());
  for (std::size_t k = 0; k < num_dims(); ++k) {
    centre[k] = centre_along(k, (cell_index / strides_[k]) % config_.cells_per_dim[k]);
  }
  return centre;
}

double Grid::squared_distance_to_centre(std::int64_t cell_index,
                                        std::span<const double> point) const {
  check_cell_index(cell_index, "Grid::squared_distance_to_centre");
  ITE_CHECK(point.size() == num_dims(), "Grid::squared_distance_to_centre: point has "
                                            + std::to_string(point.size()) + " entries, expected "
                                            + std::to_string(num_dims()));
  double sum = 0.0;
  for (std::size_t k = 0; k < num_dims(); ++k) {
    const double diff =
        point[k] - centre_along(k, (cell_index / strides_[k]) % config_.cells_per_dim[k]);
    sum += diff * diff;
  }
  return sum;
}

std::vector<std::int64_t> Grid::multi_index(std::int64_t cell_index) const {
  check_cell_index(cell_index, "Grid::multi_index");
  std::vector<std::int64_t> index(num_dims());
  for (std::size_t k = 0; k < num_dims(); ++k) {
    index[k] = (cell_index / strides_[k]) % config_.cells_per_dim[k];
  }
  return index;
}

std::int64_t Grid::flat_index(std::span<const std::int64_t> multi_index) const {
  ITE_CHECK(multi_index.size() == num_dims(),
            "Grid::flat_index: multi-index has " + std::to_string(multi_index.size())
                + " entries, expected " + std::to_string(num_dims()));
  std::int64_t flat = 0;
  for (std::size_t k = 0; k < num_dims(); ++k) {
    ITE_CHECK(multi_index[k] >= 0 && multi_index[k] < config_.cells_per_dim[k],
              "Grid::flat_index: index " + std::to_string(multi_index[k]) + " along dimension "
                  + std::to_string(k) + " out of range, expected [0, "
                  + std::to_string(config_.cells_per_dim[k]) + ")");
    flat += multi_index[k] * strides_[k];
  }
  return flat;
}

}  // namespace ite::qd
