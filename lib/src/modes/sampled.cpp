#include "hinfcon/modes/sampled.h"

#include <algorithm>
#include <cmath>

#include "hinfcon/common/error.h"
#include "hinfcon/common/limits.h"

namespace hinfcon {

SampledLaw::SampledLaw(std::unique_ptr<AdaptiveLaw> law, double Ts, SampleForce force)
    : law_(std::move(law)), Ts_(Ts), force_(force) {
  if (!(Ts_ > 0.0 && std::isfinite(Ts_)))
    throw ConfigError("numerics.Ts: the controller period must be positive, got " +
                      std::to_string(Ts_) + " s");
  n_ = law_->layout().n;
  held_ = law_->num_states();
  Columns inner;
  law_->declare_signals(inner);
  inner_columns_ = inner.count();
}

void SampledLaw::initial_states(const Measurement& m0, const VecC& lambda0, double* z0) const {
  law_->initial_states(m0, lambda0, z0);
  for (int i = 0; i < 3 * n_; ++i) z0[held_ + i] = 0.0;
  // u_0 at t_0 = 0 from the force measured before any torque acted; with kSolved the simulator
  // samples t0 again on the solved loop.
  Measurement m = m0;
  m.z.assign(z0, num_states());
  const auto w = law_->make_workspace();
  law_->prepare(m, *w);
  sample(m, *w, lambda0, z0);
}

bool SampledLaw::command(const Measurement& m, LawWorkspace& w, const VecC& lambda_m, Vec& u,
                         MatNC* du) const {
  Vec u_cont;
  law_->command(m, w, lambda_m, u_cont, nullptr);
  ControllerSignals& s = AdaptiveLaw::signals_of(w);
  // The zero-order hold: u, and the τ_d, τ̇_d it was computed for, from t_k.
  s.u = m.z.segment(held_, n_);
  s.tau_d_u = m.z.segment(held_ + n_, n_);
  s.tau_d_dot_u = m.z.segment(held_ + 2 * n_, n_);
  s.hold = s.tau_d_u - s.tau_d;
  u = s.u;
  if (du) du->setZero(n_, lambda_m.size());  // the held input does not see λ
  return true;
}

void SampledLaw::rates(const Measurement& m, LawWorkspace& w, double* zdot) const {
  law_->rates(m, w, zdot);
  for (int i = 0; i < 3 * n_; ++i) zdot[held_ + i] = 0.0;  // held between samples
}

bool SampledLaw::on_sample_grid(double t) const {
  const double k = std::round(t / Ts_);
  return std::abs(t - k * Ts_) <= 1e-9 * std::max(1.0, std::abs(t));
}

std::vector<double> SampledLaw::breakpoints(double T) const {
  const std::string too_many = controller_samples_problem(T, Ts_);
  if (!too_many.empty()) throw ConfigError("sampled mode: " + too_many);
  return law_->breakpoints(T);
}

double SampledLaw::next_sample(double t) const {
  const double tol = 1e-9 * std::max(1.0, std::abs(t));
  double k = std::floor(t / Ts_) + 1.0;
  if (k < 1.0) k = 1.0;
  // k·Ts is not accumulated (no drift); one within tol of t is t's own instant.
  while (k * Ts_ - t <= tol) k += 1.0;
  return k * Ts_;
}

void SampledLaw::sample(const Measurement& m, LawWorkspace& w, const VecC& lambda_m,
                        double* z) const {
  if (!on_sample_grid(m.t)) return;
  Vec u;
  law_->command(m, w, lambda_m, u, nullptr);
  const ControllerSignals& s = AdaptiveLaw::signals_of(w);
  for (int i = 0; i < n_; ++i) {
    z[held_ + i] = s.u[i];
    z[held_ + n_ + i] = s.tau_d[i];
    z[held_ + 2 * n_ + i] = s.tau_d_dot[i];
  }
}

void SampledLaw::declare_signals(Columns& c) const {
  law_->declare_signals(c);
  c.add(Signal::kHoldError, n_);
}

void SampledLaw::signals(const Measurement& m, LawWorkspace& w, double* out) const {
  law_->signals(m, w, out);
  const ControllerSignals& s = AdaptiveLaw::signals_of(w);
  for (int i = 0; i < n_; ++i) out[inner_columns_ + i] = s.hold[i];
}

}  // namespace hinfcon
