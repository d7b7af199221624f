#include "ite/qd/cma_mae_emitter.hpp"

#include <cmath>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/multi_emitter.hpp"
#include "ite/qd/state_text.hpp"

namespace ite::qd {

CellThresholds::CellThresholds(double learning_rate, double threshold_min)
    : learning_rate_(learning_rate), threshold_min_(threshold_min) {
  if (!(learning_rate >= 0.0 && learning_rate <= 1.0)) {
    throw ConfigError("cma_me.learning_rate = " + format_number(learning_rate)
                      + ", expected a number in [0, 1]");
  }
  if (!std::isfinite(threshold_min)) {
    throw ConfigError("cma_me.threshold_min = " + format_number(threshold_min)
                      + ", expected a finite number");
  }
}

double CellThresholds::threshold(std::int64_t cell) const {
  const auto it = thresholds_.find(cell);
  return it == thresholds_.end() ? threshold_min_ : it->second;
}

double CellThresholds::offer(std::int64_t cell, double fitness) {
  ITE_CHECK(cell >= 0, "CellThresholds::offer: cell " + std::to_string(cell) + ", expected >= 0");
  ITE_CHECK(std::isfinite(fitness),
            "CellThresholds::offer: fitness " + format_number(fitness) + ", expected finite");
  const double t = threshold(cell);
  if (fitness > t) {
    thresholds_[cell] = (1.0 - learning_rate_) * t + learning_rate_ * fitness;
  }
  return fitness - t;
}

std::string CellThresholds::state() const {
  detail::StateWriter w;
  w.tag("thresholds");
  w.u64(1);
  w.u64(thresholds_.size());
  for (const auto& [cell, t] : thresholds_) {
    w.u64(static_cast<std::uint64_t>(cell));
    w.real(t);
  }
  return w.str();
}

void CellThresholds::restore_state(const std::string& text) {
  detail::StateReader r(text, "CellThresholds::restore_state");
  r.expect("thresholds");
  const std::uint64_t version = r.u64();
  ITE_CHECK(version == 1, "CellThresholds::restore_state: layout version "
                              + std::to_string(version) + ", expected 1");
  const std::uint64_t n = r.u64();
  std::map<std::int64_t, double> thresholds;
  for (std::uint64_t k = 0; k < n; ++k) {
    const std::uint64_t cell = r.u64();
    const double t = r.real();
    ITE_CHECK(cell <= static_cast<std::uint64_t>(INT64_MAX) && std::isfinite(t),
              "CellThresholds::restore_state: entry " + std::to_string(k) + " (cell "
                  + std::to_string(cell) + ", threshold " + format_number(t)
                  + "), expected a cell index and a finite threshold");
    ITE_CHECK(thresholds.emplace(static_cast<std::int64_t>(cell), t).second,
              "CellThresholds::restore_state: cell " + std::to_string(cell) + " twice");
  }
  r.finish();
  thresholds_ = std::move(thresholds);
}

CmaMaeEmitter::CmaMaeEmitter(CmaMeEmitterConfig config, std::size_t num_emitters) {
  config.validate();
  if (config.ranker != CmaMeRanker::kThreshold) {
    throw ConfigError(std::string("CmaMaeEmitter: ranker = '") + to_string(config.ranker)
                      + "', expected 'threshold'");
  }
  if (num_emitters == 0) {
    throw ConfigError("CmaMaeEmitter: num_emitters = 0, expected >= 1");
  }
  thresholds_ = std::make_shared<CellThresholds>(config.learning_rate, config.threshold_min);
  std::vector<std::unique_ptr<Emitter>> many;
  for (std::size_t k = 0; k < num_emitters; ++k) {
    auto emitter = std::make_unique<CmaMeEmitter>(config, thresholds_);
    emitters_.push_back(emitter.get());
    many.push_back(std::move(emitter));
  }
  group_ = num_emitters == 1 ? std::move(many.front())
                             : std::make_unique<MultiEmitter>(MultiEmitterConfig{}, std::move(many));
}

std::string CmaMaeEmitter::state() const {
  detail::StateWriter w;
  w.tag("cma_mae");
  w.u64(1);
  w.text(thresholds_->state());
  w.text(group_->state());
  return w.str();
}

void CmaMaeEmitter::restore_state(const std::string& text) {
  detail::StateReader r(text, "CmaMaeEmitter::restore_state");
  r.expect("cma_mae");
  const std::uint64_t version = r.u64();
  ITE_CHECK(version == 1, "CmaMaeEmitter::restore_state: layout version "
                              + std::to_string(version) + ", expected 1");
  const std::string thresholds_state = r.text();
  const std::string group_state = r.text();
  r.finish();
  CellThresholds thresholds(thresholds_->learning_rate(), thresholds_->threshold_min());
  thresholds.restore_state(thresholds_state);  // first, so that a bad text changes nothing
  group_->restore_state(group_state);          // all or nothing itself
  *thresholds_ = std::move(thresholds);
}

std::unique_ptr<Emitter> make_cma_me_emitters(const CmaMeEmitterConfig& config,
                                              std::size_t num_emitters) {
  config.validate();
  if (num_emitters == 0) {
    throw ConfigError("cma_me: num_emitters = 0, expected >= 1");
  }
  if (config.ranker == CmaMeRanker::kThreshold) {
    return std::make_unique<CmaMaeEmitter>(config, num_emitters);
  }
  if (num_emitters == 1) {
    return std::make_unique<CmaMeEmitter>(config);
  }
  std::vector<std::unique_ptr<Emitter>> many;
  for (std::size_t k = 0; k < num_emitters; ++k) {
    many.push_back(std::make_unique<CmaMeEmitter>(config));
  }
  return std::make_unique<MultiEmitter>(MultiEmitterConfig{}, std::move(many));
}

}  // namespace ite::qd
