#pragma once
// The H∞ norm ‖G‖∞ = sup_ω σ_max(G(jω)) of a stable linear system, G(s) = C (sI − A)⁻¹ B + D,
// computed independently of any simulation by Hamiltonian-matrix bisection (Boyd, Balakrishnan &
// Kabamba 1989) with the frequency-refined lower bound of Bruinsma & Steinbuch (1990).
//
// For γ > σ_max(D), γ is a singular value of G(jω) iff jω is an eigenvalue of
//   H(γ) = [ A + B R⁻¹DᵀC        B R⁻¹Bᵀ          ]      R = γ² I − DᵀD,
//          [ −Cᵀ(I + D R⁻¹Dᵀ)C   −(A + B R⁻¹DᵀC)ᵀ ],
// so γ > ‖G‖∞ iff H(γ) has no purely imaginary eigenvalue. Starting from a lower bound γ_lb (D,
// ω = 0 and the most resonant pole), each step tests γ = (1 + 2 tol) γ_lb: the imaginary
// eigenvalues jω_i cut the axis into intervals; σ_max at their midpoints raises γ_lb. When no
// midpoint exceeds γ (in particular when there are no crossings) γ is an upper bound, and the
// midpoint (1 + tol) γ_lb of [γ_lb, γ] is returned: relative error ≤ tol. The iteration converges
// quadratically.
#include "hinfcon/analysis/gain/linear_system.h"

namespace hinfcon::gain {

struct HinfNormOptions {
  double rel_tol = 1e-10;  // relative accuracy of the returned norm, in (0, 0.1]
  int max_iterations = 100;
};

struct HinfNorm {
  double norm = 0.0;  // the midpoint of [lower, upper]
  // lower = σ_max(G(jω)) at peak_frequency; upper = (1 + 2 tol) lower, certified by H(upper)
  // having no imaginary eigenvalue (within the detection tolerance of hinf_norm.cpp).
  double lower = 0.0, upper = 0.0;
  // A frequency (rad/s) at which σ_max(G(jω)) ≥ norm / (1 + tol); +inf when the supremum is
  // approached as ω → ∞ (the norm is σ_max(D)).
  double peak_frequency = 0.0;
  int iterations = 0;  // Hamiltonian eigenvalue problems solved
};

// Throws ConfigError "the H∞ norm is infinite: A has an eigenvalue with real part ≥ 0: λ = …"
// when A is not Hurwitz (real part ≥ −100 ε ‖A‖, so that round-off cannot hide an eigenvalue on
// the axis), and NumericalError when the bisection does not converge in max_iterations.
HinfNorm hinf_norm(const LinearSystem& sys, const HinfNormOptions& options = {});

// σ_max(G(jω)); ω = +inf gives σ_max(D).
double max_singular_value(const LinearSystem& sys, double omega);

}  // namespace hinfcon::gain
