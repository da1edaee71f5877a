#pragma once
// Dead-zone actuator (47), its exact inverse (48)–(50) and the smooth adaptive inverse (53)–(57).
// Per joint i: φ2i = [m_r, −(m_r b_r), m_l, −(m_l b_l)] (56) in regressor coordinates, so that
// τ_d = φ̂2iᵀ ω2i + ε_i (55) with ω2i = [u χ_r, χ_r, u χ_l, χ_l] (57).
#include <Eigen/Core>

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
// (48) exact inverse, u = DZ⁻¹(τ): (τ + m_r b_r)/m_r for τ > 0, (τ + m_l b_l)/m_l for τ < 0, 0 at 0.
double deadzone_inverse(const DeadzoneParams& p, double tau);

// (54) χ_r(τ) = ½(1 + tanh(τ/e0)), χ_l(τ) = ½(1 − tanh(τ/e0)).
double chi_r(double tau, double e0);
double chi_l(double tau, double e0);

// (53): u = (τ_d + (m_r b_r)^)/m̂_r χ_r(τ_d) + (τ_d + (m_l b_l)^)/m̂_l χ_l(τ_d), with
// phi_hat = [m̂_r, −(m_r b_r)^, m̂_l, −(m_l b_l)^] (56).
double smooth_deadzone_inverse(const Eigen::Vector4d& phi_hat, double tau_d, double e0);
// (57): ω2i = [u χ_r(τ_d), χ_r(τ_d), u χ_l(τ_d), χ_l(τ_d)].
Eigen::Vector4d deadzone_regressor(double u, double tau_d, double e0);
// (55): ε_i = τ_d − φ̂2iᵀ ω2i at u = smooth_deadzone_inverse(φ̂, τ_d).
double deadzone_inverse_residual(const Eigen::Vector4d& phi_hat, double tau_d, double e0);

}  // namespace hinfcon
