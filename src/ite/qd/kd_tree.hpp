#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace ite::qd {

/// A static k-d tree over a set of points, for exact nearest-neighbour queries (the CVT's
/// descriptor -> cell conversion and its Lloyd iterations).
///
/// The tree splits each range at the median along the dimension of largest spread, ordering
/// points by (coordinate, original index), and stops at small leaves that are scanned. A query
/// returns exactly what a brute-force scan over the points in their original order returns,
/// with ties (equal squared distance) going to the lowest original index.
class KdTree {
 public:
  /// An empty tree (no queries possible).
  KdTree() = default;

  /// @param points row-major, `num_points x num_dims` (copied)
  /// @param num_dims the dimension, >= 1
  /// @throws std::invalid_argument when num_dims is 0, the size is not a multiple of it, or a
  ///         coordinate is not finite
  KdTree(std::span<const double> points, std::size_t num_dims);

  [[nodiscard]] std::size_t size() const { return index_.size(); }

  [[nodiscard]] std::size_t num_dims() const { return num_dims_; }

  /// @param query size `num_dims()`, finite
  /// @returns the original index of the nearest point (Euclidean; ties to the lowest index)
  /// @throws std::invalid_argument when the tree is empty, the size is wrong or a coordinate
  ///         is not finite
  [[nodiscard]] std::size_t nearest(std::span<const double> query) const;

  /// The same as `nearest(query)`, faster when `hint` is close to the answer (e.g. the previous
  /// assignment of a sample in Lloyd's algorithm): the hint only seeds the search bound.
  /// @param query size `num_dims()`, finite
  /// @param hint a point index in [0, size())
  /// @returns exactly `nearest(query)`
  /// @throws std::invalid_argument as `nearest`, or when the hint is out of range
  [[nodiscard]] std::size_t nearest(std::span<const double> query, std::size_t hint) const;

 private:
  static constexpr std::size_t kLeafSize = 8;

  void build(std::size_t lo, std::size_t hi, const std::vector<double>& points);

  struct Query {
    const double* point{nullptr};
    double* offsets{nullptr};  // per-dimension distance from the query to the current box
    double best_squared_distance{0.0};
    std::size_t best_index{0};
  };

  void check_query(std::span<const double> query) const;

  [[nodiscard]] std::size_t run_query(std::span<const double> query,
                                      double best_squared_distance,
                                      std::size_t best_index) const;

  // rd: squared distance from the query to the box of [lo, hi) (Arya & Mount's incremental bound)
  void search(std::size_t lo, std::size_t hi, double rd, Query& q) const;

  [[nodiscard]] double squared_distance(std::size_t pos, const double* query) const;

  std::size_t num_dims_{0};
  std::vector<double> points_;         // in tree order, row-major
  std::vector<std::size_t> index_;     // tree position -> original index
  std::vector<std::size_t> position_;  // original index -> tree position
  std::vector<std::uint32_t> split_;   // tree position of a node's median -> split dimension
};

}  // namespace ite::qd
