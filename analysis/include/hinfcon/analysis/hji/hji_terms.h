#pragma once
// The HJI left-hand side (85)/(100) assembled from its parts, templated on the scalar (double,
// Interval, Dual of either) so that one code path is evaluated at points, enclosed over boxes and
// differentiated for the mean-value form. Any arm of n joints with m constraints: the planar
// two-link arm (its closed-form maths, planar2.h) or a serial chain (the Newton–Euler templates
// of chain_dynamics.h), and Ψ built from the templated surfaces of surfaces.h on the tool point.
//
// Partition θ = [θ¹; θ²] (9), θ¹ ∈ R^r, θ² ∈ R^m, r = n − m; J = [J1 J2] (10), X = −J2⁻¹J1,
// L = [I; X] (15) in joint order, θ̇ = Lθ̇¹ (13), L̇ = [0; Ẋ], Ẋ = −J2⁻¹(J̇1 + J̇2 X).
// Virtual system (82) (Section VI) / (98) (Section VII) in x = [σ; μ] ∈ R^2n, time varying through
// the motion θ(t), θ̇(t) = L θ̇¹ on Ψ = 0 (true M, C of the plant):
//   f(x) = [−M⁻¹Cσ; −κμ], g2 = [M⁻¹; 0],
//   VI:  g11 = [(1+α)M⁻¹; −κI] (f̃), g12 = [M⁻¹Ω1ᵀ; 0] (Φ̃1), g13 = [M⁻¹; 0] (d), γ1, γ2, γ3;
//   VII: g11 = [M⁻¹Ω1ᵀ; 0] (Φ̃1), g12 = [M⁻¹; 0] (d), γ1, γ2.
// Storage V = V0 = ½σᵀM(θ)σ + (1+α)/(2κ)‖μ‖² (40); ∂V/∂σ, ∂V/∂μ by Dual numbers through V0, and
// ∂V/∂t = (∂V/∂θ) θ̇ by a Dual seeded with θ̇ through M(θ) (V depends on t through θ(t) only; not
// through Ṁ = C + Cᵀ, so that a C that breaks skew symmetry shows up).
//   hji    = ∂V/∂t + L_fV + ¼(Σ‖L_{g1i}V‖²/γi² − L_{g2}V R⁻¹(L_{g2}V)ᵀ) + q          (85)/(100)
//   closed = ∂V/∂t + L_fV + ¼Σ‖L_{g1i}V‖²/γi² + L_{g2}V v + vᵀRv + q                  (93)
// with R⁻¹, v and q from the law. closed ≥ hji whenever R ≻ 0, with equality iff
// v = −½R⁻¹(L_{g2}V)ᵀ (92)/(105); closed ≤ 0 is the pointwise dissipation inequality behind
// (96)/(107) for the worst disturbance, so a wrong sign in v shows up there.
// Ω1 = Ω1(θ, θ̇, ν̇, ν) (36) with ν = Lθ̇_r¹ − μ (31), ν̇ = Lθ̈_r¹ + L̇θ̇_r¹ + κ(μ + f̃) (33, NOTES),
// f̃ = Jᵀλ̃ (28); in the law's coordinates (the rows of the base parameters when the law runs on
// them, base_parameters.h).
// The law's R⁻¹, v and q are the section's own stabiliser template (hji_law.h).
//
// The templates below are instantiated for the check's scalars (double, Interval and the Dual
// types of hji_law.h) in analysis/src/hji/terms_*.cpp only (extern template at the end), so that
// every Interval evaluation is compiled with -frounding-math -fno-builtin-sqrt (interval.h).
#include <array>
#include <memory>
#include <tuple>
#include <type_traits>
#include <variant>
#include <vector>

#include "hinfcon/analysis/hji/hji_law.h"
#include "hinfcon/common/dual.h"
#include "hinfcon/common/interval.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/robot/chain_dynamics.h"
#include "hinfcon/robot/planar2.h"

namespace hinfcon::hji {

constexpr int kP = 5;  // |Φ1| of the planar arm

// A built-in surface on the tool point: line, circle (planar) or plane, sphere (spatial).
using Surface = std::variant<LineSurface, CircleSurface, PlaneSurface, SphereSurface>;

// The scalar the chain's Eigen code runs on: T itself, except a plain Interval, which runs boxed
// as Dual<Interval, 0> (Boost.Interval's converting constructor template makes Eigen's
// scalar × matrix operator match a matrix argument, so matrix products of plain intervals are
// ambiguous; a Dual of no direction is the same arithmetic).
template <class T>
struct ChainScalar {
  using type = T;
};
template <>
struct ChainScalar<Interval> {
  using type = Dual<Interval, 0>;
};
template <class T>
using ChainScalarT = typename ChainScalar<T>::type;

// The chain's constant description cast to every scalar the check evaluates it on (the chain
// scalars of double, Interval and the Dual types, and their Dual<·, 1> through which ∂V/∂t is
// taken), built once per problem.
template <class... Ts>
struct ChainCasts {
  std::tuple<ChainModel<Ts>...> models;
  template <class T>
  const ChainModel<T>& get() const {
    return std::get<ChainModel<T>>(models);
  }
};
using ChainModels =
    ChainCasts<double, Dual<Interval, 0>, DualD, DualI, DualDW, DualIW, Dual<double, 1>,
               Dual<Interval, 1>, Dual<DualD, 1>, Dual<DualI, 1>, Dual<DualDW, 1>, Dual<DualIW, 1>>;
// Casts `chain` to every scalar of ChainModels (analysis/src/hji/problem.cpp).
std::shared_ptr<const ChainModels> cast_chain(const ChainModel<double>& chain);

// The constant description of the check: plant, constraint, partition, and the section whose
// gains are the law's and whose γ's are the ones (85)/(100) prescribe.
struct HjiModel {
  int n = 2, m = 1;  // joints, constraints
  std::variant<Planar2Maths, ChainModel<double>> robot = Planar2Maths{1.0, 1.0, 0.0, 0.0};
  std::shared_ptr<const ChainModels> chain;  // the chain's casts (robot holds a chain)
  ParamVec phi = ParamVec::Zero(kP);         // true Φ1 of the robot's maths (M, C of the plant)
  std::vector<int> law_rows;  // rows of the maths' Ω1 the law's Ω1 holds; empty: all
  HinfSection section;        // Hinf1Section: (82), (85); Hinf2Section: (98), (100)
  double kappa = 20.0, Lambda = 5.0;
  std::vector<int> independent{0}, dependent{1};  // joint indices of θ¹ and of θ²
  // Ψ_j = surfaces[j](p(θ)), one per constraint. Empty: Ψ comes from `runtime` alone (a
  // constraint without templated maths, e.g. an expression), on doubles only, so that such a
  // problem has point values but no enclosures or Dual derivatives.
  std::vector<Surface> surfaces{LineSurface{1.2, 0.0, 1.0, 0.0}};
  std::shared_ptr<const Constraint> runtime;

  int r() const { return n - m; }
  int p_law() const;  // |Φ1| of the law
  bool templated() const { return !surfaces.empty(); }
  double alpha() const {
    return std::visit([](const auto& s) { return s.alpha; }, section);
  }
};

// One state of the virtual system with the motion it is evaluated on.
template <class T>
struct HjiPoint {
  VecN<T> theta1, theta2;  // θ¹ (r) and θ² (m) on Ψ = 0
  VecN<T> theta_dot1;      // θ̇¹ (r)
  VecN<T> sigma, mu;       // (n)
  VecN<T> lambda_err;      // λ̃ = λ − λ_d (m)
  VecN<T> qr1, ar1;        // θ̇_r¹ (25), θ̈_r¹ (NOTES (33)) (r)
};

template <class T>
struct HjiTerms {
  T dVdt, LfV, dist, ctrl_R, ctrl_v, q;
  T hji, closed;
  VecN<T> v, Lg2V;           // (n)
  MatN<T> Rinv;              // (n×n)
  MatPN<T> Omega1;           // the law's Ω1, p × n
  VecN<T> q_full, qd_full;   // θ and θ̇ in joint order
};

// The motion the virtual system is evaluated on: θ, θ̇ in joint order with θ̇ = Lθ̇¹ (13),
// J = ∂Ψ/∂θ (5), L = [I; −J2⁻¹J1] (15) and L̇ (n × r).
template <class T>
struct Motion {
  VecN<T> th, thd;
  MatMN<T> J;
  MatN<T> L, Ld;
};

// V0 = ½σᵀM(θ)σ + (1+α)/(2κ)‖μ‖² (40), true M; θ, σ, μ of n entries each.
template <class T>
T storage_v0(const HjiModel& md, const T* th, const T* s, const T* m);
// ∂V0/∂(θ, σ, μ) (3n entries) at doubles, from the parts the check uses: ∂V0/∂θ_k as the rate of
// V0 along e_k (the Dual through M(θ) of ∂V/∂t), ∂V0/∂σ and ∂V0/∂μ by Duals through V0.
void storage_gradient(const HjiModel& md, const double* th, const double* s, const double* m,
                      double* grad);

// Ψ and J = ∂Ψ/∂θ at θ (joint order) on the templated surfaces.
template <class T>
void constraint_jacobian(const HjiModel& md, const VecN<T>& th, VecN<T>& psi, MatMN<T>& J);

template <class T>
void manifold_motion(const HjiModel& md, const HjiPoint<T>& x, Motion<T>& mo);

template <class T>
void hji_terms(const HjiModel& md, const HjiLaw& law, const HjiPoint<T>& x, HjiTerms<T>& o);

// The law's stabiliser (hji_law.h) at σ, μ and Ω1.
template <class T>
void law_stabilizer(const HjiLaw& law, const VecN<T>& sigma, const VecN<T>& mu,
                    const MatPN<T>& Omega1, Stabilizer<T>& out) {
  law.stabilizer(sigma, mu, Omega1, out);
}

#define HINFCON_HJI_EXTERN(T)                                                                  \
  extern template T storage_v0<T>(const HjiModel&, const T*, const T*, const T*);              \
  extern template void constraint_jacobian<T>(const HjiModel&, const VecN<T>&, VecN<T>&,       \
                                              MatMN<T>&);                                      \
  extern template void manifold_motion<T>(const HjiModel&, const HjiPoint<T>&, Motion<T>&);    \
  extern template void hji_terms<T>(const HjiModel&, const HjiLaw&, const HjiPoint<T>&,        \
                                    HjiTerms<T>&);
HINFCON_HJI_EXTERN(double)
HINFCON_HJI_EXTERN(Interval)
HINFCON_HJI_EXTERN(DualD)
HINFCON_HJI_EXTERN(DualI)
HINFCON_HJI_EXTERN(DualDW)
HINFCON_HJI_EXTERN(DualIW)
#undef HINFCON_HJI_EXTERN

}  // namespace hinfcon::hji
