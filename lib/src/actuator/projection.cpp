#include "hinfcon/actuator/projection.h"

#include <cmath>
#include <string>

#include "detail.h"
#include "hinfcon/common/error.h"

namespace hinfcon {


bool Box::contains(const Eigen::VectorXd& x) const {
  check_size("Box::contains: vector size", lower.size(), x.size());
  return (x.array() >= lower.array()).all() && (x.array() <= upper.array()).all();
}

void Box::validate(const char* where) const {
  check_size((std::string(where) + ": upper bound size").c_str(), lower.size(), upper.size());
  if (lower.size() == 0) throw ConfigError(std::string(where) + ": the box is empty (size 0)");
  for (Eigen::Index i = 0; i < lower.size(); ++i)
    if (!(std::isfinite(lower[i]) && std::isfinite(upper[i]) && lower[i] < upper[i]))
      throw ConfigError(std::string(where) + ": component " + std::to_string(i + 1) +
                        " needs finite lower < upper, got [" + format_number(lower[i]) + ", " +
                        format_number(upper[i]) + "]");
}

void validate(const ProjectionOptions& opt, const char* where) {
  if (opt.kind == ProjectionKind::kSmooth && !(opt.layer > 0.0 && opt.layer < 0.5))
    throw ConfigError(std::string(where) +
                      ": smooth projection layer must lie in (0, 0.5) of the box width, got " +
                      format_number(opt.layer));
}

void project(const Box& box, const Eigen::Ref<const Eigen::VectorXd>& theta_hat,
             const Eigen::Ref<const Eigen::VectorXd>& rate, Eigen::Ref<Eigen::VectorXd> out,
             const ProjectionOptions& opt) {
  check_size("project: theta_hat size", box.lower.size(), theta_hat.size());
  check_size("project: rate size", box.lower.size(), rate.size());
  check_size("project: out size", box.lower.size(), out.size());
  validate(opt, "project");
  for (Eigen::Index i = 0; i < rate.size(); ++i) {
    const double r = rate[i];  // read before writing: out may alias rate
    // Distance to the face that r points at (≥ 0 inside the box); r = 0 is left as it is.
    const double inward_gap = r > 0.0 ? box.upper[i] - theta_hat[i] : theta_hat[i] - box.lower[i];
    double factor = 1.0;
    if (r != 0.0) {
      if (opt.kind == ProjectionKind::kSwitching) {
        factor = inward_gap > 0.0 ? 1.0 : 0.0;
      } else {
        const double x = inward_gap / (opt.layer * (box.upper[i] - box.lower[i]));
        factor = x >= 1.0 ? 1.0 : x <= 0.0 ? 0.0 : x * x * (3.0 - 2.0 * x);
      }
    }
    out[i] = factor * r;
  }
}

Box property_box(const Box& box, const ProjectionOptions& opt) {
  validate(opt, "property_box");
  if (opt.kind == ProjectionKind::kSwitching) return box;
  const Eigen::VectorXd w = opt.layer * (box.upper - box.lower);
  return {box.lower + w, box.upper - w};
}

Box detail::per_joint_box(const char* where, int joints, double slope_lower,
                          const Eigen::Ref<const Eigen::VectorXd>& lower,
                          const Eigen::Ref<const Eigen::VectorXd>& upper) {
  if (joints < 1)
    throw ConfigError(std::string(where) + ": joints must be at least 1, got " +
                      std::to_string(joints));
  if (!(slope_lower > 0.0))
    throw ConfigError(std::string(where) +
                      ": the slope range must be strictly positive (65), got lower bound " +
                      format_number(slope_lower));
  Box box{lower.replicate(joints, 1), upper.replicate(joints, 1)};
  box.validate(where);
  return box;
}

}  // namespace hinfcon
