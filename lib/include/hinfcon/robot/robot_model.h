#pragma once
// Runtime interface of a rigid manipulator with rotational joints, (1) and (8):
//   M(θ) θ̈ + C(θ, θ̇) θ̇ + G(θ) = τ + f,    M a + C b + G = Ω1(θ, θ̇, a, b)ᵀ Φ1.
// Concrete models write their maths once as templates on the scalar (see planar2.h) and
// implement the protected Do… hooks; the public calls check sizes and forward (Drake style).
#include <string>
#include <vector>

#include "hinfcon/common/types.h"

namespace hinfcon {

class RobotMathsVisitor;  // maths_visitor.h

// End-effector kinematics in the task space (dimension 2 for planar arms, 3 for spatial ones):
// position p(θ), Jacobian Jp = ∂p/∂θ and its time derivative J̇p = Σ_k ∂Jp/∂θ_k θ̇_k.
struct TaskKinematics {
  Vec3 p = Vec3::Zero();
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDof> Jp;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDof> Jp_dot;
};

class RobotModel {
 public:
  virtual ~RobotModel() = default;

  virtual std::string name() const = 0;
  int dof() const { return dof_; }
  int num_params() const { return static_cast<int>(parameters_.size()); }
  // 2 for a planar arm (p = [x, y, 0]), 3 for a spatial one.
  int task_dim() const { return task_dim_; }
  // The true rigid-body parameters Φ1 of (8), and a short name for each.
  const ParamVec& parameters() const { return parameters_; }
  const std::vector<std::string>& parameter_names() const { return parameter_names_; }
  // What the model accepted but is physically inconsistent (a massless link, an inertia breaking
  // the triangle inequality, ...), one line each, for callers to print; empty when consistent.
  const std::vector<std::string>& warnings() const { return warnings_; }

  // M(θ), symmetric positive definite (Property 1).
  void mass_matrix(const Vec& q, Mat& M) const;
  // C(θ, θ̇) from the Christoffel symbols of M, so Ṁ − 2C is skew (Property 2).
  void coriolis(const Vec& q, const Vec& qd, Mat& C) const;
  void gravity(const Vec& q, Vec& G) const;
  // (8): the p×n regressor with Ω1ᵀ Φ1 = M a + C(θ, θ̇) b + G.
  void regressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b, Regressor& Omega1) const;
  // M(θ; Φ) for any parameter vector Φ (for instance the estimate M̂ from Φ̂1), from the linearity
  // of (8) in a: column j is Ω1(θ, 0, e_j, 0)ᵀΦ − Ω1(θ, 0, 0, 0)ᵀΦ.
  void mass_matrix_for(const ParamVec& phi, const Vec& q, Mat& M) const;
  void kinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const;
  // Hands the robot's templated maths to an analysis (maths_visitor.h); a robot without them
  // calls visitor.unsupported(*this).
  void accept(RobotMathsVisitor& visitor) const { DoAccept(visitor); }

 protected:
  RobotModel(int dof, int task_dim, ParamVec parameters, std::vector<std::string> names);
  virtual void DoMassMatrix(const Vec& q, Mat& M) const = 0;
  virtual void DoCoriolis(const Vec& q, const Vec& qd, Mat& C) const = 0;
  virtual void DoGravity(const Vec& q, Vec& G) const = 0;
  virtual void DoRegressor(const Vec& q, const Vec& qd, const Vec& a, const Vec& b,
                           Regressor& Omega1) const = 0;
  virtual void DoKinematics(const Vec& q, const Vec& qd, TaskKinematics& out) const = 0;
  virtual void DoAccept(RobotMathsVisitor& visitor) const;
  void add_warning(std::string warning) { warnings_.push_back(std::move(warning)); }

 private:
  int dof_;
  int task_dim_;
  ParamVec parameters_;
  std::vector<std::string> parameter_names_;
  std::vector<std::string> warnings_;
};

// M(θ) counts as positive definite when λ_min > kMassMatrixRelativeFloor · λ_max: below it the
// smallest eigenvalue is within a few hundred roundings of λ_max (ε = 2.2e-16 per entry, summed
// over at most 7 × 7 terms), so M θ̈ = … has no trustworthy solution along that direction.
inline constexpr double kMassMatrixRelativeFloor = 1e-13;
// Throws ConfigError "<where>: M(theta) is not positive definite at theta = [...]: smallest
// eigenvalue x kg m^2 (largest y kg m^2)" unless M(q) is positive definite (Property 1) by the
// floor above. Physically inconsistent links (check_link_inertia) are refused only here, at the
// configurations a command uses.
void check_mass_matrix(const RobotModel& robot, const Vec& q, const std::string& where);

}  // namespace hinfcon
