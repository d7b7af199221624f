#pragma once
// A fixed-seed arm map built with the shipped settings (polynomial mutation eta = 10, rate 1/8,
// 400 random initial genomes, 100 x 100 cells), shared by the arm's integration tests.
#include <cstdint>
#include <memory>
#include <vector>

#include "ite/core/parallel.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/robots/arm/evaluator.hpp"

namespace ite::robots::arm::test {

inline qd::MapElitesConfig map_config(std::uint64_t seed) {
  qd::MapElitesConfig c;
  c.num_random_init = 400;
  c.batch_size = 400;
  c.archive.qd_score_offset = -3.0;
  c.seed = seed;
  return c;
}

inline std::unique_ptr<qd::Emitter> map_emitter() {
  return std::make_unique<qd::PolynomialMutationEmitter>(
      qd::PolynomialEmitterConfig{.genome_dim = kNumJoints, .eta = 10.0, .mutation_rate = 0.125});
}

inline qd::BatchEvaluate evaluate_on(int num_threads) {
  return [num_threads](const qd::Batch& batch) {
    std::vector<qd::Evaluation> out(batch.size());
    parallel_for_each_index(
        batch.size(), num_threads, [] { return std::make_unique<ArmEvaluator>(); },
        [&](ArmEvaluator& evaluator, std::size_t i) {
          out[i] = evaluator.evaluate(batch.genomes[i]);
        });
    return out;
  };
}

inline std::unique_ptr<qd::MapElites> build_map(std::uint64_t evaluations,
                                                std::uint64_t seed,
                                                int num_threads = 1) {
  auto me =
      std::make_unique<qd::MapElites>(map_config(seed), qd::Grid(grid_config()), map_emitter());
  me->run(evaluate_on(num_threads), evaluations);
  return me;
}

/// the elites of a 1 M-evaluation map with seed 1 (built once per test program)
inline const std::vector<qd::Elite>& shared_elites() {
  static const std::vector<qd::Elite> elites = [] {
    const auto me = build_map(1000000, 1, 2);
    std::vector<qd::Elite> out;
    me->archive().for_each_elite([&](const qd::Elite& e) { out.push_back(e); });
    return out;
  }();
  return elites;
}

}  // namespace ite::robots::arm::test
