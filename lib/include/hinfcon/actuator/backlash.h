#pragma once
// Backlash actuator (51) as a play operator with output memory, its exact inverse (52) and the
// smooth adaptive inverse (59)–(62). Per joint: φ2i = [m, −(m b_r), −(m b_l)] (61) in regressor
// coordinates, τ_d = φ̂2iᵀ ω2i (60) with ω2i = [u, χ_r, χ_l] (62), where the smooth switches act on
// the direction of change of the desired torque, χ(τ̇_d) (paper/NOTES.md correction of (59)).
#include <Eigen/Core>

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

}  // namespace hinfcon
