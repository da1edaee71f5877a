#pragma once
// A linear time-invariant system  ẋ = A x + B w,  z = C x + D w,  x(0) = 0, the plain check case
// of the L²-gain tools: its true L² gain from w to z is the H∞ norm of G(s) = C (sI − A)⁻¹ B + D.
//
// File format (TOML): every matrix is an array of rows, every entry a finite number.
//
//   # G(s) = 1 / (s² + 0.1 s + 1): ‖G‖∞ = 1 / (2ζ√(1 − ζ²)) = 10.012523486435 at ζ = 0.05
//   A = [[0, 1], [-1, -0.1]]     # n×n, n ≥ 1
//   B = [[0], [1]]               # n×m, m ≥ 1 disturbance channels
//   C = [[1, 0]]                 # p×n, p ≥ 1 outputs
//   D = [[0]]                    # p×m, optional (zero)
//   P = [[0, 0], [0, 0]]         # n×n symmetric, optional: terminal storage V(x) = xᵀP x
//
// P, when given, adds V(x(T)) to the output energy of a finite-horizon run (the dissipation
// inequality ∫‖z‖² + V(x(T)) − V(x(0)) ≤ γ² ∫‖w‖² with x(0) = 0); it does not enter the H∞ norm.
#include <Eigen/Core>
#include <string>

namespace hinfcon::gain {

struct LinearSystem {
  Eigen::MatrixXd A, B, C, D;
  Eigen::MatrixXd P;  // terminal storage weight; empty when not given

  int states() const { return static_cast<int>(A.rows()); }
  int inputs() const { return static_cast<int>(B.cols()); }
  int outputs() const { return static_cast<int>(C.rows()); }
  bool has_storage() const { return P.size() > 0; }

  // Throws ConfigError "<what>: <field>: expected …, got …" for inconsistent sizes, an empty
  // system or a non-finite entry (`what` names the source, e.g. the file).
  void validate(const std::string& what) const;
};

// Reads and validates a system file; errors are one line "<path>:<line>: <field>: <what>".
LinearSystem read_linear_system(const std::string& path);
// The same from TOML text; `source` names it in messages.
LinearSystem parse_linear_system(const std::string& text, const std::string& source);

}  // namespace hinfcon::gain
