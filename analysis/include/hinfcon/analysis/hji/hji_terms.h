#pragma once
// The HJI left-hand side (85)/(100) assembled from its parts, templated on the scalar (double,
// Interval, Dual of either) so that one code path is evaluated at points, enclosed over boxes and
// differentiated for the mean-value form.
//
// Virtual system (82) (Section VI) / (98) (Section VII) in x = [σ; μ], time varying through the
// motion θ(t), θ̇(t) = L θ̇¹ on Ψ = 0 (true M, C of the plant):
//   f(x) = [−M⁻¹Cσ; −κμ], g2 = [M⁻¹; 0],
//   VI:  g11 = [(1+α)M⁻¹; −κI] (f̃), g12 = [M⁻¹Ω1ᵀ; 0] (Φ̃1), g13 = [M⁻¹; 0] (d), γ1, γ2, γ3;
//   VII: g11 = [M⁻¹Ω1ᵀ; 0] (Φ̃1), g12 = [M⁻¹; 0] (d), γ1, γ2.
// Storage V = V0 = ½σᵀM(θ)σ + (1+α)/(2κ)‖μ‖² (40); ∇V by Dual numbers through M(θ), and
// ∂V/∂t = (∂V/∂θ) θ̇ (V depends on t through θ(t) only).
//   hji    = ∂V/∂t + L_fV + ¼(Σ‖L_{g1i}V‖²/γi² − L_{g2}V R⁻¹(L_{g2}V)ᵀ) + q          (85)/(100)
//   closed = ∂V/∂t + L_fV + ¼Σ‖L_{g1i}V‖²/γi² + L_{g2}V v + vᵀRv + q                  (93)
// with R⁻¹, v and q from the law. closed ≥ hji whenever R ≻ 0, with equality iff
// v = −½R⁻¹(L_{g2}V)ᵀ (92)/(105); closed ≤ 0 is the pointwise dissipation inequality behind
// (96)/(107) for the worst disturbance, so a wrong sign in v shows up there.
// Ω1 = Ω1(θ, θ̇, ν̇, ν) (36) with ν = Lθ̇_r¹ − μ (31), ν̇ = Lθ̈_r¹ + L̇θ̇_r¹ + κ(μ + f̃) (33, NOTES),
// f̃ = Jᵀλ̃ (28).
// The law's R⁻¹, v and q are the section's own stabiliser template (hji_law.h).
#include <array>
#include <variant>

#include "hinfcon/common/dual.h"
#include "hinfcon/analysis/hji/hji_law.h"
#include "hinfcon/common/interval.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/robot/planar2.h"

namespace hinfcon::hji {

constexpr int kP = 5;  // |Φ1| of the planar arm

// The constant description of the check: plant, constraint, partition, and the section whose
// gains are the law's and whose γ's are the ones (85)/(100) prescribe.
struct HjiModel {
  Planar2Maths maths{1.0, 1.0, 0.0, 0.0};
  std::array<double, kP> phi{};  // true Φ1 (the plant's M and C)
  HinfSection section;           // Hinf1Section: (82), (85); Hinf2Section: (98), (100)
  double kappa = 20.0, Lambda = 5.0;
  int i1 = 0, i2 = 1;            // joint index of θ¹ and of θ²
  std::variant<LineSurface, CircleSurface> surface = LineSurface{1.2, 0.0, 1.0, 0.0};

  double alpha() const {
    return std::visit([](const auto& s) { return s.alpha; }, section);
  }
  template <class T>
  void psi(const T* q, T* out) const {
    T p[2];
    maths.end_effector(q, p);
    std::visit([&](const auto& s) { s(static_cast<const T*>(p), out); }, surface);
  }
};

// One state of the virtual system with the motion it is evaluated on.
template <class T>
struct HjiPoint {
  T theta1, theta2;  // θ¹ and θ² on Ψ = 0
  T theta_dot1;      // θ̇¹
  T sigma[2], mu[2];
  T lambda_err;      // λ̃ = λ − λ_d
  T qr1, ar1;        // θ̇_r¹ (25), θ̈_r¹ (NOTES (33))
};

template <class T>
struct HjiTerms {
  T dVdt, LfV, dist, ctrl_R, ctrl_v, q;
  T hji, closed;
  T v[2], Rinv[4], Lg2V[2];
  T Omega1[2 * kP];
  T q_full[2], qd_full[2];  // θ and θ̇ in joint order
};

// V0 = ½σᵀM(θ)σ + (1+α)/(2κ)‖μ‖² (40), true M.
template <class T>
T storage_v0(const HjiModel& md, const T* th, const T* s, const T* m) {
  T M[4];
  md.maths.mass_matrix(th, md.phi.data(), M);
  return 0.5 * (s[0] * (M[0] * s[0] + M[1] * s[1]) + s[1] * (M[2] * s[0] + M[3] * s[1])) +
         (1.0 + md.alpha()) / (2.0 * md.kappa) * (m[0] * m[0] + m[1] * m[1]);
}

// ∂V0/∂(θ1, θ2, σ1, σ2, μ1, μ2) by a Dual through M(θ).
template <class T>
void storage_gradient(const HjiModel& md, const T* th, const T* s, const T* m, T* grad) {
  using D6 = Dual<T, 6>;
  const D6 q[2] = {D6(th[0], 0), D6(th[1], 1)};
  const D6 sd[2] = {D6(s[0], 2), D6(s[1], 3)};
  const D6 md_[2] = {D6(m[0], 4), D6(m[1], 5)};
  const D6 V = storage_v0(md, q, sd, md_);
  for (int k = 0; k < 6; ++k) grad[k] = V.v[k];
}

// The law's stabiliser (hji_law.h) at σ, μ and Ω1 (p×2 column-major, Ω1[k + p i]).
template <class T>
void law_stabilizer(const HjiLaw& law, const T* sigma, const T* mu, const T* Omega1,
                    Stabilizer<T>& out) {
  VecN<T> s(2), m(2);
  MatPN<T> W(kP, 2);
  for (int i = 0; i < 2; ++i) {
    s[i] = sigma[i];
    m[i] = mu[i];
    for (int k = 0; k < kP; ++k) W(k, i) = Omega1[k + kP * i];
  }
  law.stabilizer(s, m, W, out);
}

// The motion the virtual system is evaluated on: θ, θ̇ in joint order with θ̇ = Lθ̇¹ (13),
// J = ∂Ψ/∂θ (5), L = [I; −J2⁻¹J1] (15) and L̇.
template <class T>
struct Motion {
  T th[2], thd[2], J[2], L[2], Ld[2];
};

template <class T>
void manifold_motion(const HjiModel& md, const HjiPoint<T>& x, Motion<T>& mo) {
  const int i1 = md.i1, i2 = md.i2;
  mo.th[i1] = x.theta1;
  mo.th[i2] = x.theta2;
  using D2 = Dual<T, 2>;  // J by a Dual over θ
  {
    D2 q[2] = {D2(mo.th[0], 0), D2(mo.th[1], 1)}, y[1];
    md.psi(static_cast<const D2*>(q), y);
    mo.J[0] = y[0].v[0];
    mo.J[1] = y[0].v[1];
  }
  const T X = -mo.J[i1] / mo.J[i2];
  mo.L[i1] = T(1.0);
  mo.L[i2] = X;
  mo.thd[i1] = x.theta_dot1;
  mo.thd[i2] = X * x.theta_dot1;  // (13)
  // J̇ = Σ_k ∂J/∂θ_k θ̇_k: outer Dual over θ, inner Dual seeded with θ̇.
  using D1 = Dual<T, 1>;
  using DD = Dual<D1, 2>;
  T Jd[2];
  {
    DD q[2], y[1];
    for (int k = 0; k < 2; ++k) {
      D1 a(mo.th[k]);
      a.v[0] = mo.thd[k];
      q[k] = DD(a, k);
    }
    md.psi(static_cast<const DD*>(q), y);
    Jd[0] = y[0].v[0].v[0];
    Jd[1] = y[0].v[1].v[0];
  }
  mo.Ld[i1] = T(0.0);
  mo.Ld[i2] = -(Jd[i1] + Jd[i2] * X) / mo.J[i2];  // Ẋ = −J2⁻¹(J̇1 + J̇2 X)
}

// Ω1(θ, θ̇, ν̇, ν) (36) with ν (31), ν̇ (33) and f̃ = Jᵀλ̃ (28).
template <class T>
void regressor_at(const HjiModel& md, const HjiPoint<T>& x, const Motion<T>& mo, T* Omega1) {
  T nu[2], nud[2];
  for (int i = 0; i < 2; ++i) {
    const T f_err = mo.J[i] * x.lambda_err;                                       // (28)
    nu[i] = mo.L[i] * x.qr1 - x.mu[i];                                            // (31)
    nud[i] = mo.L[i] * x.ar1 + mo.Ld[i] * x.qr1 + md.kappa * (x.mu[i] + f_err);  // (33)
  }
  md.maths.regressor(static_cast<const T*>(mo.th), static_cast<const T*>(mo.thd),
                     static_cast<const T*>(nud), static_cast<const T*>(nu), Omega1);  // (36)
}

// ∂V/∂t and L_fV of the drift f (82)/(98) with the true M, C; L_{g2}V = (∂V/∂σ)M⁻¹ into o.Lg2V
// (a row, also the block the Φ̃1 and d channels share) and ∂V/∂μ into Vm.
template <class T>
void drift_terms(const HjiModel& md, const HjiPoint<T>& x, const Motion<T>& mo, HjiTerms<T>& o,
                 T* Vm) {
  T M[4], C[4];
  md.maths.mass_matrix(static_cast<const T*>(mo.th), md.phi.data(), M);
  md.maths.coriolis(static_cast<const T*>(mo.th), static_cast<const T*>(mo.thd), md.phi.data(), C);
  const T det = M[0] * M[3] - M[1] * M[2];
  const T Mi[4] = {M[3] / det, -M[1] / det, -M[2] / det, M[0] / det};
  T grad[6];  // ∇V0 (40) over (θ1, θ2, σ1, σ2, μ1, μ2)
  storage_gradient(md, mo.th, x.sigma, x.mu, grad);
  const T* Vth = grad;
  const T* Vs = grad + 2;
  Vm[0] = grad[4];
  Vm[1] = grad[5];
  o.dVdt = Vth[0] * mo.thd[0] + Vth[1] * mo.thd[1];
  const T Cs0 = C[0] * x.sigma[0] + C[1] * x.sigma[1];
  const T Cs1 = C[2] * x.sigma[0] + C[3] * x.sigma[1];
  const T fs[2] = {-(Mi[0] * Cs0 + Mi[1] * Cs1), -(Mi[2] * Cs0 + Mi[3] * Cs1)};
  o.LfV = Vs[0] * fs[0] + Vs[1] * fs[1] - md.kappa * (Vm[0] * x.mu[0] + Vm[1] * x.mu[1]);
  o.Lg2V[0] = Vs[0] * Mi[0] + Vs[1] * Mi[2];
  o.Lg2V[1] = Vs[0] * Mi[1] + Vs[1] * Mi[3];
}

// ‖L_gV‖² of the Φ̃1 channel g = [M⁻¹Ω1ᵀ; 0] ((∂V/∂σ)M⁻¹Ω1ᵀ, a p-row) and of the d channel
// g = [M⁻¹; 0].
template <class T>
void shared_channels(const T* VsMi, const T* Omega1, T& phi_ch, T& d_ch) {
  phi_ch = T(0.0);
  for (int k = 0; k < kP; ++k) {
    const T c = VsMi[0] * Omega1[k] + VsMi[1] * Omega1[k + kP];
    phi_ch = phi_ch + c * c;
  }
  d_ch = VsMi[0] * VsMi[0] + VsMi[1] * VsMi[1];
}

// ¼Σ‖L_{g1i}V‖²/γi² of (85): f̃ through g11 = [(1+α)M⁻¹; −κI], Φ̃1 (γ2) and d (γ3).
template <class T>
T disturbance_term(const Hinf1Section& s, double kappa, const T* VsMi, const T* Vm,
                   const T* Omega1) {
  T phi_ch, d_ch;
  shared_channels(VsMi, Omega1, phi_ch, d_ch);
  T f_ch = T(0.0);
  for (int i = 0; i < 2; ++i) {
    const T c = (1.0 + s.alpha) * VsMi[i] - kappa * Vm[i];
    f_ch = f_ch + c * c;
  }
  const Eigen::Vector3d g2 = s.gamma.cwiseAbs2();
  return 0.25 * (f_ch / g2[0] + phi_ch / g2[1] + d_ch / g2[2]);
}

// ¼Σ‖L_{g1i}V‖²/γi² of (100): Φ̃1 (γ1) and d (γ2).
template <class T>
T disturbance_term(const Hinf2Section& s, double, const T* VsMi, const T*, const T* Omega1) {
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
  for (int i = 0; i < 2; ++i) {
    o.v[i] = st.v[i];
    for (int j = 0; j < 2; ++j) o.Rinv[2 * i + j] = st.Rinv(i, j);
  }
  o.q = st.q;
  const T* Ri = o.Rinv;
  const T* g = o.Lg2V;
  o.ctrl_R = -0.25 * (g[0] * (Ri[0] * g[0] + Ri[1] * g[1]) + g[1] * (Ri[2] * g[0] + Ri[3] * g[1]));
  const T rdet = Ri[0] * Ri[3] - Ri[1] * Ri[2];
  const T R[4] = {Ri[3] / rdet, -Ri[1] / rdet, -Ri[2] / rdet, Ri[0] / rdet};
  const T* v = o.v;
  o.ctrl_v = g[0] * v[0] + g[1] * v[1] + v[0] * (R[0] * v[0] + R[1] * v[1]) +
             v[1] * (R[2] * v[0] + R[3] * v[1]);
}

template <class T>
void hji_terms(const HjiModel& md, const HjiLaw& law, const HjiPoint<T>& x, HjiTerms<T>& o) {
  Motion<T> mo;
  manifold_motion(md, x, mo);
  regressor_at(md, x, mo, o.Omega1);
  T Vm[2];
  drift_terms(md, x, mo, o, Vm);
  o.dist = std::visit(
      [&](const auto& s) { return disturbance_term(s, md.kappa, o.Lg2V, Vm, o.Omega1); },
      md.section);
  control_terms(law, x, o);
  o.hji = o.dVdt + o.LfV + o.dist + o.ctrl_R + o.q;     // (85)/(100)
  o.closed = o.dVdt + o.LfV + o.dist + o.ctrl_v + o.q;  // (93) at the worst disturbance
  for (int i = 0; i < 2; ++i) {
    o.q_full[i] = mo.th[i];
    o.qd_full[i] = mo.thd[i];
  }
}

}  // namespace hinfcon::hji
