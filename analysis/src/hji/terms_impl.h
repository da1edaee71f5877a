#pragma once
// The definitions of hji_terms.h's templates, included only by the translation units that
// instantiate them (terms_point.cpp, terms_box.cpp, terms_wide.cpp; compiled with
// -frounding-math -fno-builtin-sqrt).
#include <type_traits>

#include <Eigen/LU>
#include <boost/numeric/interval.hpp>

#include "hinfcon/analysis/hji/hji_terms.h"
#include "hinfcon/common/error.h"

namespace hinfcon::hji {

namespace detail {

template <class T>
constexpr bool kIsDouble = std::is_same_v<T, double>;

// The midpoint of a scalar's value: itself, an interval's median, a Dual's value part's.
template <class T>
double midpoint(const T& x) {
  if constexpr (kIsDouble<T>)
    return x;
  else if constexpr (std::is_same_v<T, Interval>)
    return boost::numeric::median(x);
  else
    return midpoint(x.a);
}

// Gauss–Jordan elimination without pivoting: A⁻¹.
template <class T>
MatN<T> gauss_jordan_inverse(const MatN<T>& A) {
  const int n = static_cast<int>(A.rows());
  MatN<T> W = A, Ai(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Ai(i, j) = T(i == j ? 1.0 : 0.0);
  for (int k = 0; k < n; ++k) {
    const T piv = W(k, k);
    for (int j = 0; j < n; ++j) {
      W(k, j) = W(k, j) / piv;
      Ai(k, j) = Ai(k, j) / piv;
    }
    for (int i = 0; i < n; ++i) {
      if (i == k) continue;
      const T f = W(i, k);
      for (int j = 0; j < n; ++j) {
        W(i, j) = W(i, j) - f * W(k, j);
        Ai(i, j) = Ai(i, j) - f * Ai(k, j);
      }
    }
  }
  return Ai;
}

// A⁻¹ of a small matrix: the adjugate for 2×2 (as the planar arm's check always had); otherwise
// Gauss–Jordan, on doubles directly and on enclosures preconditioned by the midpoint inverse C:
// A⁻¹ = (CA)⁻¹C exactly, and CA is close to I, whose elimination does not blow up the widths as
// elimination on A does (pivoting would need comparisons the enclosures cannot answer).
template <class T>
MatN<T> small_inverse(const MatN<T>& A) {
  const int n = static_cast<int>(A.rows());
  MatN<T> Ai(n, n);
  if (n == 1) {
    Ai(0, 0) = T(1.0) / A(0, 0);
    return Ai;
  }
  if (n == 2) {
    const T det = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0);
    Ai(0, 0) = A(1, 1) / det;
    Ai(0, 1) = -A(0, 1) / det;
    Ai(1, 0) = -A(1, 0) / det;
    Ai(1, 1) = A(0, 0) / det;
    return Ai;
  }
  if constexpr (kIsDouble<T>) {
    return gauss_jordan_inverse(A);
  } else {
    Mat Am(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Am(i, j) = midpoint(A(i, j));
    const Mat C = Am.inverse();
    MatN<T> P(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        T s = T(0.0);
        for (int k = 0; k < n; ++k) s = s + C(i, k) * A(k, j);
        P(i, j) = s;
      }
    const MatN<T> Pi = gauss_jordan_inverse(P);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        T s = T(0.0);
        for (int k = 0; k < n; ++k) s = s + Pi(i, k) * C(k, j);
        Ai(i, j) = s;
      }
    return Ai;
  }
}

// A⁻¹B for the m×m J2: one division for m = 1 (the planar arm's −J1/J2), Eigen's partial-pivoting
// LU on doubles, the inverse above otherwise.
template <class T>
MatMN<T> small_solve(const MatM<T>& A, const MatMN<T>& B) {
  const int m = static_cast<int>(A.rows()), c = static_cast<int>(B.cols());
  MatMN<T> X(m, c);
  if (m == 1) {
    for (int k = 0; k < c; ++k) X(0, k) = B(0, k) / A(0, 0);
    return X;
  }
  if constexpr (kIsDouble<T>) {
    X = Eigen::PartialPivLU<MatM<double>>(A).solve(B);
  } else {
    MatN<T> An(m, m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) An(i, j) = A(i, j);
    const MatN<T> Ai = small_inverse(An);
    for (int i = 0; i < m; ++i)
      for (int k = 0; k < c; ++k) {
        T s = T(0.0);
        for (int j = 0; j < m; ++j) s = s + Ai(i, j) * B(j, k);
        X(i, k) = s;
      }
  }
  return X;
}

// To and from the chain's scalar (ChainScalar, hji_terms.h).
template <class T>
ChainScalarT<T> to_chain(const T& x) {
  return ChainScalarT<T>(x);
}
template <class T>
T from_chain(const ChainScalarT<T>& x) {
  if constexpr (std::is_same_v<T, ChainScalarT<T>>)
    return x;
  else
    return x.a;
}
template <class T>
VecN<ChainScalarT<T>> to_chain(const VecN<T>& x) {
  VecN<ChainScalarT<T>> y(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) y[i] = to_chain(x[i]);
  return y;
}

// The tool point of a chain with the joint axes z_i and a point o_i of each (base frame), and
// Jp (3×n) with column i z_i × (p − o_i) (chain_dynamics.h's chain_tool_kinematics).
template <class T>
struct ToolPoint {
  spatial::V3<T> p;
  JacobianP<T> Jp;
  std::array<spatial::V3<T>, kMaxDof> z, o;
};

template <class T>
void tool_point(const ChainModel<T>& cm, const VecN<T>& th, ToolPoint<T>& tp) {
  PoseArray<T> X;
  chain_joint_poses(cm, th.data(), X);
  spatial::Pose<T> P = X[0];
  for (int i = 0; i < cm.n; ++i) {
    if (i > 0) P = spatial::compose(P, X[i]);
    tp.z[i] = P.R * cm.S[i].template head<3>();
    tp.o[i] = P.p + P.R * cm.axis_point[i];
  }
  tp.p = P.p + P.R * cm.tool;
  tp.Jp.resize(3, cm.n);
  for (int i = 0; i < cm.n; ++i) tp.Jp.col(i) = tp.z[i].cross(tp.p - tp.o[i]);
}

// J̇p in closed form: z_i and o_i are fixed in link i, whose angular velocity is
// ω_i = Σ_{k≤i} z_k θ̇_k, so ż_i = ω_i × z_i, ȯ_i = Σ_{k≤i} z_k × (o_i − o_k) θ̇_k, ṗ = Jp θ̇, and
// d/dt [z_i × (p − o_i)] = ż_i × (p − o_i) + z_i × (ṗ − ȯ_i). (A second formulation beside the
// library's Jet-seeded J̇p, serial_chain.h.)
template <class T>
JacobianP<T> tool_jacobian_dot(const ToolPoint<T>& tp, const VecN<T>& thd, int n) {
  spatial::V3<T> pd = spatial::V3<T>::Constant(T(0.0)), w = pd;
  for (int k = 0; k < n; ++k) pd = pd + tp.Jp.col(k) * thd[k];
  JacobianP<T> Jd(3, n);
  for (int i = 0; i < n; ++i) {
    w = w + tp.z[i] * thd[i];
    spatial::V3<T> od = spatial::V3<T>::Constant(T(0.0));
    for (int k = 0; k < i; ++k) od = od + tp.z[k].cross(tp.o[i] - tp.o[k]) * thd[k];
    const spatial::V3<T> zd = w.cross(tp.z[i]);
    Jd.col(i) = zd.cross(tp.p - tp.o[i]) + tp.z[i].cross(pd - od);
  }
  return Jd;
}

// Ψ_j and ∂Ψ_j/∂p of every surface at the tool point p (3 entries; planar surfaces read two).
template <class T>
void surfaces_at(const HjiModel& md, const spatial::V3<T>& p, VecN<T>& psi,
                 Eigen::Matrix<T, Eigen::Dynamic, 3, 0, kMaxConstraints, 3>& grad) {
  using D3 = Dual<T, 3>;
  const D3 x[3] = {D3(p[0], 0), D3(p[1], 1), D3(p[2], 2)};
  psi.resize(md.m);
  grad.resize(md.m, 3);
  for (int j = 0; j < md.m; ++j) {
    D3 y[1];
    std::visit([&](const auto& s) { s(x, y); }, md.surfaces[j]);
    psi[j] = y[0].a;
    for (int a = 0; a < 3; ++a) grad(j, a) = y[0].v[a];
  }
}

// (∇²Ψ_j ṗ) of every surface: a Dual seeded with ṗ inside a Dual over p.
template <class T>
void surface_hessians_along(const HjiModel& md, const spatial::V3<T>& p,
                            const spatial::V3<T>& pd,
                            Eigen::Matrix<T, Eigen::Dynamic, 3, 0, kMaxConstraints, 3>& hpd) {
  using D1 = Dual<T, 1>;
  using DD = Dual<D1, 3>;
  DD x[3];
  for (int a = 0; a < 3; ++a) {
    D1 c(p[a]);
    c.v[0] = pd[a];
    x[a] = DD(c, a);
  }
  hpd.resize(md.m, 3);
  for (int j = 0; j < md.m; ++j) {
    DD y[1];
    std::visit([&](const auto& s) { s(static_cast<const DD*>(x), y); }, md.surfaces[j]);
    for (int a = 0; a < 3; ++a) hpd(j, a) = y[0].v[a].v[0];
  }
}

// Ψ(θ) of the planar arm's surfaces on its end effector, for any scalar U.
template <class U>
void planar_psi(const HjiModel& md, const Planar2Maths& maths, const U* q, U* out) {
  U p[3];
  maths.end_effector(q, p);
  p[2] = U(0.0);
  for (int j = 0; j < md.m; ++j)
    std::visit([&](const auto& s) { s(static_cast<const U*>(p), out + j); }, md.surfaces[j]);
}

}  // namespace detail

template <class T>
void constraint_jacobian(const HjiModel& md, const VecN<T>& th, VecN<T>& psi, MatMN<T>& J) {
  const int n = md.n, m = md.m;
  psi.resize(m);
  J.resize(m, n);
  if (!md.templated()) {
    if constexpr (detail::kIsDouble<T>) {
      VecC p;
      MatCN Jc;
      md.runtime->value_and_jacobian(th, p, Jc);
      psi = p;
      J = Jc;
      return;
    } else {
      throw ConfigError("check hji: the constraint '" + md.runtime->name() +
                        "' has no templated Psi, so it has point values only (no enclosures or "
                        "derivatives)");
    }
  }
  std::visit(
      [&](const auto& robot) {
        using R = std::decay_t<decltype(robot)>;
        if constexpr (std::is_same_v<R, Planar2Maths>) {
          using D2 = Dual<T, 2>;  // J by a Dual over θ
          D2 q[2] = {D2(th[0], 0), D2(th[1], 1)}, y[kMaxConstraints];
          detail::planar_psi(md, robot, static_cast<const D2*>(q), y);
          for (int j = 0; j < m; ++j) {
            psi[j] = y[j].a;
            J(j, 0) = y[j].v[0];
            J(j, 1) = y[j].v[1];
          }
        } else {
          using U = ChainScalarT<T>;
          detail::ToolPoint<U> tp;
          detail::tool_point(md.chain->template get<U>(), detail::to_chain(th), tp);
          Eigen::Matrix<U, Eigen::Dynamic, 3, 0, kMaxConstraints, 3> grad;
          VecN<U> pu;
          detail::surfaces_at(md, tp.p, pu, grad);
          const MatMN<U> Ju = grad.lazyProduct(tp.Jp);
          for (int j = 0; j < m; ++j) {
            psi[j] = detail::from_chain<T>(pu[j]);
            for (int k = 0; k < n; ++k) J(j, k) = detail::from_chain<T>(Ju(j, k));
          }
        }
      },
      md.robot);
}

namespace detail {

// J̇ = Σ_k ∂J/∂θ_k θ̇_k at (θ, θ̇).
template <class T>
void constraint_jacobian_dot(const HjiModel& md, const VecN<T>& th, const VecN<T>& thd,
                             MatMN<T>& Jd) {
  const int n = md.n, m = md.m;
  Jd.resize(m, n);
  if (!md.templated()) {
    if constexpr (kIsDouble<T>) {
      ConstraintEval c;
      md.runtime->evaluate(th, thd, c);
      Jd = c.J_dot;
    }
    return;
  }
  std::visit(
      [&](const auto& robot) {
        using R = std::decay_t<decltype(robot)>;
        if constexpr (std::is_same_v<R, Planar2Maths>) {
          // Outer Dual over θ, inner Dual seeded with θ̇.
          using D1 = Dual<T, 1>;
          using DD = Dual<D1, 2>;
          DD q[2], y[kMaxConstraints];
          for (int k = 0; k < 2; ++k) {
            D1 a(th[k]);
            a.v[0] = thd[k];
            q[k] = DD(a, k);
          }
          planar_psi(md, robot, static_cast<const DD*>(q), y);
          for (int j = 0; j < m; ++j) {
            Jd(j, 0) = y[j].v[0].v[0];
            Jd(j, 1) = y[j].v[1].v[0];
          }
        } else {
          using U = ChainScalarT<T>;
          ToolPoint<U> tp;
          tool_point(md.chain->template get<U>(), to_chain(th), tp);
          VecN<U> psi;
          Eigen::Matrix<U, Eigen::Dynamic, 3, 0, kMaxConstraints, 3> grad, hpd;
          surfaces_at(md, tp.p, psi, grad);
          const VecN<U> thdu = to_chain(thd);
          const JacobianP<U> Jpd = tool_jacobian_dot(tp, thdu, n);
          spatial::V3<U> pd = spatial::V3<U>::Constant(U(0.0));
          for (int k = 0; k < n; ++k) pd = pd + tp.Jp.col(k) * thdu[k];
          surface_hessians_along(md, tp.p, pd, hpd);
          const MatMN<U> Jdu = hpd.lazyProduct(tp.Jp) + grad.lazyProduct(Jpd);  // (∇²h ṗ)ᵀJp + ∇h J̇p
          for (int j = 0; j < m; ++j)
            for (int k = 0; k < n; ++k) Jd(j, k) = from_chain<T>(Jdu(j, k));
        }
      },
      md.robot);
}

// M(θ) of the true plant, n×n, for any scalar U.
template <class U>
void mass_matrix(const HjiModel& md, const U* th, MatN<U>& M) {
  const int n = md.n;
  M.resize(n, n);
  std::visit(
      [&](const auto& robot) {
        using R = std::decay_t<decltype(robot)>;
        if constexpr (std::is_same_v<R, Planar2Maths>) {
          U Mr[4];
          robot.mass_matrix(th, md.phi.data(), Mr);
          M(0, 0) = Mr[0];
          M(0, 1) = Mr[1];
          M(1, 0) = Mr[2];
          M(1, 1) = Mr[3];
        } else {
          using W = ChainScalarT<U>;
          const ChainModel<W>& cm = md.chain->template get<W>();
          W q[kMaxDof];
          for (int k = 0; k < n; ++k) q[k] = to_chain(th[k]);
          PoseArray<W> X;
          chain_joint_poses(cm, static_cast<const W*>(q), X);
          MatN<W> Mw(n, n);
          chain_mass_matrix(cm, X, Mw);
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) M(i, j) = from_chain<U>(Mw(i, j));
        }
      },
      md.robot);
}

// C(θ, θ̇) of the true plant (the Christoffel form of both maths).
template <class T>
void coriolis(const HjiModel& md, const VecN<T>& th, const VecN<T>& thd, MatN<T>& C) {
  const int n = md.n;
  C.resize(n, n);
  std::visit(
      [&](const auto& robot) {
        using R = std::decay_t<decltype(robot)>;
        if constexpr (std::is_same_v<R, Planar2Maths>) {
          T Cr[4];
          robot.coriolis(th.data(), thd.data(), md.phi.data(), Cr);
          C(0, 0) = Cr[0];
          C(0, 1) = Cr[1];
          C(1, 0) = Cr[2];
          C(1, 1) = Cr[3];
        } else {
          using U = ChainScalarT<T>;
          const ChainModel<U>& cm = md.chain->template get<U>();
          const VecN<U> q = to_chain(th), qd = to_chain(thd);
          PoseArray<U> X;
          chain_joint_poses(cm, q.data(), X);
          MatN<U> Cu(n, n);
          chain_coriolis(cm, X, qd.data(), Cu);
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) C(i, j) = from_chain<T>(Cu(i, j));
        }
      },
      md.robot);
}

// ∂V0/∂t = ½σᵀ(Σ_k ∂M/∂θ_k θ̇_k)σ: M(θ) on a Dual seeded with θ̇.
template <class T>
T storage_rate(const HjiModel& md, const VecN<T>& th, const VecN<T>& thd, const VecN<T>& s) {
  using D1 = Dual<T, 1>;
  const int n = md.n;
  D1 q[kMaxDof];
  for (int k = 0; k < n; ++k) {
    q[k] = D1(th[k]);
    q[k].v[0] = thd[k];
  }
  MatN<D1> M;
  mass_matrix(md, static_cast<const D1*>(q), M);
  T acc = T(0.0);
  for (int i = 0; i < n; ++i) {
    T row = T(0.0);
    for (int j = 0; j < n; ++j) row = row + M(i, j).v[0] * s[j];
    acc = acc + s[i] * row;
  }
  return 0.5 * acc;
}

// ∂V0/∂σ and ∂V0/∂μ by a Dual over (σ, μ) (N ≥ 2n directions) through V0 at the given M.
template <int N, class T>
void storage_state_gradient_as(const HjiModel& md, const MatN<T>& M, const VecN<T>& s,
                               const VecN<T>& mu, VecN<T>& Vs, VecN<T>& Vm) {
  using DS = Dual<T, N>;
  const int n = md.n;
  DS sd[kMaxDof], md_[kMaxDof];
  for (int i = 0; i < n; ++i) {
    sd[i] = DS(s[i], i);
    md_[i] = DS(mu[i], n + i);
  }
  DS quad = DS(0.0), mm = DS(0.0);
  for (int i = 0; i < n; ++i) {
    DS row = DS(0.0);
    for (int j = 0; j < n; ++j) row = row + DS(M(i, j)) * sd[j];
    quad = quad + sd[i] * row;
    mm = mm + md_[i] * md_[i];
  }
  const DS V = 0.5 * quad + (1.0 + md.alpha()) / (2.0 * md.kappa) * mm;  // (40)
  Vs.resize(n);
  Vm.resize(n);
  for (int i = 0; i < n; ++i) {
    Vs[i] = V.v[i];
    Vm[i] = V.v[n + i];
  }
}

// Four directions for two joints (the planar arm), 2 kMaxDof otherwise.
template <class T>
void storage_state_gradient(const HjiModel& md, const MatN<T>& M, const VecN<T>& s,
                            const VecN<T>& mu, VecN<T>& Vs, VecN<T>& Vm) {
  if (md.n <= 2)
    storage_state_gradient_as<4>(md, M, s, mu, Vs, Vm);
  else
    storage_state_gradient_as<2 * kMaxDof>(md, M, s, mu, Vs, Vm);
}

// Ω1(θ, θ̇, ν̇, ν) (36) with ν (31), ν̇ (33) and f̃ = Jᵀλ̃ (28), in the law's coordinates.
template <class T>
void regressor_at(const HjiModel& md, const HjiPoint<T>& x, const Motion<T>& mo,
                  MatPN<T>& Omega1) {
  const int n = md.n, m = md.m, r = md.r();
  VecN<T> nu(n), nud(n);
  for (int i = 0; i < n; ++i) {
    T f_err = T(0.0);
    for (int j = 0; j < m; ++j) f_err = f_err + mo.J(j, i) * x.lambda_err[j];  // (28)
    T Lq = T(0.0), La = T(0.0), Ldq = T(0.0);
    for (int k = 0; k < r; ++k) {
      Lq = Lq + mo.L(i, k) * x.qr1[k];
      La = La + mo.L(i, k) * x.ar1[k];
      Ldq = Ldq + mo.Ld(i, k) * x.qr1[k];
    }
    nu[i] = Lq - x.mu[i];                                  // (31)
    nud[i] = La + Ldq + md.kappa * (x.mu[i] + f_err);      // (33)
  }
  MatPN<T> full;
  std::visit(
      [&](const auto& robot) {
        using R = std::decay_t<decltype(robot)>;
        if constexpr (std::is_same_v<R, Planar2Maths>) {
          T W[2 * kP];
          robot.regressor(mo.th.data(), mo.thd.data(), nud.data(), nu.data(), W);  // (36)
          full.resize(kP, 2);
          for (int i = 0; i < 2; ++i)
            for (int k = 0; k < kP; ++k) full(k, i) = W[k + kP * i];
        } else {
          using U = ChainScalarT<T>;
          const ChainModel<U>& cm = md.chain->template get<U>();
          const VecN<U> q = to_chain(mo.th), qd = to_chain(mo.thd), a = to_chain(nud),
                        b = to_chain(nu);
          PoseArray<U> X;
          chain_joint_poses(cm, q.data(), X);
          MatPN<U> Wu(10 * n, n);
          chain_regressor(cm, X, qd.data(), a.data(), b.data(), Wu);  // (36)
          full.resize(10 * n, n);
          for (int k = 0; k < 10 * n; ++k)
            for (int i = 0; i < n; ++i) full(k, i) = from_chain<T>(Wu(k, i));
        }
      },
      md.robot);
  if (md.law_rows.empty()) {
    Omega1 = full;
    return;
  }
  Omega1.resize(static_cast<Eigen::Index>(md.law_rows.size()), n);
  for (size_t k = 0; k < md.law_rows.size(); ++k) Omega1.row(k) = full.row(md.law_rows[k]);
}

// ∂V/∂t and L_fV of the drift f (82)/(98) with the true M, C; L_{g2}V = (∂V/∂σ)M⁻¹ into o.Lg2V
// (a row, also the block the Φ̃1 and d channels share) and ∂V/∂μ into Vm.
template <class T>
void drift_terms(const HjiModel& md, const HjiPoint<T>& x, const Motion<T>& mo, HjiTerms<T>& o,
                 VecN<T>& Vm) {
  const int n = md.n;
  MatN<T> M, C;
  mass_matrix(md, mo.th.data(), M);
  coriolis(md, mo.th, mo.thd, C);
  const MatN<T> Mi = small_inverse(M);
  VecN<T> Vs;
  storage_state_gradient(md, M, x.sigma, x.mu, Vs, Vm);
  o.dVdt = storage_rate(md, mo.th, mo.thd, x.sigma);
  T LfV = T(0.0), Vmu = T(0.0);
  for (int i = 0; i < n; ++i) {
    T fs = T(0.0);  // −(M⁻¹Cσ)_i
    for (int j = 0; j < n; ++j) {
      T Cs = T(0.0);
      for (int k = 0; k < n; ++k) Cs = Cs + C(j, k) * x.sigma[k];
      fs = fs + Mi(i, j) * Cs;
    }
    LfV = LfV + Vs[i] * (-fs);
    Vmu = Vmu + Vm[i] * x.mu[i];
  }
  o.LfV = LfV - md.kappa * Vmu;
  o.Lg2V.resize(n);
  for (int j = 0; j < n; ++j) {
    T g = T(0.0);
    for (int i = 0; i < n; ++i) g = g + Vs[i] * Mi(i, j);
    o.Lg2V[j] = g;
  }
}

// ‖L_gV‖² of the Φ̃1 channel g = [M⁻¹Ω1ᵀ; 0] ((∂V/∂σ)M⁻¹Ω1ᵀ, a p-row) and of the d channel
// g = [M⁻¹; 0].
template <class T>
void shared_channels(const VecN<T>& VsMi, const MatPN<T>& Omega1, T& phi_ch, T& d_ch) {
  const int n = static_cast<int>(VsMi.size()), p = static_cast<int>(Omega1.rows());
  phi_ch = T(0.0);
  for (int k = 0; k < p; ++k) {
    T c = T(0.0);
    for (int i = 0; i < n; ++i) c = c + VsMi[i] * Omega1(k, i);
    phi_ch = phi_ch + c * c;
  }
  d_ch = T(0.0);
  for (int i = 0; i < n; ++i) d_ch = d_ch + VsMi[i] * VsMi[i];
}

// ¼Σ‖L_{g1i}V‖²/γi² of (85): f̃ through g11 = [(1+α)M⁻¹; −κI], Φ̃1 (γ2) and d (γ3).
template <class T>
T disturbance_term(const Hinf1Section& s, double kappa, const VecN<T>& VsMi, const VecN<T>& Vm,
                   const MatPN<T>& Omega1) {
  T phi_ch, d_ch;
  shared_channels(VsMi, Omega1, phi_ch, d_ch);
  T f_ch = T(0.0);
  for (int i = 0; i < VsMi.size(); ++i) {
    const T c = (1.0 + s.alpha) * VsMi[i] - kappa * Vm[i];
    f_ch = f_ch + c * c;
  }
  const Eigen::Vector3d g2 = s.gamma.cwiseAbs2();
  return 0.25 * (f_ch / g2[0] + phi_ch / g2[1] + d_ch / g2[2]);
}

// ¼Σ‖L_{g1i}V‖²/γi² of (100): Φ̃1 (γ1) and d (γ2).
template <class T>
T disturbance_term(const Hinf2Section& s, double, const VecN<T>& VsMi, const VecN<T>&,
                   const MatPN<T>& Omega1) {
  T phi_ch, d_ch;
  shared_channels(VsMi, Omega1, phi_ch, d_ch);
  const Eigen::Vector2d g2 = s.gamma.cwiseAbs2();
  return 0.25 * (phi_ch / g2[0] + d_ch / g2[1]);
}

// The law's R⁻¹, v, q at the state and the two control terms: −¼ L_{g2}V R⁻¹ (L_{g2}V)ᵀ of
// (85)/(100), and L_{g2}V v + vᵀRv of (93) with the law's own v.
template <class T>
void control_terms(const HjiLaw& law, const HjiPoint<T>& x, HjiTerms<T>& o) {
  Stabilizer<T> st;
  law_stabilizer(law, x.sigma, x.mu, o.Omega1, st);
  const int n = static_cast<int>(x.sigma.size());
  o.v = st.v;
  o.Rinv = st.Rinv;
  o.q = st.q;
  const VecN<T>& g = o.Lg2V;
  T gRg = T(0.0);
  for (int i = 0; i < n; ++i) {
    T row = T(0.0);
    for (int j = 0; j < n; ++j) row = row + o.Rinv(i, j) * g[j];
    gRg = gRg + g[i] * row;
  }
  o.ctrl_R = -0.25 * gRg;
  const MatN<T> R = small_inverse(o.Rinv);
  T acc = T(0.0);
  for (int i = 0; i < n; ++i) acc = acc + g[i] * o.v[i];
  for (int i = 0; i < n; ++i) {
    T row = T(0.0);
    for (int j = 0; j < n; ++j) row = row + R(i, j) * o.v[j];
    acc = acc + o.v[i] * row;
  }
  o.ctrl_v = acc;
}

}  // namespace detail

template <class T>
T storage_v0(const HjiModel& md, const T* th, const T* s, const T* m) {
  MatN<T> M;
  detail::mass_matrix(md, th, M);
  const int n = md.n;
  T quad = T(0.0), mm = T(0.0);
  for (int i = 0; i < n; ++i) {
    T row = T(0.0);
    for (int j = 0; j < n; ++j) row = row + M(i, j) * s[j];
    quad = quad + s[i] * row;
    mm = mm + m[i] * m[i];
  }
  return 0.5 * quad + (1.0 + md.alpha()) / (2.0 * md.kappa) * mm;  // (40)
}

template <class T>
void manifold_motion(const HjiModel& md, const HjiPoint<T>& x, Motion<T>& mo) {
  const int n = md.n, m = md.m, r = md.r();
  mo.th.resize(n);
  for (int k = 0; k < r; ++k) mo.th[md.independent[k]] = x.theta1[k];
  for (int j = 0; j < m; ++j) mo.th[md.dependent[j]] = x.theta2[j];
  VecN<T> psi;
  constraint_jacobian(md, mo.th, psi, mo.J);
  MatM<T> J2(m, m);
  MatMN<T> J1(m, r);
  for (int j = 0; j < m; ++j) {
    for (int k = 0; k < r; ++k) J1(j, k) = mo.J(j, md.independent[k]);
    for (int l = 0; l < m; ++l) J2(j, l) = mo.J(j, md.dependent[l]);
  }
  MatMN<T> X = detail::small_solve(J2, J1);  // X = −J2⁻¹J1
  for (int j = 0; j < m; ++j)
    for (int k = 0; k < r; ++k) X(j, k) = -X(j, k);
  mo.thd.resize(n);
  mo.L.resize(n, r);
  mo.Ld.resize(n, r);
  for (int k = 0; k < r; ++k) {
    mo.thd[md.independent[k]] = x.theta_dot1[k];
    for (int c = 0; c < r; ++c) {
      mo.L(md.independent[k], c) = T(k == c ? 1.0 : 0.0);
      mo.Ld(md.independent[k], c) = T(0.0);
    }
  }
  for (int j = 0; j < m; ++j) {
    T v = T(0.0);
    for (int k = 0; k < r; ++k) {
      v = v + X(j, k) * x.theta_dot1[k];
      mo.L(md.dependent[j], k) = X(j, k);
    }
    mo.thd[md.dependent[j]] = v;  // (13)
  }
  MatMN<T> Jd;
  detail::constraint_jacobian_dot(md, mo.th, mo.thd, Jd);
  MatMN<T> B(m, r);  // J̇1 + J̇2 X
  for (int j = 0; j < m; ++j)
    for (int k = 0; k < r; ++k) {
      T b = Jd(j, md.independent[k]);
      for (int l = 0; l < m; ++l) b = b + Jd(j, md.dependent[l]) * X(l, k);
      B(j, k) = b;
    }
  const MatMN<T> Xd = detail::small_solve(J2, B);  // Ẋ = −J2⁻¹(J̇1 + J̇2 X)
  for (int j = 0; j < m; ++j)
    for (int k = 0; k < r; ++k) mo.Ld(md.dependent[j], k) = -Xd(j, k);
}

template <class T>
void hji_terms(const HjiModel& md, const HjiLaw& law, const HjiPoint<T>& x, HjiTerms<T>& o) {
  Motion<T> mo;
  manifold_motion(md, x, mo);
  detail::regressor_at(md, x, mo, o.Omega1);
  VecN<T> Vm;
  detail::drift_terms(md, x, mo, o, Vm);
  o.dist = std::visit(
      [&](const auto& s) {
        return detail::disturbance_term(s, md.kappa, o.Lg2V, Vm, o.Omega1);
      },
      md.section);
  detail::control_terms(law, x, o);
  o.hji = o.dVdt + o.LfV + o.dist + o.ctrl_R + o.q;     // (85)/(100)
  o.closed = o.dVdt + o.LfV + o.dist + o.ctrl_v + o.q;  // (93) at the worst disturbance
  o.q_full = mo.th;
  o.qd_full = mo.thd;
}

#define HINFCON_HJI_INSTANTIATE(T)                                                           \
  template T storage_v0<T>(const HjiModel&, const T*, const T*, const T*);                   \
  template void constraint_jacobian<T>(const HjiModel&, const VecN<T>&, VecN<T>&,            \
                                       MatMN<T>&);                                           \
  template void manifold_motion<T>(const HjiModel&, const HjiPoint<T>&, Motion<T>&);         \
  template void hji_terms<T>(const HjiModel&, const HjiLaw&, const HjiPoint<T>&, HjiTerms<T>&);

}  // namespace hinfcon::hji
