#include "ite/robots/arm/adaptation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <fmt/format.h>

#include "ite/core/check.hpp"
#include "ite/core/rng.hpp"

namespace ite::robots::arm {

adapt::MboaConfig mboa_config(int max_trials) {
  adapt::MboaConfig c;
  c.ucb_kappa = 0.3;
  c.noise_variance = 0.03;
  c.max_trials = max_trials;
  c.kernel = gp::Matern52{.length_scale = 0.1, .signal_variance = 1.0};
  c.stop_value = -kSuccessDistanceM;
  return c;
}

adapt::BoParamsConfig bo_config(int max_trials) {
  adapt::BoParamsConfig c;
  c.genome_dim = kNumJoints;
  c.max_trials = max_trials;
  c.ucb_kappa = 0.3;
  c.noise_variance = 0.03;
  c.kernel = gp::Matern52{.length_scale = 0.2, .signal_variance = 1.0};
  c.prior_mean = -0.3;
  c.stop_value = -kSuccessDistanceM;
  return c;
}

adapt::Repertoire target_repertoire(std::span<const qd::Elite> elites, const Point& target) {
  ITE_CHECK(!elites.empty(), "arm::target_repertoire: the map has no entries");
  const auto n = static_cast<Eigen::Index>(elites.size());
  Eigen::MatrixXd descriptors(n, 2);
  Eigen::VectorXd priors(n);
  adapt::Repertoire::GenomeMatrix genomes(n, kNumJoints);
  std::vector<std::int64_t> cells(elites.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const qd::Elite& e = elites[static_cast<std::size_t>(i)];
    ITE_CHECK(e.descriptor.size() == 2 && e.genome.size() == kNumJoints,
              fmt::format("arm::target_repertoire: entry {} has a {}-value descriptor and a "
                          "{}-value genome, expected 2 (end effector x, y) and 8 (joints): not "
                          "an arm map?",
                          i, e.descriptor.size(), e.genome.size()));
    descriptors(i, 0) = e.descriptor[0];
    descriptors(i, 1) = e.descriptor[1];
    priors(i) = -distance(Point{e.descriptor[0], e.descriptor[1]}, target);
    for (int j = 0; j < kNumJoints; ++j) {
      genomes(i, j) = e.genome[static_cast<std::size_t>(j)];
    }
    cells[static_cast<std::size_t>(i)] = e.cell_index;
  }
  return {std::move(descriptors), std::move(priors), std::move(genomes), std::move(cells)};
}

double reach_performance(std::span<const double> genome,
                         const Damage& damage,
                         const Point& target) {
  return -distance(end_effector(damage.apply(angles_of_genome(genome))), target);
}

std::string method_name(Method method) {
  return method == Method::kIte ? "ite" : "bo";
}

run::TrialFn reach_trial(const Damage& damage, const Point& target) {
  return [damage, target](const adapt::Proposal& p) {
    const Point tip = end_effector(damage.apply(angles_of_genome(p.genome)));
    return qd::Evaluation{.fitness = -distance(tip, target),
                          .descriptor = {tip.x_m, tip.y_m},
                          .valid = true,
                          .reason = {}};
  };
}

std::unique_ptr<adapt::Adapter> make_adapter(Method method, const adapt::Repertoire* repertoire,
                                             std::uint64_t seed, int max_trials) {
  if (method == Method::kIte) {
    ITE_CHECK(repertoire != nullptr, "arm::run_adaptation: IT&E needs a repertoire (the map)");
    run::AdaptationSettings settings;
    settings.mboa = mboa_config(max_trials);
    return run::make_adapter(run::Method::kIte, *repertoire, max_trials, seed, settings);
  }
  // BO searches the joint space, without the map (the stream as run::make_adapter's)
  return std::make_unique<adapt::BoParams>(bo_config(max_trials), Rng::derive(seed, 1));
}

run::AdaptationOptions fixed_budget() {
  run::AdaptationOptions options;
  options.use_stop_rule = false;
  return options;
}

RunResult run_adaptation(Method method, const adapt::Repertoire* repertoire, const Damage& damage,
                         const Point& target, std::uint64_t seed, int max_trials,
                         const run::AdaptationOptions& options) {
  const std::unique_ptr<adapt::Adapter> adapter =
      make_adapter(method, repertoire, seed, max_trials);
  RunResult result;
  result.run = run::run_adaptation(*adapter, reach_trial(damage, target), options);
  for (const run::TrialRecord& r : result.run.trials) {
    result.best_distance_m.push_back(-r.trial.best_observed);
    if (result.trials_to_success == 0 && -r.trial.best_observed <= kSuccessDistanceM) {
      result.trials_to_success = static_cast<int>(result.best_distance_m.size());
    }
  }
  return result;
}

Point experiment_target(const Damage& damage, std::uint64_t seed) {
  constexpr double kMinRadiusM = 0.3;
  constexpr double kMaxRadiusM = 0.55;
  Rng rng(seed);
  while (true) {
    JointAngles command{};
    for (double& a : command) {
      a = rng.uniform(-kJointLimitRad, kJointLimitRad);
    }
    const Point p = end_effector(damage.apply(command));
    const double r = std::hypot(p.x_m, p.y_m);
    if (r >= kMinRadiusM && r <= kMaxRadiusM) {
      return p;
    }
  }
}

}  // namespace ite::robots::arm
