#include "hinfcon/analysis/worstcase/disturbed_system.h"

#include <limits>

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

std::unique_ptr<ResponseEvaluator> DisturbedSystem::make_evaluator() const {
  std::unique_ptr<ResponseEvaluator> e = DoMakeEvaluator();
  check_size("disturbance response: evaluator size", basis_.size(), e->size_);
  e->has_gradient_ = has_gradient();
  return e;
}

}  // namespace hinfcon::worstcase
