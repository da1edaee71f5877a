#include "hinfcon/plant/plant.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "hinfcon/common/error.h"
#include "../constraint/sized_basis.h"

namespace hinfcon {

void Plant::validate() const {
  if (!robot || !constraint) throw ConfigError("simulator: plant is incomplete");
  check_size("simulator: constraint joints vs robot joints", robot->dof(), constraint->dof());
  partition.validate(robot->dof(), constraint->num_constraints());
  if (actuator.joints() != 0)
    check_size("actuator joints", robot->dof(), actuator.joints());
}

namespace {

using sized::InstantSizes;
using sized::Sized;
using sized::dispatch_sizes;
using sized::solve_J2;
using sized::split_sized;

// measure_on_manifold at compile-time sizes N, M (or Dynamic): the steps of the header, with
// solve_dependent's Newton for θ² and the reduced model's (13), (15) on the sized types.
template <int N, int M>
void measure_sized(const Plant& plant, double t, const double* y, double singular_tol,
                   Vec& q_guess, Measurement& ms) {
  using S = InstantSizes<N, M>;
  const Partition& P = plant.partition;
  const int n = plant.dof(), m = plant.num_constraints(), r = n - m;
  ms.t = t;
  ms.q = q_guess;
  ms.qd.setZero(n);
  for (int j = 0; j < r; ++j) {
    ms.q[P.independent[j]] = y[j];
    ms.qd[P.independent[j]] = y[r + j];
  }
  typename S::MatMR J1;
  typename S::MatM J2;
  {
    MatCN J;
    solve_dependent(*plant.constraint, P, ms.q, J);
    q_guess = ms.q;
    sized::dependent_velocity<S>(P, J, ms.qd);  // (13)
  }
  plant.constraint->evaluate(ms.q, ms.qd, ms.c);
  split_sized<S>(P, ms.c.J, J1, J2);
  {
    // Theorem 1, condition 2: J2 must stay invertible along the motion.
    const double scale = std::max(1.0, ms.c.J.cwiseAbs().maxCoeff());
    const double detJ2 = m == 1 ? J2(0, 0) : Eigen::PartialPivLU<typename S::MatM>(J2).determinant();
    if (!(std::abs(detJ2) > singular_tol * std::pow(scale, m)))
      throw NumericalError(
          "J2 = dpsi/dtheta2 became singular (|det J2| = " + std::to_string(std::abs(detJ2)) +
              "): the partition theta1/theta2 is invalid here (Theorem 1, condition 2)",
          t, "theta = " + format_vector(ms.q) + ", theta_dot = " + format_vector(ms.qd),
          kPartitionFlag);
  }
  sized::lagrangian_basis<S>(P, ms.c, ms.L, ms.L_dot);  // (15)
}

}  // namespace

void measure_on_manifold(const Plant& plant, double t, const double* y, double singular_tol,
                         Vec& q_guess, Measurement& ms) {
  dispatch_sizes(plant.dof(), plant.num_constraints(), [&](auto N, auto M) {
    measure_sized<decltype(N)::value, decltype(M)::value>(plant, t, y, singular_tol, q_guess, ms);
  });
}

template <int N, int M>
void PlantInstant::compute_sized(const RobotModel& robot, const Measurement& m) {
  using S = InstantSizes<N, M>;
  Mat Md, Cd;
  Vec G;
  robot.mass_matrix(m.q, Md);
  robot.coriolis(m.q, m.qd, Cd);
  robot.gravity(m.q, G);
  const typename S::MatN Ms = Md, C = Cd;
  const typename S::VecN qd = m.qd;
  const typename S::VecN h = C * qd + typename S::VecN(G);
  const Eigen::LLT<typename S::MatN> chol(Ms);
  if (chol.info() != Eigen::Success)
    throw NumericalError("mass matrix is not positive definite", m.t, format_vector(m.q), "");
  const typename S::MatMN J = m.c.J, J_dot = m.c.J_dot;
  const typename S::MatNM JT = J.transpose();
  // M⁻¹Jᵀ a column at a time: Eigen's solve for a matrix right-hand side of run-time width takes
  // the blocked (level-3) triangular path.
  typename S::MatNM MinvJT(JT.rows(), JT.cols());
  for (Eigen::Index j = 0; j < JT.cols(); ++j) MinvJT.col(j) = chol.solve(JT.col(j));
  const typename S::MatM A = J * MinvJT;  // J M⁻¹ Jᵀ
  const typename S::VecM Jdqd = J_dot * qd;
  const typename S::MatMN MinvJT_t = MinvJT.transpose();
  const typename S::VecM rhs = MinvJT.transpose() * h - Jdqd;
  if (A.rows() == 1) {  // SmallSolver's division
    det_A_ = A(0, 0);
    B_ = MinvJT_t / A(0, 0);
    lambda_free_ = rhs / A(0, 0);
  } else {
    const Eigen::PartialPivLU<typename S::MatM> Alu(A);
    det_A_ = Alu.determinant();
    B_ = Alu.solve(MinvJT_t);
    lambda_free_ = Alu.solve(rhs);
  }
  chol_L_ = chol.matrixL();
  JT_ = JT;
  h_ = h;
}

void PlantInstant::compute(const RobotModel& robot, const Measurement& m) {
  dispatch_sizes(robot.dof(), static_cast<int>(m.c.J.rows()), [&](auto N, auto M) {
    compute_sized<decltype(N)::value, decltype(M)::value>(robot, m);
  });
}

template <int N>
Vec PlantInstant::acceleration_sized(const Vec& tau, const VecC& lambda) const {
  using V = Sized<N, 1, N == Eigen::Dynamic ? kMaxDof : N, 1>;
  using Mt = Sized<N, N, N == Eigen::Dynamic ? kMaxDof : N, N == Eigen::Dynamic ? kMaxDof : N>;
  const Mt L = chol_L_;
  V x = tau + JT_ * lambda - h_;
  // M⁻¹ x = L⁻ᵀ L⁻¹ x, as Eigen::LLT::solve
  L.template triangularView<Eigen::Lower>().solveInPlace(x);
  L.adjoint().template triangularView<Eigen::Upper>().solveInPlace(x);
  return Vec(x);
}

Vec PlantInstant::acceleration(const Vec& tau, const VecC& lambda) const {
  Vec qdd;
  dispatch_sizes(static_cast<int>(chol_L_.rows()), static_cast<int>(JT_.cols()),
                 [&](auto N, auto) { qdd = acceleration_sized<decltype(N)::value>(tau, lambda); });
  return qdd;
}

}  // namespace hinfcon
