#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace ite::qd {

/// How a descriptor value is turned into a bin index along one dimension of a `Grid`.
/// With t = (d - lower) / (upper - lower) in [0, 1] and n cells:
enum class BinningMode {
  /// The paper's (Cully et al. 2015, Methods; sferes2's map_elites): cell = round(t (n - 1)),
  /// rounding halves away from zero (`std::round`). Cell i is centred on
  /// lower + i (upper - lower) / (n - 1), so the two end cells are half as wide as the others.
  /// For the hexapod's duty factor with 5 cells on [0, 1]: cell = round(4 d).
  kRound,
  /// n equal bins: cell = floor(t n), with d == upper in the last bin; cell i is centred on
  /// lower + (i + 1/2) (upper - lower) / n.
  kUniform,
};

/// A regular N-dimensional grid, as configured (plain data; `validate()` checks it).
struct GridConfig {
  /// cells along each dimension (>= 2 for kRound, >= 1 for kUniform)
  std::vector<int> cells_per_dim;
  std::vector<double> lower;  ///< lower bound of each dimension (finite)
  std::vector<double> upper;  ///< upper bound of each dimension (finite, > lower)
  BinningMode binning{BinningMode::kRound};

  /// @throws ite::ConfigError naming the field, its value and the expectation when the sizes
  ///         differ or are zero, a bound is not finite, lower >= upper, a cell count is too small,
  ///         or the grid has more than `kMaxCells` cells
  void validate() const;
};

/// A regular grid over a box of descriptor space.
///
/// Cells are numbered row-major: the multi-index (i_0, ..., i_{D-1}) has flat index
/// sum_k i_k * prod_{m > k} n_m, so the first dimension varies slowest and the last fastest.
class Grid {
 public:
  /// Largest accepted number of cells (the archive stores cells densely).
  static constexpr std::int64_t kMaxCells = std::int64_t{1} << 31U;

  /// @param config the grid; validated
  /// @throws ite::ConfigError when `config.validate()` fails
  explicit Grid(GridConfig config);

  /// The paper's hexapod map: 6 dimensions (duty factor of each leg) x 5 cells on [0, 1], kRound,
  /// i.e. cell = round(4 d) per leg: 5^6 = 15,625 cells.
  [[nodiscard]] static Grid hexapod_duty();

  [[nodiscard]] const GridConfig& config() const { return config_; }

  [[nodiscard]] std::size_t num_dims() const { return config_.cells_per_dim.size(); }

  [[nodiscard]] std::int64_t num_cells() const { return num_cells_; }

  /// The only descriptor -> cell conversion. Values outside [lower, upper] are clipped to the
  /// nearest bound first (the pyribs convention: the border cells collect everything beyond).
  /// @param descriptor raw behaviour descriptor, size `num_dims()`
  /// @returns the flat cell index, or std::nullopt when a value is NaN or infinite
  /// @throws std::invalid_argument when the size is not `num_dims()`
  [[nodiscard]] std::optional<std::int64_t> index_of(std::span<const double> descriptor) const;

  /// @param cell_index flat index in [0, num_cells())
  /// @returns the cell's centre (see `BinningMode`), size `num_dims()`
  /// @throws std::invalid_argument when the index is out of range
  [[nodiscard]] std::vector<double> cell_centre(std::int64_t cell_index) const;

  /// Squared Euclidean distance from a point to a cell's centre, without allocating.
  /// @param cell_index flat index in [0, num_cells())
  /// @param point size `num_dims()`
  /// @throws std::invalid_argument on a bad index or size
  [[nodiscard]] double squared_distance_to_centre(std::int64_t cell_index,
                                                  std::span<const double> point) const;

  /// @param cell_index flat index in [0, num_cells())
  /// @returns the per-dimension indices (row-major, first dimension slowest)
  /// @throws std::invalid_argument when the index is out of range
  [[nodiscard]] std::vector<std::int64_t> multi_index(std::int64_t cell_index) const;

  /// @param multi_index per-dimension indices, each in [0, cells_per_dim[k])
  /// @returns the flat index (row-major, first dimension slowest)
  /// @throws std::invalid_argument on a bad size or an index out of range
  [[nodiscard]] std::int64_t flat_index(std::span<const std::int64_t> multi_index) const;

 private:
  // centre of bin `bin` along dimension `dim`
  [[nodiscard]] double centre_along(std::size_t dim, std::int64_t bin) const;

  void check_cell_index(std::int64_t cell_index, const char* where) const;

  GridConfig config_;
  std::int64_t num_cells_{0};
  std::vector<std::int64_t> strides_;
};

}  // namespace ite::qd
