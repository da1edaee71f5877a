#include "hinfcon/sim/closed_loop.h"

#include <algorithm>

#include "hinfcon/common/error.h"

namespace hinfcon {

ClosedLoop::ClosedLoop(Plant plant, const Law& law, std::shared_ptr<const ExogenousInput> exo)
    : plant_(std::move(plant)), law_(law), exo_(std::move(exo)) {
  plant_.validate();
  n_ = plant_.dof();
  m_ = plant_.num_constraints();
  r_ = n_ - m_;
  if (exo_) {
    check_size("disturbance: torque channel components (joints)", n_,
               exo_->size(ExoChannel::kTorque));
    check_size("disturbance: force channel components (constraints)", m_,
               exo_->size(ExoChannel::kForce));
    check_size("disturbance: velocity channel components (joints)", n_,
               exo_->size(ExoChannel::kVelocity));
  }
  act_off_ = law_.num_states();
  acc_off_ = act_off_ + plant_.actuator.num_states();
  if (const AdaptiveLaw* a = law_.adaptive()) acc_.emplace(*a, plant_, exo_ != nullptr);
  Columns c;
  law_.declare_signals(c);
  law_columns_ = c.count();
}

std::vector<double> ClosedLoop::breakpoints(double T) const {
  std::vector<double> b = law_.breakpoints(T);
  if (exo_) {  // steps, pulses and pwc segments of the disturbance
    const std::vector<double> e = exo_->breakpoints(T);
    b.insert(b.end(), e.begin(), e.end());
  }
  std::sort(b.begin(), b.end());
  return b;
}

ClosedLoop::Instant ClosedLoop::make_instant() const {
  Instant in;
  in.law = law_.make_workspace();
  return in;
}

void ClosedLoop::read_exogenous(double t, double input_time, Instant& in) const {
  ExoValues& w = in.w;
  in.velocity_error = false;
  if (!exo_) return;
  w.attached = true;
  w.w_tau.setZero(n_);
  w.w_vel.setZero(n_);
  w.w_force.setZero(m_);
  if (exo_->active(ExoChannel::kTorque)) exo_->value(ExoChannel::kTorque, t, input_time, w.w_tau.data());
  if (exo_->active(ExoChannel::kForce)) exo_->value(ExoChannel::kForce, t, input_time, w.w_force.data());
  w.velocity = exo_->active(ExoChannel::kVelocity);
  if (!w.velocity) return;
  // The law reads θ̇ + w_v wherever it reads θ̇, also in J̇ and L̇.
  exo_->value(ExoChannel::kVelocity, t, input_time, w.w_vel.data());
  in.m_law = in.m;
  in.m_law.qd = in.m.qd + w.w_vel;
  plant_.constraint->evaluate(in.m.q, in.m_law.qd, in.m_law.c);
  Mat L_meas;
  lagrangian_basis(plant_.partition, in.m_law.c, L_meas, in.m_law.L_dot);
  in.velocity_error = true;
}

void ClosedLoop::measure(double t, double input_time, const double* y, double singular_tol,
                         Vec& q_guess, Instant& in) const {
  in.m.input_time = input_time;
  measure_on_manifold(plant_, t, y, singular_tol, q_guess, in.m);
  prepare(in, y + 2 * r_);
}

void ClosedLoop::prepare(Instant& in, const double* z) const {
  in.command_valid = false;
  in.m.z.assign(z, num_states());
  in.plant.compute(*plant_.robot, in.m);
  read_exogenous(in.m.t, in.m.input_time, in);
  law_.prepare(in.velocity_error ? in.m_law : in.m, *in.law);
}

bool ClosedLoop::torque(Instant& in, const VecC& lambda, Vec& tau, MatNC* dtau,
                        bool sample) const {
  if (!dtau && in.command_valid && in.command_sample == sample && in.command_lambda == lambda) {
    tau = in.tau;
    return false;
  }
  const Measurement& ml = in.velocity_error ? in.m_law : in.m;
  const VecC lambda_m = in.w.attached ? VecC(lambda + in.w.w_force) : lambda;
  MatNC du;
  const bool has = sample ? law_.sample_command(ml, *in.law, lambda_m, in.u, dtau ? &du : nullptr)
                          : law_.command(ml, *in.law, lambda_m, in.u, dtau ? &du : nullptr);
  plant_.actuator.output(in.u, in.z() + act_off_, tau);
  if (in.w.attached) tau += in.w.w_tau;  // τ = N(u) + w_τ
  in.tau = tau;
  in.command_lambda = lambda;
  in.command_sample = sample;
  in.command_valid = true;
  if (!dtau || !has) return false;
  dtau->resize(n_, lambda.size());
  for (int i = 0; i < n_; ++i) dtau->row(i) = plant_.actuator.slope(i, in.u[i]) * du.row(i);
  return true;
}

AccountingInstant ClosedLoop::accounting_instant(const Instant& in,
                                                 const double* zdot_law) const {
  AccountingInstant x;
  x.m = &in.m;
  x.s = &AdaptiveLaw::signals_of(*in.law);
  x.z_law = in.m.z.data();
  x.zdot_law = zdot_law;
  x.tau = &in.tau;
  x.z_actuator = in.z() + act_off_;
  x.w = &in.w;
  return x;
}

void ClosedLoop::derivative(Instant& in, double* yd) const {
  const Partition& P = plant_.partition;
  for (int j = 0; j < r_; ++j) {
    yd[j] = in.m.qd[P.independent[j]];
    yd[r_ + j] = in.qdd[P.independent[j]];
  }
  rates(in, yd + 2 * r_);
}

void ClosedLoop::rates(Instant& in, double* zd) const {
  law_.rates(in.velocity_error ? in.m_law : in.m, *in.law, zd);
  plant_.actuator.rates(in.u, in.z() + act_off_, zd + act_off_);
  if (acc_) acc_->rates(accounting_instant(in, zd), zd + acc_off_);
}

void ClosedLoop::sample(Instant& in, double* z) const {
  const VecC lambda_m = in.w.attached ? VecC(in.lambda + in.w.w_force) : in.lambda;
  law_.sample(in.velocity_error ? in.m_law : in.m, *in.law, lambda_m, z);
}

void ClosedLoop::initial_states(const Measurement& m0, double* z0) const {
  Instant in = make_instant();
  in.m = m0;
  read_exogenous(m0.t, m0.input_time, in);
  // the force measured before any torque acted (control/law.h)
  const VecC lambda_d0 = [&] {
    VecC l;
    if (!law_.multiplier_guess(in.m, l)) l = VecC::Zero(m_);
    return l;
  }();
  const VecC lambda0 = in.w.attached ? VecC(lambda_d0 + in.w.w_force) : lambda_d0;
  law_.initial_states(in.velocity_error ? in.m_law : in.m, lambda0, z0);
  for (int i = act_off_; i < num_states(); ++i) z0[i] = 0.0;
  // The instant reads its own copy of z0 (the law's part is now set).
  in.m.z.assign(z0, num_states());
  if (in.velocity_error) in.m_law.z = in.m.z;
  const Measurement& ml = in.velocity_error ? in.m_law : in.m;
  law_.prepare(ml, *in.law);
  law_.command(ml, *in.law, lambda0, in.u, nullptr);
  plant_.actuator.initial_states(in.u, z0 + act_off_);
  if (!acc_) return;
  in.m.z.assign(z0, num_states());  // with the actuator's part
  plant_.actuator.output(in.u, z0 + act_off_, in.tau);
  if (in.w.attached) in.tau += in.w.w_tau;
  acc_->initial_states(accounting_instant(in, nullptr), z0 + acc_off_);
}

void ClosedLoop::declare_signals(Columns& c) const {
  law_.declare_signals(c);
  if (acc_) acc_->declare_signals(c);
}

void ClosedLoop::signals(Instant& in, double* out) const {
  law_.signals(in.velocity_error ? in.m_law : in.m, *in.law, out);
  if (!acc_) return;
  acc_->signals(accounting_instant(in, nullptr), in.z() + acc_off_, out + law_columns_);
}

}  // namespace hinfcon
