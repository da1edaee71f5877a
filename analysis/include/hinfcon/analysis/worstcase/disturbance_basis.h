#pragma once
// A finite-dimensional family of disturbances w: [0, T] → R^channels, w(t) = Σ_j c_j φ_j(t),
// with basis functions orthonormal in L²(0, T), so that ∫₀ᵀ ‖w‖² dt = ‖c‖² exactly.
//
// Coefficient layout: c[ch · K + k] multiplies term k of channel ch (one scalar function per
// term, acting on that channel only).
//   pwc:      φ_k = 1/√Δ on [kΔ, (k+1)Δ), Δ = T/K (the last interval closed at T).
//   fourier:  harmonics h of ω₁ = 2π/T from first_harmonic on, in the order
//             [1/√T if h = 0], √(2/T) cos(hω₁t), √(2/T) sin(hω₁t), (h+1) …, K terms in all.
#include <Eigen/Core>
#include <string>

namespace hinfcon::worstcase {

enum class BasisKind { kPiecewiseConstant, kFourier };
// "pwc" | "fourier"; throws ConfigError naming the known kinds for anything else.
BasisKind parse_basis_kind(const std::string& name);
const char* basis_kind_name(BasisKind kind);

struct DisturbanceBasis {
  BasisKind kind = BasisKind::kPiecewiseConstant;
  int channels = 1;
  int terms = 0;           // K, per channel
  double horizon = 0.0;    // T, s
  int first_harmonic = 0;  // fourier only

  // Throws ConfigError, e.g. "disturbance basis: K: expected at least 1 term per channel, got 0".
  void validate() const;
  int size() const { return channels * terms; }
  double interval() const { return horizon / terms; }  // Δ of pwc
  double fundamental() const;                          // ω₁ = 2π/T, rad/s
  // The harmonic h and the kind (0: constant, 1: cos, 2: sin) of Fourier term k.
  void fourier_term(int k, int& harmonic, int& kind) const;
  // φ_k(t) of one channel's term k.
  double term(int k, double t) const;
  // w(t) for coefficients c (size()).
  void evaluate(const Eigen::VectorXd& c, double t, Eigen::Ref<Eigen::VectorXd> w) const;
};

}  // namespace hinfcon::worstcase
