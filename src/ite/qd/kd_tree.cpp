#include "ite/qd/kd_tree.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "ite/core/check.hpp"

namespace ite::qd {

KdTree::KdTree(std::span<const double> points, std::size_t num_dims) : num_dims_(num_dims) {
  ITE_CHECK(num_dims > 0, "KdTree: num_dims = 0, expected >= 1");
  ITE_CHECK(points.size() % num_dims == 0, "KdTree: " + std::to_string(points.size())
                                               + " coordinates is not a multiple of "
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
  position_.resize(n);
  for (std::size_t pos = 0; pos < n; ++pos) {
    position_[index_[pos]] = pos;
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

double KdTree::squared_distance(std::size_t pos, const double* query) const {
  const double* p = points_.data() + pos * num_dims_;
  double sum = 0.0;
  for (std::size_t k = 0; k < num_dims_; ++k) {
    const double diff = query[k] - p[k];
    sum += diff * diff;
  }
  return sum;
}

void KdTree::search(std::size_t lo, std::size_t hi, double rd, Query& q) const {
  const auto visit = [&](std::size_t pos) {
    const double d = squared_distance(pos, q.point);
    const std::size_t original = index_[pos];
    if (d < q.best_squared_distance || (d == q.best_squared_distance && original < q.best_index)) {
      q.best_squared_distance = d;
      q.best_index = original;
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
  const double diff = q.point[dim] - points_[mid * num_dims_ + dim];
  // points left of mid have coordinate <= the median's, points right of it >=; the far side's
  // box is at least |diff| away along dim (<= keeps equal-distance, lower-index candidates)
  const bool left_first = diff < 0.0;
  if (left_first) {
    search(lo, mid, rd, q);
  } else {
    search(mid + 1, hi, rd, q);
  }
  const double old_offset = q.offsets[dim];
  const double far_rd = rd - old_offset * old_offset + diff * diff;
  if (far_rd <= q.best_squared_distance) {
    q.offsets[dim] = diff;
    if (left_first) {
      search(mid + 1, hi, far_rd, q);
    } else {
      search(lo, mid, far_rd, q);
    }
    q.offsets[dim] = old_offset;
  }
}

void KdTree::check_query(std::span<const double> query) const {
  ITE_CHECK(!index_.empty(), "KdTree::nearest: the tree is empty");
  ITE_CHECK(query.size() == num_dims_, "KdTree::nearest: query has " + std::to_string(query.size())
                                           + " entries, expected " + std::to_string(num_dims_));
  ITE_CHECK(std::all_of(query.begin(), query.end(), [](double x) { return std::isfinite(x); }),
            "KdTree::nearest: the query has a non-finite coordinate");
}

std::size_t KdTree::run_query(std::span<const double> query,
                              double best_squared_distance,
                              std::size_t best_index) const {
  // per-dimension offsets on the stack for small dimensions
  constexpr std::size_t kStackDims = 32;
  std::array<double, kStackDims> stack{};
  std::vector<double> heap;
  double* offsets = stack.data();
  if (num_dims_ > kStackDims) {
    heap.assign(num_dims_, 0.0);
    offsets = heap.data();
  }
  Query q{.point = query.data(),
          .offsets = offsets,
          .best_squared_distance = best_squared_distance,
          .best_index = best_index};
  search(0, index_.size(), 0.0, q);
  return q.best_index;
}

std::size_t KdTree::nearest(std::span<const double> query) const {
  check_query(query);
  return run_query(query, std::numeric_limits<double>::infinity(),
                   std::numeric_limits<std::size_t>::max());
}

std::size_t KdTree::nearest(std::span<const double> query, std::size_t hint) const {
  check_query(query);
  ITE_CHECK(hint < index_.size(), "KdTree::nearest: hint " + std::to_string(hint)
                                      + " out of range, expected [0, "
                                      + std::to_string(index_.size()) + ")");
  return run_query(query, squared_distance(position_[hint], query.data()), hint);
}

}  // namespace ite::qd
