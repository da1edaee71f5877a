#include "hinfcon/actuator/backlash.h"

#include <cmath>
#include <string>

#include "detail.h"
#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/common/error.h"

namespace hinfcon {


Eigen::Vector3d BacklashParams::phi() const { return {m, -m * b_r, -m * b_l}; }

void BacklashParams::validate(const char* where) const {
  if (!(m > 0.0) || !(b_l < 0.0) || !(b_r > 0.0) || !std::isfinite(m) || !std::isfinite(b_r) ||
      !std::isfinite(b_l))
    throw ConfigError(std::string(where) +
                      ": backlash (51) needs m > 0 and b_l < 0 < b_r, got m = " + format_number(m) +
                      ", b_r = " + format_number(b_r) + ", b_l = " + format_number(b_l));
}

double backlash_step(const BacklashParams& p, double tau_prev, double u) {
  return backlash_step(p.m, p.b_r, p.b_l, tau_prev, u);
}

double backlash_relaxed_rate(const BacklashParams& p, double tau, double u, double relax) {
  if (!(relax > 0.0))
    throw ConfigError("backlash relaxation: time constant must be positive, got " + format_number(relax));
  return (backlash_step(p, tau, u) - tau) / relax;
}

double backlash_inverse_step(const BacklashParams& p, double u_prev, double tau, double tau_dot) {
  // (52): on the right branch while τ rises, on the left branch while it falls; a reversal jumps u
  // across the gap b_r − b_l, which these two cases already give; τ̇ = 0 holds u.
  if (tau_dot > 0.0) return (tau + p.m * p.b_r) / p.m;
  if (tau_dot < 0.0) return (tau + p.m * p.b_l) / p.m;
  return u_prev;
}

double smooth_backlash_inverse(const Eigen::Vector3d& phi_hat, double tau_d, double tau_d_dot,
                               double e0) {
  if (!(phi_hat[0] > 0.0))
    throw ConfigError(
        "smooth backlash inverse (59): slope estimate must be positive (65), got m = " +
        format_number(phi_hat[0]));
  // (59) with (m b_r)^ = −φ̂[1], (m b_l)^ = −φ̂[2] (61), switching on τ̇_d (paper/NOTES.md).
  return (tau_d - phi_hat[1] * chi_r(tau_d_dot, e0) - phi_hat[2] * chi_l(tau_d_dot, e0)) /
         phi_hat[0];
}

Eigen::Vector3d backlash_regressor(double u, double tau_d_dot, double e0) {
  return {u, chi_r(tau_d_dot, e0), chi_l(tau_d_dot, e0)};  // (62)
}

double backlash_disturbance(const BacklashParams& p, const Eigen::Vector3d& phi_hat, double tau,
                            double u, double tau_d, double tau_d_dot, double e0) {
  return tau - tau_d - backlash_regressor(u, tau_d_dot, e0).dot(p.phi() - phi_hat);  // (69)
}

Box backlash_phi2_box(int joints, const Eigen::Vector2d& slope, const Eigen::Vector2d& mb_r,
                      const Eigen::Vector2d& mb_l) {
  // (61): [m̂, −(m b_r)^, −(m b_l)^]
  return detail::per_joint_box("backlash projection box", joints, slope[0],
                               Eigen::Vector3d(slope[0], -mb_r[1], -mb_l[1]),
                               Eigen::Vector3d(slope[1], -mb_r[0], -mb_l[0]));
}

}  // namespace hinfcon
