#pragma once
// The reduced model's linear algebra, (13) and (15), written once over sized types: compile-time
// sizes for the arms and surfaces that have them, Eigen::Dynamic otherwise (not part of the public
// API). Used by the simulator's instant (plant/plant.cpp: measure_on_manifold, PlantInstant) and by
// the public dependent_velocity and lagrangian_basis (constraint/reduced_model.cpp), so that the
// analyses and the tests of those functions run the simulator's code.
#include <Eigen/LU>
#include <type_traits>

#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"

namespace hinfcon::sized {

// The sizes of an instant's linear algebra, N joints and M constraints: compile-time constants for
// the arms and surfaces that have them (dispatch_sizes below), Eigen::Dynamic with the capacities of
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

// (13): θ̇² = −J2⁻¹J1θ̇¹ into qd (θ̇¹ kept), J the constraint's Jacobian at θ.
template <class S>
void dependent_velocity(const Partition& P, const MatCN& J, Vec& qd) {
  const int m = static_cast<int>(J.rows()), r = static_cast<int>(P.independent.size());
  typename S::MatMR J1;
  typename S::MatM J2;
  split_sized<S>(P, J, J1, J2);
  typename S::VecR w(r);
  for (int j = 0; j < r; ++j) w[j] = qd[P.independent[j]];
  const typename S::VecM v = -solve_J2(J2, typename S::VecM(J1 * w));
  for (int i = 0; i < m; ++i) qd[P.dependent[i]] = v[i];
}

// L, L̇ (15): rows of θ¹ are I, rows of θ² are X = −J2⁻¹J1, Ẋ = −J2⁻¹(J̇1 + J̇2 X).
template <class S>
void lagrangian_basis(const Partition& P, const ConstraintEval& c, Mat& L, Mat& L_dot) {
  const int m = static_cast<int>(c.J.rows()), n = static_cast<int>(c.J.cols()), r = n - m;
  typename S::MatMR J1, J1d;
  typename S::MatM J2, J2d;
  split_sized<S>(P, c.J, J1, J2);
  split_sized<S>(P, c.J_dot, J1d, J2d);
  const typename S::MatMR X = -solve_J2(J2, J1);
  const typename S::MatMR Xd = -solve_J2(J2, typename S::MatMR(J1d + J2d * X));
  L.setZero(n, r);
  L_dot.setZero(n, r);
  for (int j = 0; j < r; ++j) L(P.independent[j], j) = 1.0;
  for (int i = 0; i < m; ++i) {
    L.row(P.dependent[i]) = X.row(i);
    L_dot.row(P.dependent[i]) = Xd.row(i);
  }
}

}  // namespace hinfcon::sized
