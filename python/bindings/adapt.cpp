// ite._ite: the adapters (M-BOA and the paper's baselines) with propose/observe.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings/common.hpp"
#include "ite/adapt/adapter.hpp"
#include "ite/adapt/bo_no_prior.hpp"
#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/policy_gradient.hpp"
#include "ite/adapt/random_search.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"
#include "ite/run/adaptation.hpp"
#ifdef ITE_PY_WITH_HEXAPOD
#include "ite/robots/hexapod/noise.hpp"
#endif

namespace ite::python {

namespace {

/// The adapter and, for the map-based ones, the repertoire it borrows (owned here, so that its
/// address stays put).
class Adapter {
 public:
  Adapter() = default;
  Adapter(const Adapter&) = delete;
  Adapter& operator=(const Adapter&) = delete;
  virtual ~Adapter() = default;

  [[nodiscard]] adapt::Adapter& get() const { return *adapter_; }

  std::unique_ptr<const adapt::Repertoire> repertoire_;
  std::unique_ptr<adapt::Adapter> adapter_;
};

class Mboa final : public Adapter {
 public:
  [[nodiscard]] adapt::Mboa& mboa() const { return static_cast<adapt::Mboa&>(get()); }
};
class RandomSearch final : public Adapter {};
class BoNoPrior final : public Adapter {};
class BoParams final : public Adapter {};
class PolicyGradient final : public Adapter {};

// the seed as ite adapt uses it for the random baselines (Rng::derive(seed, 1))
Rng adapter_rng(std::uint64_t seed) { return Rng::derive(seed, 1); }

std::unique_ptr<const adapt::Repertoire> repertoire_of(const Map& map) {
  if (map.file().elites.empty()) {
    throw py::value_error("the map has no elites");
  }
  return std::make_unique<const adapt::Repertoire>(
      adapt::Repertoire::from_elites(map.file().elites));
}

gp::Kernel kernel_of(const std::string& kind, double length_scale, double signal_variance) {
  if (kind == "matern52") {
    return gp::Matern52{.length_scale = length_scale, .signal_variance = signal_variance};
  }
  if (kind == "squared_exponential") {
    return gp::SquaredExponential{.length_scale = length_scale, .signal_variance = signal_variance};
  }
  throw ConfigError("kernel = '" + kind + "', expected 'matern52' or 'squared_exponential'");
}

adapt::MboaConfig mboa_config(double ucb_kappa, double stop_ratio, int max_trials,
                              double noise_variance, const std::string& kernel,
                              double length_scale, double signal_variance,
                              std::optional<double> stop_value) {
  adapt::MboaConfig c;
  c.ucb_kappa = ucb_kappa;
  c.stop_ratio = stop_ratio;
  c.max_trials = max_trials;
  c.noise_variance = noise_variance;
  c.kernel = kernel_of(kernel, length_scale, signal_variance);
  c.stop_value = stop_value;
  c.validate();
  return c;
}

const char* stop_reason_name(adapt::StopReason r) {
  switch (r) {
    case adapt::StopReason::kCriterionMet:
      return "criterion_met";
    case adapt::StopReason::kBudgetExhausted:
      return "budget_exhausted";
    case adapt::StopReason::kRunning:
      break;
  }
  return "running";
}

py::dict trace_columns(const adapt::AdaptationResult& r) {
  const auto n = static_cast<py::ssize_t>(r.trace.size());
  py::array_t<std::int64_t> trial(n), entry(n), cell(n);
  py::array_t<double> prior(n), mean(n), stddev(n), ucb(n), observed(n), best(n), max_mean(n),
      threshold(n);
  py::array_t<bool> stop_met(n);
  std::vector<std::vector<double>> genomes;
  std::vector<std::vector<double>> descriptors;
  std::size_t g = 0;
  std::size_t d = 0;
  for (py::ssize_t i = 0; i < n; ++i) {
    const adapt::Trial& t = r.trace[static_cast<std::size_t>(i)];
    trial.mutable_data()[i] = i + 1;
    entry.mutable_data()[i] = t.proposal.entry_index;
    cell.mutable_data()[i] = t.proposal.cell_index;
    prior.mutable_data()[i] = t.proposal.prior;
    mean.mutable_data()[i] = t.proposal.mean;
    stddev.mutable_data()[i] = t.proposal.stddev;
    ucb.mutable_data()[i] = t.proposal.ucb;
    observed.mutable_data()[i] = t.observed;
    best.mutable_data()[i] = t.best_observed;
    max_mean.mutable_data()[i] = t.max_mean;
    threshold.mutable_data()[i] = t.stop_threshold;
    stop_met.mutable_data()[i] = t.stop_met;
    genomes.push_back(t.proposal.genome);
    descriptors.push_back(t.proposal.descriptor);
    g = t.proposal.genome.size();
    d = std::max(d, t.proposal.descriptor.size());
  }
  for (auto& row : descriptors) {  // controller-space baselines have none: NaN
    row.resize(d, std::numeric_limits<double>::quiet_NaN());
  }
  py::dict out;
  out["trial"] = trial;
  out["entry_index"] = entry;
  out["cell_index"] = cell;
  out["prior"] = prior;
  out["mean"] = mean;
  out["stddev"] = stddev;
  out["ucb"] = ucb;
  out["observed"] = observed;
  out["best_observed"] = best;
  out["max_mean"] = max_mean;
  out["stop_threshold"] = threshold;
  out["stop_met"] = stop_met;
  out["genome"] = matrix_from_rows(genomes, g);
  out["descriptor"] = matrix_from_rows(descriptors, d);
  return out;
}

}  // namespace

void bind_adapt(py::module_& m) {
  py::class_<adapt::Proposal>(m, "Proposal",
                              "What an adapter asks the robot to test next (read-only).")
      .def_readonly("entry_index", &adapt::Proposal::entry_index,
                    "Row of the map's elites (cell order), or -1 for controller-space baselines.")
      .def_readonly("cell_index", &adapt::Proposal::cell_index)
      .def_property_readonly("genome", [](const adapt::Proposal& p) { return read_only(vector_array(p.genome)); },
                             "The controller's parameters (a read-only array).")
      .def_property_readonly("params", [](const adapt::Proposal& p) { return read_only(vector_array(p.genome)); },
                             "Same as genome.")
      .def_property_readonly("descriptor", [](const adapt::Proposal& p) { return read_only(vector_array(p.descriptor)); })
      .def_readonly("prior", &adapt::Proposal::prior)
      .def_readonly("mean", &adapt::Proposal::mean)
      .def_readonly("stddev", &adapt::Proposal::stddev)
      .def_readonly("ucb", &adapt::Proposal::ucb)
      .def("__repr__", [](const adapt::Proposal& p) {
        return "ite.Proposal(entry_index=" + std::to_string(p.entry_index) + ", cell_index=" +
               std::to_string(p.cell_index) + ", prior=" + py::repr(py::float_(p.prior)).cast<std::string>() +
               ", mean=" + py::repr(py::float_(p.mean)).cast<std::string>() + ", stddev=" +
               py::repr(py::float_(p.stddev)).cast<std::string>() + ")";
      });

  py::class_<Adapter>(m, "Adapter", R"(The ask/tell shape of every adaptation algorithm.

p = adapter.propose(); value = robot(p.genome); adapter.observe(value); until
adapter.should_stop(). Exactly one observation per proposal. See ite.run_adaptation.)")
      .def("propose",
           [](Adapter& a) {
             const py::gil_scoped_release release;
             return a.get().propose();
           })
      .def("observe",
           [](Adapter& a, double value) {
             const py::gil_scoped_release release;
             a.get().observe(value);
           },
           py::arg("performance"))
      .def("should_stop", [](const Adapter& a) { return a.get().should_stop(); })
      .def_property_readonly("num_trials", [](const Adapter& a) { return a.get().num_trials(); })
      .def_property_readonly("stop_reason", [](const Adapter& a) { return stop_reason_name(a.get().result().stop_reason); },
                             "'running', 'criterion_met' or 'budget_exhausted'.")
      .def_property_readonly("best_trial_index", [](const Adapter& a) { return a.get().result().best_trial_index; },
                             "0-based index of the best observed trial (-1 before the first).")
      .def("_trace_columns", [](const Adapter& a) { return trace_columns(a.get().result()); });

  py::class_<Mboa, Adapter>(m, "Mboa", R"(M-BOA (Cully et al. 2015) over the elites of a map.

Mboa(map, ucb_kappa=0.05, stop_ratio=0.9, max_trials=20, noise_variance=0.001,
kernel="matern52", length_scale=0.4, signal_variance=1.0, stop_value=None): the paper's
defaults. A GP with the map's fitness as prior mean; each proposal is the UCB argmax over all
elites; stops once the best observation reaches stop_ratio x the best predicted mean.)")
      .def(py::init([](const Map& map, double ucb_kappa, double stop_ratio, int max_trials,
                       double noise_variance, const std::string& kernel, double length_scale,
                       double signal_variance, std::optional<double> stop_value) {
             auto a = std::make_unique<Mboa>();
             const adapt::MboaConfig c = mboa_config(ucb_kappa, stop_ratio, max_trials,
                                                     noise_variance, kernel, length_scale,
                                                     signal_variance, stop_value);
             a->repertoire_ = repertoire_of(map);
             a->adapter_ = std::make_unique<adapt::Mboa>(*a->repertoire_, c);
             return a;
           }),
           py::arg("map"), py::arg("ucb_kappa") = 0.05, py::arg("stop_ratio") = 0.9,
           py::arg("max_trials") = 20, py::arg("noise_variance") = 0.001,
           py::arg("kernel") = "matern52", py::arg("length_scale") = 0.4,
           py::arg("signal_variance") = 1.0, py::arg("stop_value") = py::none())
      .def_static("restore",
                  [](const Map& map, const std::string& state_json) {
                    auto a = std::make_unique<Mboa>();
                    a->repertoire_ = repertoire_of(map);
                    const adapt::MboaState s = adapt::MboaState::from_json(state_json);
                    a->adapter_ = std::make_unique<adapt::Mboa>(
                        adapt::Mboa::restore(*a->repertoire_, s));
                    return a;
                  },
                  py::arg("map"), py::arg("state"),
                  "Resumes a session from state() (its JSON text) on the same map.")
      .def("state", [](const Mboa& a) { return a.mboa().state().to_json(); },
           "The session's state as JSON (config, map fingerprint, observations).")
      .def("propose_entry",
           [](Mboa& a, std::int64_t entry_index) {
             const py::gil_scoped_release release;
             return a.mboa().propose_entry(entry_index);
           },
           py::arg("entry_index"), "Proposes a chosen elite (row) instead of the UCB argmax.")
      .def_property_readonly("mean", [](const Mboa& a) {
        const Eigen::VectorXd& mu = a.mboa().mean();
        return read_only(vector_array(std::vector<double>(mu.data(), mu.data() + mu.size())));
      }, "The posterior mean of every elite (a copy, read-only).")
      .def_property_readonly("variance", [](const Mboa& a) {
        const Eigen::VectorXd v = a.mboa().variance();
        return read_only(vector_array(std::vector<double>(v.data(), v.data() + v.size())));
      }, "The posterior variance of every elite (a copy, read-only).")
      .def_property_readonly("num_entries", [](const Mboa& a) { return a.mboa().repertoire().num_entries(); });

  py::class_<RandomSearch, Adapter>(m, "RandomSearch",
                                    "The 'map + random search' baseline: untested elites drawn "
                                    "uniformly, fixed budget. seed as ite adapt --seed.")
      .def(py::init([](const Map& map, int max_trials, std::uint64_t seed) {
             auto a = std::make_unique<RandomSearch>();
             a->repertoire_ = repertoire_of(map);
             a->adapter_ = std::make_unique<adapt::RandomSearch>(
                 *a->repertoire_, adapt::RandomSearchConfig{max_trials}, adapter_rng(seed));
             return a;
           }),
           py::arg("map"), py::arg("max_trials") = 20, py::arg("seed") = 0);

  py::class_<BoNoPrior, Adapter>(m, "BoNoPrior",
                                 "M-BOA's GP over the map's elites with one constant prior (the "
                                 "map's mean fitness unless prior_mean is given); fixed budget.")
      .def(py::init([](const Map& map, double ucb_kappa, double stop_ratio, int max_trials,
                       double noise_variance, const std::string& kernel, double length_scale,
                       double signal_variance, std::uint64_t seed, std::optional<double> prior_mean) {
             auto a = std::make_unique<BoNoPrior>();
             const adapt::MboaConfig c = mboa_config(ucb_kappa, stop_ratio, max_trials,
                                                     noise_variance, kernel, length_scale,
                                                     signal_variance, std::nullopt);
             const auto rep = repertoire_of(map);
             a->adapter_ = std::make_unique<adapt::BoNoPrior>(*rep, c, adapter_rng(seed), prior_mean);
             return a;
           }),
           py::arg("map"), py::arg("ucb_kappa") = 0.05, py::arg("stop_ratio") = 0.9,
           py::arg("max_trials") = 20, py::arg("noise_variance") = 0.001,
           py::arg("kernel") = "matern52", py::arg("length_scale") = 0.4,
           py::arg("signal_variance") = 1.0, py::arg("seed") = 0,
           py::arg("prior_mean") = py::none());

  py::class_<BoParams, Adapter>(m, "BoParams",
                                "GP-UCB directly over the controller's parameters in [0, 1]^D "
                                "(no map); fixed budget. start: the first controller to test.")
      .def(py::init([](int genome_dim, int max_trials, double ucb_kappa, double noise_variance,
                       const std::string& kernel, double length_scale, double signal_variance,
                       double prior_mean, int num_random_candidates, int num_local_candidates,
                       double local_stddev, std::uint64_t seed,
                       const std::optional<DoubleArray>& start) {
             adapt::BoParamsConfig c;
             c.genome_dim = genome_dim;
             c.max_trials = max_trials;
             c.ucb_kappa = ucb_kappa;
             c.noise_variance = noise_variance;
             c.kernel = kernel_of(kernel, length_scale, signal_variance);
             c.prior_mean = prior_mean;
             c.num_random_candidates = num_random_candidates;
             c.num_local_candidates = num_local_candidates;
             c.local_stddev = local_stddev;
             std::optional<std::vector<double>> s;
             if (start) {
               s = values_of(*start, static_cast<std::size_t>(genome_dim), "BoParams: start", false);
             }
             auto a = std::make_unique<BoParams>();
             a->adapter_ = std::make_unique<adapt::BoParams>(c, adapter_rng(seed), s);
             return a;
           }),
           py::arg("genome_dim") = 36, py::arg("max_trials") = 20, py::arg("ucb_kappa") = 0.05,
           py::arg("noise_variance") = 0.001, py::arg("kernel") = "matern52",
           py::arg("length_scale") = 1.0, py::arg("signal_variance") = 1.0,
           py::arg("prior_mean") = 0.0, py::arg("num_random_candidates") = 1000,
           py::arg("num_local_candidates") = 1000, py::arg("local_stddev") = 0.1,
           py::arg("seed") = 0, py::arg("start") = py::none());

  py::class_<PolicyGradient, Adapter>(m, "PolicyGradient",
                                      "Kohl & Stone's finite-difference policy gradient from "
                                      "start_policy; fixed budget.")
      .def(py::init([](const DoubleArray& start_policy, int max_trials, double epsilon,
                       double step_size, int num_policies_per_iteration, std::uint64_t seed) {
             adapt::PolicyGradientConfig c;
             c.max_trials = max_trials;
             c.epsilon = epsilon;
             c.step_size = step_size;
             c.num_policies_per_iteration = num_policies_per_iteration;
             auto a = std::make_unique<PolicyGradient>();
             a->adapter_ = std::make_unique<adapt::PolicyGradient>(
                 c, values_of(start_policy, std::nullopt, "PolicyGradient: start_policy", false),
                 adapter_rng(seed));
             return a;
           }),
           py::arg("start_policy"), py::arg("max_trials") = 20, py::arg("epsilon") = 0.05,
           py::arg("step_size") = 0.1, py::arg("num_policies_per_iteration") = 15,
           py::arg("seed") = 0)
      .def_property_readonly("policy", [](const PolicyGradient& a) {
        return vector_array(static_cast<const adapt::PolicyGradient&>(a.get()).policy());
      });

  // the loop of ite.run_adaptation: run::run_adaptation, without the GIL between the calls
  // into Python
  m.def(
      "_run_adaptation",
      [](Adapter& a, const py::function& trial, int max_trials, const py::function& on_trial) {
        run::AdaptationOptions options;
        options.max_trials = max_trials;
        options.on_trial = [&on_trial](const run::TrialRecord& r, const adapt::Adapter&) {
          const py::gil_scoped_acquire gil;
          on_trial(adapt::Proposal(r.trial.proposal), r.trial.observed);  // a copy: Python's
        };
        const run::TrialFn fn = [&trial](const adapt::Proposal& p) {
          const py::gil_scoped_acquire gil;
          const double value = trial(read_only(vector_array(p.genome))).cast<double>();
          return qd::Evaluation{.fitness = value, .descriptor = {}, .valid = true, .reason = {}};
        };
        const py::gil_scoped_release release;
        (void)run::run_adaptation(a.get(), fn, options);
      },
      py::arg("adapter"), py::arg("trial"), py::arg("max_trials"), py::arg("on_trial"),
      "run::run_adaptation on a Python trial(genome) -> float; max_trials: in all, 0 = budget.");

  // ite.run_adaptation on a robot of the library: its adaptation trial (run::robot_trial) and
  // the observation model of ite adapt, all in C++; the GIL only for on_trial
  m.def(
      "_run_adaptation_robot",
      [](Adapter& a, const Robot& robot, int max_trials, const std::string& noise,
         std::uint64_t seed, const py::function& on_trial) {
        const std::string model = noise.empty() ? robot.get().adaptation_settings().default_noise
                                                : noise;
        run::AdaptationOptions options;
        options.max_trials = max_trials;
        Rng noise_rng = Rng::derive(seed, 2);  // ite adapt's stream of the noise
        if (model == "paper") {
#ifdef ITE_PY_WITH_HEXAPOD
          options.noise = [&noise_rng](double measured) {
            return robots::hexapod::paper_noise(measured, noise_rng);
          };
#else
          throw ConfigError("noise = 'paper': this ite was built without the hexapod (ODE)");
#endif
        } else if (model != "none") {
          throw ConfigError("noise = '" + model + "', expected 'paper' or 'none'");
        }
        std::atomic<bool> stop{false};
        options.stop = &stop;
        std::optional<py::error_already_set> pending;
        options.on_trial = [&](const run::TrialRecord& r, const adapt::Adapter&) {
          const py::gil_scoped_acquire gil;
          try {
            on_trial(adapt::Proposal(r.trial.proposal), r.trial.observed, r.measured, r.valid);
            if (PyErr_CheckSignals() != 0) {  // Ctrl-C: after this trial
              throw py::error_already_set();
            }
          } catch (py::error_already_set& e) {
            pending.emplace(std::move(e));
            stop = true;
          }
        };
        {
          const py::gil_scoped_release release;
          (void)run::run_adaptation(a.get(), run::robot_trial(robot.get()), options);
        }
        if (pending) {
          throw std::move(*pending);
        }
      },
      py::arg("adapter"), py::arg("robot"), py::arg("max_trials"), py::arg("noise"),
      py::arg("seed"), py::arg("on_trial"),
      "run::run_adaptation on an ite.Robot's trial; noise '' (the robot's default), 'paper' or "
      "'none', its stream Rng::derive(seed, 2) as in ite adapt.");
}

}  // namespace ite::python
