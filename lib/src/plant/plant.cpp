#include "hinfcon/plant/plant.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "hinfcon/common/error.h"

namespace hinfcon {

void Plant::validate() const {
  if (!robot || !constraint) throw ConfigError("simulator: plant is incomplete");
  check_size("simulator: constraint joints vs robot joints", robot->dof(), constraint->dof());
  partition.validate(robot->dof(), constraint->num_constraints());
  if (actuator.joints() != 0)
    check_size("actuator joints", robot->dof(), actuator.joints());
}

void measure_on_manifold(const Plant& plant, double t, const double* y, double singular_tol,
                         Vec& q_guess, Measurement& ms) {
  const Partition& P = plant.partition;
  const int n = plant.dof(), m = plant.num_constraints(), r = n - m;
  ms.t = t;
  ms.q = q_guess;
  ms.qd.setZero(n);
  for (int j = 0; j < r; ++j) {
    ms.q[P.independent[j]] = y[j];
    ms.qd[P.independent[j]] = y[r + j];
  }
  {
    MatCN J;
    solve_dependent(*plant.constraint, P, ms.q, J);
    q_guess = ms.q;
    dependent_velocity(P, J, ms.qd);
  }
  plant.constraint->evaluate(ms.q, ms.qd, ms.c);
  {
    // Theorem 1, condition 2: J2 must stay invertible along the motion.
    MatCN J1;
    MatC J2;
    split_jacobian(P, ms.c.J, J1, J2);
    const double scale = std::max(1.0, ms.c.J.cwiseAbs().maxCoeff());
    const double detJ2 = SmallSolver(J2).determinant();
    if (!(std::abs(detJ2) > singular_tol * std::pow(scale, m)))
      throw NumericalError(
          "J2 = dpsi/dtheta2 became singular (|det J2| = " + std::to_string(std::abs(detJ2)) +
              "): the partition theta1/theta2 is invalid here (Theorem 1, condition 2)",
          t, "theta = " + format_vector(ms.q) + ", theta_dot = " + format_vector(ms.qd),
          "constraint partition");
  }
  lagrangian_basis(P, ms.c, ms.L, ms.L_dot);
}

void PlantInstant::compute(const RobotModel& robot, const Measurement& m) {
  Mat M, C;
  Vec G;
  robot.mass_matrix(m.q, M);
  robot.coriolis(m.q, m.qd, C);
  robot.gravity(m.q, G);
  h_ = C * m.qd + G;
  chol_.compute(M);
  if (chol_.info() != Eigen::Success)
    throw NumericalError("mass matrix is not positive definite", m.t, format_vector(m.q), "");
  JT_ = m.c.J.transpose();
  // M⁻¹Jᵀ a column at a time: Eigen's solve for a matrix right-hand side of run-time width takes
  // the blocked (level-3) triangular path, about 1,500 instructions per instant for n = 2, m = 1.
  MatNC MinvJT(JT_.rows(), JT_.cols());
  for (Eigen::Index j = 0; j < JT_.cols(); ++j) MinvJT.col(j) = chol_.solve(JT_.col(j));
  const MatC A = m.c.J * MinvJT;  // J M⁻¹ Jᵀ
  const SmallSolver Alu(A);
  det_A_ = Alu.determinant();
  const VecC Jdqd = m.c.J_dot * m.qd;
  B_ = Alu.solve(MatCN(MinvJT.transpose()));
  lambda_free_ = Alu.solve(VecC(MinvJT.transpose() * h_ - Jdqd));
}

}  // namespace hinfcon
