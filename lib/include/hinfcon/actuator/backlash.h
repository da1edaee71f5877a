#pragma once
// Backlash actuator (51) as a play operator with output memory, its exact inverse (52) and the
// smooth adaptive inverse (59)–(62). Per joint: φ2i = [m, −(m b_r), −(m b_l)] (61) in regressor
// coordinates, τ_d = φ̂2iᵀ ω2i (60) with ω2i = [u, χ_r, χ_l] (62), where the smooth switches act on
// the direction of change of the desired torque, χ(τ̇_d) (paper/NOTES.md correction of (59)).
#include <Eigen/Core>

#include "hinfcon/actuator/projection.h"

namespace hinfcon {

struct BacklashParams {
  double m = 1.0, b_r = 0.0, b_l = 0.0;  // (51): b_l < 0 < b_r, m > 0

  // φ2i of (61) for the true parameters: [m, −m b_r, −m b_l].
  Eigen::Vector3d phi() const;
  void validate(const char* where) const;
};

// The play operator in discrete form (exact for a piecewise-monotone input between samples):
// the new output for input u given the previous output tau_prev,
//   τ = clamp(tau_prev, m(u − b_r), m(u − b_l)).
// Rate independent; the output stays between the two branches m(u − b_r) ≤ τ ≤ m(u − b_l).
double backlash_step(const BacklashParams& p, double tau_prev, double u);

// Continuous-time realisation used inside the ODE simulator (the output memory τ is a state):
//   τ̇ = (clamp(τ, m(u − b_r), m(u − b_l)) − τ) / relax,
// a first-order relaxation onto the play operator's band with time constant `relax` (s). Along
// any input, |τ − BL(u)| ≤ relax · m · sup|u̇| (tested); relax → 0 recovers (51).
// Why it holds: the band's edges move at speed m|u̇|, and τ approaches an edge it lags behind at
// rate (distance)/relax, so the lag never exceeds relax · m · sup|u̇|; inside the band τ̇ = 0,
// exactly as (51) keeps τ(t−). On a ramp the lag tends to relax · m · |u̇|, so the bound is sharp.
// The right-hand side is Lipschitz in (τ, u) (no events to locate); relax must be positive.
double backlash_relaxed_rate(const BacklashParams& p, double tau, double u, double relax);

// (52): exact inverse for a desired torque path: given the previous command u_prev and the new
// desired torque tau (and its direction of change tau_dot), the command u that makes the play
// operator output tau.
double backlash_inverse_step(const BacklashParams& p, double u_prev, double tau, double tau_dot);

// (59) with the NOTES correction: u = (τ_d + (m b_r)^ χ_r(τ̇_d) + (m b_l)^ χ_l(τ̇_d)) / m̂, with
// phi_hat = [m̂, −(m b_r)^, −(m b_l)^] (61) and χ from deadzone.h (54) with width e0.
double smooth_backlash_inverse(const Eigen::Vector3d& phi_hat, double tau_d, double tau_d_dot,
                               double e0);
// (62): ω2i = [u, χ_r(τ̇_d), χ_l(τ̇_d)].
Eigen::Vector3d backlash_regressor(double u, double tau_d_dot, double e0);

// The play operator step for any scalar type T (double or ceres::Jet, for identification): the
// same clamp as backlash_step(p, tau_prev, u) with the parameters as scalars.
template <class T>
T backlash_step(const T& m, const T& b_r, const T& b_l, const T& tau_prev, const T& u) {
  const T lo = m * (u - b_r), hi = m * (u - b_l);
  if (tau_prev < lo) return lo;
  if (tau_prev > hi) return hi;
  return tau_prev;
}

// The residual d_i of (69) for one joint, computable when the true actuator p is known
// (simulation): d = τ − τ_d − ω2ᵀ(φ2 − φ̂2) with ω2 = ω2(u, τ̇_d) (62), where τ is the actuator's
// actual output (its state) and u the command applied. With u the smooth inverse of τ_d, (60)
// holds exactly (ε = 0) and d = τ − φ2ᵀω2, (64) with the true φ2 (paper/NOTES.md).
double backlash_disturbance(const BacklashParams& p, const Eigen::Vector3d& phi_hat, double tau,
                            double u, double tau_d, double tau_d_dot, double e0);

// The projection box for Φ̂2 = [φ̂21; …; φ̂2n] (68) of `joints` backlash joints, in the
// coordinates of (61): every slope m̂ in `slope`, every (m b_r)^ in `mb_r`, every (m b_l)^ in
// `mb_l`, so the components −(m b)^ get the negated, swapped range. Throws ConfigError unless the
// slope range is strictly positive (65) and every range has lower < upper.
Box backlash_phi2_box(int joints, const Eigen::Vector2d& slope, const Eigen::Vector2d& mb_r,
                      const Eigen::Vector2d& mb_l);

}  // namespace hinfcon
