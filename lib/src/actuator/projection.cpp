#include "hinfcon/actuator/projection.h"

#include <Eigen/Eigenvalues>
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

namespace hinfcon {

namespace {

// Σ = ½tr(Ī)𝟙 − Ī from Ī = [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]] (serial_chain.h's
// entries 4..9), and the inverse map.
Eigen::Matrix3d inertia_tensor(const Eigen::Ref<const Eigen::VectorXd>& phi) {
  Eigen::Matrix3d I;
  I << phi[4], phi[5], phi[6], phi[5], phi[7], phi[8], phi[6], phi[8], phi[9];
  return I;
}

// ∇λ_min of a link's pseudo-inertia along its ten parameters, with v the unit eigenvector:
// vᵀJv = ½tr(Ī)‖v_s‖² − v_sᵀĪv_s + 2 v₄ hᵀv_s + m v₄².
Eigen::Matrix<double, 10, 1> min_eigenvalue_gradient(const Eigen::Vector4d& v) {
  const double a = v[0], b = v[1], c = v[2], w = v[3];
  const double half = 0.5 * (a * a + b * b + c * c);
  Eigen::Matrix<double, 10, 1> n;
  n << w * w, 2.0 * w * a, 2.0 * w * b, 2.0 * w * c,  // m, h
      half - a * a, -2.0 * a * b, -2.0 * a * c,        // Ixx, Ixy, Ixz
      half - b * b, -2.0 * b * c,                      // Iyy, Iyz
      half - c * c;                                    // Izz
  return n;
}

}  // namespace

Eigen::Matrix4d pseudo_inertia(const Eigen::Ref<const Eigen::VectorXd>& phi) {
  check_size("pseudo_inertia: link parameters", 10, phi.size());
  const Eigen::Matrix3d I = inertia_tensor(phi);
  Eigen::Matrix4d J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
  J.topRightCorner<3, 1>() = phi.segment<3>(1);
  J.bottomLeftCorner<1, 3>() = phi.segment<3>(1).transpose();
  J(3, 3) = phi[0];
  return J;
}

Eigen::VectorXd pseudo_inertia_min_eigenvalues(const Eigen::Ref<const Eigen::VectorXd>& phi,
                                               int links) {
  check_size("pseudo_inertia_min_eigenvalues: parameters", 10 * links, phi.size());
  Eigen::VectorXd out(links);
  for (int i = 0; i < links; ++i) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(pseudo_inertia(phi.segment<10>(10 * i)),
                                                      Eigen::EigenvaluesOnly);
    out[i] = es.eigenvalues()[0];
  }
  return out;
}

void validate(const ConsistencyProjection& c, const char* where) {
  if (c.links < 1)
    throw ConfigError(std::string(where) + ": the consistency projection needs at least one link");
  check_size((std::string(where) + ": consistency layers (one per link)").c_str(), c.links,
             c.layer.size());
  for (int i = 0; i < c.links; ++i)
    if (!(std::isfinite(c.layer[i]) && c.layer[i] > 0.0))
      throw ConfigError(std::string(where) + ": the consistency layer of link " +
                        std::to_string(i + 1) + " must be finite and positive, got " +
                        format_number(c.layer[i]));
}

void project_consistent(const ConsistencyProjection& c,
                        const Eigen::Ref<const Eigen::VectorXd>& theta_hat,
                        const Eigen::Ref<const Eigen::VectorXd>& gamma,
                        const Eigen::Ref<const Eigen::VectorXd>& rate,
                        Eigen::Ref<Eigen::VectorXd> out) {
  const long p = 10L * c.links;
  check_size("project_consistent: theta_hat size", p, theta_hat.size());
  check_size("project_consistent: gamma size", p, gamma.size());
  check_size("project_consistent: rate size", p, rate.size());
  check_size("project_consistent: out size", p, out.size());
  check_size("project_consistent: layers", c.links, c.layer.size());
  for (int i = 0; i < c.links; ++i) {
    Eigen::Matrix<double, 10, 1> x = rate.segment<10>(10 * i);  // read first: out may alias
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(
        pseudo_inertia(theta_hat.segment<10>(10 * i)));
    const double g = es.eigenvalues()[0], delta = c.layer[i];
    if (g < delta) {
      const Eigen::Matrix<double, 10, 1> n = min_eigenvalue_gradient(es.eigenvectors().col(0));
      const Eigen::Matrix<double, 10, 1> Gn = gamma.segment<10>(10 * i).cwiseProduct(n);
      const double outward = n.dot(x), nGn = n.dot(Gn);
      if (outward < 0.0 && nGn > 0.0) {
        const double s = g <= 0.0 ? 0.0 : (g / delta) * (g / delta) * (3.0 - 2.0 * g / delta);
        x -= (1.0 - s) * (outward / nGn) * Gn;
      }
    }
    out.segment<10>(10 * i) = x;
  }
}

Eigen::VectorXd consistent_point(const Eigen::Ref<const Eigen::VectorXd>& phi, int links,
                                 double floor) {
  check_size("consistent_point: parameters", 10L * links, phi.size());
  if (!(floor >= 0.0))
    throw ConfigError("consistent_point: the eigenvalue floor must be non-negative, got " +
                      format_number(floor));
  Eigen::VectorXd out = phi;
  for (int i = 0; i < links; ++i) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(pseudo_inertia(phi.segment<10>(10 * i)));
    if (es.eigenvalues()[0] >= floor) continue;
    const Eigen::Vector4d lam = es.eigenvalues().cwiseMax(floor);
    const Eigen::Matrix4d J = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
    const Eigen::Matrix3d S = 0.5 * (J.topLeftCorner<3, 3>() + J.topLeftCorner<3, 3>().transpose());
    const Eigen::Matrix3d I = S.trace() * Eigen::Matrix3d::Identity() - S;  // Ī = tr(Σ)𝟙 − Σ
    out.segment<10>(10 * i) << J(3, 3), J(0, 3), J(1, 3), J(2, 3), I(0, 0), I(0, 1), I(0, 2),
        I(1, 1), I(1, 2), I(2, 2);
  }
  return out;
}

}  // namespace hinfcon
