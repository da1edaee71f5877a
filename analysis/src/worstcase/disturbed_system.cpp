#include "hinfcon/analysis/worstcase/disturbed_system.h"

#include <limits>
#include <string>

#include "hinfcon/common/error.h"

namespace hinfcon::worstcase {

Response ResponseEvaluator::evaluate(const Eigen::VectorXd& c, Eigen::VectorXd* gradient) {
  check_size("disturbance coefficients", size_, c.size());
  if (gradient) {
    if (!has_gradient_) throw ConfigError("disturbance response: this system provides no gradient");
    gradient->setConstant(size_, std::numeric_limits<double>::quiet_NaN());
  }
  return DoEvaluate(c, gradient);
}

DisturbedSystem::DisturbedSystem(const DisturbanceBasis& basis) : basis_(basis) {
  basis_.validate();
}

std::unique_ptr<ResponseEvaluator> DisturbedSystem::make_evaluator(int threads) const {
  if (threads < 1)
    throw ConfigError("disturbance response: threads per evaluator: expected at least 1, got " +
                      std::to_string(threads));
  std::unique_ptr<ResponseEvaluator> e =
      threads > 1 ? DoMakeParallelEvaluator(threads) : DoMakeEvaluator();
  check_size("disturbance response: evaluator size", basis_.size(), e->size_);
  e->has_gradient_ = has_gradient();
  return e;
}

}  // namespace hinfcon::worstcase
