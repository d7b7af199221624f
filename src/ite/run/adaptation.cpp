#include "ite/run/adaptation.hpp"

#include <algorithm>
#include <memory>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "ite/adapt/bo_no_prior.hpp"
#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/policy_gradient.hpp"
#include "ite/adapt/random_search.hpp"
#include "ite/core/check.hpp"
#include "ite/core/error.hpp"

namespace ite::run {

std::string method_name(Method method) {
  switch (method) {
    case Method::kIte:
      return "ite";
    case Method::kRandom:
      return "random";
    case Method::kBoNoPrior:
      return "bo-noprior";
    case Method::kBoParams:
      return "bo-params";
    case Method::kPolicyGradient:
      return "policy-gradient";
  }
  return "?";
}

Method parse_method(const std::string& text, const std::string& where) {
  for (const Method m : {Method::kIte, Method::kRandom, Method::kBoNoPrior, Method::kBoParams,
                         Method::kPolicyGradient}) {
    if (text == method_name(m)) {
      return m;
    }
  }
  throw ConfigError(fmt::format("{} '{}': expected ite, random, bo-noprior, bo-params or "
                                "policy-gradient",
                                where, text));
}

namespace {

// the policy gradient's start when the robot gives none: the entry with the highest prior
std::vector<double> best_entry_genome(const adapt::Repertoire& repertoire) {
  ITE_CHECK(repertoire.num_entries() > 0, "run::make_adapter: the repertoire has no entries");
  std::int64_t best = 0;
  for (std::int64_t i = 1; i < repertoire.num_entries(); ++i) {
    if (repertoire.prior(i) > repertoire.prior(best)) {
      best = i;
    }
  }
  const std::span<const double> genome = repertoire.genome(best);
  return {genome.begin(), genome.end()};
}

}  // namespace

std::unique_ptr<adapt::Adapter> make_adapter(Method method, const adapt::Repertoire& repertoire,
                                             int max_trials, std::uint64_t seed,
                                             const AdaptationSettings& settings) {
  const Rng rng = Rng::derive(seed, 1);
  switch (method) {
    case Method::kIte: {
      adapt::MboaConfig c = settings.mboa;
      c.max_trials = max_trials;
      return std::make_unique<adapt::Mboa>(repertoire, c);
    }
    case Method::kRandom: {
      adapt::RandomSearchConfig c;
      c.max_trials = max_trials;
      return std::make_unique<adapt::RandomSearch>(repertoire, c, rng);
    }
    case Method::kBoNoPrior: {
      adapt::MboaConfig c = settings.mboa;
      c.max_trials = max_trials;
      return std::make_unique<adapt::BoNoPrior>(repertoire, c, rng);
    }
    case Method::kBoParams: {
      adapt::BoParamsConfig c = settings.bo_params;
      c.max_trials = max_trials;
      return std::make_unique<adapt::BoParams>(c, rng);
    }
    case Method::kPolicyGradient: {
      adapt::PolicyGradientConfig c = settings.policy_gradient;
      c.max_trials = max_trials;
      return std::make_unique<adapt::PolicyGradient>(
          c, settings.start.empty() ? best_entry_genome(repertoire) : settings.start, rng);
    }
  }
  throw ConfigError(fmt::format("run::make_adapter: unknown method {}", static_cast<int>(method)));
}

AdaptationRun run_adaptation(adapt::Adapter& adapter, const TrialFn& trial,
                             const AdaptationOptions& options) {
  ITE_CHECK(static_cast<bool>(trial), "run::run_adaptation: no trial function");
  ITE_CHECK(options.max_trials >= 0, fmt::format("run::run_adaptation: max_trials = {}, expected "
                                                 ">= 0 (0: the adapter's budget)",
                                                 options.max_trials));
  const int limit = options.max_trials > 0 ? std::min(options.max_trials, adapter.budget())
                                           : adapter.budget();
  AdaptationRun run;
  while (adapter.num_trials() < limit && !(options.use_stop_rule && adapter.should_stop())) {
    if (options.stop != nullptr && options.stop->load()) {
      run.interrupted = true;
      break;
    }
    const adapt::Proposal proposal = adapter.propose();
    qd::Evaluation evaluation = trial(proposal);
    const double measured = evaluation.valid ? evaluation.fitness : 0.0;
    const double observed = options.noise ? options.noise(measured) : measured;
    adapter.observe(observed);
    TrialRecord record{.trial = adapter.result().trace.back(),
                       .measured = measured,
                       .valid = evaluation.valid,
                       .behaviour = std::move(evaluation.descriptor)};
    if (options.on_trial) {
      options.on_trial(record, adapter);
    }
    run.trials.push_back(std::move(record));
  }
  run.stop_reason = adapter.result().stop_reason;
  return run;
}

TrialFn robot_trial(const Robot& robot) {
  std::shared_ptr<qd::Evaluator> evaluator = robot.make_evaluator();
  return [evaluator](const adapt::Proposal& proposal) {
    return evaluator->evaluate(proposal.genome);
  };
}

namespace {

std::vector<std::string> trace_columns(std::size_t descriptor_dim) {
  std::vector<std::string> columns{"trial",           "entry",      "cell",     "prior",
                                   "predicted_mean",  "predicted_stddev", "ucb", "measured",
                                   "observed",        "best",       "max_mean", "stop_threshold",
                                   "stop_met"};
  for (std::size_t i = 0; i < descriptor_dim; ++i) {
    columns.push_back(fmt::format("d{}", i));
  }
  return columns;
}

}  // namespace

AdaptationTrace::AdaptationTrace(std::size_t descriptor_dim)
    : descriptor_dim_(descriptor_dim),
      table_(trace_columns(descriptor_dim), "the adaptation trace") {}

void AdaptationTrace::add(int trial, const TrialRecord& record) {
  const adapt::Proposal& p = record.trial.proposal;
  const adapt::Trial& t = record.trial;
  io::CsvRow row;
  row.add(trial).add(p.entry_index).add(p.cell_index).add(p.prior).add(p.mean).add(p.stddev);
  row.add(p.ucb).add(record.measured).add(t.observed).add(t.best_observed).add(t.max_mean);
  row.add(t.stop_threshold).add(t.stop_met);
  for (std::size_t i = 0; i < descriptor_dim_; ++i) {
    if (i < record.behaviour.size()) {
      row.add(record.behaviour[i]);
    } else {
      row.add("nan");
    }
  }
  table_.write(row);
}

}  // namespace ite::run
