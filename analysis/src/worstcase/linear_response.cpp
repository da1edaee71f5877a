#include "hinfcon/analysis/worstcase/linear_response.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>
#include <vector>

#include "hinfcon/common/error.h"

namespace hinfcon::worstcase {

struct LinearResponse::Precomputed {
  // pwc
  Eigen::MatrixXd Phi, Gamma, W;  // e^{FΔ} = [Φ Γ; 0 I], W = ∫₀^Δ e^{Fᵀt}HᵀH e^{Ft} dt
  // fourier
  Eigen::MatrixXd Qz, Qv;  // ∫‖z‖² = cᵀQz c, V(x(T)) = cᵀQv c (Qv empty without storage)
};

namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

Mat symmetric_part(const Mat& X) { return 0.5 * (X + X.transpose()); }

class PwcEvaluator final : public ResponseEvaluator {
 public:
  PwcEvaluator(const LinearResponse& sys, const LinearResponse::Precomputed& pre)
      : ResponseEvaluator(sys.basis().size()),
        pre_(pre),
        P_(sys.system().P),
        K_(sys.basis().terms),
        scale_(1.0 / std::sqrt(sys.basis().interval())),
        n_(sys.system().states()),
        m_(sys.system().inputs()),
        x_(n_),
        s_(n_ + m_),
        next_(n_),
        lambda_(n_),
        g_u_(m_),
        Ws_(n_ + m_, K_) {}

 private:
  // Forward: s_k = [x_k; u_k], J = Σ s_kᵀ W s_k (+ x_Kᵀ P x_K). Adjoint with λ_K = 2 P x_K:
  // ∂J/∂u_k = 2 (W s_k)_u + Γᵀ λ_{k+1},  λ_k = 2 (W s_k)_x + Φᵀ λ_{k+1}.
  Response DoEvaluate(const Vec& c, Vec* gradient) override {
    Response r;
    x_.setZero();
    for (int k = 0; k < K_; ++k) {
      s_.head(n_) = x_;
      for (int ch = 0; ch < m_; ++ch) s_[n_ + ch] = scale_ * c[ch * K_ + k];
      Ws_.col(k).noalias() = pre_.W * s_;
      r.output_energy += s_.dot(Ws_.col(k));
      next_.noalias() = pre_.Phi * x_;
      next_.noalias() += pre_.Gamma * s_.tail(m_);
      x_.swap(next_);
    }
    if (P_.size() > 0) r.terminal_storage = x_.dot(P_ * x_);
    if (gradient) {
      if (P_.size() > 0)
        lambda_.noalias() = 2.0 * P_ * x_;
      else
        lambda_.setZero();
      for (int k = K_ - 1; k >= 0; --k) {
        g_u_ = 2.0 * Ws_.col(k).tail(m_);
        g_u_.noalias() += pre_.Gamma.transpose() * lambda_;
        for (int ch = 0; ch < m_; ++ch) (*gradient)[ch * K_ + k] = scale_ * g_u_[ch];
        next_ = 2.0 * Ws_.col(k).head(n_);
        next_.noalias() += pre_.Phi.transpose() * lambda_;
        lambda_.swap(next_);
      }
    }
    return r;
  }

  const LinearResponse::Precomputed& pre_;
  const Mat& P_;
  int K_;
  double scale_;
  int n_, m_;
  Vec x_, s_, next_, lambda_, g_u_;
  Mat Ws_;  // W s_k, kept for the adjoint sweep
};

class QuadraticEvaluator final : public ResponseEvaluator {
 public:
  QuadraticEvaluator(int size, const LinearResponse::Precomputed& pre)
      : ResponseEvaluator(size), pre_(pre), Qc_(size), Qvc_(size) {}

 private:
  Response DoEvaluate(const Vec& c, Vec* gradient) override {
    Response r;
    Qc_.noalias() = pre_.Qz * c;
    r.output_energy = c.dot(Qc_);
    if (pre_.Qv.size() > 0) {
      Qvc_.noalias() = pre_.Qv * c;
      r.terminal_storage = c.dot(Qvc_);
      Qc_ += Qvc_;
    }
    if (gradient) *gradient = 2.0 * Qc_;
    return r;
  }

  const LinearResponse::Precomputed& pre_;
  Vec Qc_, Qvc_;
};

void precompute_pwc(const gain::LinearSystem& s, const DisturbanceBasis& basis,
                    LinearResponse::Precomputed& pre) {
  const Eigen::Index n = s.states(), m = s.inputs();
  Mat F = Mat::Zero(n + m, n + m);
  F.topLeftCorner(n, n) = s.A;
  F.topRightCorner(n, m) = s.B;
  Mat H(s.outputs(), n + m);
  H << s.C, s.D;
  Mat exp_F;
  exp_and_gramian(F, H.transpose() * H, basis.interval(), exp_F, pre.W);
  pre.Phi = exp_F.topLeftCorner(n, n);
  pre.Gamma = exp_F.topRightCorner(n, m);
}

// The exosystem: per channel a constant state (harmonic 0) and an oscillator (p, q),
// ṗ = −ω q, q̇ = ω p, per harmonic ω = hω₁ ≥ ω₁; p(t) = c_cos cos ωt + c_sin sin ωt when
// p(0) = c_cos, q(0) = −c_sin.
void precompute_fourier(const gain::LinearSystem& s, const DisturbanceBasis& basis,
                        LinearResponse::Precomputed& pre) {
  const int n = s.states(), m = s.inputs(), K = basis.terms;
  struct Term {
    int harmonic, type;
  };
  std::vector<Term> terms(K);
  for (int k = 0; k < K; ++k) basis.fourier_term(k, terms[k].harmonic, terms[k].type);
  // Exosystem states of one channel: slot 0 for the constant (if used), then 2 per harmonic.
  const int h_lo = std::max(terms.front().harmonic, 1), h_hi = terms.back().harmonic;
  const bool has_constant = terms.front().harmonic == 0;
  const int has_osc = h_hi >= 1 ? 1 : 0;
  const int per_channel = (has_constant ? 1 : 0) + has_osc * 2 * (h_hi - h_lo + 1);
  const int nx = m * per_channel;
  const auto osc_state = [&](int ch, int h) {
    return ch * per_channel + (has_constant ? 1 : 0) + 2 * (h - h_lo);
  };
  Mat Omega = Mat::Zero(nx, nx), E = Mat::Zero(m, nx), S = Mat::Zero(nx, basis.size());
  const double w1 = basis.fundamental(), T = basis.horizon;
  for (int ch = 0; ch < m; ++ch) {
    if (has_constant) E(ch, ch * per_channel) = 1.0 / std::sqrt(T);
    for (int h = h_lo; has_osc && h <= h_hi; ++h) {
      const int p = osc_state(ch, h);
      Omega(p, p + 1) = -h * w1;
      Omega(p + 1, p) = h * w1;
      E(ch, p) = std::sqrt(2.0 / T);
    }
    for (int k = 0; k < K; ++k) {
      const int j = ch * K + k;
      if (terms[k].type == 0)
        S(ch * per_channel, j) = 1.0;
      else if (terms[k].type == 1)
        S(osc_state(ch, terms[k].harmonic), j) = 1.0;
      else
        S(osc_state(ch, terms[k].harmonic) + 1, j) = -1.0;
    }
  }
  Mat F = Mat::Zero(n + nx, n + nx);
  F.topLeftCorner(n, n) = s.A;
  F.topRightCorner(n, nx) = s.B * E;
  F.bottomRightCorner(nx, nx) = Omega;
  Mat H(s.outputs(), n + nx);
  H << s.C, s.D * E;
  Mat exp_F, G;
  exp_and_gramian(F, H.transpose() * H, T, exp_F, G);
  pre.Qz = symmetric_part(S.transpose() * G.bottomRightCorner(nx, nx) * S);
  if (s.has_storage()) {
    const Mat L = exp_F.topRightCorner(n, nx) * S;  // x(T) = L c
    pre.Qv = symmetric_part(L.transpose() * s.P * L);
  }
}

}  // namespace

void exp_and_gramian(const Mat& F, const Mat& M, double tau, Mat& exp_F, Mat& gramian) {
  const Eigen::Index n = F.rows();
  check_size("exp_and_gramian: F columns", n, F.cols());
  check_size("exp_and_gramian: M rows", n, M.rows());
  check_size("exp_and_gramian: M columns", n, M.cols());
  if (!(tau > 0.0) || !std::isfinite(tau))
    throw ConfigError("exp_and_gramian: tau: expected a positive finite time, got " +
                      std::to_string(tau));
  const double norm = F.cwiseAbs().colwise().sum().maxCoeff();
  double step = tau;
  int doublings = 0;
  while (norm * step > 0.5) step *= 0.5, ++doublings;
  Mat big = Mat::Zero(2 * n, 2 * n);
  big.topLeftCorner(n, n) = -F.transpose() * step;
  big.topRightCorner(n, n) = M * step;
  big.bottomRightCorner(n, n) = F * step;
  const Mat E = big.exp();
  exp_F = E.bottomRightCorner(n, n);
  gramian = symmetric_part(exp_F.transpose() * E.topRightCorner(n, n));
  for (int d = 0; d < doublings; ++d) {
    gramian = symmetric_part(gramian + exp_F.transpose() * gramian * exp_F);
    exp_F = exp_F * exp_F;
  }
}

DisturbanceBasis peak_basis(const gain::LinearSystem& system, double peak_frequency, int terms,
                            double horizon) {
  system.validate("peak basis");
  DisturbanceBasis b;
  b.channels = system.inputs();
  b.terms = terms;
  if (!std::isfinite(peak_frequency)) {  // ‖G‖∞ = σ_max(D), approached as ω → ∞ (header)
    b.kind = BasisKind::kPiecewiseConstant;
    b.horizon = horizon > 0.0 ? horizon : 50.0;
    b.validate();
    return b;
  }
  if (!(peak_frequency >= 0.0))
    throw ConfigError("peak basis: peak frequency: expected a non-negative frequency, got " +
                      std::to_string(peak_frequency));
  const Eigen::VectorXcd poles = system.A.eigenvalues();
  double d = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < poles.size(); ++i)
    d = std::min(d, std::abs(poles[i] - std::complex<double>(0.0, peak_frequency)));
  if (!(d > 0.0))
    throw ConfigError("peak basis: A has an eigenvalue at the peak j" +
                      std::to_string(peak_frequency) + " (the norm is infinite)");
  constexpr double kTwoPi = 6.28318530717958647692;
  b.kind = BasisKind::kFourier;
  b.horizon = horizon > 0.0 ? horizon : kPeakWidths / d;
  if (!(horizon > 0.0) && peak_frequency > 0.0)
    b.horizon = std::max(b.horizon, kPeakPeriods * kTwoPi / peak_frequency);
  const long h_peak = std::lround(peak_frequency * b.horizon / kTwoPi);
  b.first_harmonic = static_cast<int>(std::max(0L, h_peak - terms / 4));
  b.validate();
  return b;
}

LinearResponse::LinearResponse(gain::LinearSystem system, const DisturbanceBasis& basis,
                               std::string name)
    : DisturbedSystem(basis), system_(std::move(system)), name_(std::move(name)) {
  system_.validate(name_);
  if (basis.channels != system_.inputs())
    throw ConfigError("disturbance basis: channels: expected " + std::to_string(system_.inputs()) +
                      " (the inputs of B in " + name_ + "), got " + std::to_string(basis.channels));
  auto pre = std::make_unique<Precomputed>();
  if (basis.kind == BasisKind::kPiecewiseConstant)
    precompute_pwc(system_, basis, *pre);
  else
    precompute_fourier(system_, basis, *pre);
  pre_ = std::move(pre);
}

LinearResponse::~LinearResponse() = default;

std::string LinearResponse::DoDescribe() const {
  return "linear system " + name_ + " (" + std::to_string(system_.states()) + " states, " +
         std::to_string(system_.inputs()) + " inputs, " + std::to_string(system_.outputs()) +
         " outputs" + (system_.has_storage() ? ", terminal storage x'Px" : "") +
         "), exact simulation";
}

std::unique_ptr<ResponseEvaluator> LinearResponse::DoMakeEvaluator() const {
  if (basis().kind == BasisKind::kPiecewiseConstant)
    return std::make_unique<PwcEvaluator>(*this, *pre_);
  return std::make_unique<QuadraticEvaluator>(basis().size(), *pre_);
}

}  // namespace hinfcon::worstcase
