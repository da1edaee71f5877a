#include "hinfcon/control/adaptive_law.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "hinfcon/actuator/backlash.h"
#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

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

// The λ-independent part of an instant (prepare) and the last command, on the caller's workspace.
struct AdaptiveWorkspace final : LawWorkspace {
  ControllerSignals s;
  Vec nu_dot0;          // ν̇ (33) at f̃ = 0 (λ_m = λ_d)
  Regressor Omega1_0;   // Ω1 (36) at ν̇⁰
  // Ω1ʲ: the part of the regressor linear in the acceleration argument, at κ J_jᵀ (the
  // difference Ω1(ν̇⁰ + κ J_jᵀ) − Ω1(ν̇⁰)); unused when the force is measured by a sensor.
  Regressor Omega1_lam[kMaxConstraints];
  Vec f_err_sensor;     // sensor: f̃ = f_m − f_d
  bool lambda_enters = true;
  int m = 0;
  // θ_d(t) by inverse kinematics is a sixth of an instant, and the simulator asks for several
  // instants of one time (stages, recorded samples): the last one is kept.
  bool have_desired = false;
  double desired_t = 0.0;
};

}  // namespace

AdaptiveLaw::AdaptiveLaw(std::unique_ptr<Design> design, std::shared_ptr<const RobotModel> robot,
                         std::shared_ptr<const DesiredTrajectory> desired, Partition partition,
                         ControllerGains gains, AdaptationSettings adaptation, ActuatorKind inverse)
    : design_(std::move(design)), robot_(std::move(robot)), desired_(std::move(desired)),
      P_(std::move(partition)), g_(gains), a_(std::move(adaptation)),
      inverse_(design_->uses_inverse() ? inverse : ActuatorKind::kIdeal) {
  const int n = robot_->dof(), p = robot_->num_params();
  if (!(g_.Lambda > 0.0) || !(g_.kappa > 0.0) || !(g_.alpha > 0.0))
    throw ConfigError(name() + ": Lambda, kappa and alpha must be positive");
  check_diagonal_positive(a_.Gamma1, p, "controller.Gamma1");
  gamma1_ = a_.Gamma1.diagonal();
  check_size("controller.phi1_hat0", p, a_.phi1_hat0.size());
  if (a_.phi1_consistency) {
    validate(*a_.phi1_consistency, "controller.phi1_projection");
    check_size("controller.phi1_projection = consistent: parameters (10 per link)",
               10L * a_.phi1_consistency->links, p);
    const Eigen::VectorXd lam =
        pseudo_inertia_min_eigenvalues(a_.phi1_hat0, a_.phi1_consistency->links);
    for (int i = 0; i < lam.size(); ++i)
      if (!(lam[i] >= 0.0))
        throw ConfigError(name() + ": Phi1_hat(0) of link " + std::to_string(i + 1) +
                          " is not physically consistent (smallest pseudo-inertia eigenvalue " +
                          format_number(lam[i]) + " < 0)");
  } else if (design_->projects_phi1()) {
    a_.phi1_box.validate("controller.phi1_box");
    check_size("controller.phi1_box", p, a_.phi1_box.lower.size());
    if (!a_.phi1_box.contains(a_.phi1_hat0))
      throw ConfigError(name() + ": the Phi1 projection box does not contain Phi1_hat(0)");
    validate(a_.projection, "controller.projection");
  }
  int n2 = 0;
  if (inverse_ != ActuatorKind::kIdeal) {
    if (!(a_.e0 > 0.0)) throw ConfigError("controller.e0: must be positive (54)");
    n2 = (inverse_ == ActuatorKind::kDeadzone ? 4 : 3) * n;
    check_diagonal_positive(a_.Gamma2, n2, "controller.Gamma2");
    check_size("controller.phi2_hat0", n2, a_.phi2_hat0.size());
    a_.phi2_box.validate("controller.phi2_box");
    check_size("controller.phi2_box", n2, a_.phi2_box.lower.size());
    if (!a_.phi2_box.contains(a_.phi2_hat0))
      throw ConfigError(name() + ": the Phi2 projection box does not contain Phi2_hat(0)");
    if (inverse_ == ActuatorKind::kBacklash && !(a_.tau_d_filter > 0.0))
      throw ConfigError("controller: the tau_d derivative filter time constant must be positive");
  }
  layout_.n = n;
  layout_.p = p;
  layout_.n2 = n2;
  layout_.mu = 0;
  layout_.phi1 = n;
  layout_.phi2 = n + p;
  layout_.filter = n + p + n2;
  layout_.size = layout_.filter + (inverse_ == ActuatorKind::kBacklash ? n : 0);
}

std::unique_ptr<LawWorkspace> AdaptiveLaw::make_workspace() const {
  return std::make_unique<AdaptiveWorkspace>();
}

const ControllerSignals& AdaptiveLaw::signals_of(const LawWorkspace& w) {
  return static_cast<const AdaptiveWorkspace&>(w).s;
}
ControllerSignals& AdaptiveLaw::signals_of(LawWorkspace& w) {
  return static_cast<AdaptiveWorkspace&>(w).s;
}

void AdaptiveLaw::initial_states(const Measurement& m0, const VecC& lambda0, double* z0) const {
  for (int i = 0; i < layout_.size; ++i) z0[i] = 0.0;  // μ(0) = 0 (scenario)
  for (int k = 0; k < layout_.p; ++k) z0[layout_.phi1 + k] = a_.phi1_hat0[k];
  for (int k = 0; k < layout_.n2; ++k) z0[layout_.phi2 + k] = a_.phi2_hat0[k];
  if (inverse_ == ActuatorKind::kBacklash) {
    // The τ_d filter starts at τ_d(0) (τ̇_d estimate 0; τ_d does not depend on the filter).
    Measurement m = m0;
    m.z.assign(z0, layout_.size);
    const ControllerSignals s = evaluate(m, lambda0);
    for (int i = 0; i < layout_.n; ++i) z0[layout_.filter + i] = s.tau_d[i];
  }
}

void AdaptiveLaw::prepare(const Measurement& m, LawWorkspace& w) const {
  prepare_common(m, w, nullptr);
}

void AdaptiveLaw::prepare_with_force(const Measurement& m, const Vec& f_measured,
                                     LawWorkspace& w) const {
  prepare_common(m, w, &f_measured);
}

void AdaptiveLaw::prepare_common(const Measurement& m, LawWorkspace& base,
                                 const Vec* f_measured) const {
  auto& w = static_cast<AdaptiveWorkspace&>(base);
  ControllerSignals& s = w.s;
  if (!w.have_desired || w.desired_t != m.t) {
    w.have_desired = false;  // invalid while it is being filled (evaluate may throw)
    desired_->evaluate(m.t, s.d);
    w.desired_t = m.t;
    w.have_desired = true;
  }
  s.lambda_d = desired_->lambda_d(m.input_time);
  w.m = static_cast<int>(s.lambda_d.size());
  s.mu = m.z.segment(layout_.mu, layout_.n);
  Vec qr1, ar1;
  reference_signals(P_, s.d, m.q, m.qd, g_.Lambda, s.theta_err, qr1, ar1, s.s);
  s.f_d = m.c.J.transpose() * s.lambda_d;
  s.sigma = sliding_variable(m.L, s.s, s.mu);    // (30)
  s.nu = reference_velocity(m.L, qr1, s.mu);     // (31), (26)
  // (33) at f̃ = 0. Expanding about f̃ = 0 rather than λ = 0 keeps the two parts of Ω1 small where
  // f̃ is: about λ = 0 they are of the size of κ f_d and cancel, and the rounding noise of that
  // cancellation (1e-14 relative) held CVODE's Adams steps to 1 ms on the reference run.
  w.nu_dot0 = reference_acceleration0(m.L, m.L_dot, ar1, qr1, g_.kappa, s.mu);
  w.lambda_enters = f_measured == nullptr;
  if (!w.lambda_enters) {
    w.f_err_sensor = *f_measured - s.f_d;  // (28) with the sensor's f_m
    w.nu_dot0 += g_.kappa * w.f_err_sensor;
  }
  robot_->regressor(m.q, m.qd, w.nu_dot0, s.nu, w.Omega1_0);  // (36)
  if (w.lambda_enters) {
    // (36) is linear in its acceleration argument (M(θ) a of (8)).
    for (int j = 0; j < w.m; ++j) {
      const Vec a = w.nu_dot0 + g_.kappa * m.c.J.row(j).transpose();
      robot_->regressor(m.q, m.qd, a, s.nu, w.Omega1_lam[j]);
      w.Omega1_lam[j] -= w.Omega1_0;
    }
  }
}

bool AdaptiveLaw::command(const Measurement& m, LawWorkspace& base, const VecC& lambda_m, Vec& u,
                          MatNC* du) const {
  auto& w = static_cast<AdaptiveWorkspace&>(base);
  ControllerSignals& s = w.s;
  const int n = layout_.n;
  if (w.lambda_enters) {
    const VecC dl = lambda_m - s.lambda_d;  // f̃ = Jᵀ(λ_m − λ_d)
    s.f_err = m.c.J.transpose() * dl;       // (28)
    s.nu_dot = w.nu_dot0 + g_.kappa * s.f_err;  // (33)
    s.Omega1 = w.Omega1_0;                       // (36)
    for (int j = 0; j < w.m; ++j) s.Omega1 += dl[j] * w.Omega1_lam[j];
  } else {
    s.f_err = w.f_err_sensor;
    s.nu_dot = w.nu_dot0;
    s.Omega1 = w.Omega1_0;
  }
  s.sensor_err.setZero(n);
  Stabilizer<double> st;
  design_->stabilizer(s.sigma, s.mu, s.Omega1, st);
  s.Rinv = st.Rinv;
  s.v = st.v;
  s.q = st.q;
  s.vRv = st.vRv;
  const Eigen::Map<const Eigen::VectorXd> phi1 = m.z.segment(layout_.phi1, layout_.p);
  s.tau_d = desired_torque(s.f_d, s.f_err, s.Omega1, phi1, s.v, g_.alpha);  // (35), (72)
  s.tau_d_dot.setZero(n);
  if (inverse_ == ActuatorKind::kBacklash)
    for (int i = 0; i < n; ++i)
      s.tau_d_dot[i] = (s.tau_d[i] - m.z[layout_.filter + i]) / a_.tau_d_filter;  // filtered τ̇_d
  // ∂u/∂λ only where the law has one (the backlash inverse's plant has memory; a sensor's f̃ does
  // not depend on λ).
  const bool jacobian = du && inverse_ != ActuatorKind::kBacklash && w.lambda_enters;
  Vec chain;
  input(m, s, jacobian ? &chain : nullptr);
  s.tau_d_u = s.tau_d;
  s.tau_d_dot_u = s.tau_d_dot;
  s.hold.setZero(n);
  u = s.u;
  if (!du) return true;
  if (!jacobian) return false;
  input_jacobian(m, w, chain, *du);
  return true;
}

void AdaptiveLaw::input(const Measurement& m, ControllerSignals& s, Vec* chain) const {
  const int n = layout_.n;
  s.u.resize(n);
  if (chain) chain->setOnes(n);  // ∂u_i/∂τ_d,i = 1 for u = τ_d
  switch (inverse_) {
    case ActuatorKind::kIdeal: s.u = s.tau_d; break;  // Section III, or an ideal actuator
    case ActuatorKind::kDeadzone:
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector4d phi2(
            Eigen::Map<const Eigen::Vector4d>(m.z.data() + layout_.phi2 + 4 * i));
        s.u[i] = chain ? smooth_deadzone_inverse(phi2, s.tau_d[i], a_.e0, (*chain)[i])
                       : smooth_deadzone_inverse(phi2, s.tau_d[i], a_.e0);  // (53)
      }
      break;
    case ActuatorKind::kBacklash:
      for (int i = 0; i < n; ++i)
        s.u[i] = smooth_backlash_inverse(
            Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(m.z.data() + layout_.phi2 + 3 * i)),
            s.tau_d[i], s.tau_d_dot[i], a_.e0);  // (59), NOTES
      break;
  }
}

void AdaptiveLaw::input_jacobian(const Measurement& m, const LawWorkspace& base, const Vec& chain,
                                 MatNC& du) const {
  const auto& w = static_cast<const AdaptiveWorkspace&>(base);
  const ControllerSignals& s = w.s;
  const int n = layout_.n;
  const Eigen::Map<const Eigen::VectorXd> phi1 = m.z.segment(layout_.phi1, layout_.p);
  du.resize(n, w.m);
  Vec dv(n);
  for (int j = 0; j < w.m; ++j) {
    design_->stabilizer_derivative(s.sigma, s.mu, s.Omega1, w.Omega1_lam[j], dv);
    const Vec dtau_d = g_.alpha * m.c.J.row(j).transpose() +
                       w.Omega1_lam[j].transpose() * phi1 + dv;  // ∂(35)/∂λ_j
    du.col(j) = chain.cwiseProduct(dtau_d);
  }
}

void AdaptiveLaw::rates(const Measurement& m, LawWorkspace& w, double* zdot) const {
  const ControllerSignals& s = signals_of(w);
  const double* z = m.z.data();
  const int n = layout_.n, p = layout_.p, n2 = layout_.n2;
  Eigen::Map<Eigen::VectorXd> mu_dot(zdot + layout_.mu, n);
  mu_dot = -g_.kappa * s.mu - g_.kappa * s.f_err;  // (29)
  const Eigen::Map<const Eigen::VectorXd> phi1(z + layout_.phi1, p);
  Eigen::Map<Eigen::VectorXd> phi1_dot(zdot + layout_.phi1, p);
  phi1_dot = -(a_.Gamma1.diagonal().asDiagonal() * (s.Omega1 * s.sigma));  // (37)
  if (a_.phi1_consistency)  // physical consistency (actuator/projection.h), in place of (76)'s box
    project_consistent(*a_.phi1_consistency, phi1, gamma1_, phi1_dot, phi1_dot);
  else if (design_->projects_phi1())
    project(a_.phi1_box, phi1, phi1_dot, phi1_dot, a_.projection);  // (76)
  if (inverse_ == ActuatorKind::kIdeal) return;
  const int per = n2 / n;
  const Eigen::Map<const Eigen::VectorXd> phi2(z + layout_.phi2, n2);
  Eigen::Map<Eigen::VectorXd> phi2_dot(zdot + layout_.phi2, n2);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector4d w2 = Eigen::Vector4d::Zero();
    if (inverse_ == ActuatorKind::kDeadzone) {
      w2 = deadzone_regressor(s.u[i], s.tau_d_u[i], a_.e0);  // (57), of the applied input
    } else {
      w2.head<3>() = backlash_regressor(s.u[i], s.tau_d_dot_u[i], a_.e0);  // (62)
      zdot[layout_.filter + i] = s.tau_d_dot[i];  // the τ_d filter follows the current τ_d
    }
    for (int k = 0; k < per; ++k)  // Γ2 Ω2 σ, Ω2 = blockdiag(ω2i) (67)
      phi2_dot[per * i + k] = a_.Gamma2(per * i + k, per * i + k) * w2[k] * s.sigma[i];
  }
  project(a_.phi2_box, phi2, phi2_dot, phi2_dot, a_.projection);  // (77)
}

LoopTerms AdaptiveLaw::loop_terms(const LawWorkspace& base) {
  const auto& w = static_cast<const AdaptiveWorkspace&>(base);
  LoopTerms t;
  t.sigma = &w.s.sigma;
  t.mu = &w.s.mu;
  t.f_d = &w.s.f_d;
  t.lambda_d = &w.s.lambda_d;
  t.Omega1_0 = &w.Omega1_0;
  t.Omega1_lam = w.Omega1_lam;
  t.m = w.m;
  t.lambda_enters = w.lambda_enters;
  return t;
}

ControllerSignals AdaptiveLaw::evaluate(const Measurement& m, const VecC& lambda_m) const {
  AdaptiveWorkspace w;
  prepare(m, w);
  Vec u;
  command(m, w, lambda_m, u, nullptr);
  return w.s;
}

void AdaptiveLaw::declare_signals(Columns& c) const {
  const int n = layout_.n, r = static_cast<int>(P_.independent.size());
  c.add(Signal::kThetaDesired, n);
  c.add(Signal::kThetaError, n);
  c.add(Signal::kS, r);
  c.add(Signal::kSigma, n);
  c.add(Signal::kMu, n);
  c.add(Signal::kLambdaDesired, static_cast<int>(P_.dependent.size()));
  c.add(Signal::kForceError, n);
  c.add(Signal::kU, n);
  c.add(Signal::kTauDesired, n);
  c.add(Signal::kV, n);
  c.add(Signal::kPhi1Hat, layout_.p);
  if (layout_.n2 > 0) c.add(Signal::kPhi2Hat, layout_.n2);
  c.add(Signal::kQ);
  c.add(Signal::kVRv);
  c.add(Signal::kCondition3);
}

void AdaptiveLaw::signals(const Measurement& m, LawWorkspace& w, double* out) const {
  const ControllerSignals& s = signals_of(w);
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
  put(m.z.segment(layout_.phi1, layout_.p));
  if (layout_.n2 > 0) put(m.z.segment(layout_.phi2, layout_.n2));
  out[k++] = s.q;
  out[k++] = s.vRv;
  // Theorem 1's condition 3 at this instant's estimate (recorded samples only, not the RHS).
  Mat M_hat;
  robot_->mass_matrix_for(m.z.segment(layout_.phi1, layout_.p), m.q, M_hat);
  const Mat A = (1.0 + g_.alpha) * Mat::Identity(layout_.n, layout_.n) + g_.kappa * M_hat;
  out[k++] = Eigen::SelfAdjointEigenSolver<Mat>(A, Eigen::EigenvaluesOnly).eigenvalues()[0];
}

}  // namespace hinfcon
