#include "ite/qd/emitter_config.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/qd/cma_es.hpp"

namespace ite::qd {

namespace {

void validate_spec(const EmitterSpec& e, const std::string& section, bool top_level) {
  const auto fail = [&](const std::string& key, const std::string& value,
                        const std::string& expected) {
    throw ConfigError(
        fmt::format("map config: {}.{} = {}, expected {}", section, key, value, expected));
  };
  const bool mutation = e.type == "sampled" || e.type == "polynomial" || e.type == "iso_line";
  if (!mutation && e.type != "cma_me" && !(top_level && e.type == "multi")) {
    fail("type", e.type,
         top_level ? "'sampled', 'polynomial', 'iso_line', 'cma_me' or 'multi'"
                   : "'sampled', 'polynomial', 'iso_line' or 'cma_me' (a child is not 'multi')");
  }
  if (!mutation && e.selector.kind != ParentSelector::kUniform) {
    fail("selector", "'curiosity'",
         "'uniform' with type '" + e.type + "' (curiosity selects the parents of sampled, "
         "polynomial and iso_line)");
  }
  e.selector.validate();
  e.sampled.validate();
  e.polynomial.validate();
  e.iso_line.validate();
  e.cma_me.validate();
}

std::size_t cma_me_count(const EmitterSpec& e, std::size_t batch_size, bool top_level) {
  if (e.num_emitters != 0) {
    return e.num_emitters;
  }
  if (!top_level) {
    return 1;
  }
  const CmaEs probe(e.cma_me.cma_es(),
                    Eigen::VectorXd::Zero(static_cast<Eigen::Index>(e.cma_me.genome_dim)));
  return std::max<std::size_t>(1, batch_size / probe.lambda());
}

std::unique_ptr<Emitter> make_single(EmitterSpec e, std::size_t genome_dim,
                                     std::size_t batch_size, bool top_level) {
  e.sampled.genome_dim = e.polynomial.genome_dim = e.iso_line.genome_dim = e.cma_me.genome_dim =
      genome_dim;
  e.sampled.selector = e.polynomial.selector = e.iso_line.selector = e.selector;
  if (e.type == "polynomial") {
    return std::make_unique<PolynomialMutationEmitter>(e.polynomial);
  }
  if (e.type == "iso_line") {
    return std::make_unique<IsoLineEmitter>(e.iso_line);
  }
  if (e.type == "cma_me") {
    return make_cma_me_emitters(e.cma_me, cma_me_count(e, batch_size, top_level));
  }
  return std::make_unique<SampledEmitter>(e.sampled);
}

std::string describe_single(const EmitterSpec& e, std::size_t batch_size, bool top_level) {
  const std::string selector =
      e.selector.kind == ParentSelector::kCuriosity
          ? fmt::format("selector=curiosity, tournament_size={}", e.selector.tournament_size)
          : "";
  if (e.type == "cma_me") {
    const CmaEs probe(e.cma_me.cma_es(),
                      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(e.cma_me.genome_dim)));
    const std::size_t n = cma_me_count(e, batch_size, top_level);
    return fmt::format("cma_me(sigma0={}, lambda={}{}){}", e.cma_me.sigma0, probe.lambda(),
                       describe_cma_me_options(e.cma_me), n > 1 ? fmt::format(" x {}", n) : "");
  }
  if (e.type == "iso_line") {
    return fmt::format("iso_line(iso_stddev={}, line_stddev={}{}{})", e.iso_line.iso_stddev,
                       e.iso_line.line_stddev, selector.empty() ? "" : ", ", selector);
  }
  if (e.type == "polynomial") {
    return fmt::format("polynomial(eta={}, mutation_rate={}{}{})", e.polynomial.eta,
                       e.polynomial.mutation_rate, selector.empty() ? "" : ", ", selector);
  }
  const SampledEmitterConfig defaults{};
  if (selector.empty() && e.sampled.num_values == defaults.num_values
      && e.sampled.mutation_rate == defaults.mutation_rate) {
    return "sampled";  // the paper's (what every map before emitter sets said)
  }
  return fmt::format("sampled(num_values={}, mutation_rate={}{}{})", e.sampled.num_values,
                     e.sampled.mutation_rate, selector.empty() ? "" : ", ", selector);
}

}  // namespace

void EmitterConfig::validate() const {
  validate_spec(spec, "emitter", /*top_level=*/true);
  if (spec.type == "multi") {
    if (children.empty()) {
      throw ConfigError("map config: emitter.children = [], expected at least one child emitter "
                        "([[emitter.children]] tables)");
    }
    for (std::size_t k = 0; k < children.size(); ++k) {
      validate_spec(children[k], fmt::format("emitter.children[{}]", k), false);
    }
    multi.validate(children.size());
  } else if (!children.empty()) {
    throw ConfigError(fmt::format("map config: emitter.children = {} tables, expected none "
                                  "unless emitter.type = 'multi'",
                                  children.size()));
  }
}

std::unique_ptr<Emitter> make_emitter(const EmitterConfig& c, std::size_t genome_dim,
                                      std::size_t batch_size) {
  if (c.spec.type != "multi") {
    return make_single(c.spec, genome_dim, batch_size, /*top_level=*/true);
  }
  std::vector<std::unique_ptr<Emitter>> children;
  for (const EmitterSpec& child : c.children) {
    children.push_back(make_single(child, genome_dim, batch_size, /*top_level=*/false));
  }
  return std::make_unique<MultiEmitter>(c.multi, std::move(children));
}

std::string describe_emitter_spec(const EmitterSpec& spec) {
  ITE_CHECK(spec.type != "multi",
            "describe_emitter_spec: a 'multi' spec is described by describe_multi_emitter");
  return describe_single(spec, /*batch_size=*/0, /*top_level=*/false);
}

std::string describe_multi_emitter(const MultiEmitterConfig& multi,
                                   const std::vector<std::string>& children) {
  std::string allocation = to_string(multi.allocation);
  if (multi.allocation == Allocation::kBandit) {
    allocation +=
        fmt::format(" num_active={} exploration={}", multi.num_active, multi.exploration);
  } else if (!multi.shares.empty()) {
    allocation += " shares=";
    for (std::size_t k = 0; k < multi.shares.size(); ++k) {
      allocation += fmt::format("{}{}", k == 0 ? "" : ":", multi.shares[k]);
    }
  }
  std::string kids;
  for (const std::string& child : children) {
    kids += (kids.empty() ? "" : ", ") + child;
  }
  return fmt::format("multi({}: {})", allocation, kids);
}

std::string describe_emitter(const EmitterConfig& c, std::size_t batch_size) {
  if (c.spec.type != "multi") {
    return describe_single(c.spec, batch_size, /*top_level=*/true);
  }
  std::vector<std::string> kids;
  for (const EmitterSpec& child : c.children) {
    kids.push_back(describe_single(child, batch_size, /*top_level=*/false));
  }
  return describe_multi_emitter(c.multi, kids);
}

}  // namespace ite::qd
