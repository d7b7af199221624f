// Google Benchmark for the quality-diversity core (no physics): the overhead MAP-Elites adds to
// each evaluation, and the descriptor -> cell lookups. Run e.g. build/release/bench/qd_bench.
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include <benchmark/benchmark.h>

#include "ite/core/rng.hpp"
#include "ite/qd/archive.hpp"
#include "ite/qd/cvt.hpp"
#include "ite/qd/grid.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/sampled_emitter.hpp"

namespace {

using ite::Rng;
using ite::qd::Archive;
using ite::qd::Batch;
using ite::qd::Cvt;
using ite::qd::CvtConfig;
using ite::qd::Evaluation;
using ite::qd::Grid;
using ite::qd::MapElites;
using ite::qd::MapElitesConfig;
using ite::qd::SampledEmitter;
using ite::qd::SampledEmitterConfig;

constexpr std::size_t kGenomeDim = 36;
constexpr std::size_t kDescriptorDim = 6;
constexpr std::uint64_t kWarmUpEvaluations = 100'000;

// a trivial stand-in for the hexapod: descriptor = the first 6 genes (on the 21-value grid, so
// the archive sees the paper's cell statistics), fitness = a cheap function of the others
std::vector<Evaluation> trivial_evaluate(const Batch& batch) {
  std::vector<Evaluation> out(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const std::vector<double>& g = batch.genomes[i];
    double fitness = 0.0;
    for (std::size_t k = kDescriptorDim; k < g.size(); ++k) {
      fitness += g[k] * static_cast<double>(k % 3);
    }
    out[i].fitness = fitness / 10.0;
    out[i].descriptor.assign(g.begin(), g.begin() + kDescriptorDim);
    out[i].valid = true;
  }
  return out;
}

std::unique_ptr<MapElites> warm_map_elites() {
  auto me = std::make_unique<MapElites>(
      MapElitesConfig{.archive = {.qd_score_offset = -1.0}, .seed = 1}, Grid::hexapod_duty(),
      std::make_unique<SampledEmitter>(SampledEmitterConfig{}));
  me->run(trivial_evaluate, kWarmUpEvaluations);
  return me;
}

// one generation (400 offspring) per iteration: ask + trivial evaluation + tell (+ stats row)
void BM_MapElitesGeneration(benchmark::State& state) {
  const std::unique_ptr<MapElites> me = warm_map_elites();
  std::int64_t evaluations = 0;
  for (auto _ : state) {
    const Batch batch = me->ask();
    const std::vector<Evaluation> results = trivial_evaluate(batch);
    benchmark::DoNotOptimize(me->tell(batch, results));
    evaluations += static_cast<std::int64_t>(batch.size());
  }
  state.SetItemsProcessed(evaluations);
  state.counters["coverage"] = me->archive().coverage();
}

BENCHMARK(BM_MapElitesGeneration)->Unit(benchmark::kMicrosecond);

// the same without the evaluator: variation + insertion + stats only
void BM_MapElitesAskTellOnly(benchmark::State& state) {
  const std::unique_ptr<MapElites> me = warm_map_elites();
  std::int64_t evaluations = 0;
  for (auto _ : state) {
    const Batch batch = me->ask();
    state.PauseTiming();
    const std::vector<Evaluation> results = trivial_evaluate(batch);
    state.ResumeTiming();
    benchmark::DoNotOptimize(me->tell(batch, results));
    evaluations += static_cast<std::int64_t>(batch.size());
  }
  state.SetItemsProcessed(evaluations);
}

BENCHMARK(BM_MapElitesAskTellOnly)->Unit(benchmark::kMicrosecond);

void BM_SampledEmitterAsk(benchmark::State& state) {
  const std::unique_ptr<MapElites> me = warm_map_elites();
  SampledEmitter emitter(SampledEmitterConfig{});
  Rng rng(2);
  const auto batch_size = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(emitter.ask(me->archive(), rng, batch_size));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

BENCHMARK(BM_SampledEmitterAsk)->Arg(400)->Unit(benchmark::kMicrosecond);

void BM_IsoLineEmitterAsk(benchmark::State& state) {
  const std::unique_ptr<MapElites> me = warm_map_elites();
  ite::qd::IsoLineEmitter emitter(ite::qd::IsoLineEmitterConfig{});
  Rng rng(3);
  const auto batch_size = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(emitter.ask(me->archive(), rng, batch_size));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

BENCHMARK(BM_IsoLineEmitterAsk)->Arg(400)->Unit(benchmark::kMicrosecond);

// Archive::add of pre-made candidates into a warm hexapod archive (mostly kNotAdded, as late in
// a run)
void BM_ArchiveAdd(benchmark::State& state) {
  const std::unique_ptr<MapElites> me = warm_map_elites();
  Archive archive = me->archive();
  SampledEmitter emitter(SampledEmitterConfig{});
  Rng rng(4);
  Batch batch{.genomes = emitter.ask(archive, rng, 4096), .first_evaluation_index = 0};
  const std::vector<Evaluation> results = trivial_evaluate(batch);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        archive.add(batch.genomes[i], results[i].fitness, results[i].descriptor, i));
    i = (i + 1) % batch.size();
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_ArchiveAdd);

void BM_ArchiveStats(benchmark::State& state) {
  const std::unique_ptr<MapElites> me = warm_map_elites();
  for (auto _ : state) {
    benchmark::DoNotOptimize(me->archive().stats());
  }
  state.counters["elites"] = static_cast<double>(me->archive().num_elites());
}

BENCHMARK(BM_ArchiveStats)->Unit(benchmark::kMicrosecond);

std::vector<double> random_descriptors(std::size_t count, std::size_t dims) {
  Rng rng(5);
  std::vector<double> d(count * dims);
  for (double& x : d) {
    x = rng.uniform01();
  }
  return d;
}

void BM_GridIndexOf(benchmark::State& state) {
  const Grid grid = Grid::hexapod_duty();
  constexpr std::size_t kCount = 4096;
  const std::vector<double> d = random_descriptors(kCount, kDescriptorDim);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        grid.index_of(std::span<const double>(d.data() + i * kDescriptorDim, kDescriptorDim)));
    i = (i + 1) % kCount;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_GridIndexOf);

// CVT over a 6-D descriptor with 10 samples per centroid
const Cvt& cached_cvt(int num_centroids) {
  static std::map<int, Cvt> cache;
  auto it = cache.find(num_centroids);
  if (it == cache.end()) {
    it = cache
             .emplace(num_centroids,
                      Cvt::build(CvtConfig{.num_centroids = num_centroids,
                                           .lower = std::vector<double>(kDescriptorDim, 0.0),
                                           .upper = std::vector<double>(kDescriptorDim, 1.0),
                                           .num_samples = 10 * num_centroids,
                                           .num_iterations = 20,
                                           .seed = 6}))
             .first;
  }
  return it->second;
}

void BM_CvtIndexOf(benchmark::State& state) {
  const Cvt& cvt = cached_cvt(static_cast<int>(state.range(0)));
  constexpr std::size_t kCount = 4096;
  const std::vector<double> d = random_descriptors(kCount, kDescriptorDim);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        cvt.index_of(std::span<const double>(d.data() + i * kDescriptorDim, kDescriptorDim)));
    i = (i + 1) % kCount;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_CvtIndexOf)->Arg(1000)->Arg(10000);

// Lloyd on 10 samples per centroid, 20 iterations, one thread
void BM_CvtBuild(benchmark::State& state) {
  const auto num_centroids = static_cast<int>(state.range(0));
  const auto dims = static_cast<std::size_t>(state.range(1));
  for (auto _ : state) {
    benchmark::DoNotOptimize(Cvt::build(CvtConfig{.num_centroids = num_centroids,
                                                  .lower = std::vector<double>(dims, 0.0),
                                                  .upper = std::vector<double>(dims, 1.0),
                                                  .num_samples = 10 * num_centroids,
                                                  .num_iterations = 20,
                                                  .seed = 7}));
  }
}

BENCHMARK(BM_CvtBuild)->Args({10000, 2})->Args({10000, 6})->Iterations(1)->Unit(benchmark::kSecond);

// ---- the task of hucebot/fast_map-elites (issue 16's speed anchor) -----------------------------
// a 10-joint planar arm of unit total length, joints in [-pi/2, pi/2] from genes in [0, 1];
// descriptor = the end effector in [0, 1]^2, fitness = -variance of the joint angles; a 64 x 64
// grid, batches of 128, Iso+LineDD variation, plain elitist insertion. One iteration = 1 M
// evaluations from an empty archive (random initialisation, then offspring), in one thread.

constexpr std::size_t kArmJoints = 10;

std::vector<Evaluation> arm_evaluate(const Batch& batch) {
  std::vector<Evaluation> out(batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const std::vector<double>& g = batch.genomes[i];
    double angle = 0.0;
    double x = 0.0;
    double y = 0.0;
    double mean = 0.0;
    for (std::size_t k = 0; k < kArmJoints; ++k) {
      const double q = (g[k] - 0.5) * 3.141592653589793;
      mean += q;
      angle += q;
      x += std::cos(angle) / static_cast<double>(kArmJoints);
      y += std::sin(angle) / static_cast<double>(kArmJoints);
    }
    mean /= static_cast<double>(kArmJoints);
    double variance = 0.0;
    for (std::size_t k = 0; k < kArmJoints; ++k) {
      const double q = (g[k] - 0.5) * 3.141592653589793 - mean;
      variance += q * q;
    }
    out[i].fitness = -variance / static_cast<double>(kArmJoints);
    out[i].descriptor = {0.5 * (x + 1.0), 0.5 * (y + 1.0)};
    out[i].valid = true;
  }
  return out;
}

void BM_ArmTaskOneMillionEvaluations(benchmark::State& state) {
  double coverage = 0.0;
  for (auto _ : state) {
    MapElites me(MapElitesConfig{.num_random_init = 1000,
                                 .batch_size = 128,
                                 .archive = {.insertion_rule = ite::qd::InsertionRule::kElitist,
                                             .qd_score_offset = -3.0},
                                 .seed = 1},
                 Grid(ite::qd::GridConfig{.cells_per_dim = {64, 64},
                                          .lower = {0.0, 0.0},
                                          .upper = {1.0, 1.0},
                                          .binning = ite::qd::BinningMode::kUniform}),
                 std::make_unique<ite::qd::IsoLineEmitter>(
                     ite::qd::IsoLineEmitterConfig{.genome_dim = kArmJoints}));
    me.run(arm_evaluate, 1'000'000);
    coverage = me.archive().coverage();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 1'000'000);
  state.counters["coverage"] = coverage;
}

BENCHMARK(BM_ArmTaskOneMillionEvaluations)->Iterations(3)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
