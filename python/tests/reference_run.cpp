// The C++ side of the Python module's equality tests (python/tests/test_map_elites.py,
// test_adapt.py): the library driven from C++ on the tests' toy task, written where Python can
// read it back.
//
//   ite_py_reference map-elites SETUP SEED EVALS BATCH OUT_DIR
//       MapElites::run on the toy task below; the archive and its checkpoint (generator and
//       emitter state) written as a map (io::write_map)
//   ite_py_reference adapt METHOD MAP_DIR SEED TRIALS
//       one adaptation on the map's elites with the toy observation below; one line per trial:
//       entry_index cell_index observed mean stddev ucb genome... (%.17g)
//
// The toy task and the setups must stay equal to python/tests/toy.py.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ite/adapt/bo_no_prior.hpp"
#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/policy_gradient.hpp"
#include "ite/adapt/random_search.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/io/map_io.hpp"
#include "ite/qd/cma_mae_emitter.hpp"
#include "ite/qd/cma_me_emitter.hpp"
#include "ite/qd/cvt.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/multi_emitter.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/qd/sampled_emitter.hpp"

namespace {

using namespace ite;  // NOLINT: a test program

constexpr std::size_t kGenomeDim = 6;

// fitness = -sum_i (x_i - 0.5)^2 (in gene order), descriptor = (x_0, x_1); invalid when x_2 > 0.9
qd::Evaluation toy(std::span<const double> x) {
  double f = 0.0;
  for (double v : x) {
    f -= (v - 0.5) * (v - 0.5);
  }
  qd::Evaluation e;
  if (x[2] > 0.9) {
    e.reason = "x2 > 0.9";
    return e;
  }
  e.fitness = f;
  e.descriptor = {x[0], x[1]};
  e.valid = true;
  return e;
}

// observation = -sum_i (g_i - 0.3)^2 (in gene order)
double toy_observation(std::span<const double> g) {
  double v = 0.0;
  for (double x : g) {
    v -= (x - 0.3) * (x - 0.3);
  }
  return v;
}

qd::CellSpace grid() {
  return qd::Grid(qd::GridConfig{{10, 10}, {0.0, 0.0}, {1.0, 1.0}, qd::BinningMode::kUniform});
}

qd::CellSpace cvt() {
  return qd::Cvt::build(qd::CvtConfig{50, {0.0, 0.0}, {1.0, 1.0}, 5000, 20, 3});
}

qd::SelectorConfig curiosity() {
  qd::SelectorConfig s;
  s.kind = qd::ParentSelector::kCuriosity;
  return s;
}

struct Setup {
  qd::CellSpace cells;
  qd::InsertionRule rule{qd::InsertionRule::kPaper};
  std::unique_ptr<qd::Emitter> emitter;
};

Setup setup(const std::string& name) {
  const qd::SampledEmitterConfig sampled{kGenomeDim};
  const qd::PolynomialEmitterConfig polynomial{kGenomeDim};
  const qd::IsoLineEmitterConfig iso{kGenomeDim};
  qd::CmaMeEmitterConfig cma{kGenomeDim};
  cma.sigma0 = 0.2;
  if (name == "sampled") {
    return {grid(), qd::InsertionRule::kPaper, std::make_unique<qd::SampledEmitter>(sampled)};
  }
  if (name == "polynomial") {
    return {grid(), qd::InsertionRule::kElitist,
            std::make_unique<qd::PolynomialMutationEmitter>(polynomial)};
  }
  if (name == "iso_line") {
    return {cvt(), qd::InsertionRule::kElitist, std::make_unique<qd::IsoLineEmitter>(iso)};
  }
  if (name == "curiosity") {
    qd::IsoLineEmitterConfig c = iso;
    c.selector = curiosity();
    return {grid(), qd::InsertionRule::kElitist, std::make_unique<qd::IsoLineEmitter>(c)};
  }
  if (name == "cma_me") {
    std::vector<std::unique_ptr<qd::Emitter>> two;
    two.push_back(std::make_unique<qd::CmaMeEmitter>(cma));
    two.push_back(std::make_unique<qd::CmaMeEmitter>(cma));
    return {grid(), qd::InsertionRule::kElitist,
            std::make_unique<qd::MultiEmitter>(qd::MultiEmitterConfig{}, std::move(two))};
  }
  if (name == "cma_mae") {  // two CMA-MAE emitters sharing their thresholds
    qd::CmaMeEmitterConfig mae = cma;
    mae.ranker = qd::CmaMeRanker::kThreshold;
    mae.learning_rate = 0.1;
    mae.threshold_min = -1.0;
    return {grid(), qd::InsertionRule::kElitist, std::make_unique<qd::CmaMaeEmitter>(mae, 2)};
  }
  if (name == "cma_opt") {  // the optimizing emitter from the best elite, beside iso_line
    qd::CmaMeEmitterConfig opt = cma;
    opt.ranker = qd::CmaMeRanker::kObjective;
    opt.start = qd::CmaMeStart::kBestElite;
    std::vector<std::unique_ptr<qd::Emitter>> kids;
    kids.push_back(std::make_unique<qd::IsoLineEmitter>(iso));
    kids.push_back(std::make_unique<qd::CmaMeEmitter>(opt));
    return {grid(), qd::InsertionRule::kElitist,
            std::make_unique<qd::MultiEmitter>(qd::MultiEmitterConfig{}, std::move(kids))};
  }
  if (name == "multi_fixed") {
    std::vector<std::unique_ptr<qd::Emitter>> kids;
    kids.push_back(std::make_unique<qd::SampledEmitter>(sampled));
    kids.push_back(std::make_unique<qd::IsoLineEmitter>(iso));
    qd::MultiEmitterConfig c;
    c.shares = {1.0, 3.0};
    return {cvt(), qd::InsertionRule::kElitist,
            std::make_unique<qd::MultiEmitter>(c, std::move(kids))};
  }
  if (name == "multi_bandit") {
    qd::PolynomialEmitterConfig p = polynomial;
    p.selector = curiosity();
    std::vector<std::unique_ptr<qd::Emitter>> kids;
    kids.push_back(std::make_unique<qd::IsoLineEmitter>(iso));
    kids.push_back(std::make_unique<qd::CmaMeEmitter>(cma));
    kids.push_back(std::make_unique<qd::PolynomialMutationEmitter>(p));
    qd::MultiEmitterConfig c;
    c.allocation = qd::Allocation::kBandit;
    c.num_active = 2;
    return {grid(), qd::InsertionRule::kPaper,
            std::make_unique<qd::MultiEmitter>(c, std::move(kids))};
  }
  throw std::invalid_argument("unknown setup '" + name + "'");
}

int run_map_elites(const std::string& name, std::uint64_t seed, std::uint64_t evals,
                   std::size_t batch, const std::string& out) {
  Setup s = setup(name);
  qd::MapElitesConfig config;
  config.seed = seed;
  config.batch_size = batch;
  config.num_random_init = 2 * batch;
  config.archive.insertion_rule = s.rule;
  qd::MapElites me(config, s.cells, std::move(s.emitter));
  me.run(
      [](const qd::Batch& b) {
        std::vector<qd::Evaluation> r;
        for (const auto& g : b.genomes) {
          r.push_back(toy(g));
        }
        return r;
      },
      evals);
  io::MapInfo info;
  info.robot = "toy";
  info.num_evaluations = me.num_evaluations();
  info.num_generations = me.num_generations();
  io::MapFile f = io::map_from_archive(me.archive(), info);
  f.rng_state = me.rng().state();
  f.emitter_state = me.emitter().state();
  io::write_map(out, f);
  return 0;
}

int run_adapt(const std::string& method, const std::string& map_dir, std::uint64_t seed,
              int trials) {
  const io::MapFile map = io::read_map(map_dir);
  const adapt::Repertoire rep = adapt::Repertoire::from_elites(map.elites);
  const Rng rng = Rng::derive(seed, 1);
  std::unique_ptr<adapt::Adapter> a;
  adapt::MboaConfig mc;
  mc.max_trials = trials;
  if (method == "ite") {
    a = std::make_unique<adapt::Mboa>(rep, mc);
  } else if (method == "random") {
    a = std::make_unique<adapt::RandomSearch>(rep, adapt::RandomSearchConfig{trials}, rng);
  } else if (method == "bo-noprior") {
    a = std::make_unique<adapt::BoNoPrior>(rep, mc, rng);
  } else if (method == "bo-params") {
    adapt::BoParamsConfig c;
    c.max_trials = trials;
    c.genome_dim = rep.genome_dim();
    c.num_random_candidates = 200;
    c.num_local_candidates = 200;
    a = std::make_unique<adapt::BoParams>(c, rng);
  } else if (method == "policy-gradient") {
    adapt::PolicyGradientConfig c;
    c.max_trials = trials;
    const auto start = rep.genome(0);
    a = std::make_unique<adapt::PolicyGradient>(c, std::vector<double>(start.begin(), start.end()),
                                                rng);
  } else {
    throw std::invalid_argument("unknown method '" + method + "'");
  }
  while (!a->should_stop()) {
    const adapt::Proposal p = a->propose();
    const double v = toy_observation(p.genome);
    a->observe(v);
    std::printf("%lld %lld %.17g %.17g %.17g %.17g", static_cast<long long>(p.entry_index),
                static_cast<long long>(p.cell_index), v, p.mean, p.stddev, p.ucb);
    for (double g : p.genome) {
      std::printf(" %.17g", g);
    }
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() == 6 && args[0] == "map-elites") {
      return run_map_elites(args[1], std::stoull(args[2]), std::stoull(args[3]),
                            std::stoull(args[4]), args[5]);
    }
    if (args.size() == 5 && args[0] == "adapt") {
      return run_adapt(args[1], args[2], std::stoull(args[3]), std::stoi(args[4]));
    }
    std::fprintf(stderr, "usage: ite_py_reference map-elites SETUP SEED EVALS BATCH OUT_DIR\n"
                         "       ite_py_reference adapt METHOD MAP_DIR SEED TRIALS\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
