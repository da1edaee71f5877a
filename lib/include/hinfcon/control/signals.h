#pragma once
// The signals of Section III-B that all four of the paper's laws share, (23)–(35) with the
// corrections of paper/NOTES.md, as free functions:
//   θ̃ = θ − θ_d (23)–(24),  θ̇_r¹ = θ̇_d¹ − Λ θ̃¹ (25),  θ̇_r = L θ̇_r¹ (26),  s = θ̇¹ − θ̇_r¹ (27),
//   f̃ = f − f_d with f = Jᵀλ, f_d = Jᵀλ_d (28),  μ̇ = −κ μ − κ f̃ (29),  σ = L s + μ (30),
//   ν = θ̇_r − μ (31),  ν̇ = L θ̈_r¹ + L̇ θ̇_r¹ + κ(μ + f̃) (33), θ̈_r¹ = θ̈_d¹ − Λ(θ̇¹ − θ̇_d¹),
//   Ω1 = Ω1(θ, θ̇, ν̇, ν) (36),  τ_d = −f_d + α f̃ + Ω1ᵀΦ̂1 + v (35)/(72).
#include "hinfcon/control/stabilizer.h"
#include "hinfcon/control/law.h"
#include "hinfcon/scenario/desired.h"

namespace hinfcon {

// Per-instant signals of a paper law (sizes: n joints, r = n − m, p = |Φ1|), all from the
// measured θ̇ and λ.
struct ControllerSignals {
  DesiredState d;
  VecC lambda_d;
  Vec theta_err, s, sigma, mu, nu, nu_dot, f_d, f_err;
  Regressor Omega1;
  Vec v, tau_d, u;
  Mat Rinv;                   // R⁻¹ of the design (K for III and V)
  double q = 0.0, vRv = 0.0;  // q(x) and vᵀRv (VI, VII)
  // τ̇_d estimate of the backlash inverse (filtered, NOTES (59)); 0 otherwise.
  Vec tau_d_dot;
  // The τ_d and τ̇_d that the applied input u was computed for: τ_d, τ̇_d in continuous and
  // sensor modes, the held τ_d(t_k), τ̇_d(t_k) in sampled mode (modes/sampled.h).
  Vec tau_d_u, tau_d_dot_u;
  Vec hold;        // sampled: hold error τ_d(t_k) − τ_d(t); 0 otherwise
  Vec sensor_err;  // sensor: e_s = Jᵀλ − f_m; 0 otherwise
};

// The reference of (25), (27) and NOTES (33) on the independent joints: θ̃ = θ − θ_d, θ̇_r¹,
// θ̈_r¹ and s. `qd` is the velocity the law reads (the measured one).
void reference_signals(const Partition& P, const DesiredState& d, const Vec& q, const Vec& qd,
                       double Lambda, Vec& theta_err, Vec& qr1, Vec& ar1, Vec& s);

// σ = L s + μ (30).
inline Vec sliding_variable(const Mat& L, const Vec& s, const Vec& mu) { return L * s + mu; }
// ν = L θ̇_r¹ − μ (31), (26).
inline Vec reference_velocity(const Mat& L, const Vec& qr1, const Vec& mu) { return L * qr1 - mu; }
// ν̇ of (33) at f̃ = 0: L θ̈_r¹ + L̇ θ̇_r¹ + κ μ; the full ν̇ adds κ f̃.
inline Vec reference_acceleration0(const Mat& L, const Mat& L_dot, const Vec& ar1, const Vec& qr1,
                                   double kappa, const Vec& mu) {
  return L * ar1 + L_dot * qr1 + kappa * mu;
}
// τ_d = −f_d + α f̃ + Ω1ᵀΦ̂1 + v (35), (72).
template <class Phi>
Vec desired_torque(const Vec& f_d, const Vec& f_err, const Regressor& Omega1, const Phi& phi1_hat,
                   const Vec& v, double alpha) {
  return -f_d + alpha * f_err + Omega1.transpose() * phi1_hat + v;
}

}  // namespace hinfcon
