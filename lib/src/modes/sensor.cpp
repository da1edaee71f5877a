#include "hinfcon/modes/sensor.h"

#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon {

SensorLaw::SensorLaw(std::unique_ptr<AdaptiveLaw> law, double bandwidth)
    : law_(std::move(law)), bandwidth_(bandwidth) {
  if (!(bandwidth_ > 0.0 && std::isfinite(bandwidth_)))
    throw ConfigError("numerics.sensor_bandwidth: must be positive, got " +
                      std::to_string(bandwidth_) + " rad/s");
  n_ = law_->layout().n;
  f_m_ = law_->num_states();
  Columns inner;
  law_->declare_signals(inner);
  inner_columns_ = inner.count();
}

void SensorLaw::initial_states(const Measurement& m0, const VecC& lambda0, double* z0) const {
  law_->initial_states(m0, lambda0, z0);
  // f_m(0) = J(θ(0))ᵀλ_d(0): the sensor has seen the force before any torque acted.
  Eigen::Map<Eigen::VectorXd>(z0 + f_m_, n_) = m0.c.J.transpose() * lambda0;
}

void SensorLaw::prepare(const Measurement& m, LawWorkspace& w) const {
  law_->prepare_with_force(m, Vec(m.z.segment(f_m_, n_)), w);
}

bool SensorLaw::command(const Measurement& m, LawWorkspace& w, const VecC& lambda_m, Vec& u,
                        MatNC* du) const {
  law_->command(m, w, lambda_m, u, nullptr);
  ControllerSignals& s = AdaptiveLaw::signals_of(w);
  s.sensor_err = m.c.J.transpose() * lambda_m - m.z.segment(f_m_, n_);
  if (du) du->setZero(n_, lambda_m.size());  // the sensor breaks the loop
  return true;
}

void SensorLaw::rates(const Measurement& m, LawWorkspace& w, double* zdot) const {
  law_->rates(m, w, zdot);
  const ControllerSignals& s = AdaptiveLaw::signals_of(w);
  for (int i = 0; i < n_; ++i) zdot[f_m_ + i] = bandwidth_ * s.sensor_err[i];
}

void SensorLaw::declare_signals(Columns& c) const {
  law_->declare_signals(c);
  c.add(Signal::kSensorForce, n_);
  c.add(Signal::kSensorError, n_);
}

void SensorLaw::signals(const Measurement& m, LawWorkspace& w, double* out) const {
  law_->signals(m, w, out);
  int k = inner_columns_;
  for (int i = 0; i < n_; ++i) out[k++] = m.z[f_m_ + i];
  const ControllerSignals& s = AdaptiveLaw::signals_of(w);
  for (int i = 0; i < n_; ++i) out[k++] = s.sensor_err[i];
}

}  // namespace hinfcon
