#pragma once
// The linear check case of the worst-case search: ẋ = A x + B w, z = C x + D w, x(0) = 0, driven
// by a disturbance of a DisturbanceBasis and simulated exactly (up to round-off):
//
//   pwc:      on each interval w is constant, so with F = [A B; 0 0], H = [C D] and
//             s_k = [x_k; u_k],  x_{k+1} = Φ x_k + Γ u_k,  ∫‖z‖² over the interval = s_kᵀ W s_k,
//             where e^{FΔ} = [Φ Γ; 0 I] and W = ∫₀^Δ e^{Fᵀt} HᵀH e^{Ft} dt. The energy is summed
//             forward; the gradient comes from the discrete adjoint (one backward sweep), so an
//             evaluation costs O(K (n + m)²) and nothing of size K² is stored.
//   fourier:  each harmonic is the state of an undamped oscillator, so the system plus its
//             exosystem is autonomous, ṡ = F s, s(0) = [0; S c]; the energy is cᵀQ c with
//             Q = Sᵀ [∫₀ᵀ e^{Fᵀt} HᵀH e^{Ft} dt]_ξξ S (+ LᵀP L for the storage, x(T) = L c),
//             assembled once; the gradient is 2Q c.
//
// The Gramian pairs (e^{Fτ}, ∫₀^τ e^{Fᵀt}HᵀH e^{Ft} dt) come from Van Loan's block exponential
// (Eigen's Padé scaling-and-squaring) on τ/2^N with ‖F‖τ/2^N ≤ 1/2, then N doublings
// W(2s) = W(s) + Φ(s)ᵀW(s)Φ(s), Φ(2s) = Φ(s)²: Van Loan over a long τ would multiply e^{−Fᵀτ}
// (growing) by e^{Fτ} (decaying) and lose every digit.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "hinfcon/analysis/gain/linear_system.h"
#include "hinfcon/analysis/worstcase/disturbed_system.h"

namespace hinfcon::worstcase {

// e^{Fτ} and ∫₀^τ e^{Fᵀt} M e^{Ft} dt for a symmetric M, as described above (τ > 0).
void exp_and_gramian(const Eigen::MatrixXd& F, const Eigen::MatrixXd& M, double tau,
                     Eigen::MatrixXd& exp_F, Eigen::MatrixXd& gramian);

// The default basis of a linear system's search (`hinfcon worst-case --linear FILE` without
// --basis): Fourier harmonics placed around the frequency ω_p of the H∞ norm's peak, which the
// Hamiltonian bisection already returns (gain::HinfNorm::peak_frequency).
//   horizon   T = max(kPeakWidths / d, kPeakPeriods · 2π/ω_p), d = min_i |λ_i(A) − jω_p| the
//             distance from the peak to the nearest pole (for a resonance ≈ ζω_n, the half width
//             of the peak). On [0, T] from x(0) = 0 an input concentrated within π/T of ω_p falls
//             short of ‖G‖∞² by about (π/(T d))² (the peak's curvature): 0.4 % of the ratio at
//             kPeakWidths = 50. `horizon` > 0 replaces the rule.
//   terms     K per channel (default kPeakTerms), harmonics from h₀ = max(0, h_p − ⌊K/4⌋) on,
//             h_p = round(ω_p T / 2π), i.e. about K/2 harmonics (cos and sin) centred on ω_p,
//             ±K/4 harmonics = ±(K/4)(2π/T) rad/s, a few peak widths d.
// A peak at ω_p = 0 starts the basis with the constant; a norm approached only as ω → ∞
// (σ_max(D), peak_frequency = +inf) has no frequency to place a basis at: then the basis is
// piecewise constant, K = 40 on T = 50 s (or `horizon`), the closed loop's default.
// Throws ConfigError for an A with an eigenvalue on the peak (d = 0: the norm is infinite).
inline constexpr double kPeakWidths = 50.0;
inline constexpr double kPeakPeriods = 20.0;
inline constexpr int kPeakTerms = 16;
DisturbanceBasis peak_basis(const gain::LinearSystem& system, double peak_frequency,
                            int terms = kPeakTerms, double horizon = 0.0);

class LinearResponse final : public DisturbedSystem {
 public:
  // Throws ConfigError when the system is invalid or the basis does not have one channel per
  // input of B. `name` (e.g. the file) appears in describe().
  LinearResponse(gain::LinearSystem system, const DisturbanceBasis& basis, std::string name);
  ~LinearResponse() override;

  const gain::LinearSystem& system() const { return system_; }

  struct Precomputed;  // the exact per-interval or whole-horizon matrices (linear_response.cpp)

 private:
  bool DoHasGradient() const override { return true; }
  std::string DoDescribe() const override;
  std::unique_ptr<ResponseEvaluator> DoMakeEvaluator() const override;

  gain::LinearSystem system_;
  std::string name_;
  std::unique_ptr<const Precomputed> pre_;
};

}  // namespace hinfcon::worstcase
