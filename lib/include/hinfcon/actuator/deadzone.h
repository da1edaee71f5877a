#pragma once
// Dead-zone actuator (47), its exact inverse (48)–(50) and the smooth adaptive inverse (53)–(57).
// Per joint i: φ2i = [m_r, −(m_r b_r), m_l, −(m_l b_l)] (56) in regressor coordinates, so that
// τ_d = φ̂2iᵀ ω2i + ε_i (55) with ω2i = [u χ_r, χ_r, u χ_l, χ_l] (57).
#include <Eigen/Core>

#include "hinfcon/actuator/projection.h"

namespace hinfcon {

struct DeadzoneParams {
  double m_r = 1.0, b_r = 0.0, m_l = 1.0, b_l = 0.0;  // (47): b_l < 0 < b_r, m_r, m_l > 0

  // φ2i of (56) for the true parameters: [m_r, −m_r b_r, m_l, −m_l b_l].
  Eigen::Vector4d phi() const;
  // Throws ConfigError (naming `where`) unless b_l < 0 < b_r and both slopes are positive.
  void validate(const char* where) const;
};

// (47) τ = DZ(u).
double deadzone(const DeadzoneParams& p, double u);
// (48) exact inverse, u = DZ⁻¹(τ): (τ + m_r b_r)/m_r for τ > 0, (τ + m_l b_l)/m_l for τ < 0, 0 at
// 0.
double deadzone_inverse(const DeadzoneParams& p, double tau);

// (54) χ_r(τ) = ½(1 + tanh(τ/e0)), χ_l(τ) = ½(1 − tanh(τ/e0)).
double chi_r(double tau, double e0);
double chi_l(double tau, double e0);

// (53): u = (τ_d + (m_r b_r)^)/m̂_r χ_r(τ_d) + (τ_d + (m_l b_l)^)/m̂_l χ_l(τ_d), with
// phi_hat = [m̂_r, −(m_r b_r)^, m̂_l, −(m_l b_l)^] (56).
double smooth_deadzone_inverse(const Eigen::Vector4d& phi_hat, double tau_d, double e0);
// d/dτ_d of (53), with χ_r' = (2/e0) χ_r χ_l = −χ_l':
//   χ_r/m̂_r + χ_l/m̂_l + ((τ_d + (m_r b_r)^)/m̂_r − (τ_d + (m_l b_l)^)/m̂_l)(2/e0) χ_r χ_l.
double smooth_deadzone_inverse_derivative(const Eigen::Vector4d& phi_hat, double tau_d, double e0);
// Both at once, (53) returned and its d/dτ_d in `derivative`, from one evaluation of χ_r and χ_l:
// the force loop's Newton solve asks for both at every trial λ (control/adaptive_law.cpp). The
// same expressions in the same order as the two functions above, so the same bits.
double smooth_deadzone_inverse(const Eigen::Vector4d& phi_hat, double tau_d, double e0,
                               double& derivative);

// (53), (54) and d/dτ_d of (53) for any scalar T with exp (double, an interval, a dual number):
// the functions above are these at T = double, after checking their arguments.
template <class T>
T chi_r_of(const T& tau, double e0) {
  using std::exp;
  return T(1.0) / (T(1.0) + exp(T(-2.0) * tau / T(e0)));
}
template <class T>
T chi_l_of(const T& tau, double e0) {
  using std::exp;
  return T(1.0) / (T(1.0) + exp(T(2.0) * tau / T(e0)));
}
template <class T>
T smooth_deadzone_inverse_of(const Eigen::Vector4d& phi_hat, const T& tau_d, double e0) {
  // (53) with (m_r b_r)^ = −φ̂[1], (m_l b_l)^ = −φ̂[3] (56).
  return (tau_d - T(phi_hat[1])) / T(phi_hat[0]) * chi_r_of(tau_d, e0) +
         (tau_d - T(phi_hat[3])) / T(phi_hat[2]) * chi_l_of(tau_d, e0);
}
// (53) returned and d/dτ_d of it in `derivative`, from one evaluation of χ_r, χ_l; (53) in the
// same order of operations as smooth_deadzone_inverse_of.
template <class T>
T smooth_deadzone_inverse_and_derivative_of(const Eigen::Vector4d& phi_hat, const T& tau_d,
                                            double e0, T& derivative) {
  const T cr = chi_r_of(tau_d, e0), cl = chi_l_of(tau_d, e0);
  const T ar = (tau_d - T(phi_hat[1])) / T(phi_hat[0]), al = (tau_d - T(phi_hat[3])) / T(phi_hat[2]);
  derivative = cr / T(phi_hat[0]) + cl / T(phi_hat[2]) + (ar - al) * T(2.0 / e0) * cr * cl;
  return ar * cr + al * cl;
}
template <class T>
T smooth_deadzone_inverse_derivative_of(const Eigen::Vector4d& phi_hat, const T& tau_d,
                                        double e0) {
  T derivative;
  smooth_deadzone_inverse_and_derivative_of(phi_hat, tau_d, e0, derivative);
  return derivative;
}
// dτ/du of (47): m_r for u ≥ b_r, m_l for u ≤ b_l, 0 inside the dead band (at a kink, the slope
// of the branch deadzone() takes there).
double deadzone_slope(const DeadzoneParams& p, double u);
// (57): ω2i = [u χ_r(τ_d), χ_r(τ_d), u χ_l(τ_d), χ_l(τ_d)].
Eigen::Vector4d deadzone_regressor(double u, double tau_d, double e0);
// (55): ε_i = τ_d − φ̂2iᵀ ω2i at u = smooth_deadzone_inverse(φ̂, τ_d).
double deadzone_inverse_residual(const Eigen::Vector4d& phi_hat, double tau_d, double e0);

// (47) for any scalar type T (double or ceres::Jet, for identification): the same branches as
// deadzone(p, u) with the parameters as scalars.
template <class T>
T deadzone(const T& m_r, const T& b_r, const T& m_l, const T& b_l, const T& u) {
  if (u >= b_r) return m_r * (u - b_r);
  if (u <= b_l) return m_l * (u - b_l);
  return T(0.0);
}

// The residual d_i of (69) for one joint, computable when the true actuator p is known
// (simulation): d = τ − τ_d − ω2ᵀ(φ2 − φ̂2) with τ = DZ(u) and ω2 = ω2(u, τ_d) (57). Equal to
// (64) with the true φ2 (paper/NOTES.md): d = DZ(u) − φ2ᵀω2 − ε. `u` is the command actually
// applied (the smooth inverse of τ_d in continuous time, a held value in a sampled loop).
double deadzone_disturbance(const DeadzoneParams& p, const Eigen::Vector4d& phi_hat, double u,
                            double tau_d, double e0);

// The projection box for Φ̂2 = [φ̂21; …; φ̂2n] (68) of `joints` dead-zone joints, in the
// coordinates of (56): every slope m̂ in `slope`, every (m_r b_r)^ in `mb_r`, every (m_l b_l)^ in
// `mb_l` (each a [lower, upper] pair), so the components −(m b)^ get the negated, swapped range.
// Throws ConfigError unless the slope range is strictly positive (65) and every range has
// lower < upper.
Box deadzone_phi2_box(int joints, const Eigen::Vector2d& slope, const Eigen::Vector2d& mb_r,
                      const Eigen::Vector2d& mb_l);

}  // namespace hinfcon
