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

namespace {

// The sizes of an instant's linear algebra, N joints and M constraints: compile-time constants for
// the arms and surfaces that have them (kSized below), Eigen::Dynamic with the capacities of
// types.h otherwise. The functions of this file are written once over these types; Eigen unrolls
// the fixed-size instantiations into straight-line code, where the dynamic one pays loop and size
// bookkeeping on every 2×2 product. Measured on the reference run (callgrind, #17):
// PlantInstant::compute 1,550 → 520 instructions per instant, measure_on_manifold 4,190 → 3,140.
// A row vector type must be row-major in Eigen.
template <int R, int C, int RMax = R, int CMax = C>
using Sized = Eigen::Matrix<double, R, C, (R == 1 && C != 1) ? Eigen::RowMajor : Eigen::ColMajor,
                            RMax, CMax>;

template <int N, int M>
struct InstantSizes {
  static constexpr bool kFixed = N != Eigen::Dynamic;
  static constexpr int NMax = kFixed ? N : kMaxDof;
  static constexpr int MMax = kFixed ? M : kMaxConstraints;
  static constexpr int R = kFixed ? N - M : Eigen::Dynamic;  // n − m independent joints
  static constexpr int RMax = kFixed ? N - M : kMaxDof;
  using VecN = Sized<N, 1, NMax, 1>;
  using VecR = Sized<R, 1, RMax, 1>;
  using VecM = Sized<M, 1, MMax, 1>;
  using MatN = Sized<N, N, NMax, NMax>;
  using MatMN = Sized<M, N, MMax, NMax>;
  using MatNM = Sized<N, M, NMax, MMax>;
  using MatMR = Sized<M, R, MMax, RMax>;
  using MatM = Sized<M, M, MMax, MMax>;
};

// The (n, m) instantiated at compile-time sizes: the planar two-link arm on one surface (the
// reference scenario); every other size takes the dynamic path of the same source. For n = 2 the
// fixed-size arithmetic is the dynamic one to the bit (every sum has at most two terms, in the
// same order), so the reference runs are unchanged bit for bit. For n = 3 and n = 6 on one surface
// Eigen's fixed-size kernels order some sums differently: measured on planar3-wall and
// puma560-plane (hinf2, dead-zone, 20 s) the step sequences change and θ moves by up to 2e-8 rad,
// the integration tolerance's size; left out so that every shipped scenario's runs stay the same
// to the bit (the saving for those sizes is not measured).
template <class F>
void dispatch_sizes(int n, int m, F&& f) {
  if (m == 1 && n == 2)
    f(std::integral_constant<int, 2>{}, std::integral_constant<int, 1>{});
  else
    f(std::integral_constant<int, Eigen::Dynamic>{}, std::integral_constant<int, Eigen::Dynamic>{});
}

// J2⁻¹ b for the m×m J2: a division for one constraint (as SmallSolver), partial-pivoting LU else.
template <class MatM, class Rhs>
auto solve_J2(const MatM& J2, const Rhs& b) {
  using Out = Eigen::Matrix<double, MatM::RowsAtCompileTime, Rhs::ColsAtCompileTime,
                            (MatM::RowsAtCompileTime == 1 && Rhs::ColsAtCompileTime != 1)
                                ? Eigen::RowMajor
                                : Eigen::ColMajor,
                            MatM::MaxRowsAtCompileTime, Rhs::MaxColsAtCompileTime>;
  if (J2.rows() == 1) return Out(b / J2(0, 0));
  return Out(Eigen::PartialPivLU<MatM>(J2).solve(b));
}

// J1 = ∂Ψ/∂θ¹, J2 = ∂Ψ/∂θ² (10) of an m×n matrix of the constraint's.
template <class S>
void split_sized(const Partition& P, const MatCN& J, typename S::MatMR& J1,
                 typename S::MatM& J2) {
  const int m = static_cast<int>(J.rows()), r = static_cast<int>(P.independent.size());
  J1.resize(m, r);
  J2.resize(m, m);
  for (int j = 0; j < r; ++j) J1.col(j) = J.col(P.independent[j]);
  for (int j = 0; j < m; ++j) J2.col(j) = J.col(P.dependent[j]);
}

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
    // (13): θ̇² = −J2⁻¹J1θ̇¹
    split_sized<S>(P, J, J1, J2);
    typename S::VecR w(r);
    for (int j = 0; j < r; ++j) w[j] = ms.qd[P.independent[j]];
    const typename S::VecM v = -solve_J2(J2, typename S::VecM(J1 * w));
    for (int i = 0; i < m; ++i) ms.qd[P.dependent[i]] = v[i];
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
          "constraint partition");
  }
  // L, L̇ (15) as lagrangian_basis: X = −J2⁻¹J1, Ẋ = −J2⁻¹(J̇1 + J̇2 X).
  typename S::MatMR J1d;
  typename S::MatM J2d;
  split_sized<S>(P, ms.c.J_dot, J1d, J2d);
  const typename S::MatMR X = -solve_J2(J2, J1);
  const typename S::MatMR Xd = -solve_J2(J2, typename S::MatMR(J1d + J2d * X));
  ms.L.setZero(n, r);
  ms.L_dot.setZero(n, r);
  for (int j = 0; j < r; ++j) ms.L(P.independent[j], j) = 1.0;
  for (int i = 0; i < m; ++i) {
    ms.L.row(P.dependent[i]) = X.row(i);
    ms.L_dot.row(P.dependent[i]) = Xd.row(i);
  }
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
  // the sizes of dispatch_sizes
  if (chol_L_.rows() == 2) return acceleration_sized<2>(tau, lambda);
  return acceleration_sized<Eigen::Dynamic>(tau, lambda);
}

}  // namespace hinfcon
