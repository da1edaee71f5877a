#pragma once
// The true constrained manipulator (1)–(5): the robot with its true parameters Φ1, the
// holonomic constraint Ψ(θ) = 0 with the partition θ = [θ¹; θ²] (9), and the true actuator.
// What is true lives here; what a controller estimates lives in its law (control/).
//
// PlantInstant is the plant at one (θ, θ̇) on the manifold: M, C, G, the Cholesky factor of M and
// the plant's side of the force loop,
//   A λ = −J̇θ̇ − J M⁻¹(τ − h),  A = J M⁻¹ Jᵀ,  h = Cθ̇ + G,
// i.e. λ_plant(τ) = λ_free − B τ with B = A⁻¹ J M⁻¹ (m×n) and λ_free = A⁻¹(J M⁻¹ h − J̇θ̇),
// factored once per instant because the loop solve evaluates it at every trial λ.
#include <Eigen/Cholesky>
#include <memory>

#include "hinfcon/actuator/actuator.h"
#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/control/law.h"
#include "hinfcon/robot/robot_model.h"

namespace hinfcon {

struct Plant {
  std::shared_ptr<const RobotModel> robot;
  std::shared_ptr<const Constraint> constraint;
  Partition partition;
  Actuator actuator;  // ideal unless given

  int dof() const { return robot->dof(); }
  int num_constraints() const { return constraint->num_constraints(); }
  // Throws ConfigError when a part is missing or the sizes disagree.
  void validate() const;
};

// Puts the independent coordinates θ¹ = y[0..r), θ̇¹ = y[r..2r) on the manifold: θ² from
// Ψ(θ¹, θ²) = 0 by Newton from q_guess's θ² (to 1e-13), θ̇² = −J2⁻¹J1θ̇¹ (13), then Ψ, J, J̇ and
// L, L̇ (15). Stops with a NumericalError at time t when J2 is singular (|det J2| below
// singular_tol relative to max(1, |J|)^m: Theorem 1, condition 2), whose flag is kPartitionFlag.
// q_guess is updated to θ.
inline constexpr const char* kPartitionFlag = "constraint partition";
void measure_on_manifold(const Plant& plant, double t, const double* y, double singular_tol,
                         Vec& q_guess, Measurement& m);

class PlantInstant {
 public:
  // At the measurement's (θ, θ̇). NumericalError when M(θ) is not positive definite.
  void compute(const RobotModel& robot, const Measurement& m);
  // (5) with (1): the multiplier the plant produces under torque τ.
  VecC lambda(const Vec& tau) const { return lambda_free_ - B_ * tau; }
  // (1): θ̈ = M⁻¹(τ + Jᵀλ − Cθ̇ − G).
  Vec acceleration(const Vec& tau, const VecC& lambda) const;
  // B = A⁻¹ J M⁻¹: ∂λ_plant/∂τ = −B.
  const MatCN& B() const { return B_; }
  // λ_plant at τ = 0.
  const VecC& lambda_free() const { return lambda_free_; }
  // det A = det J M⁻¹ Jᵀ (> 0 for a full-rank J).
  double det_A() const { return det_A_; }

 private:
  // The instant's linear algebra at compile-time sizes where the arm has them (plant.cpp).
  template <int N, int M>
  void compute_sized(const RobotModel& robot, const Measurement& m);
  template <int N>
  Vec acceleration_sized(const Vec& tau, const VecC& lambda) const;

  Mat chol_L_;  // the Cholesky factor L of M(θ) = L Lᵀ
  MatNC JT_;
  Vec h_;
  MatCN B_;
  VecC lambda_free_;
  double det_A_ = 0.0;
};

}  // namespace hinfcon
