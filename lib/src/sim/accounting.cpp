#include "hinfcon/sim/accounting.h"

#include "hinfcon/actuator/backlash.h"
#include "hinfcon/actuator/deadzone.h"

namespace hinfcon {

namespace {
constexpr int kAccounting = 6;  // ∫Ṡ, ∫w, ∫‖f̃‖², ∫‖Φ̃1‖², ∫‖d‖², ∫(q + vᵀRv)
}  // namespace

Accounting::Accounting(const AdaptiveLaw& law, const Plant& plant, bool exogenous)
    : law_(law), plant_(plant), exo_(exogenous), phi1_true_(plant.robot->parameters()) {
  if (law_.inverse() != ActuatorKind::kIdeal) {
    phi2_true_ = plant_.actuator.phi2();
    check_size("the law's Phi2 (the inverse it compensates) vs the plant's actuator",
               law_.num_phi2(), phi2_true_.size());
  }
}

Vec Accounting::true_sigma(const AccountingInstant& x) const {
  const ControllerSignals& s = *x.s;
  if (!x.w || !x.w->velocity) return s.sigma;
  Vec theta_err, qr1, ar1, s_true;
  reference_signals(law_.partition(), s.d, x.m->q, x.m->qd, law_.gains().Lambda, theta_err, qr1,
                    ar1, s_true);
  return sliding_variable(x.m->L, s_true, s.mu);  // σ of the true state
}

double Accounting::v0(const AccountingInstant& x, const Vec& sx) const {
  Mat M;
  plant_.robot->mass_matrix(x.m->q, M);
  const ControllerGains& g = law_.gains();
  return 0.5 * sx.dot(M * sx) + (1.0 + g.alpha) / (2.0 * g.kappa) * x.s->mu.squaredNorm();  // (40)
}

double Accounting::storage(const AccountingInstant& x) const {
  const AdaptiveLayout& L = law_.layout();
  const AdaptationSettings& a = law_.adaptation();
  double S = v0(x, true_sigma(x));
  if (law_.design().storage_has_phi1()) {
    const ParamVec e = Eigen::Map<const Eigen::VectorXd>(x.z_law + L.phi1, L.p) - phi1_true_;
    S += 0.5 * e.dot(a.Gamma1.diagonal().cwiseInverse().cwiseProduct(e));  // (41), (73)
  }
  if (L.n2 > 0) {
    const ParamVec e = Eigen::Map<const Eigen::VectorXd>(x.z_law + L.phi2, L.n2) - phi2_true_;
    S += 0.5 * e.dot(a.Gamma2.diagonal().cwiseInverse().cwiseProduct(e));  // (73), (80)
  }
  return S;
}

Vec Accounting::disturbance(const AccountingInstant& x) const {
  const ControllerSignals& s = *x.s;
  const int n = law_.layout().n;
  if (law_.inverse() == ActuatorKind::kIdeal) return *x.tau - s.tau_d_u;  // τ − τ_d
  const int per = law_.num_phi2() / n;
  Vec d(n);
  for (int i = 0; i < n; ++i)
    d[i] = plant_.actuator.disturbance(i, x.z_law + law_.layout().phi2 + per * i, s.u[i],
                                       s.tau_d_u[i], s.tau_d_dot_u[i], law_.adaptation().e0,
                                       x.z_actuator,
                                       x.w && x.w->attached ? x.w->w_tau[i] : 0.0);  // (69)
  return d;
}

void Accounting::initial_states(const AccountingInstant& x, double* z) const {
  for (int i = 0; i < num_states(); ++i) z[i] = 0.0;
  const double S0 = storage(x);
  z[0] = S0;   // E = S(t) − ∫Ṡ with the integral started at S(0)
  z[1] = -S0;  // D = S(t) + ∫w with the integral started at −S(0)
}

void Accounting::rates(const AccountingInstant& x, double* zdot) const {
  const ControllerSignals& s = *x.s;
  const AdaptiveLayout& L = law_.layout();
  const AdaptationSettings& a = law_.adaptation();
  const Eigen::Map<const Eigen::VectorXd> phi1(x.z_law + L.phi1, L.p);
  const Eigen::Map<const Eigen::VectorXd> phi1_dot(x.zdot_law + L.phi1, L.p);
  const ParamVec e1 = phi1 - phi1_true_;
  const double ap1 = 1.0 + law_.gains().alpha;
  const Vec sx = true_sigma(x);
  const bool vel = x.w && x.w->velocity;
  double pi_v = 0.0;  // adaptation cross-power of a velocity error (exogenous.h)
  double phi2_term = 0.0;
  if (L.n2 > 0) {
    const int per = L.n2 / L.n;
    const ParamVec e2 = Eigen::Map<const Eigen::VectorXd>(x.z_law + L.phi2, L.n2) - phi2_true_;
    const Eigen::Map<const Eigen::VectorXd> phi2_dot(x.zdot_law + L.phi2, L.n2);
    phi2_term = e2.dot(a.Gamma2.diagonal().cwiseInverse().cwiseProduct(phi2_dot));
    for (int i = 0; i < L.n && vel; ++i) {
      // π_v ∋ Φ̃2ᵀΩ2(σ_c − σ): (77) adapts on the measured σ_c
      Eigen::Vector4d w2 = Eigen::Vector4d::Zero();
      if (law_.inverse() == ActuatorKind::kDeadzone)
        w2 = deadzone_regressor(s.u[i], s.tau_d_u[i], a.e0);
      else
        w2.head<3>() = backlash_regressor(s.u[i], s.tau_d_dot_u[i], a.e0);
      for (int k = 0; k < per; ++k) pi_v += e2[per * i + k] * w2[k] * (s.sigma[i] - sx[i]);
    }
  }
  // τ − τ_d(t) = (τ − τ_d of the applied input) + hold error; + σᵀe_s in sensor mode.
  double S_dot = ap1 * (sx - s.mu).dot(s.f_err) + sx.dot(s.Omega1.transpose() * e1) +
                 sx.dot(s.v) + sx.dot(*x.tau - s.tau_d_u) + sx.dot(s.hold) +
                 sx.dot(s.sensor_err) - ap1 * s.mu.squaredNorm();
  if (law_.design().storage_has_phi1()) {
    S_dot += e1.dot(a.Gamma1.diagonal().cwiseInverse().cwiseProduct(phi1_dot));
    if (vel) pi_v += e1.dot(s.Omega1 * (sx - s.sigma));  // Φ̃1ᵀΩ1c(σ − σ_c), (76) on σ_c
  }
  S_dot += phi2_term;
  const Vec dist = disturbance(x);
  SupplyNorms norms{s.f_err.squaredNorm(), e1.squaredNorm(), 0.0};
  Stabilizer<double> st;
  st.q = s.q;
  st.vRv = s.vRv;
  if (!exo_) {
    norms.d2 = dist.squaredNorm();
    zdot[0] = S_dot;
    zdot[1] = law_.design().supply_deficit(st, s.sigma, s.mu, norms);
    zdot[2] = norms.f_err2;
    zdot[3] = norms.phi1_err2;
    zdot[4] = norms.d2;
    zdot[5] = s.q + s.vRv;
    return;
  }
  const ExoValues& w = *x.w;
  double z_x = 0.0;
  Vec d_eff, e_omega;
  exogenous_terms(x, sx, dist, z_x, d_eff, e_omega);
  // M σ̇ + C σ gains e_Ω − Jᵀw_λ (exogenous.h)
  S_dot += sx.dot(e_omega - x.m->c.J.transpose() * w.w_force);
  norms.d2 = d_eff.squaredNorm();
  st.q = z_x;  // the supply deficit of the true state
  st.vRv = 0.0;
  zdot[0] = S_dot;
  zdot[1] = law_.design().supply_deficit(st, sx, s.mu, norms) - pi_v;  // (96)/(107) + π_v
  zdot[2] = norms.f_err2;
  zdot[3] = norms.phi1_err2;
  zdot[4] = norms.d2;
  zdot[5] = z_x;
  zdot[6] = w.w_tau.squaredNorm();
  zdot[7] = w.w_force.squaredNorm();
  zdot[8] = w.w_vel.squaredNorm();
  zdot[9] = pi_v;
}

void Accounting::exogenous_terms(const AccountingInstant& x, const Vec& sx, const Vec& dist,
                                 double& z_x, Vec& d_eff, Vec& e_omega) const {
  const ControllerSignals& s = *x.s;
  const ExoValues& w = *x.w;
  // d_eff = d + e_Ω − Jᵀw_λ + (v_c − v(x)) (exogenous.h)
  d_eff = dist - x.m->c.J.transpose() * w.w_force;
  e_omega.setZero(law_.layout().n);
  if (!w.velocity) {
    z_x = s.q + s.vRv;
    return;
  }
  // v(x), q(x), vᵀRv(x) of the true σ with the controller's R (Ω1c).
  Stabilizer<double> st;
  law_.design().stabilizer(sx, s.mu, s.Omega1, st);
  z_x = st.q + st.vRv;
  d_eff += s.v - st.v;
  // e_Ω = (Ω1c − Ω1)ᵀΦ1: Ω1 at the true θ̇ with the true ν̇ = L θ̈_r¹ + L̇ θ̇_r¹ + κ(μ + f̃_c).
  const ControllerGains& g = law_.gains();
  Vec theta_err, qr1, ar1, s_true;
  reference_signals(law_.partition(), s.d, x.m->q, x.m->qd, g.Lambda, theta_err, qr1, ar1,
                    s_true);
  const Vec nu_dot =
      reference_acceleration0(x.m->L, x.m->L_dot, ar1, qr1, g.kappa, s.mu) + g.kappa * s.f_err;
  Regressor Om;
  plant_.robot->regressor(x.m->q, x.m->qd, nu_dot, s.nu, Om);
  e_omega = (s.Omega1 - Om).transpose() * phi1_true_;
  d_eff += e_omega;
}

void Accounting::declare_signals(Columns& c) const {
  const AdaptiveLayout& L = law_.layout();
  c.add(Signal::kD, L.n);
  c.add(Signal::kPhi1Error, L.p);
  if (L.n2 > 0) c.add(Signal::kPhi2Error, L.n2);
  c.add(Signal::kV0);
  c.add(Signal::kStorage);
  c.add(Signal::kIntForceError2);
  c.add(Signal::kIntPhi1Error2);
  c.add(Signal::kIntD2);
  c.add(Signal::kIntZ2);
  c.add(Signal::kEnergyBalance);
  c.add(Signal::kDissipationResidual);
  if (!exo_) return;
  c.add(Signal::kWTau, L.n);
  c.add(Signal::kWForce, static_cast<int>(law_.partition().dependent.size()));
  c.add(Signal::kWVel, L.n);
  c.add(Signal::kIntWTau2);
  c.add(Signal::kIntWForce2);
  c.add(Signal::kIntWVel2);
  c.add(Signal::kIntPiVel);
}

void Accounting::signals(const AccountingInstant& x, const double* z, double* out) const {
  const AdaptiveLayout& L = law_.layout();
  int k = 0;
  auto put = [&](const Eigen::Ref<const Eigen::VectorXd>& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) out[k++] = v[i];
  };
  put(disturbance(x));
  put(Eigen::Map<const Eigen::VectorXd>(x.z_law + L.phi1, L.p) - phi1_true_);
  if (L.n2 > 0) put(Eigen::Map<const Eigen::VectorXd>(x.z_law + L.phi2, L.n2) - phi2_true_);
  const double S = storage(x);
  out[k++] = v0(x, true_sigma(x));
  out[k++] = S;
  for (int j = 2; j < kAccounting; ++j) out[k++] = z[j];
  out[k++] = S - z[0];  // energy balance E(t)
  out[k++] = S + z[1];  // dissipation residual D(t)
  if (!exo_) return;
  put(x.w->w_tau);
  put(x.w->w_force);
  put(x.w->w_vel);
  for (int j = kAccounting; j < num_states(); ++j) out[k++] = z[j];
}

}  // namespace hinfcon
