#include "ite/qd/cvt.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/rng.hpp"
#include "ite/qd/format.hpp"

namespace ite::qd {


namespace {

bool all_finite(std::span<const double> values) {
  return std::all_of(values.begin(), values.end(), [](double x) { return std::isfinite(x); });
}

// samples handed to one worker at a time in the assignment step
constexpr std::size_t kAssignChunk = 2048;

}  // namespace

void CvtConfig::validate() const {
  if (num_centroids < 1) {
    throw ConfigError("cvt.num_centroids = " + std::to_string(num_centroids) + ", expected >= 1");
  }
  if (num_samples < num_centroids) {
    throw ConfigError("cvt.num_samples = " + std::to_string(num_samples)
                      + ", expected >= cvt.num_centroids = " + std::to_string(num_centroids));
  }
  if (num_iterations < 0) {
    throw ConfigError("cvt.num_iterations = " + std::to_string(num_iterations) + ", expected >= 0");
  }
  if (lower.empty() || lower.size() != upper.size()) {
    throw ConfigError("cvt: lower has " + std::to_string(lower.size()) + " entries and upper "
                      + std::to_string(upper.size())
                      + "; expected the same, non-zero number (one per descriptor dimension)");
  }
  for (std::size_t k = 0; k < lower.size(); ++k) {
    if (!std::isfinite(lower[k]) || !std::isfinite(upper[k]) || !(lower[k] < upper[k])) {
      throw ConfigError(detail::bounds_message("cvt", k, lower[k], upper[k]));
    }
  }
}

LloydResult lloyd(std::span<const double> samples,
                  std::size_t num_dims,
                  std::vector<double> initial_centroids,
                  int max_iterations,
                  int num_threads) {
  ITE_CHECK(num_dims > 0, "lloyd: num_dims = 0, expected >= 1");
  ITE_CHECK(samples.size() % num_dims == 0 && !samples.empty(),
            "lloyd: " + std::to_string(samples.size())
                + " sample coordinates, expected a non-zero multiple of num_dims = "
                + std::to_string(num_dims));
  ITE_CHECK(initial_centroids.size() % num_dims == 0 && !initial_centroids.empty(),
            "lloyd: " + std::to_string(initial_centroids.size())
                + " centroid coordinates, expected a non-zero multiple of num_dims = "
                + std::to_string(num_dims));
  ITE_CHECK(max_iterations >= 0,
            "lloyd: max_iterations = " + std::to_string(max_iterations) + ", expected >= 0");
  ITE_CHECK(all_finite(samples), "lloyd: a sample coordinate is not finite");
  const std::size_t num_samples = samples.size() / num_dims;
  const std::size_t num_centroids = initial_centroids.size() / num_dims;

  LloydResult result;
  result.centroids = std::move(initial_centroids);
  constexpr std::size_t kUnassigned = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> assignment(num_samples, kUnassigned);
  std::vector<std::size_t> previous(num_samples, kUnassigned);
  std::vector<double> squared_distance(num_samples, 0.0);
  std::vector<double> sums(result.centroids.size());
  std::vector<std::size_t> counts(num_centroids);
  const std::size_t num_chunks = (num_samples + kAssignChunk - 1) / kAssignChunk;
  for (int iteration = 0;; ++iteration) {
    // assignment step (parallel; each sample's result goes to its own slot)
    const KdTree tree(result.centroids, num_dims);
    parallel_for_each_index(
        num_chunks, num_threads, [] { return std::make_unique<int>(0); },
        [&](int& /*unused*/, std::size_t chunk) {
          const std::size_t end = std::min(num_samples, (chunk + 1) * kAssignChunk);
          for (std::size_t j = chunk * kAssignChunk; j < end; ++j) {
            const std::span<const double> x = samples.subspan(j * num_dims, num_dims);
            // the previous assignment seeds the search bound (same answer, much faster)
            const std::size_t c =
                previous[j] == kUnassigned ? tree.nearest(x) : tree.nearest(x, previous[j]);
            double sum = 0.0;
            for (std::size_t k = 0; k < num_dims; ++k) {
              const double diff = x[k] - result.centroids[c * num_dims + k];
              sum += diff * diff;
            }
            assignment[j] = c;
            squared_distance[j] = sum;
          }
        });
    double energy = 0.0;
    for (const double d : squared_distance) {
      energy += d;
    }
    result.energy.push_back(energy / static_cast<double>(num_samples));
    if (assignment == previous) {
      result.converged = true;
      break;
    }
    if (iteration == max_iterations) {
      break;
    }
    // update step, in sample order (deterministic)
    std::fill(sums.begin(), sums.end(), 0.0);
    std::fill(counts.begin(), counts.end(), std::size_t{0});
    for (std::size_t j = 0; j < num_samples; ++j) {
      const std::size_t c = assignment[j];
      ++counts[c];
      for (std::size_t k = 0; k < num_dims; ++k) {
        sums[c * num_dims + k] += samples[j * num_dims + k];
      }
    }
    for (std::size_t c = 0; c < num_centroids; ++c) {
      if (counts[c] == 0) {
        continue;
      }
      for (std::size_t k = 0; k < num_dims; ++k) {
        result.centroids[c * num_dims + k] =
            sums[c * num_dims + k] / static_cast<double>(counts[c]);
      }
    }
    ++result.num_updates;
    std::swap(assignment, previous);
  }
  return result;
}

Cvt::Cvt(std::vector<double> centroids, std::vector<double> lower, std::vector<double> upper)
    : centroids_(std::move(centroids)), lower_(std::move(lower)), upper_(std::move(upper)) {
  ITE_CHECK(!lower_.empty() && lower_.size() == upper_.size(),
            "Cvt: lower has " + std::to_string(lower_.size()) + " entries and upper "
                + std::to_string(upper_.size()) + "; expected the same, non-zero number");
  for (std::size_t k = 0; k < lower_.size(); ++k) {
    ITE_CHECK(std::isfinite(lower_[k]) && std::isfinite(upper_[k]) && lower_[k] < upper_[k],
              "Cvt: bounds [" + format_number(lower_[k]) + ", " + format_number(upper_[k])
                  + "] along dimension " + std::to_string(k)
                  + ", expected finite bounds with lower < upper");
  }
  ITE_CHECK(!centroids_.empty() && centroids_.size() % lower_.size() == 0,
            "Cvt: " + std::to_string(centroids_.size())
                + " centroid coordinates, expected a non-zero multiple of "
                + std::to_string(lower_.size()) + " dimensions");
  ITE_CHECK(all_finite(centroids_), "Cvt: a centroid coordinate is not finite");
  tree_ = KdTree(centroids_, lower_.size());
}

Cvt Cvt::build(const CvtConfig& config, int num_threads) {
  config.validate();
  const std::size_t dims = config.lower.size();
  const auto num_samples = static_cast<std::size_t>(config.num_samples);
  std::vector<double> samples(num_samples * dims);
  Rng rng(config.seed);
  for (std::size_t j = 0; j < num_samples; ++j) {
    for (std::size_t k = 0; k < dims; ++k) {
      samples[j * dims + k] = rng.uniform(config.lower[k], config.upper[k]);
    }
  }
  // the samples are i.i.d., so the first num_centroids of them are a uniform random subset
  std::vector<double> initial(
      samples.begin(),
      samples.begin()
          + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(config.num_centroids) * dims));
  LloydResult result = lloyd(samples, dims, std::move(initial), config.num_iterations, num_threads);
  return {std::move(result.centroids), config.lower, config.upper};
}

std::span<const double> Cvt::centroid(std::int64_t cell_index) const {
  ITE_CHECK(cell_index >= 0 && cell_index < num_cells(),
            "Cvt::centroid: cell index " + std::to_string(cell_index)
                + " out of range, expected [0, " + std::to_string(num_cells()) + ")");
  return std::span<const double>(centroids_)
      .subspan(static_cast<std::size_t>(cell_index) * num_dims(), num_dims());
}

std::optional<std::int64_t> Cvt::index_of(std::span<const double> descriptor) const {
  ITE_CHECK(descriptor.size() == num_dims(),
            "Cvt::index_of: descriptor has " + std::to_string(descriptor.size())
                + " entries, expected " + std::to_string(num_dims()));
  if (!all_finite(descriptor)) {
    return std::nullopt;
  }
  // clip to the bounds; small descriptors avoid a heap allocation
  constexpr std::size_t kStackDims = 32;
  std::array<double, kStackDims> stack{};
  std::vector<double> heap;
  double* clipped = stack.data();
  if (num_dims() > kStackDims) {
    heap.resize(num_dims());
    clipped = heap.data();
  }
  for (std::size_t k = 0; k < num_dims(); ++k) {
    clipped[k] = std::clamp(descriptor[k], lower_[k], upper_[k]);
  }
  return static_cast<std::int64_t>(tree_.nearest(std::span<const double>(clipped, num_dims())));
}

std::vector<double> Cvt::cell_centre(std::int64_t cell_index) const {
  const std::span<const double> c = centroid(cell_index);
  return {c.begin(), c.end()};
}

double Cvt::squared_distance_to_centre(std::int64_t cell_index,
                                       std::span<const double> point) const {
  const std::span<const double> c = centroid(cell_index);
  ITE_CHECK(point.size() == num_dims(), "Cvt::squared_distance_to_centre: point has "
                                            + std::to_string(point.size()) + " entries, expected "
                                            + std::to_string(num_dims()));
  double sum = 0.0;
  for (std::size_t k = 0; k < num_dims(); ++k) {
    const double diff = point[k] - c[k];
    sum += diff * diff;
  }
  return sum;
}

}  // namespace ite::qd
