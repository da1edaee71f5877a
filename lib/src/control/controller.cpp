#include "hinfcon/control/controller.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

constexpr int kAccounting = 6;  // E integral, D integral, ∫‖f̃‖², ∫‖Φ̃1‖², ∫‖d‖², ∫(q + vᵀRv)
constexpr int kExoAccounting = 4;  // with set_exogenous: ∫‖w_τ‖², ∫‖w_λ‖², ∫‖w_v‖², ∫π_v
// Φ̂2 has 4 (dead-zone) or 3 (backlash) entries per joint: it fits a ParamVec.
static_assert(4 * kMaxDof <= kMaxParams, "Phi2 must fit a ParamVec");

void check_diagonal_positive(const Eigen::MatrixXd& G, long size, const char* what) {
  check_size(what, size, G.rows());
  check_size(what, size, G.cols());
  for (long i = 0; i < size; ++i)
    for (long j = 0; j < size; ++j) {
      if (i != j && G(i, j) != 0.0)
        throw ConfigError(std::string(what) +
                          ": the projection needs a diagonal adaptation gain (entry (" +
                          std::to_string(i + 1) + "," + std::to_string(j + 1) + ") is not 0)");
      if (i == j && !(G(i, i) > 0.0))
        throw ConfigError(std::string(what) + ": diagonal entries must be positive");
    }
}

}  // namespace

AdaptiveController::AdaptiveController(std::unique_ptr<ControllerDesign> design,
                                       std::shared_ptr<const RobotModel> robot,
                                       std::shared_ptr<const DesiredTrajectory> desired,
                                       Partition partition, ControllerGains gains,
                                       AdaptationSettings adaptation, ActuatorModel actuator,
                                       TimeMode mode)
    : design_(std::move(design)), robot_(std::move(robot)), desired_(std::move(desired)),
      P_(std::move(partition)), g_(std::move(gains)), a_(std::move(adaptation)),
      act_(std::move(actuator)), mode_(mode) {
  static std::atomic<std::uint64_t> next_serial{1};
  serial_ = next_serial.fetch_add(1);
  n_ = robot_->dof();
  r_ = static_cast<int>(P_.independent.size());
  p_ = robot_->num_params();
  if (!(g_.Lambda > 0.0) || !(g_.kappa > 0.0) || !(g_.alpha > 0.0))
    throw ConfigError(name() + ": Lambda, kappa and alpha must be positive");
  check_diagonal_positive(a_.Gamma1, p_, "controller.Gamma1");
  check_size("controller.phi1_hat0", p_, a_.phi1_hat0.size());
  phi1_true_ = robot_->parameters();
  if (design_->projects_phi1()) {
    a_.phi1_box.validate("controller.phi1_box");
    check_size("controller.phi1_box", p_, a_.phi1_box.lower.size());
    if (!a_.phi1_box.contains(a_.phi1_hat0))
      throw ConfigError(name() + ": the Phi1 projection box does not contain Phi1_hat(0)");
    validate(a_.projection, "controller.projection");
  }
  if (act_.kind == ActuatorKind::kDeadzone) {
    check_size("actuator.deadzone joints", n_, act_.deadzone.size());
    for (const auto& d : act_.deadzone) d.validate("actuator.deadzone");
  }
  if (act_.kind == ActuatorKind::kBacklash) {
    check_size("actuator.backlash joints", n_, act_.backlash.size());
    for (const auto& b : act_.backlash) b.validate("actuator.backlash");
    if (!(act_.backlash_relax > 0.0))
      throw ConfigError("actuator.backlash: relaxation time constant must be positive");
  }
  inverse_ = design_->uses_inverse() && act_.kind != ActuatorKind::kIdeal;
  if (inverse_) {
    if (!(a_.e0 > 0.0)) throw ConfigError("controller.e0: must be positive (54)");
    const int per = act_.kind == ActuatorKind::kDeadzone ? 4 : 3;
    n2_ = per * n_;
    check_diagonal_positive(a_.Gamma2, n2_, "controller.Gamma2");
    check_size("controller.phi2_hat0", n2_, a_.phi2_hat0.size());
    a_.phi2_box.validate("controller.phi2_box");
    check_size("controller.phi2_box", n2_, a_.phi2_box.lower.size());
    if (!a_.phi2_box.contains(a_.phi2_hat0))
      throw ConfigError(name() + ": the Phi2 projection box does not contain Phi2_hat(0)");
    phi2_true_.resize(n2_);
    for (int i = 0; i < n_; ++i) {
      if (act_.kind == ActuatorKind::kDeadzone)
        phi2_true_.segment<4>(4 * i) = act_.deadzone[i].phi();
      else
        phi2_true_.segment<3>(3 * i) = act_.backlash[i].phi();
    }
    if (act_.kind == ActuatorKind::kBacklash && !(a_.tau_d_filter > 0.0))
      throw ConfigError("controller: the tau_d derivative filter time constant must be positive");
  }
  if (mode_.kind == TimeModeKind::kSampled && !(mode_.Ts > 0.0 && std::isfinite(mode_.Ts)))
    throw ConfigError("numerics.Ts: the controller period must be positive, got " +
                      std::to_string(mode_.Ts) + " s");
  if (mode_.kind == TimeModeKind::kSensor &&
      !(mode_.sensor_bandwidth > 0.0 && std::isfinite(mode_.sensor_bandwidth)))
    throw ConfigError("numerics.sensor_bandwidth: must be positive, got " +
                      std::to_string(mode_.sensor_bandwidth) + " rad/s");
  // state layout
  i_mu_ = 0;
  i_phi1_ = i_mu_ + n_;
  i_phi2_ = i_phi1_ + p_;
  i_bl_ = i_phi2_ + n2_;
  i_filt_ = i_bl_ + (act_.kind == ActuatorKind::kBacklash ? n_ : 0);
  i_mode_ = i_filt_ + (inverse_ && act_.kind == ActuatorKind::kBacklash ? n_ : 0);
  i_acc_ = i_mode_ + (mode_.kind == TimeModeKind::kSampled  ? 3 * n_
                      : mode_.kind == TimeModeKind::kSensor ? n_
                                                            : 0);
  n_states_ = i_acc_ + kAccounting;
}

struct AdaptiveController::Prepared {
  DesiredState d;
  VecC lambda_d;
  Vec theta_err, s, sigma, sigma_x, mu, nu, f_d;
  Vec w_tau, w_vel;
  VecC w_force;
  Vec f_err_sensor, f_m;   // sensor mode: f̃ = f_m − f_d does not depend on λ
  Vec nu_dot0;             // ν̇ (33) at f̃ = 0 (λ = λ_d − w_λ)
  Regressor Omega1_0;      // Ω1 (36) at ν̇⁰
  // Ω1ʲ: the regressor's part that is linear in the acceleration argument, at κ J_jᵀ (the
  // difference Ω1(ν̇⁰ + κ J_jᵀ) − Ω1(ν̇⁰)); empty in sensor mode (there ν̇ does not see λ).
  Regressor Omega1_lam[kMaxConstraints];
  int m = 0;
  bool lambda_enters = true;
};

void AdaptiveController::compute(const Measurement& m, const VecC& lambda,
                                 ControllerSignals& s) const {
  compute(m, lambda, s, false);
}

void AdaptiveController::compute(const Measurement& m, const VecC& lambda, ControllerSignals& s,
                                 bool fresh) const {
  Prepared p;
  prepare(m, p);
  finish(m, p, lambda, s, fresh, true, false);
}

void AdaptiveController::prepare(const Measurement& m, Prepared& p) const {
  const double* z = m.z;
  {
    // θ_d(t) by inverse kinematics is a sixth of an instant, and an instant is asked for at
    // several states of one time: keep the last one per thread (a law may be shared by threads).
    thread_local struct {
      std::uint64_t owner = 0;  // the law's serial_ (never reused, unlike an address)
      double t = 0.0;
      DesiredState d;
    } last;
    if (last.owner != serial_ || last.t != m.t) {
      last.owner = 0;  // invalid while it is being filled (evaluate may throw)
      desired_->evaluate(m.t, last.d);
      last.t = m.t;
      last.owner = serial_;
    }
    p.d = last.d;
  }
  p.lambda_d = desired_->lambda_d(m.input_time);
  p.m = static_cast<int>(p.lambda_d.size());
  p.mu = Eigen::Map<const Eigen::VectorXd>(z + i_mu_, n_);
  p.theta_err = m.q - p.d.theta;  // (23), (24)
  // Exogenous channels (exogenous.h): the controller reads θ̇ + w_v and λ + w_λ.
  const Vec* qd = &m.qd;
  const Mat* L_dot = &m.L_dot;
  Vec qd_meas;
  Mat L_meas, L_dot_meas;
  p.w_force.setZero(p.m);
  if (exo_) {
    p.w_tau.setZero(n_);
    p.w_vel.setZero(n_);
    if (exo_->active(ExoChannel::kTorque))
      exo_->value(ExoChannel::kTorque, m.t, m.input_time, p.w_tau.data());
    if (exo_->active(ExoChannel::kForce))
      exo_->value(ExoChannel::kForce, m.t, m.input_time, p.w_force.data());
    if (exo_vel_) {
      exo_->value(ExoChannel::kVelocity, m.t, m.input_time, p.w_vel.data());
      qd_meas = m.qd + p.w_vel;
      ConstraintEval ce;
      constraint_->evaluate(m.q, qd_meas, ce);  // J̇ at the measured θ̇
      lagrangian_basis(P_, ce, L_meas, L_dot_meas);
      qd = &qd_meas;
      L_dot = &L_dot_meas;
    }
  } else {
    p.w_tau.resize(0);
    p.w_vel.resize(0);
  }
  Vec qr1(r_), ar1(r_);
  p.s.resize(r_);
  for (int j = 0; j < r_; ++j) {
    const int k = P_.independent[j];
    qr1[j] = p.d.theta_dot[k] - g_.Lambda * p.theta_err[k];                   // (25)
    ar1[j] = p.d.theta_ddot[k] - g_.Lambda * ((*qd)[k] - p.d.theta_dot[k]);   // NOTES (33)
    p.s[j] = (*qd)[k] - qr1[j];                                                // (27)
  }
  p.f_d = m.c.J.transpose() * p.lambda_d;
  p.sigma = m.L * p.s + p.mu;  // (30)
  p.nu = m.L * qr1 - p.mu;     // (31), (26)
  p.lambda_enters = mode_.kind != TimeModeKind::kSensor;
  // (33) at f̃ = 0: ν̇ = L θ̈_r¹ + L̇ θ̇_r¹ + κ(μ + f̃), f̃ = Jᵀ(λ + w_λ − λ_d) (28), or f_m − f_d.
  // Expanding about f̃ = 0 rather than λ = 0 keeps the two parts of Ω1 small where f̃ is: about
  // λ = 0 they are of the size of κ f_d and cancel, and the rounding noise of that cancellation
  // (1e-14 relative) held CVODE's Adams steps to 1 ms on the reference run.
  p.nu_dot0 = m.L * ar1 + *L_dot * qr1 + g_.kappa * p.mu;
  if (!p.lambda_enters) {
    p.f_m = Eigen::Map<const Eigen::VectorXd>(z + i_mode_, n_);
    p.f_err_sensor = p.f_m - p.f_d;  // (28) with the sensor's f_m
    p.nu_dot0 += g_.kappa * p.f_err_sensor;
  }
  robot_->regressor(m.q, *qd, p.nu_dot0, p.nu, p.Omega1_0);  // (36)
  if (p.lambda_enters) {
    // (36) is linear in its acceleration argument (M(θ) a of (8)).
    for (int j = 0; j < p.m; ++j) {
      const Vec a = p.nu_dot0 + g_.kappa * m.c.J.row(j).transpose();
      robot_->regressor(m.q, *qd, a, p.nu, p.Omega1_lam[j]);
      p.Omega1_lam[j] -= p.Omega1_0;
    }
  }
  if (exo_vel_) {
    Vec s_true(r_);
    for (int j = 0; j < r_; ++j) s_true[j] = m.qd[P_.independent[j]] - qr1[j];
    p.sigma_x = m.L * s_true + p.mu;  // σ of the true state
  } else {
    p.sigma_x = p.sigma;
  }
}

void AdaptiveController::finish(const Measurement& m, const Prepared& p, const VecC& lambda,
                                ControllerSignals& s, bool fresh, bool disturbance,
                                bool has_fixed) const {
  const double* z = m.z;
  if (!has_fixed) {  // the signals that do not depend on λ
    s.d = p.d;
    s.lambda_d = p.lambda_d;
    s.theta_err = p.theta_err;
    s.s = p.s;
    s.sigma = p.sigma;
    s.sigma_x = p.sigma_x;
    s.mu = p.mu;
    s.nu = p.nu;
    s.f_d = p.f_d;
    s.w_tau = p.w_tau;
    s.w_vel = p.w_vel;
    s.w_force = exo_ ? p.w_force : VecC();
  }
  const Eigen::Map<const Eigen::VectorXd> phi1(z + i_phi1_, p_);
  if (p.lambda_enters) {
    const VecC dl = lambda + p.w_force - p.lambda_d;  // f̃ = Jᵀ(λ + w_λ − λ_d)
    s.f_err = m.c.J.transpose() * dl;                  // (28), measured λ
    s.sensor_err.setZero(n_);
    s.nu_dot = p.nu_dot0 + g_.kappa * s.f_err;  // (33)
    s.Omega1 = p.Omega1_0;                      // (36)
    for (int j = 0; j < p.m; ++j) s.Omega1 += dl[j] * p.Omega1_lam[j];
  } else {
    s.f_err = p.f_err_sensor;
    s.sensor_err = m.c.J.transpose() * lambda - p.f_m;  // e_s = Jᵀλ − f_m
    s.nu_dot = p.nu_dot0;
    s.Omega1 = p.Omega1_0;
  }
  design_->stabilizer(s);
  s.tau_d = -s.f_d + g_.alpha * s.f_err + s.Omega1.transpose() * phi1 + s.v;  // (35), (72)
  s.tau_d_dot.setZero(n_);
  if (inverse_ && act_.kind == ActuatorKind::kBacklash)
    for (int i = 0; i < n_; ++i)
      s.tau_d_dot[i] = (s.tau_d[i] - z[i_filt_ + i]) / a_.tau_d_filter;  // filtered τ̇_d
  s.u.resize(n_);
  s.tau.resize(n_);
  const bool held = mode_.kind == TimeModeKind::kSampled && !fresh;
  if (held) {  // the zero-order hold: u, and the τ_d, τ̇_d it was computed for, from t_k
    s.u = Eigen::Map<const Eigen::VectorXd>(z + i_mode_, n_);
    s.tau_d_u = Eigen::Map<const Eigen::VectorXd>(z + i_mode_ + n_, n_);
    s.tau_d_dot_u = Eigen::Map<const Eigen::VectorXd>(z + i_mode_ + 2 * n_, n_);
  } else {
    s.tau_d_u = s.tau_d;
    s.tau_d_dot_u = s.tau_d_dot;
    if (!inverse_) {
      s.u = s.tau_d;  // Section III, or an ideal actuator
    } else if (act_.kind == ActuatorKind::kDeadzone) {
      for (int i = 0; i < n_; ++i)
        s.u[i] = smooth_deadzone_inverse(Eigen::Vector4d(Eigen::Map<const Eigen::Vector4d>(
                                             z + i_phi2_ + 4 * i)),
                                         s.tau_d[i], a_.e0);  // (53)
    } else {
      for (int i = 0; i < n_; ++i)
        s.u[i] = smooth_backlash_inverse(
            Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(z + i_phi2_ + 3 * i)), s.tau_d[i],
            s.tau_d_dot[i], a_.e0);  // (59), NOTES
    }
  }
  s.hold = s.tau_d_u - s.tau_d;  // zero unless the input is held
  for (int i = 0; i < n_; ++i) {
    switch (act_.kind) {
      case ActuatorKind::kIdeal: s.tau[i] = s.u[i]; break;
      case ActuatorKind::kDeadzone: s.tau[i] = deadzone(act_.deadzone[i], s.u[i]); break;  // (47)
      case ActuatorKind::kBacklash: s.tau[i] = z[i_bl_ + i]; break;  // the play's output memory
    }
  }
  if (exo_ && exo_->active(ExoChannel::kTorque)) s.tau += s.w_tau;  // τ = N(u) + w_τ
  if (disturbance) finish_disturbance(m, s);
}

void AdaptiveController::finish_disturbance(const Measurement& m, ControllerSignals& s) const {
  const double* z = m.z;
  s.dist.resize(n_);
  if (!inverse_) {
    s.dist = s.tau - s.tau_d_u;
    return;
  }
  for (int i = 0; i < n_; ++i) {
    if (act_.kind == ActuatorKind::kDeadzone) {
      s.dist[i] = deadzone_disturbance(act_.deadzone[i],
                                       Eigen::Map<const Eigen::Vector4d>(z + i_phi2_ + 4 * i),
                                       s.u[i], s.tau_d_u[i], a_.e0);  // (69)
    } else {
      s.dist[i] = backlash_disturbance(
          act_.backlash[i], Eigen::Map<const Eigen::Vector3d>(z + i_phi2_ + 3 * i), s.tau[i],
          s.u[i], s.tau_d_u[i], s.tau_d_dot_u[i], a_.e0);  // (69)
    }
  }
  // (69) with τ = N(u) + w_τ: the backlash's call above already saw it through s.tau.
  if (exo_ && exo_->active(ExoChannel::kTorque) && act_.kind == ActuatorKind::kDeadzone)
    s.dist += s.w_tau;
}

double AdaptiveController::storage(const Measurement& m, const ControllerSignals& s) const {
  Mat M;
  robot_->mass_matrix(m.q, M);
  double S = 0.5 * s.sigma_x.dot(M * s.sigma_x) +
             (1.0 + g_.alpha) / (2.0 * g_.kappa) * s.mu.squaredNorm();  // V0 (40), true σ
  if (design_->storage_has_phi1()) {
    const ParamVec e = Eigen::Map<const Eigen::VectorXd>(m.z + i_phi1_, p_) - phi1_true_;
    S += 0.5 * e.dot(a_.Gamma1.diagonal().cwiseInverse().cwiseProduct(e));  // (41)
  }
  if (inverse_) {
    const ParamVec e = Eigen::Map<const Eigen::VectorXd>(m.z + i_phi2_, n2_) - phi2_true_;
    S += 0.5 * e.dot(a_.Gamma2.diagonal().cwiseInverse().cwiseProduct(e));  // (73), (80)
  }
  return S;
}

void AdaptiveController::initial_states(const Measurement& m0, double* z0) const {
  for (int i = 0; i < n_states_; ++i) z0[i] = 0.0;  // μ(0) = 0 (scenario)
  for (int k = 0; k < p_; ++k) z0[i_phi1_ + k] = a_.phi1_hat0[k];
  for (int k = 0; k < n2_; ++k) z0[i_phi2_ + k] = a_.phi2_hat0[k];
  Measurement m = m0;
  m.z = z0;
  m.instant = 0;  // z is being written below (Measurement::instant)
  // λ at t = 0 is taken as λ_d (no torque has acted yet) wherever the law needs a measured force
  // before the first solved instant: the backlash start, the first sample, the sensor's f_m(0).
  const VecC lambda0 = desired_->lambda_d(m0.input_time);
  if (mode_.kind == TimeModeKind::kSensor)
    Eigen::Map<Eigen::VectorXd>(z0 + i_mode_, n_) = m0.c.J.transpose() * lambda0;
  ControllerSignals s;
  if (act_.kind == ActuatorKind::kBacklash && inverse_) {
    // The τ_d filter starts at τ_d(0) (τ̇_d estimate 0; τ_d does not depend on the filter).
    compute(m, lambda0, s, true);
    for (int i = 0; i < n_; ++i) z0[i_filt_ + i] = s.tau_d[i];
  }
  if (mode_.kind == TimeModeKind::kSampled) sample(m, lambda0, z0);  // u_0 at t_0 = 0
  if (act_.kind == ActuatorKind::kBacklash) {
    // The play starts unloaded: its memory is 0 clamped into the band of the first command u(0).
    compute(m, lambda0, s);
    for (int i = 0; i < n_; ++i) z0[i_bl_ + i] = backlash_step(act_.backlash[i], 0.0, s.u[i]);
  }
  compute(m, lambda0, s);
  const double S0 = storage(m, s);
  z0[i_acc_ + 0] = S0;   // E = S(t) − ∫Ṡ with the integral started at S(0)
  z0[i_acc_ + 1] = -S0;  // D = S(t) + ∫w with the integral started at −S(0)
}

namespace {

// Per-thread caches of the last two prepared instants and the last two evaluations. The simulator
// asks for one instant several times: the loop solve's trial λ (each a finish() of the same
// prepared instant), its slope check, torque(), then state_derivative(), events() and signals()
// at the solved λ. Keyed on the instant's number when the simulator gave it one, else on
// everything prepare() and finish() read: the law, t, input_time, θ, θ̇, the law's states z (the
// geometry in Measurement is a function of θ, θ̇); an evaluation also on λ and the fresh flag.
// thread_local: a law may be shared by threads.
struct InstantKey {
  std::uint64_t owner = 0;  // the law's serial_ (never reused, unlike an address)
  std::uint64_t instant = 0;  // Measurement::instant (0: compare the fields)
  double t = 0.0, input_time = 0.0;
  Vec q, qd;
  std::vector<double> z;

  bool matches(std::uint64_t o, const Measurement& m, int nz) const {
    if (owner != o) return false;
    if (m.instant != 0) return instant == m.instant;  // numbered by the simulator
    return t == m.t && input_time == m.input_time && q.size() == m.q.size() && q == m.q &&
           qd == m.qd && static_cast<int>(z.size()) == nz && std::equal(z.begin(), z.end(), m.z);
  }
  void set(std::uint64_t o, const Measurement& m, int nz) {
    instant = m.instant;
    t = m.t;
    input_time = m.input_time;
    q = m.q;
    qd = m.qd;
    z.assign(m.z, m.z + nz);
    owner = o;
  }
};

}  // namespace

struct AdaptiveController::PreparedEntry {
  InstantKey key;
  std::uint64_t generation = 0;  // unique per prepare() on this thread: the evaluations' key
  Prepared value;
};

const AdaptiveController::PreparedEntry& AdaptiveController::prepared(const Measurement& m) const {
  thread_local PreparedEntry entries[2];
  thread_local int next = 0;
  thread_local std::uint64_t generations = 0;
  for (const auto& c : entries)
    if (c.key.matches(serial_, m, n_states_)) return c;
  PreparedEntry& c = entries[next];
  next = 1 - next;
  c.key.owner = 0;  // invalid while it is being filled (prepare may throw)
  prepare(m, c.value);
  c.key.set(serial_, m, n_states_);
  c.generation = ++generations;
  return c;
}

const ControllerSignals& AdaptiveController::evaluate(const Measurement& m, const VecC& lambda,
                                                      bool fresh, bool disturbance) const {
  struct Evaluation {
    std::uint64_t generation = 0;  // of the prepared instant this evaluation finished (0: none)
    bool valid = false;            // λ, fresh and s hold a finished evaluation
    VecC lambda;
    bool fresh = false;
    bool has_disturbance = false;
    ControllerSignals s;
  };
  thread_local Evaluation evals[2];
  thread_local int evals_next = 0;
  const PreparedEntry* p = &prepared(m);
  for (auto& c : evals)
    if (c.valid && c.generation == p->generation && c.fresh == fresh &&
        c.lambda.size() == lambda.size() && c.lambda == lambda) {
      if (disturbance && !c.has_disturbance) {
        finish_disturbance(m, c.s);
        c.has_disturbance = true;
      }
      return c.s;
    }
  // The older entry is overwritten; when it already holds this instant's λ-independent signals
  // (a trial λ of the loop solve), only the λ-dependent part is computed.
  Evaluation& c = evals[evals_next];
  evals_next = 1 - evals_next;
  const bool has_fixed = c.generation == p->generation;
  c.valid = false;  // (finish may throw)
  c.generation = 0;
  finish(m, p->value, lambda, c.s, fresh, disturbance, has_fixed);
  c.generation = p->generation;
  c.lambda = lambda;
  c.fresh = fresh;
  c.has_disturbance = disturbance;
  c.valid = true;
  return c.s;
}

void AdaptiveController::sample_torque(const Measurement& m, const VecC& lambda, Vec& tau) const {
  tau = evaluate(m, lambda, true, false).tau;
}

bool AdaptiveController::on_sample_grid(double t) const {
  const double k = std::round(t / mode_.Ts);
  return std::abs(t - k * mode_.Ts) <= 1e-9 * std::max(1.0, std::abs(t));
}

std::vector<double> AdaptiveController::breakpoints(double T) const {
  std::vector<double> b = desired_->breakpoints(T);
  if (exo_) {  // steps, pulses and pwc segments of the disturbance
    const std::vector<double> e = exo_->breakpoints(T);
    b.insert(b.end(), e.begin(), e.end());
  }
  if (mode_.kind != TimeModeKind::kSampled) {
    std::sort(b.begin(), b.end());
    return b;
  }
  const long last = static_cast<long>(std::ceil(T / mode_.Ts)) + 1;
  for (long k = 1; k <= last; ++k) {
    const double t = static_cast<double>(k) * mode_.Ts;  // not accumulated: no drift
    if (T - t > 1e-9 * std::max(1.0, std::abs(T))) b.push_back(t);
  }
  std::sort(b.begin(), b.end());
  // A λ_d step that falls on a sample instant (to 1e-9 relative) is one breakpoint.
  std::vector<double> out;
  for (double t : b)
    if (out.empty() || t - out.back() > 1e-9 * std::max(1.0, std::abs(t))) out.push_back(t);
  return out;
}

void AdaptiveController::sample(const Measurement& m, const VecC& lambda, double* z) const {
  if (mode_.kind != TimeModeKind::kSampled || !on_sample_grid(m.t)) return;
  const ControllerSignals& s = evaluate(m, lambda, true, false);
  for (int i = 0; i < n_; ++i) {
    z[i_mode_ + i] = s.u[i];
    z[i_mode_ + n_ + i] = s.tau_d[i];
    z[i_mode_ + 2 * n_ + i] = s.tau_d_dot[i];
  }
}

void AdaptiveController::torque(const Measurement& m, const VecC& lambda, Vec& tau) const {
  tau = evaluate(m, lambda, false, false).tau;
}

bool AdaptiveController::torque_jacobian(const Measurement& m, const VecC& lambda, Vec& tau,
                                         MatNC& dtau) const {
  if (!torque_depends_on_force()) return false;
  const ControllerSignals& s = evaluate(m, lambda, false, false);
  const Prepared& p = prepared(m).value;  // the instant s was finished from
  tau = s.tau;
  const int mc = static_cast<int>(lambda.size());
  // dτ/dτ_d per joint: N'(u) ∂u/∂τ_d (u = τ_d for Section III or an ideal actuator)
  Vec chain(n_);
  for (int i = 0; i < n_; ++i) {
    const double du = inverse_ ? smooth_deadzone_inverse_derivative(
                                     Eigen::Vector4d(Eigen::Map<const Eigen::Vector4d>(
                                         m.z + i_phi2_ + 4 * i)),
                                     s.tau_d[i], a_.e0)
                               : 1.0;
    const double dN = act_.kind == ActuatorKind::kDeadzone ? deadzone_slope(act_.deadzone[i], s.u[i])
                                                           : 1.0;
    chain[i] = dN * du;
  }
  const Eigen::Map<const Eigen::VectorXd> phi1(m.z + i_phi1_, p_);
  dtau.resize(n_, mc);
  Vec dv(n_);
  for (int j = 0; j < mc; ++j) {
    design_->stabilizer_derivative(s, p.Omega1_lam[j], dv);
    const Vec dtau_d = g_.alpha * m.c.J.row(j).transpose() +
                       p.Omega1_lam[j].transpose() * phi1 + dv;  // ∂(35)/∂λ_j
    dtau.col(j) = chain.cwiseProduct(dtau_d);
  }
  return true;
}

void AdaptiveController::rates(const Measurement& m, const ControllerSignals& s,
                               double* zdot) const {
  const double* z = m.z;
  Eigen::Map<Eigen::VectorXd> mu_dot(zdot + i_mu_, n_);
  mu_dot = -g_.kappa * s.mu - g_.kappa * s.f_err;  // (29)
  const Eigen::Map<const Eigen::VectorXd> phi1(z + i_phi1_, p_);
  Eigen::Map<Eigen::VectorXd> phi1_dot(zdot + i_phi1_, p_);
  phi1_dot = -(a_.Gamma1.diagonal().asDiagonal() * (s.Omega1 * s.sigma));  // (37)
  if (design_->projects_phi1()) project(a_.phi1_box, phi1, phi1_dot, phi1_dot, a_.projection);  // (76)
  double phi2_term = 0.0;
  double pi_v = 0.0;  // adaptation cross-power of a velocity error (exogenous.h)
  if (inverse_) {
    const int per = n2_ / n_;
    const Eigen::Map<const Eigen::VectorXd> phi2(z + i_phi2_, n2_);
    Eigen::Map<Eigen::VectorXd> phi2_dot(zdot + i_phi2_, n2_);
    for (int i = 0; i < n_; ++i) {
      Eigen::Vector4d w = Eigen::Vector4d::Zero();
      if (act_.kind == ActuatorKind::kDeadzone) {
        w = deadzone_regressor(s.u[i], s.tau_d_u[i], a_.e0);  // (57), of the applied input
      } else {
        w.head<3>() = backlash_regressor(s.u[i], s.tau_d_dot_u[i], a_.e0);  // (62)
        zdot[i_filt_ + i] = s.tau_d_dot[i];  // the τ_d filter follows the current τ_d
      }
      for (int k = 0; k < per; ++k)  // Γ2 Ω2 σ, Ω2 = blockdiag(ω2i) (67)
        phi2_dot[per * i + k] = a_.Gamma2(per * i + k, per * i + k) * w[k] * s.sigma[i];
    }
    project(a_.phi2_box, phi2, phi2_dot, phi2_dot, a_.projection);  // (77)
    const ParamVec e2 = phi2 - phi2_true_;
    phi2_term = e2.dot(a_.Gamma2.diagonal().cwiseInverse().cwiseProduct(phi2_dot));
    if (exo_vel_) {
      // π_v ∋ Φ̃2ᵀΩ2(σ_c − σ): (77) adapts on the measured σ_c
      for (int i = 0; i < n_; ++i) {
        Eigen::Vector4d w = Eigen::Vector4d::Zero();
        if (act_.kind == ActuatorKind::kDeadzone)
          w = deadzone_regressor(s.u[i], s.tau_d[i], a_.e0);
        else
          w.head<3>() = backlash_regressor(
              s.u[i], (s.tau_d[i] - z[i_filt_ + i]) / a_.tau_d_filter, a_.e0);
        for (int k = 0; k < per; ++k)
          pi_v += e2[per * i + k] * w[k] * (s.sigma[i] - s.sigma_x[i]);
      }
    }
  }
  if (act_.kind == ActuatorKind::kBacklash)
    for (int i = 0; i < n_; ++i)
      zdot[i_bl_ + i] = backlash_relaxed_rate(act_.backlash[i], z[i_bl_ + i], s.u[i],
                                              act_.backlash_relax);
  if (mode_.kind == TimeModeKind::kSampled)
    for (int i = 0; i < 3 * n_; ++i) zdot[i_mode_ + i] = 0.0;  // held between samples
  if (mode_.kind == TimeModeKind::kSensor)
    for (int i = 0; i < n_; ++i) zdot[i_mode_ + i] = mode_.sensor_bandwidth * s.sensor_err[i];
  // accounting (the true state's σ_x = σ without a velocity error)
  const ParamVec e1 = phi1 - phi1_true_;
  const double ap1 = 1.0 + g_.alpha;
  const Vec& sx = s.sigma_x;
  // τ − τ_d(t) = (τ − τ_d of the applied input) + hold error; + σᵀe_s in sensor mode (header).
  double S_dot = ap1 * (sx - s.mu).dot(s.f_err) + sx.dot(s.Omega1.transpose() * e1) +
                 sx.dot(s.v) + sx.dot(s.tau - s.tau_d_u) + sx.dot(s.hold) +
                 sx.dot(s.sensor_err) - ap1 * s.mu.squaredNorm();
  if (design_->storage_has_phi1()) {
    S_dot += e1.dot(a_.Gamma1.diagonal().cwiseInverse().cwiseProduct(phi1_dot));
    if (exo_vel_) pi_v += e1.dot(s.Omega1 * (sx - s.sigma));  // Φ̃1ᵀΩ1c(σ − σ_c), (76) on σ_c
  }
  S_dot += phi2_term;
  const double f2 = s.f_err.squaredNorm(), p2 = e1.squaredNorm();
  double* acc = zdot + i_acc_;
  if (!exo_) {
    const double d2 = s.dist.squaredNorm();
    acc[0] = S_dot;
    acc[1] = design_->supply_deficit(s, f2, p2, d2);
    acc[2] = f2;
    acc[3] = p2;
    acc[4] = d2;
    acc[5] = s.q + s.vRv;
    return;
  }
  double z_x = 0.0;
  Vec d_eff, e_omega;
  exogenous_accounting(m, s, z_x, d_eff, e_omega);
  // M σ̇ + C σ gains e_Ω − Jᵀw_λ (exogenous.h)
  S_dot += sx.dot(e_omega - m.c.J.transpose() * s.w_force);
  const double d2 = d_eff.squaredNorm();
  ControllerSignals sxs;  // the supply deficit evaluates q, vᵀRv of the true state
  sxs.q = z_x;
  sxs.vRv = 0.0;
  sxs.sigma = sx;
  sxs.mu = s.mu;
  acc[0] = S_dot;
  acc[1] = design_->supply_deficit(sxs, f2, p2, d2) - pi_v;  // (96)/(107) + π_v
  acc[2] = f2;
  acc[3] = p2;
  acc[4] = d2;
  acc[5] = z_x;
  acc[6] = s.w_tau.squaredNorm();
  acc[7] = s.w_force.squaredNorm();
  acc[8] = s.w_vel.squaredNorm();
  acc[9] = pi_v;
}

void AdaptiveController::exogenous_accounting(const Measurement& m, const ControllerSignals& s,
                                              double& z_x, Vec& d_eff, Vec& e_omega) const {
  // d_eff = d + e_Ω − Jᵀw_λ + (v_c − v(x)) (exogenous.h)
  d_eff = s.dist - m.c.J.transpose() * s.w_force;
  e_omega.setZero(n_);
  if (!exo_vel_) {
    z_x = s.q + s.vRv;
    return;
  }
  // v(x), q(x), vᵀRv(x) of the true σ with the controller's R (Ω1c).
  ControllerSignals x;
  x.sigma = s.sigma_x;
  x.mu = s.mu;
  x.Omega1 = s.Omega1;
  design_->stabilizer(x);
  z_x = x.q + x.vRv;
  d_eff += s.v - x.v;
  // e_Ω = (Ω1c − Ω1)ᵀΦ1: Ω1 at the true θ̇ with the true ν̇ = L θ̈_r¹ + L̇ θ̇_r¹ + κ(μ + f̃_c).
  Vec qr1(r_), ar1(r_);
  for (int j = 0; j < r_; ++j) {
    const int k = P_.independent[j];
    qr1[j] = s.d.theta_dot[k] - g_.Lambda * s.theta_err[k];                  // (25)
    ar1[j] = s.d.theta_ddot[k] - g_.Lambda * (m.qd[k] - s.d.theta_dot[k]);   // NOTES (33)
  }
  const Vec nu_dot = m.L * ar1 + m.L_dot * qr1 + g_.kappa * (s.mu + s.f_err);
  Regressor Om;
  robot_->regressor(m.q, m.qd, nu_dot, s.nu, Om);
  e_omega = (s.Omega1 - Om).transpose() * phi1_true_;
  d_eff += e_omega;
}

void AdaptiveController::set_exogenous(std::shared_ptr<const ExogenousInput> input,
                                       std::shared_ptr<const Constraint> constraint) {
  exo_ = std::move(input);
  constraint_ = std::move(constraint);
  exo_vel_ = false;
  n_states_ = i_acc_ + kAccounting;
  if (!exo_) return;
  const int m = static_cast<int>(P_.dependent.size());
  check_size("disturbance: torque channel components (joints)", n_,
             exo_->size(ExoChannel::kTorque));
  check_size("disturbance: force channel components (constraints)", m,
             exo_->size(ExoChannel::kForce));
  check_size("disturbance: velocity channel components (joints)", n_,
             exo_->size(ExoChannel::kVelocity));
  exo_vel_ = exo_->active(ExoChannel::kVelocity);
  if (exo_vel_ && !constraint_)
    throw ConfigError("disturbance: the velocity channel needs the constraint (L-dot at the "
                      "measured velocity)");
  n_states_ = i_acc_ + kAccounting + kExoAccounting;
}

void AdaptiveController::state_derivative(const Measurement& m, const VecC& lambda,
                                          const Vec& /*tau*/, const Vec& /*qdd*/,
                                          double* zdot) const {
  rates(m, evaluate(m, lambda, false), zdot);
}

int AdaptiveController::num_events() const {
  // A held u cannot cross a kink between samples: no events in sampled mode.
  return act_.kind == ActuatorKind::kDeadzone && mode_.kind != TimeModeKind::kSampled ? 2 * n_
                                                                                         : 0;
}

void AdaptiveController::events(const Measurement& m, const VecC& lambda, const Vec& /*tau*/,
                                double* g) const {
  // The dead-zone's kinks (47): u_i = b_ri and u_i = b_li.
  const ControllerSignals& s = evaluate(m, lambda, false, false);
  for (int i = 0; i < n_; ++i) {
    g[2 * i] = s.u[i] - act_.deadzone[i].b_r;
    g[2 * i + 1] = s.u[i] - act_.deadzone[i].b_l;
  }
}

std::vector<std::string> AdaptiveController::signal_names() const {
  std::vector<std::string> c;
  auto add = [&](const std::string& b, int k) {
    for (int i = 0; i < k; ++i) c.push_back(b + std::to_string(i + 1));
  };
  add("theta_d", n_);
  add("theta_err", n_);
  add("s", r_);
  add("sigma", n_);
  add("mu", n_);
  add("lambda_d", static_cast<int>(P_.dependent.size()));
  add("f_err", n_);
  add("u", n_);
  add("tau_d", n_);
  add("v", n_);
  add("d", n_);
  add("phi1_hat", p_);
  add("phi1_err", p_);
  add("phi2_hat", n2_);
  add("phi2_err", n2_);
  if (mode_.kind == TimeModeKind::kSampled) add("hold_err", n_);
  if (mode_.kind == TimeModeKind::kSensor) {
    add("f_m", n_);
    add("sensor_err", n_);
  }
  for (const char* s : {"V0", "storage", "q", "vRv", "int_f_err2", "int_phi1_err2", "int_d2",
                        "int_z2", "energy_balance", "dissipation_residual"})
    c.push_back(s);
  if (exo_) {
    add("w_tau", n_);
    add("w_force", static_cast<int>(P_.dependent.size()));
    add("w_vel", n_);
    for (const char* s : {"int_w_tau2", "int_w_force2", "int_w_vel2", "int_pi_vel"})
      c.push_back(s);
  }
  return c;
}

void AdaptiveController::signals(const Measurement& m, const VecC& lambda, const Vec& /*tau*/,
                                 const Vec& /*qdd*/, double* out) const {
  const ControllerSignals& s = evaluate(m, lambda, false);
  const double* z = m.z;
  int k = 0;
  auto put = [&](const Eigen::Ref<const Eigen::VectorXd>& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) out[k++] = v[i];
  };
  put(s.d.theta);
  put(s.theta_err);
  put(s.s);
  put(s.sigma);
  put(s.mu);
  put(s.lambda_d);
  put(s.f_err);
  put(s.u);
  put(s.tau_d);
  put(s.v);
  put(s.dist);
  const Eigen::Map<const Eigen::VectorXd> phi1(z + i_phi1_, p_);
  put(phi1);
  put(phi1 - phi1_true_);
  if (n2_ > 0) {
    const Eigen::Map<const Eigen::VectorXd> phi2(z + i_phi2_, n2_);
    put(phi2);
    put(phi2 - phi2_true_);
  }
  if (mode_.kind == TimeModeKind::kSampled) put(s.hold);
  if (mode_.kind == TimeModeKind::kSensor) {
    put(Eigen::Map<const Eigen::VectorXd>(z + i_mode_, n_));
    put(s.sensor_err);
  }
  Mat M;
  robot_->mass_matrix(m.q, M);
  const double S = storage(m, s);
  out[k++] = 0.5 * s.sigma_x.dot(M * s.sigma_x) +
             (1.0 + g_.alpha) / (2.0 * g_.kappa) * s.mu.squaredNorm();
  out[k++] = S;
  out[k++] = s.q;
  out[k++] = s.vRv;
  const double* acc = z + i_acc_;
  out[k++] = acc[2];
  out[k++] = acc[3];
  out[k++] = acc[4];
  out[k++] = acc[5];
  out[k++] = S - acc[0];  // energy balance E(t)
  out[k++] = S + acc[1];  // dissipation residual D(t)
  if (exo_) {
    put(s.w_tau);
    put(s.w_force);
    put(s.w_vel);
    for (int j = 0; j < kExoAccounting; ++j) out[k++] = acc[kAccounting + j];
  }
}

}  // namespace hinfcon
