#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "ite/qd/kd_tree.hpp"

namespace ite::qd {

/// How to build a centroidal Voronoi tessellation (Vassiliades, Chatzilygeroudis & Mouret 2018,
/// "Using centroidal Voronoi tessellations to scale up the MAP-Elites algorithm", IEEE TEVC):
/// Lloyd's algorithm (k-means) on `num_samples` points drawn uniformly in the box.
struct CvtConfig {
  int num_centroids{10000};   ///< number of cells, >= 1
  std::vector<double> lower;  ///< lower bound of each descriptor dimension (finite)
  std::vector<double> upper;  ///< upper bound of each descriptor dimension (finite, > lower)
  int num_samples{100000};    ///< uniform samples for k-means, >= num_centroids
  int num_iterations{20};     ///< maximum Lloyd iterations (fewer once assignments stop changing)
  std::uint64_t seed{0};      ///< seeds the samples

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// The trace of a Lloyd (k-means) run.
struct LloydResult {
  std::vector<double> centroids;  ///< row-major, num_centroids x num_dims
  /// energy[i] = mean squared distance from each sample to its nearest centroid, before update i
  /// (energy[0] is that of the initial centroids); non-increasing in exact arithmetic
  std::vector<double> energy;
  int num_updates{0};     ///< centroid updates performed
  bool converged{false};  ///< true when the assignment stopped changing (a fixed point)
};

/// Lloyd's algorithm: assign every sample to its nearest centroid (ties to the lowest index),
/// move each centroid to the mean of its samples (a centroid without samples stays put), repeat
/// until the assignment no longer changes or `max_iterations` updates were made. Deterministic:
/// the result does not depend on `num_threads` (only the assignment step is parallel).
/// @param samples row-major, num_samples x num_dims
/// @param num_dims the dimension, >= 1
/// @param initial_centroids row-major, num_centroids x num_dims
/// @param max_iterations maximum number of centroid updates, >= 0
/// @param num_threads threads for the assignment step (0 = all hardware threads)
/// @returns the final centroids and the energy trace
/// @throws std::invalid_argument on inconsistent sizes or non-finite values
[[nodiscard]] LloydResult lloyd(std::span<const double> samples,
                                std::size_t num_dims,
                                std::vector<double> initial_centroids,
                                int max_iterations,
                                int num_threads = 1);

/// Cells given by a set of centroids: a descriptor belongs to the cell of its nearest centroid.
/// For many-dimensional descriptors, where a regular grid would have too many cells.
class Cvt {
 public:
  /// Builds the tessellation from saved centroids (e.g. when loading a map).
  /// @param centroids row-major, num_centroids x lower.size(), finite, num_centroids >= 1
  /// @param lower lower bound of each dimension (finite)
  /// @param upper upper bound of each dimension (finite, > lower)
  /// @throws std::invalid_argument on inconsistent sizes, non-finite values or lower >= upper
  Cvt(std::vector<double> centroids, std::vector<double> lower, std::vector<double> upper);

  /// Draws `config.num_samples` uniform samples from `Rng(config.seed)`, initialises the centroids
  /// to the first `num_centroids` samples and runs `lloyd()`. Deterministic given the config.
  /// @param config validated here
  /// @param num_threads threads for the assignment step; the result does not depend on it
  /// @throws ite::ConfigError when the config is invalid
  [[nodiscard]] static Cvt build(const CvtConfig& config, int num_threads = 1);

  [[nodiscard]] std::size_t num_dims() const { return lower_.size(); }

  [[nodiscard]] std::int64_t num_cells() const { return static_cast<std::int64_t>(tree_.size()); }

  [[nodiscard]] const std::vector<double>& lower() const { return lower_; }

  [[nodiscard]] const std::vector<double>& upper() const { return upper_; }

  /// @returns all centroids, row-major (num_cells x num_dims), to be saved with the map
  [[nodiscard]] const std::vector<double>& centroids() const { return centroids_; }

  /// @param cell_index in [0, num_cells())
  /// @returns the centroid of that cell (a view into `centroids()`)
  /// @throws std::invalid_argument when the index is out of range
  [[nodiscard]] std::span<const double> centroid(std::int64_t cell_index) const;

  /// The descriptor -> cell conversion: values outside [lower, upper] are clipped to the bounds
  /// (as for `Grid`), then the nearest centroid is found (ties to the lowest index).
  /// @param descriptor size `num_dims()`
  /// @returns the cell index, or std::nullopt when a value is NaN or infinite
  /// @throws std::invalid_argument when the size is wrong
  [[nodiscard]] std::optional<std::int64_t> index_of(std::span<const double> descriptor) const;

  /// @returns the centroid as a vector (same as `centroid()`)
  [[nodiscard]] std::vector<double> cell_centre(std::int64_t cell_index) const;

  /// @returns the squared Euclidean distance from a point to the cell's centroid
  /// @throws std::invalid_argument on a bad index or size
  [[nodiscard]] double squared_distance_to_centre(std::int64_t cell_index,
                                                  std::span<const double> point) const;

 private:
  std::vector<double> centroids_;
  std::vector<double> lower_;
  std::vector<double> upper_;
  KdTree tree_;
};

}  // namespace ite::qd
