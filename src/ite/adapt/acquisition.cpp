#include "ite/adapt/acquisition.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "ite/core/check.hpp"

namespace ite::adapt {

UcbChoice ucb_argmax(const Eigen::Ref<const Eigen::VectorXd>& mean,
                     const Eigen::Ref<const Eigen::VectorXd>& variance,
                     double kappa) {
  ITE_CHECK(mean.size() >= 1 && mean.size() == variance.size(),
            "ucb_argmax: " + std::to_string(mean.size()) + " means and "
                + std::to_string(variance.size()) + " variances, expected as many (>= 1)");
  UcbChoice choice{.index = 0, .ucb = -std::numeric_limits<double>::infinity()};
  for (Eigen::Index i = 0; i < mean.size(); ++i) {
    const double ucb = mean(i) + kappa * std::sqrt(std::max(variance(i), 0.0));
    // strictly greater: the lowest index wins ties
    if (ucb > choice.ucb) {
      choice = UcbChoice{.index = i, .ucb = ucb};
    }
  }
  return choice;
}

}  // namespace ite::adapt
