// ite._ite: the emitters (as specifications: each MapElites builds its own emitter from one) and
// MapElites' ask/tell.

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bindings/common.hpp"
#include "ite/core/error.hpp"
#include "ite/qd/cma_mae_emitter.hpp"
#include "ite/qd/cma_me_emitter.hpp"
#include "ite/qd/emitter_config.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/multi_emitter.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/qd/sampled_emitter.hpp"
#include "ite/qd/selection.hpp"

namespace ite::python {

namespace {

std::string real_text(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

/// What ite.MapElites builds its emitter from (a plain, validated config).
class EmitterSpec {
 public:
  EmitterSpec() = default;
  EmitterSpec(const EmitterSpec&) = delete;
  EmitterSpec& operator=(const EmitterSpec&) = delete;
  virtual ~EmitterSpec() = default;
  [[nodiscard]] virtual std::unique_ptr<qd::Emitter> make() const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  [[nodiscard]] virtual std::size_t genome_dim() const = 0;
};

qd::SelectorConfig selector_of(const py::object& selector) {
  if (py::isinstance<py::str>(selector)) {
    const auto name = selector.cast<std::string>();
    qd::SelectorConfig c;
    if (name == "curiosity") {
      c.kind = qd::ParentSelector::kCuriosity;
    } else if (name != "uniform") {
      throw ConfigError("selector = '" + name + "', expected 'uniform', 'curiosity' or an "
                        "ite.Selector");
    }
    return c;
  }
  if (py::isinstance<qd::SelectorConfig>(selector)) {
    return selector.cast<qd::SelectorConfig>();
  }
  throw py::type_error("selector: expected 'uniform', 'curiosity' or an ite.Selector");
}

class SampledSpec final : public EmitterSpec {
 public:
  explicit SampledSpec(qd::SampledEmitterConfig c) : c_(std::move(c)) { c_.validate(); }
  [[nodiscard]] std::unique_ptr<qd::Emitter> make() const override {
    return std::make_unique<qd::SampledEmitter>(c_);
  }
  [[nodiscard]] std::string describe() const override {
    return qd::describe_emitter_spec({.type = "sampled", .sampled = c_, .selector = c_.selector});
  }
  [[nodiscard]] std::size_t genome_dim() const override { return c_.genome_dim; }
  [[nodiscard]] const qd::SampledEmitterConfig& config() const { return c_; }

 private:
  qd::SampledEmitterConfig c_;
};

class PolynomialSpec final : public EmitterSpec {
 public:
  explicit PolynomialSpec(qd::PolynomialEmitterConfig c) : c_(std::move(c)) { c_.validate(); }
  [[nodiscard]] std::unique_ptr<qd::Emitter> make() const override {
    return std::make_unique<qd::PolynomialMutationEmitter>(c_);
  }
  [[nodiscard]] std::string describe() const override {
    return qd::describe_emitter_spec(
        {.type = "polynomial", .polynomial = c_, .selector = c_.selector});
  }
  [[nodiscard]] std::size_t genome_dim() const override { return c_.genome_dim; }
  [[nodiscard]] const qd::PolynomialEmitterConfig& config() const { return c_; }

 private:
  qd::PolynomialEmitterConfig c_;
};

class IsoLineSpec final : public EmitterSpec {
 public:
  explicit IsoLineSpec(qd::IsoLineEmitterConfig c) : c_(std::move(c)) { c_.validate(); }
  [[nodiscard]] std::unique_ptr<qd::Emitter> make() const override {
    return std::make_unique<qd::IsoLineEmitter>(c_);
  }
  [[nodiscard]] std::string describe() const override {
    return qd::describe_emitter_spec({.type = "iso_line", .iso_line = c_, .selector = c_.selector});
  }
  [[nodiscard]] std::size_t genome_dim() const override { return c_.genome_dim; }
  [[nodiscard]] const qd::IsoLineEmitterConfig& config() const { return c_; }

 private:
  qd::IsoLineEmitterConfig c_;
};

// The CmaMeEmitter option of that name: the value whose to_string is `text`, else a
// ConfigError naming the option, the value and the names expected.
template <typename E>
E choice_of(const char* option, const std::string& text, std::initializer_list<E> values) {
  std::string expected;
  for (const E v : values) {
    if (text == qd::to_string(v)) {
      return v;
    }
    expected += std::string(expected.empty() ? "" : ", ") + "'" + qd::to_string(v) + "'";
  }
  const auto last = expected.rfind(", ");  // "'a', 'b' or 'c'"
  if (last != std::string::npos) {
    expected.replace(last, 2, " or ");
  }
  throw ConfigError("CmaMeEmitter: " + std::string(option) + " = '" + text + "', expected " +
                    expected);
}

// num_emitters > 1: that many independent CMA-ME emitters sharing each batch equally (as
// ite map's [emitter] num_emitters)
class CmaMeSpec final : public EmitterSpec {
 public:
  CmaMeSpec(qd::CmaMeEmitterConfig c, std::size_t num_emitters)
      : c_(c), num_emitters_(num_emitters) {
    c_.validate();
    if (num_emitters_ < 1) {
      throw ConfigError("CmaMeEmitter: num_emitters = 0, expected >= 1");
    }
  }
  [[nodiscard]] std::unique_ptr<qd::Emitter> make() const override {
    return qd::make_cma_me_emitters(c_, num_emitters_);
  }
  [[nodiscard]] std::string describe() const override {
    return qd::describe_emitter_spec(
        {.type = "cma_me", .cma_me = c_, .num_emitters = num_emitters_});
  }
  [[nodiscard]] std::size_t genome_dim() const override { return c_.genome_dim; }
  [[nodiscard]] const qd::CmaMeEmitterConfig& config() const { return c_; }
  [[nodiscard]] std::size_t num_emitters() const { return num_emitters_; }

 private:
  qd::CmaMeEmitterConfig c_;
  std::size_t num_emitters_;
};

class MultiSpec final : public EmitterSpec {
 public:
  MultiSpec(qd::MultiEmitterConfig c, std::vector<std::shared_ptr<EmitterSpec>> children)
      : c_(std::move(c)), children_(std::move(children)) {
    if (children_.empty()) {
      throw ConfigError("MultiEmitter: children = [], expected at least one emitter");
    }
    for (std::size_t k = 0; k < children_.size(); ++k) {
      if (!children_[k]) {
        throw py::value_error("MultiEmitter: children[" + std::to_string(k) + "] is None");
      }
      if (children_[k]->genome_dim() != children_.front()->genome_dim()) {
        throw ConfigError("MultiEmitter: children[" + std::to_string(k) + "] has genome_dim " +
                          std::to_string(children_[k]->genome_dim()) + ", children[0] " +
                          std::to_string(children_.front()->genome_dim()) +
                          "; expected one genome size");
      }
    }
    c_.validate(children_.size());
  }
  [[nodiscard]] std::unique_ptr<qd::Emitter> make() const override {
    std::vector<std::unique_ptr<qd::Emitter>> kids;
    for (const auto& child : children_) {
      kids.push_back(child->make());
    }
    return std::make_unique<qd::MultiEmitter>(c_, std::move(kids));
  }
  [[nodiscard]] std::string describe() const override {
    std::vector<std::string> kids;
    for (const auto& child : children_) {
      kids.push_back(child->describe());
    }
    return qd::describe_multi_emitter(c_, kids);
  }
  [[nodiscard]] std::size_t genome_dim() const override { return children_.front()->genome_dim(); }
  [[nodiscard]] const qd::MultiEmitterConfig& config() const { return c_; }
  [[nodiscard]] const std::vector<std::shared_ptr<EmitterSpec>>& children() const {
    return children_;
  }

 private:
  qd::MultiEmitterConfig c_;
  std::vector<std::shared_ptr<EmitterSpec>> children_;
};

constexpr std::int8_t status_code(qd::AddStatus s) {
  return s == qd::AddStatus::kNew ? 2 : (s == qd::AddStatus::kImproved ? 1 : 0);
}

/// ite.MapElites: the library's MapElites with the outstanding batch kept on this side.
class MapElites {
 public:
  MapElites(const py::handle& cells, std::shared_ptr<EmitterSpec> emitter,
            std::size_t batch_size, std::uint64_t num_random_init, std::uint64_t seed,
            const std::string& insertion_rule, double epsilon, double qd_score_offset)
      : spec_(std::move(emitter)) {
    if (!spec_) {
      throw py::value_error("MapElites: emitter is None");
    }
    qd::MapElitesConfig config;
    config.batch_size = batch_size;
    config.num_random_init = num_random_init;
    config.seed = seed;
    config.archive = archive_config(insertion_rule, epsilon, qd_score_offset);
    me_ = std::make_unique<qd::MapElites>(config, cell_space_of(cells), spec_->make());
  }

  py::array_t<double> ask(std::optional<std::uint64_t> max_size) {
    {
      const py::gil_scoped_release release;
      batch_ = me_->ask(max_size.value_or(std::numeric_limits<std::uint64_t>::max()));
    }
    return matrix_from_rows(batch_->genomes, spec_->genome_dim());
  }

  py::array_t<std::int8_t> tell(const DoubleArray& fitness, const DoubleArray& descriptors,
                                const std::optional<py::array_t<bool, py::array::forcecast>>& valid) {
    if (!batch_) {
      throw py::value_error("MapElites.tell: no batch is outstanding; call ask() first");
    }
    const std::size_t n = batch_->size();
    const std::size_t d = me_->archive().num_dims();
    const std::vector<double> f = values_of(fitness, n, "MapElites.tell: fitness", true);
    const auto desc = rows_of(descriptors, d, n, "MapElites.tell: descriptors", true);
    std::vector<bool> ok(n, true);
    if (valid) {
      if (valid->ndim() != 1 || static_cast<std::size_t>(valid->shape(0)) != n) {
        throw py::value_error("MapElites.tell: valid must have shape (" + std::to_string(n) +
                              ",), the batch's size");
      }
      for (std::size_t i = 0; i < n; ++i) {
        ok[i] = valid->at(static_cast<py::ssize_t>(i));
      }
    }
    std::vector<qd::Evaluation> evaluations(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!ok[i]) {
        evaluations[i].reason = "invalid (from Python)";
        continue;
      }
      if (!std::isfinite(f[i])) {
        throw py::value_error("MapElites.tell: fitness[" + std::to_string(i) + "] = " +
                              real_text(f[i]) +
                              " is not finite; pass valid=False for an evaluation that failed");
      }
      for (std::size_t j = 0; j < d; ++j) {
        if (!std::isfinite(desc[i][j])) {
          throw py::value_error("MapElites.tell: descriptors[" + std::to_string(i) + ", " +
                                std::to_string(j) + "] = " + real_text(desc[i][j]) +
                                " is not finite; pass valid=False for an evaluation that failed");
        }
      }
      evaluations[i] = qd::Evaluation{f[i], desc[i], true, {}};
    }
    std::vector<qd::AddStatus> statuses;
    {
      const py::gil_scoped_release release;
      statuses = me_->tell(*batch_, evaluations);
    }
    batch_.reset();
    py::array_t<std::int8_t> out(static_cast<py::ssize_t>(n));
    for (std::size_t i = 0; i < n; ++i) {
      out.mutable_data()[i] = status_code(statuses[i]);
    }
    return out;
  }

  [[nodiscard]] py::dict state() const {
    const qd::MapElitesState s = me_->state();
    py::dict d;
    d["elites"] = elite_arrays(s.elites, spec_->genome_dim(), me_->archive().num_dims());
    d["rng_state"] = s.rng_state;
    d["num_evaluations"] = s.num_evaluations;
    d["num_generations"] = s.num_generations;
    d["emitter_state"] = s.emitter_state;
    return d;
  }

  void restore(const py::object& state) {
    qd::MapElitesState s;
    if (py::isinstance<Map>(state)) {
      const io::MapFile& f = state.cast<const Map&>().file();
      if (!f.rng_state) {
        throw py::value_error("MapElites.restore: the map is not a checkpoint (it has no "
                              "[checkpoint] rng_state)");
      }
      s.elites = f.elites;
      s.rng_state = *f.rng_state;
      s.emitter_state = f.emitter_state.value_or("");
      s.num_evaluations = f.info.num_evaluations;
      s.num_generations = f.info.num_generations;
    } else {
      const auto d = state.cast<py::dict>();
      for (const char* key : {"elites", "rng_state", "num_evaluations", "num_generations",
                              "emitter_state"}) {
        if (!d.contains(key)) {
          throw py::value_error(std::string("MapElites.restore: the state has no '") + key +
                                "' (expected a dict from state() or a checkpoint Map)");
        }
      }
      s.elites = elites_from_arrays(d["elites"].cast<py::dict>(), "MapElites.restore: elites");
      s.rng_state = d["rng_state"].cast<std::string>();
      s.num_evaluations = d["num_evaluations"].cast<std::uint64_t>();
      s.num_generations = d["num_generations"].cast<std::uint64_t>();
      s.emitter_state = d["emitter_state"].cast<std::string>();
    }
    {
      const py::gil_scoped_release release;
      me_->restore_state(s);
    }
    batch_.reset();
  }

  [[nodiscard]] Map to_map(const std::string& robot, const std::string& descriptor,
                           const std::string& damage, bool checkpoint) const {
    io::MapInfo info;
    info.robot = robot;
    info.descriptor = descriptor;
    info.damage = damage;
    info.emitter = spec_->describe();
    info.code_version = code_version();
    info.engine = "";
    info.seed = me_->config().seed;
    info.num_evaluations = me_->num_evaluations();
    info.num_generations = me_->num_generations();
    io::MapFile f = io::map_from_archive(me_->archive(), info);
    if (f.genome_dim == 0) {
      f.genome_dim = spec_->genome_dim();
    }
    if (checkpoint && !me_->has_outstanding_batch()) {
      f.rng_state = me_->rng().state();
      const std::string es = me_->emitter().state();
      if (!es.empty()) {
        f.emitter_state = es;
      }
    }
    return Map(std::move(f));
  }

  [[nodiscard]] py::dict history_columns() const {
    const auto& h = me_->history();
    const auto n = static_cast<py::ssize_t>(h.size());
    py::array_t<std::uint64_t> generation(n), evaluations(n), batch(n), invalid(n), added(n),
        improved(n);
    py::array_t<std::int64_t> elites(n);
    py::array_t<double> coverage(n), best(n), mean(n), qd_score(n), elapsed(n);
    for (py::ssize_t i = 0; i < n; ++i) {
      const qd::GenerationStats& g = h[static_cast<std::size_t>(i)];
      generation.mutable_data()[i] = g.generation;
      evaluations.mutable_data()[i] = g.num_evaluations;
      batch.mutable_data()[i] = g.batch_size;
      invalid.mutable_data()[i] = g.num_invalid;
      added.mutable_data()[i] = g.num_new;
      improved.mutable_data()[i] = g.num_improved;
      elites.mutable_data()[i] = g.archive.num_elites;
      coverage.mutable_data()[i] = g.archive.coverage;
      best.mutable_data()[i] = g.archive.best_fitness;
      mean.mutable_data()[i] = g.archive.mean_fitness;
      qd_score.mutable_data()[i] = g.archive.qd_score;
      elapsed.mutable_data()[i] = g.elapsed_s;
    }
    py::dict d;
    d["generation"] = generation;
    d["num_evaluations"] = evaluations;
    d["batch_size"] = batch;
    d["num_invalid"] = invalid;
    d["num_new"] = added;
    d["num_improved"] = improved;
    d["num_elites"] = elites;
    d["coverage"] = coverage;
    d["best_fitness"] = best;
    d["mean_fitness"] = mean;
    d["qd_score"] = qd_score;
    d["elapsed_s"] = elapsed;
    return d;
  }

  [[nodiscard]] const qd::MapElites& core() const { return *me_; }
  [[nodiscard]] const std::shared_ptr<EmitterSpec>& spec() const { return spec_; }

 private:
  std::shared_ptr<EmitterSpec> spec_;
  std::unique_ptr<qd::MapElites> me_;
  std::optional<qd::Batch> batch_;
};

}  // namespace

void bind_qd(py::module_& m) {
  m.attr("NOT_ADDED") = 0;
  m.attr("IMPROVED") = 1;
  m.attr("NEW") = 2;

  py::class_<qd::SelectorConfig>(m, "Selector", R"(Parent selection of the mutation emitters.

Selector(kind="uniform" | "curiosity", tournament_size=2, reward=1.0, penalty=0.5): curiosity
(Cully & Demiris 2018) scores cells by what their offspring did and picks the most curious of a
tournament.)")
      .def(py::init([](const std::string& kind, std::size_t tournament_size, double reward,
                       double penalty) {
             qd::SelectorConfig c = selector_of(py::str(kind));
             c.tournament_size = tournament_size;
             c.reward = reward;
             c.penalty = penalty;
             c.validate();
             return c;
           }),
           py::arg("kind") = "uniform", py::arg("tournament_size") = 2, py::arg("reward") = 1.0,
           py::arg("penalty") = 0.5)
      .def_property_readonly("kind", [](const qd::SelectorConfig& c) { return std::string(qd::to_string(c.kind)); })
      .def_readonly("tournament_size", &qd::SelectorConfig::tournament_size)
      .def_readonly("reward", &qd::SelectorConfig::reward)
      .def_readonly("penalty", &qd::SelectorConfig::penalty)
      .def("__repr__", [](const qd::SelectorConfig& c) {
        return "ite.Selector('" + std::string(qd::to_string(c.kind)) + "', tournament_size=" +
               std::to_string(c.tournament_size) + ", reward=" + real_text(c.reward) +
               ", penalty=" + real_text(c.penalty) + ")";
      });

  py::class_<EmitterSpec, std::shared_ptr<EmitterSpec>>(
      m, "Emitter",
      "Base of the emitter specifications; each ite.MapElites builds its own emitter from one.")
      .def_property_readonly("genome_dim", &EmitterSpec::genome_dim)
      .def("describe", &EmitterSpec::describe, "The text a map's header records as its emitter.")
      .def("__repr__", [](const EmitterSpec& e) { return "ite." + e.describe(); });

  py::class_<SampledSpec, EmitterSpec, std::shared_ptr<SampledSpec>>(
      m, "SampledEmitter",
      "The paper's variation: genes among num_values values k/(num_values-1), each re-drawn "
      "with probability mutation_rate.")
      .def(py::init([](std::size_t genome_dim, int num_values, double mutation_rate,
                       const py::object& selector) {
             return std::make_shared<SampledSpec>(qd::SampledEmitterConfig{
                 genome_dim, num_values, mutation_rate, selector_of(selector)});
           }),
           py::arg("genome_dim") = 36, py::arg("num_values") = 21, py::arg("mutation_rate") = 0.05,
           py::arg("selector") = "uniform")
      .def_property_readonly("num_values", [](const SampledSpec& s) { return s.config().num_values; })
      .def_property_readonly("mutation_rate", [](const SampledSpec& s) { return s.config().mutation_rate; })
      .def_property_readonly("selector", [](const SampledSpec& s) { return s.config().selector; });

  py::class_<PolynomialSpec, EmitterSpec, std::shared_ptr<PolynomialSpec>>(
      m, "PolynomialEmitter", "Deb's bounded polynomial mutation on genes in [0, 1].")
      .def(py::init([](std::size_t genome_dim, double eta, double mutation_rate,
                       const py::object& selector) {
             return std::make_shared<PolynomialSpec>(
                 qd::PolynomialEmitterConfig{genome_dim, eta, mutation_rate, selector_of(selector)});
           }),
           py::arg("genome_dim") = 36, py::arg("eta") = 15.0, py::arg("mutation_rate") = 0.1,
           py::arg("selector") = "uniform")
      .def_property_readonly("eta", [](const PolynomialSpec& s) { return s.config().eta; })
      .def_property_readonly("mutation_rate", [](const PolynomialSpec& s) { return s.config().mutation_rate; })
      .def_property_readonly("selector", [](const PolynomialSpec& s) { return s.config().selector; });

  py::class_<IsoLineSpec, EmitterSpec, std::shared_ptr<IsoLineSpec>>(
      m, "IsoLineEmitter",
      "Iso+LineDD (Vassiliades & Mouret 2018): x_i + iso_stddev N(0, I) + line_stddev N(0, 1) "
      "(x_j - x_i), clipped to [0, 1].")
      .def(py::init([](std::size_t genome_dim, double iso_stddev, double line_stddev,
                       const py::object& selector) {
             return std::make_shared<IsoLineSpec>(
                 qd::IsoLineEmitterConfig{genome_dim, iso_stddev, line_stddev, selector_of(selector)});
           }),
           py::arg("genome_dim") = 36, py::arg("iso_stddev") = 0.01, py::arg("line_stddev") = 0.2,
           py::arg("selector") = "uniform")
      .def_property_readonly("iso_stddev", [](const IsoLineSpec& s) { return s.config().iso_stddev; })
      .def_property_readonly("line_stddev", [](const IsoLineSpec& s) { return s.config().line_stddev; })
      .def_property_readonly("selector", [](const IsoLineSpec& s) { return s.config().selector; });

  py::class_<CmaMeSpec, EmitterSpec, std::shared_ptr<CmaMeSpec>>(
      m, "CmaMeEmitter",
      "CMA-ME (Fontaine et al. 2020): ranker 'improvement' (the improvement emitter) or "
      "'objective' (the optimizing emitter) or 'threshold' (CMA-MAE: the num_emitters share "
      "per-cell thresholds with learning_rate and threshold_min), restarting from a 'random' or "
      "the 'best' elite; num_emitters > 1 runs that many sharing each batch (as ite map). "
      "lambda_=0: 4 + floor(3 ln n).")
      .def(py::init([](std::size_t genome_dim, double sigma0, std::size_t lambda,
                       std::size_t max_resamples, std::size_t num_emitters,
                       const std::string& ranker, const std::string& start,
                       double learning_rate, double threshold_min) {
             qd::CmaMeEmitterConfig c{genome_dim, sigma0, lambda, max_resamples};
             c.ranker = choice_of("ranker", ranker,
                                  {qd::CmaMeRanker::kImprovement, qd::CmaMeRanker::kObjective,
                                   qd::CmaMeRanker::kThreshold});
             c.start = choice_of("start", start,
                                 {qd::CmaMeStart::kRandomElite, qd::CmaMeStart::kBestElite});
             c.learning_rate = learning_rate;
             c.threshold_min = threshold_min;
             return std::make_shared<CmaMeSpec>(c, num_emitters);
           }),
           py::arg("genome_dim") = 36, py::arg("sigma0") = 0.1, py::arg("lambda_") = 0,
           py::arg("max_resamples") = 10, py::arg("num_emitters") = 1,
           py::arg("ranker") = "improvement", py::arg("start") = "random",
           py::arg("learning_rate") = 0.01, py::arg("threshold_min") = 0.0)
      .def_property_readonly("learning_rate", [](const CmaMeSpec& s) { return s.config().learning_rate; })
      .def_property_readonly("threshold_min", [](const CmaMeSpec& s) { return s.config().threshold_min; })
      .def_property_readonly("ranker", [](const CmaMeSpec& s) {
        return std::string(qd::to_string(s.config().ranker));
      })
      .def_property_readonly("start", [](const CmaMeSpec& s) {
        return std::string(qd::to_string(s.config().start));
      })
      .def_property_readonly("sigma0", [](const CmaMeSpec& s) { return s.config().sigma0; })
      .def_property_readonly("lambda_", [](const CmaMeSpec& s) { return s.config().lambda; })
      .def_property_readonly("max_resamples", [](const CmaMeSpec& s) { return s.config().max_resamples; })
      .def_property_readonly("num_emitters", &CmaMeSpec::num_emitters);

  py::class_<MultiSpec, EmitterSpec, std::shared_ptr<MultiSpec>>(
      m, "MultiEmitter",
      "Several emitters sharing each batch: allocation 'fixed' (shares; empty: equal) or "
      "'bandit' (UCB1 over num_active parts, Cully 2021).")
      .def(py::init([](std::vector<std::shared_ptr<EmitterSpec>> children,
                       const std::string& allocation, std::vector<double> shares,
                       std::size_t num_active, double exploration) {
             qd::MultiEmitterConfig c;
             if (allocation == "bandit") {
               c.allocation = qd::Allocation::kBandit;
             } else if (allocation != "fixed") {
               throw ConfigError("MultiEmitter: allocation = '" + allocation +
                                 "', expected 'fixed' or 'bandit'");
             }
             c.shares = std::move(shares);
             c.num_active = num_active;
             c.exploration = exploration;
             return std::make_shared<MultiSpec>(std::move(c), std::move(children));
           }),
           py::arg("children"), py::arg("allocation") = "fixed",
           py::arg("shares") = std::vector<double>{}, py::arg("num_active") = 1,
           py::arg("exploration") = 1.0)
      .def_property_readonly("children", &MultiSpec::children)
      .def_property_readonly("allocation", [](const MultiSpec& s) { return std::string(qd::to_string(s.config().allocation)); })
      .def_property_readonly("shares", [](const MultiSpec& s) { return s.config().shares; })
      .def_property_readonly("num_active", [](const MultiSpec& s) { return s.config().num_active; })
      .def_property_readonly("exploration", [](const MultiSpec& s) { return s.config().exploration; });

  py::class_<MapElites>(m, "MapElites", R"(MAP-Elites as an ask/tell loop (the library's qd::MapElites).

MapElites(cells, emitter, batch_size=400, num_random_init=200, seed=0, insertion_rule="paper",
epsilon=0.05, qd_score_offset=0.0) - the defaults are the paper's hexapod settings; use
insertion_rule="elitist" for plain MAP-Elites.

genomes = me.ask()                     # (n, genome_dim) float64, a new array
status = me.tell(fitness, descriptors)  # (n,), (n, descriptor_dim); valid=mask for failures
A given seed gives the same archive as the C++ MapElites driven with the same evaluations.)")
      .def(py::init<const py::handle&, std::shared_ptr<EmitterSpec>, std::size_t, std::uint64_t,
                    std::uint64_t, const std::string&, double, double>(),
           py::arg("cells"), py::arg("emitter"), py::arg("batch_size") = 400,
           py::arg("num_random_init") = 200, py::arg("seed") = 0,
           py::arg("insertion_rule") = "paper", py::arg("epsilon") = 0.05,
           py::arg("qd_score_offset") = 0.0)
      .def("ask", &MapElites::ask, py::arg("max_size") = py::none(),
           "The next batch of genomes (n, genome_dim): random ones first, then the emitter's "
           "offspring; at most max_size. Tell it before the next ask.")
      .def("tell", &MapElites::tell, py::arg("fitness"), py::arg("descriptors"),
           py::arg("valid") = py::none(),
           "Inserts the outstanding batch's evaluations in batch order; returns the status of "
           "each (ite.NOT_ADDED, ite.IMPROVED, ite.NEW). Rows with valid False are counted, not "
           "inserted; NaN or infinite values in other rows raise ValueError.")
      .def("state", &MapElites::state,
           "The checkpoint (elites, generator and emitter state, counters) as a dict of arrays "
           "and strings (picklable); between a tell and the next ask.")
      .def("restore", &MapElites::restore, py::arg("state"),
           "Continues from state() (or a checkpoint Map) exactly as the original run would.")
      .def("to_map", &MapElites::to_map, py::arg("robot") = "custom",
           py::arg("descriptor") = "custom", py::arg("damage") = "", py::arg("checkpoint") = true,
           "The archive as an ite.Map (a copy), with the checkpoint (generator and emitter "
           "state) unless a batch is outstanding or checkpoint=False.")
      .def_property_readonly("archive",
                             [](const MapElites& me) { return me.to_map("custom", "custom", "", false); },
                             "A snapshot of the archive as an ite.Map (a copy).")
      .def("stats", [](const MapElites& me) { return stats_dict(me.core().archive().stats()); })
      .def("_history_columns", &MapElites::history_columns)
      .def_property_readonly("num_evaluations", [](const MapElites& me) { return me.core().num_evaluations(); })
      .def_property_readonly("num_generations", [](const MapElites& me) { return me.core().num_generations(); })
      .def_property_readonly("num_elites", [](const MapElites& me) { return me.core().archive().num_elites(); })
      .def_property_readonly("coverage", [](const MapElites& me) { return me.core().archive().coverage(); })
      .def_property_readonly("genome_dim", [](const MapElites& me) { return me.spec()->genome_dim(); })
      .def_property_readonly("descriptor_dim", [](const MapElites& me) { return me.core().archive().num_dims(); })
      .def_property_readonly("batch_size", [](const MapElites& me) { return me.core().config().batch_size; })
      .def_property_readonly("seed", [](const MapElites& me) { return me.core().config().seed; })
      .def_property_readonly("has_outstanding_batch", [](const MapElites& me) { return me.core().has_outstanding_batch(); })
      .def_property_readonly("emitter", &MapElites::spec)
      .def_property_readonly("cells", [](const MapElites& me) { return cell_space_object(me.core().archive().cells()); })
      .def("__repr__", [](const MapElites& me) {
        return "ite.MapElites(" + me.spec()->describe() + ", evaluations=" +
               std::to_string(me.core().num_evaluations()) + ", elites=" +
               std::to_string(me.core().archive().num_elites()) + ")";
      });
}

}  // namespace ite::python
