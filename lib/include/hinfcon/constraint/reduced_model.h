#pragma once
// The partition θ = [θ¹; θ²] (9), L(θ) (15), L̇, and the reduced model (19)–(22).
#include <vector>

#include <Eigen/LU>

#include "hinfcon/constraint/constraint.h"
#include "hinfcon/robot/robot_model.h"

namespace hinfcon {

// Indices of θ¹ (independent, n − m) and θ² (dependent, m) in the joint vector. J2 = J(:, dependent).
struct Partition {
  std::vector<int> independent;
  std::vector<int> dependent;

  // Checks that the two index sets partition {0, …, n−1} with |dependent| = m.
  void validate(int n, int m) const;
};

// The partition that maximises the smallest singular value of J2 at J (all C(n, m) choices).
Partition best_partition(const MatCN& J);

// Solves A x = b for a small square A (m×m, m ≤ kMaxConstraints: J2, J M⁻¹ Jᵀ, the loop
// Jacobian). A single constraint, the common case, is one division; larger systems use Eigen's
// partial-pivoting LU, whose set-up costs more than the arithmetic at these sizes. Like the LU, a
// singular A gives non-finite results, not an error.
class SmallSolver {
 public:
  explicit SmallSolver(const MatC& A);
  VecC solve(const VecC& b) const;
  MatCN solve(const MatCN& b) const;
  double determinant() const;

 private:
  Eigen::Index n_ = 0;
  double a_ = 0.0;  // n_ == 1
  Eigen::PartialPivLU<MatC> lu_;
};

// Gathers J1 = ∂Ψ/∂θ¹ and J2 = ∂Ψ/∂θ² (10).
void split_jacobian(const Partition& P, const MatCN& J, MatCN& J1, MatC& J2);

// L (15) and L̇ in the original joint order: rows of θ¹ are I, rows of θ² are X = −J2⁻¹J1,
// and Ẋ = −J2⁻¹(J̇1 + J̇2 X) from differentiating J2 X = −J1. L is n×(n−m). Throws
// NumericalError(time unknown, passed as t) when J2 is singular to working precision.
void lagrangian_basis(const Partition& P, const ConstraintEval& c, Mat& L, Mat& L_dot);

// (20)–(22): M1 = LᵀML, C1 = Lᵀ(M L̇ + C L), G1 = LᵀG.
struct ReducedModel {
  Mat M1, C1;
  Vec G1;
};
void reduced_model(const Mat& L, const Mat& L_dot, const Mat& M, const Mat& C, const Vec& G,
                   ReducedModel& out);

// Solves Ψ(θ¹, θ²) = 0 for θ² by Newton with θ¹ fixed, starting from q's θ² (which is
// overwritten). Returns the number of iterations; throws ConfigError if it does not converge to
// |Ψ| ≤ tol within max_iter iterations (the configuration is off the manifold's reach or J2 is
// singular).
int solve_dependent(const Constraint& c, const Partition& P, Vec& q, double tol = 1e-13,
                    int max_iter = 30);
// The same, also returning J = ∂Ψ/∂θ at the solution (the last evaluation of the iteration).
int solve_dependent(const Constraint& c, const Partition& P, Vec& q, MatCN& J,
                    double tol = 1e-13, int max_iter = 30);

// θ̇² = −J2⁻¹J1 θ̇¹ (13): fills the dependent velocities of qd from its independent ones.
void dependent_velocity(const Partition& P, const MatCN& J, Vec& qd);

}  // namespace hinfcon
