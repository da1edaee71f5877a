#include "hinfcon/actuator/deadzone.h"

#include <cmath>
#include <string>

#include "detail.h"
#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {


void check_width(const char* what, double e0) {
  if (!(e0 > 0.0))
    throw ConfigError(std::string(what) + ": width e0 must be positive, got " + format_number(e0));
}

void check_slopes(const Eigen::Vector4d& phi_hat) {
  if (!(phi_hat[0] > 0.0) || !(phi_hat[2] > 0.0))
    throw ConfigError(
        "smooth dead-zone inverse (53): slope estimates must be positive (65), got m_r = " +
        format_number(phi_hat[0]) + ", m_l = " + format_number(phi_hat[2]));
}

}  // namespace

Eigen::Vector4d DeadzoneParams::phi() const { return {m_r, -m_r * b_r, m_l, -m_l * b_l}; }

void DeadzoneParams::validate(const char* where) const {
  if (!(m_r > 0.0) || !(m_l > 0.0) || !(b_l < 0.0) || !(b_r > 0.0) || !std::isfinite(m_r) ||
      !std::isfinite(m_l) || !std::isfinite(b_r) || !std::isfinite(b_l))
    throw ConfigError(
        std::string(where) + ": dead-zone (47) needs m_r, m_l > 0 and b_l < 0 < b_r, got m_r = " +
        format_number(m_r) + ", b_r = " + format_number(b_r) + ", m_l = " + format_number(m_l) + ", b_l = " + format_number(b_l));
}

double deadzone(const DeadzoneParams& p, double u) {
  return deadzone(p.m_r, p.b_r, p.m_l, p.b_l, u);
}

double deadzone_inverse(const DeadzoneParams& p, double tau) {
  if (tau > 0.0) return (tau + p.m_r * p.b_r) / p.m_r;  // (48), σ_r(τ) = 1 (49)
  if (tau < 0.0) return (tau + p.m_l * p.b_l) / p.m_l;  // (48), σ_l(τ) = 1 (49)
  return 0.0;
}

// (54) written as ½(1 ± tanh x) = 1/(1 + e^{∓2x}): the same function, but the small tail keeps its
// relative precision where 1 − tanh x would cancel to zero.
double chi_r(double tau, double e0) {
  check_width("chi_r (54)", e0);
  return chi_r_of(tau, e0);
}

double chi_l(double tau, double e0) {
  check_width("chi_l (54)", e0);
  return chi_l_of(tau, e0);
}

double smooth_deadzone_inverse(const Eigen::Vector4d& phi_hat, double tau_d, double e0) {
  check_slopes(phi_hat);
  check_width("chi_r (54)", e0);
  return smooth_deadzone_inverse_of(phi_hat, tau_d, e0);
}

double smooth_deadzone_inverse_derivative(const Eigen::Vector4d& phi_hat, double tau_d,
                                          double e0) {
  check_slopes(phi_hat);
  check_width("chi_r (54)", e0);
  return smooth_deadzone_inverse_derivative_of(phi_hat, tau_d, e0);  // d/dτ_d (53)
}

double smooth_deadzone_inverse(const Eigen::Vector4d& phi_hat, double tau_d, double e0,
                               double& derivative) {
  check_slopes(phi_hat);
  check_width("chi_r (54)", e0);
  return smooth_deadzone_inverse_and_derivative_of(phi_hat, tau_d, e0, derivative);
}

double deadzone_slope(const DeadzoneParams& p, double u) {
  if (u >= p.b_r) return p.m_r;  // the branches of deadzone() (47)
  if (u <= p.b_l) return p.m_l;
  return 0.0;
}

Eigen::Vector4d deadzone_regressor(double u, double tau_d, double e0) {
  const double cr = chi_r(tau_d, e0), cl = chi_l(tau_d, e0);
  return {u * cr, cr, u * cl, cl};  // (57)
}

double deadzone_inverse_residual(const Eigen::Vector4d& phi_hat, double tau_d, double e0) {
  const double u = smooth_deadzone_inverse(phi_hat, tau_d, e0);
  return tau_d - phi_hat.dot(deadzone_regressor(u, tau_d, e0));  // (55)
}

double deadzone_disturbance(const DeadzoneParams& p, const Eigen::Vector4d& phi_hat, double u,
                            double tau_d, double e0) {
  return deadzone(p, u) - tau_d - deadzone_regressor(u, tau_d, e0).dot(p.phi() - phi_hat);  // (69)
}

Box deadzone_phi2_box(int joints, const Eigen::Vector2d& slope, const Eigen::Vector2d& mb_r,
                      const Eigen::Vector2d& mb_l) {
  // (56): [m̂_r, −(m_r b_r)^, m̂_l, −(m_l b_l)^]
  return detail::per_joint_box("dead-zone projection box", joints, slope[0],
                               Eigen::Vector4d(slope[0], -mb_r[1], slope[0], -mb_l[1]),
                               Eigen::Vector4d(slope[1], -mb_r[0], slope[1], -mb_l[0]));
}

}  // namespace hinfcon
