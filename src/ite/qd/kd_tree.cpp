#include "ite/qd/kd_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "ite/core/check.hpp"

namespace ite::qd {

KdTree::KdTree(std::span<const double> points, std::size_t num_dims) : num_dims_(num_dims) {
  ITE_CHECK(num_dims > 0, "KdTree: num_dims = 0, expected >= 1");
  ITE_CHECK(points.size() % num_dims == 0,
            "KdTree: " + std::to_string(points.size()) + " coordinates is not a multiple of "
                + std::to_string(num_dims) + " dimensions");
  ITE_CHECK(std::all_of(points.begin(), points.end(), [](double x) { return std::isfinite(x); }),
            "KdTree: a coordinate is not finite");
  const std::size_t n = points.size() / num_dims;
  const std::vector<double> original(points.begin(), points.end());
  index_.resize(n);
  std::iota(index_.begin(), index_.end(), std::size_t{0});
  split_.assign(n, 0);
  build(0, n, original);
  points_.resize(points.size());
  for (std::size_t pos = 0; pos < n; ++pos) {
    std::copy_n(original.begin() + static_cast<std::ptrdiff_t>(index_[pos] * num_dims), num_dims,
                points_.begin() + static_cast<std::ptrdiff_t>(pos * num_dims));
  }
}

void KdTree::build(std::size_t lo, std::size_t hi, const std::vector<double>& points) {
  if (hi - lo <= kLeafSize) {
    return;
  }
  // split along the dimension of largest spread
  std::uint32_t best_dim = 0;
  double best_spread = -1.0;
  for (std::size_t k = 0; k < num_dims_; ++k) {
    double low = std::numeric_limits<double>::infinity();
    double high = -low;
    for (std::size_t pos = lo; pos < hi; ++pos) {
      const double x = points[index_[pos] * num_dims_ + k];
      low = std::min(low, x);
      high = std::max(high, x);
    }
    if (high - low > best_spread) {
      best_spread = high - low;
      best_dim = static_cast<std::uint32_t>(k);
    }
  }
  const std::size_t mid = lo + (hi - lo) / 2;
  // a total order (coordinate, index) makes the tree independent of nth_element's implementation
  const auto less = [&](std::size_t a, std::size_t b) {
    const double xa = points[a * num_dims_ + best_dim];
    const double xb = points[b * num_dims_ + best_dim];
    return xa < xb || (xa == xb && a < b);
  };
  std::nth_element(index_.begin() + static_cast<std::ptrdiff_t>(lo),
                   index_.begin() + static_cast<std::ptrdiff_t>(mid),
                   index_.begin() + static_cast<std::ptrdiff_t>(hi), less);
  split_[mid] = best_dim;
  build(lo, mid, points);
  build(mid + 1, hi, points);
}

void KdTree::search(std::size_t lo, std::size_t hi, const double* query,
                    double& best_squared_distance, std::size_t& best_index) const {
  const auto visit = [&](std::size_t pos) {
    const double* p = points_.data() + pos * num_dims_;
    double sum = 0.0;
    for (std::size_t k = 0; k < num_dims_; ++k) {
      const double diff = query[k] - p[k];
      sum += diff * diff;
    }
    const std::size_t original = index_[pos];
    if (sum < best_squared_distance || (sum == best_squared_distance && original < best_index)) {
      best_squared_distance = sum;
      best_index = original;
    }
  };
  if (hi - lo <= kLeafSize) {
    for (std::size_t pos = lo; pos < hi; ++pos) {
      visit(pos);
    }
    return;
  }
  const std::size_t mid = lo + (hi - lo) / 2;
  visit(mid);
  const std::uint32_t dim = split_[mid];
  const double diff = query[dim] - points_[mid * num_dims_ + dim];
  // points left of mid have coordinate <= the median's, points right of it >=
  if (diff < 0.0) {
    search(lo, mid, query, best_squared_distance, best_index);
    if (diff * diff <= best_squared_distance) {
      search(mid + 1, hi, query, best_squared_distance, best_index);
    }
  } else {
    search(mid + 1, hi, query, best_squared_distance, best_index);
    if (diff * diff <= best_squared_distance) {
      search(lo, mid, query, best_squared_distance, best_index);
    }
  }
}

std::size_t KdTree::nearest(std::span<const double> query) const {
  ITE_CHECK(!index_.empty(), "KdTree::nearest: the tree is empty");
  ITE_CHECK(query.size() == num_dims_, "KdTree::nearest: query has " + std::to_string(query.size())
                                           + " entries, expected " + std::to_string(num_dims_));
  ITE_CHECK(std::all_of(query.begin(), query.end(), [](double x) { return std::isfinite(x); }),
            "KdTree::nearest: the query has a non-finite coordinate");
  double best_squared_distance = std::numeric_limits<double>::infinity();
  std::size_t best_index = std::numeric_limits<std::size_t>::max();
  search(0, index_.size(), query.data(), best_squared_distance, best_index);
  return best_index;
}

}  // namespace ite::qd
