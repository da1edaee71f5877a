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
#include <array>
#include <string>
#include <vector>

#include "hinfcon/analysis/hji/dual.h"
#include "hinfcon/analysis/hji/interval.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/robot/planar2.h"

namespace hinfcon::hji {

constexpr int kP = 5;  // |Φ1| of the planar arm
// Derivative directions of the mean-value form: θ¹, θ̇¹, σ1, σ2, μ1, μ2, λ̃, θ̇_r¹, θ̈_r¹.
constexpr int kDirs = 9;
using DualD = Dual<double, kDirs>;
using DualI = Dual<Interval, kDirs>;

// What a law returns for σ, μ and Ω1 (p×n column-major, Ω1[k + 5i]).
template <class T>
struct LawOut {
  T Rinv[4];  // R⁻¹, row-major
  T v[2];
  T q;
};

// Runtime wrapper of a templated law functor (as ceres::AutoDiffCostFunction wraps a cost).
class HinfLaw {
 public:
  virtual ~HinfLaw() = default;
  virtual std::string name() const = 0;
  virtual void evaluate(const double* s, const double* m, const double* W,
                        LawOut<double>& o) const = 0;
  virtual void evaluate(const Interval* s, const Interval* m, const Interval* W,
                        LawOut<Interval>& o) const = 0;
  virtual void evaluate(const DualD* s, const DualD* m, const DualD* W, LawOut<DualD>& o) const = 0;
  virtual void evaluate(const DualI* s, const DualI* m, const DualI* W, LawOut<DualI>& o) const = 0;
};

template <class F>
class LawAdapter final : public HinfLaw {
 public:
  LawAdapter(F f, std::string name) : f_(std::move(f)), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void evaluate(const double* s, const double* m, const double* W,
                LawOut<double>& o) const override { f_(s, m, W, o); }
  void evaluate(const Interval* s, const Interval* m, const Interval* W,
                LawOut<Interval>& o) const override { f_(s, m, W, o); }
  void evaluate(const DualD* s, const DualD* m, const DualD* W, LawOut<DualD>& o) const override {
    f_(s, m, W, o);
  }
  void evaluate(const DualI* s, const DualI* m, const DualI* W, LawOut<DualI>& o) const override {
    f_(s, m, W, o);
  }

 private:
  F f_;
  std::string name_;
};

// (Ω1ᵀΩ1)_ij for Ω1 p×2 column-major.
template <class T>
T omega_gram(const T* W, int i, int j) {
  T g = W[5 * i] * W[5 * j];
  for (int k = 1; k < kP; ++k) g = g + W[k + 5 * i] * W[k + 5 * j];
  return g;
}

// Section VI: (88), (89), (92).
struct Hinf1Law {
  double alpha = 1.0;
  double KR[4] = {20, 0, 0, 20};
  double gamma[3] = {1.5, 2.0, 1.0};  // f̃, Φ̃1, d
  template <class T>
  void operator()(const T* s, const T* mu, const T* W, LawOut<T>& o) const {
    const double a1 = 1.0 + alpha;
    const double diag = 2.0 * a1 * a1 / (gamma[0] * gamma[0]) + 1.0 / (gamma[2] * gamma[2]);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)  // (89): R⁻¹ = 2(1+α)²/γ1² I + Ω1ᵀΩ1/γ2² + I/γ3² + K_R
        o.Rinv[2 * i + j] = omega_gram(W, i, j) / (gamma[1] * gamma[1]) + KR[2 * i + j] +
                            (i == j ? diag : 0.0);
    for (int i = 0; i < 2; ++i) o.v[i] = -0.5 * (o.Rinv[2 * i] * s[0] + o.Rinv[2 * i + 1] * s[1]);
    const T sKs = s[0] * (KR[0] * s[0] + KR[1] * s[1]) + s[1] * (KR[2] * s[0] + KR[3] * s[1]);
    o.q = 0.25 * sKs + a1 * (1.0 - a1 / (2.0 * gamma[0] * gamma[0])) *
                           (mu[0] * mu[0] + mu[1] * mu[1]);  // (88)
  }
};

// Section VII: (102), (103), (105).
struct Hinf2Law {
  double alpha = 1.0;
  double KR[4] = {20, 0, 0, 20};
  double gamma[2] = {2.0, 1.0};  // Φ̃1, d
  template <class T>
  void operator()(const T* s, const T* mu, const T* W, LawOut<T>& o) const {
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)  // (103): R⁻¹ = Ω1ᵀΩ1/γ1² + I/γ2² + K_R
        o.Rinv[2 * i + j] = omega_gram(W, i, j) / (gamma[0] * gamma[0]) + KR[2 * i + j] +
                            (i == j ? 1.0 / (gamma[1] * gamma[1]) : 0.0);
    for (int i = 0; i < 2; ++i) o.v[i] = -0.5 * (o.Rinv[2 * i] * s[0] + o.Rinv[2 * i + 1] * s[1]);
    const T sKs = s[0] * (KR[0] * s[0] + KR[1] * s[1]) + s[1] * (KR[2] * s[0] + KR[3] * s[1]);
    o.q = 0.25 * sKs + (1.0 + alpha) * (mu[0] * mu[0] + mu[1] * mu[1]);  // (102)
  }
};

// The constant description of the check: plant, constraint, partition, gains and prescribed γ's.
struct HjiModel {
  Planar2Maths maths{1.0, 1.0, 0.0, 0.0};
  std::array<double, kP> phi{};  // true Φ1 (the plant's M and C)
  int section = 7;               // 6: (82), (85); 7: (98), (100)
  double alpha = 1.0, kappa = 20.0, Lambda = 5.0;
  std::vector<double> gamma;     // VI: γ(f̃), γ(Φ̃1), γ(d); VII: γ(Φ̃1), γ(d)
  int i1 = 0, i2 = 1;            // joint index of θ¹ and of θ²
  bool circle = false;
  LineSurface line{1.2, 0.0, 1.0, 0.0};
  CircleSurface circ{0.0, 0.0, 1.0};

  template <class T>
  void psi(const T* q, T* out) const {
    T p[2];
    maths.end_effector(q, p);
    if (circle)
      circ(static_cast<const T*>(p), out);
    else
      line(static_cast<const T*>(p), out);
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
         (1.0 + md.alpha) / (2.0 * md.kappa) * (m[0] * m[0] + m[1] * m[1]);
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

template <class T>
void hji_terms(const HjiModel& md, const HinfLaw& law, const HjiPoint<T>& x, HjiTerms<T>& o) {
  const int i1 = md.i1, i2 = md.i2;
  T th[2];
  th[i1] = x.theta1;
  th[i2] = x.theta2;
  // J = ∂Ψ/∂θ (5) by a Dual over θ.
  using D2 = Dual<T, 2>;
  T J[2];
  {
    D2 q[2] = {D2(th[0], 0), D2(th[1], 1)}, y[1];
    md.psi(static_cast<const D2*>(q), y);
    J[0] = y[0].v[0];
    J[1] = y[0].v[1];
  }
  const T X = -J[i1] / J[i2];  // L = [I; −J2⁻¹J1] (15)
  T L[2], thd[2];
  L[i1] = T(1.0);
  L[i2] = X;
  thd[i1] = x.theta_dot1;
  thd[i2] = X * x.theta_dot1;  // (13)
  // J̇ = Σ_k ∂J/∂θ_k θ̇_k: outer Dual over θ, inner Dual seeded with θ̇.
  using D1 = Dual<T, 1>;
  using DD = Dual<D1, 2>;
  T Jd[2];
  {
    DD q[2], y[1];
    for (int k = 0; k < 2; ++k) {
      D1 a(th[k]);
      a.v[0] = thd[k];
      q[k] = DD(a, k);
    }
    md.psi(static_cast<const DD*>(q), y);
    Jd[0] = y[0].v[0].v[0];
    Jd[1] = y[0].v[1].v[0];
  }
  T Ld[2];
  Ld[i1] = T(0.0);
  Ld[i2] = -(Jd[i1] + Jd[i2] * X) / J[i2];  // Ẋ = −J2⁻¹(J̇1 + J̇2 X)
  T nu[2], nud[2];
  for (int i = 0; i < 2; ++i) {
    const T f_err = J[i] * x.lambda_err;                               // (28)
    nu[i] = L[i] * x.qr1 - x.mu[i];                                    // (31)
    nud[i] = L[i] * x.ar1 + Ld[i] * x.qr1 + md.kappa * (x.mu[i] + f_err);  // (33)
  }
  md.maths.regressor(static_cast<const T*>(th), static_cast<const T*>(thd),
                     static_cast<const T*>(nud), static_cast<const T*>(nu), o.Omega1);  // (36)
  // True M, C of the virtual system (82)/(98).
  T M[4], C[4];
  md.maths.mass_matrix(static_cast<const T*>(th), md.phi.data(), M);
  md.maths.coriolis(static_cast<const T*>(th), static_cast<const T*>(thd), md.phi.data(), C);
  const T det = M[0] * M[3] - M[1] * M[2];
  const T Mi[4] = {M[3] / det, -M[1] / det, -M[2] / det, M[0] / det};
  // ∇V0 (40) over (θ1, θ2, σ1, σ2, μ1, μ2).
  T Vth[2], Vs[2], Vm[2];
  {
    T grad[6];
    storage_gradient(md, th, x.sigma, x.mu, grad);
    for (int k = 0; k < 2; ++k) {
      Vth[k] = grad[k];
      Vs[k] = grad[2 + k];
      Vm[k] = grad[4 + k];
    }
  }
  o.dVdt = Vth[0] * thd[0] + Vth[1] * thd[1];
  T fs[2];
  {
    const T Cs0 = C[0] * x.sigma[0] + C[1] * x.sigma[1];
    const T Cs1 = C[2] * x.sigma[0] + C[3] * x.sigma[1];
    fs[0] = -(Mi[0] * Cs0 + Mi[1] * Cs1);
    fs[1] = -(Mi[2] * Cs0 + Mi[3] * Cs1);
  }
  o.LfV = Vs[0] * fs[0] + Vs[1] * fs[1] - md.kappa * (Vm[0] * x.mu[0] + Vm[1] * x.mu[1]);  // f (82)
  // L_{g2}V = (∂V/∂σ) M⁻¹ (row), also the block shared by the Φ̃1 and d channels.
  T VsMi[2];
  VsMi[0] = Vs[0] * Mi[0] + Vs[1] * Mi[2];
  VsMi[1] = Vs[0] * Mi[1] + Vs[1] * Mi[3];
  o.Lg2V[0] = VsMi[0];
  o.Lg2V[1] = VsMi[1];
  // L_{g}V for g = [M⁻¹Ω1ᵀ; 0]: (∂V/∂σ) M⁻¹ Ω1ᵀ, a p-row.
  T phi_ch = T(0.0);
  for (int k = 0; k < kP; ++k) {
    const T c = VsMi[0] * o.Omega1[k] + VsMi[1] * o.Omega1[k + kP];
    phi_ch = phi_ch + c * c;
  }
  const T d_ch = VsMi[0] * VsMi[0] + VsMi[1] * VsMi[1];
  const auto g2 = [&](int i) { return md.gamma[i] * md.gamma[i]; };
  if (md.section == 6) {
    // g11 = [(1+α)M⁻¹; −κI]: (1+α)(∂V/∂σ)M⁻¹ − κ ∂V/∂μ.
    T f_ch = T(0.0);
    for (int i = 0; i < 2; ++i) {
      const T c = (1.0 + md.alpha) * VsMi[i] - md.kappa * Vm[i];
      f_ch = f_ch + c * c;
    }
    o.dist = 0.25 * (f_ch / g2(0) + phi_ch / g2(1) + d_ch / g2(2));  // (85)
  } else {
    o.dist = 0.25 * (phi_ch / g2(0) + d_ch / g2(1));  // (100)
  }
  LawOut<T> lo;
  law.evaluate(x.sigma, x.mu, o.Omega1, lo);
  for (int k = 0; k < 4; ++k) o.Rinv[k] = lo.Rinv[k];
  o.v[0] = lo.v[0];
  o.v[1] = lo.v[1];
  o.q = lo.q;
  const T* Ri = lo.Rinv;
  o.ctrl_R = -0.25 * (VsMi[0] * (Ri[0] * VsMi[0] + Ri[1] * VsMi[1]) +
                      VsMi[1] * (Ri[2] * VsMi[0] + Ri[3] * VsMi[1]));
  const T rdet = Ri[0] * Ri[3] - Ri[1] * Ri[2];
  const T R[4] = {Ri[3] / rdet, -Ri[1] / rdet, -Ri[2] / rdet, Ri[0] / rdet};
  o.ctrl_v = VsMi[0] * lo.v[0] + VsMi[1] * lo.v[1] +
             lo.v[0] * (R[0] * lo.v[0] + R[1] * lo.v[1]) + lo.v[1] * (R[2] * lo.v[0] + R[3] * lo.v[1]);
  o.hji = o.dVdt + o.LfV + o.dist + o.ctrl_R + o.q;     // (85)/(100)
  o.closed = o.dVdt + o.LfV + o.dist + o.ctrl_v + o.q;  // (93) at the worst disturbance
  for (int i = 0; i < 2; ++i) {
    o.q_full[i] = th[i];
    o.qd_full[i] = thd[i];
  }
}

}  // namespace hinfcon::hji
