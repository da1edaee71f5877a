#include "hinfcon/control/factory.h"

#include "hinfcon/common/error.h"
#include "hinfcon/control/computed_torque.h"
#include "hinfcon/control/controller.h"
#include "hinfcon/control/designs.h"

namespace hinfcon {

std::vector<std::string> controller_names() {
  return {"computed-torque", "adaptive", "adaptive-inverse", "hinf1", "hinf2"};
}
std::vector<std::string> actuator_names() { return {"ideal", "deadzone", "backlash"}; }

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::unique_ptr<ClosedLoopLaw> make_controller(const Scenario& sc, const ScenarioSetup& setup,
                                               const ControllerRequest& req) {
  const ControllerSpec& c = sc.controller;
  const int n = setup.robot->dof();
  TimeMode mode;  // numerics.mode, Ts, sensor_bandwidth (checked again by the controller)
  mode.kind = parse_time_mode(sc.numerics.mode, "numerics.mode");
  mode.Ts = sc.numerics.Ts;
  mode.sensor_bandwidth = sc.numerics.sensor_bandwidth;
  if (sc.numerics.sample_force == "held")
    mode.sample_force = SampleForce::kHeld;
  else if (sc.numerics.sample_force != "solved")
    throw ConfigError("numerics.sample_force: expected solved or held, got '" +
                      sc.numerics.sample_force + "'");
  if (req.controller == "computed-torque") {
    if (req.exogenous)
      throw ConfigError("--disturbance: the exogenous channels are implemented for the adaptive "
                        "controllers (adaptive, adaptive-inverse, hinf1, hinf2), not computed-torque");
    if (mode.kind != TimeModeKind::kContinuous)
      throw ConfigError("--mode: computed-torque is a baseline in continuous mode only");
    if (req.actuator != "ideal")
      throw ConfigError("--actuator: computed-torque is a baseline on the ideal actuator only");
    return std::make_unique<ComputedTorque>(setup.robot, setup.desired, setup.partition,
                                            ComputedTorqueGains{c.ct_kp, c.ct_kd, c.ct_kf});
  }
  std::unique_ptr<ControllerDesign> design;
  if (req.controller == "adaptive") {
    design = make_adaptive_design(c.K, c.alpha);
  } else if (req.controller == "adaptive-inverse") {
    design = make_adaptive_inverse_design(c.K, c.alpha);
  } else if (req.controller == "hinf1") {
    check_size("controller.gamma_hinf1", 3, c.gamma_hinf1.size());
    design = make_hinf1_design(c.K_R, c.alpha, c.gamma_hinf1, req.allow_violation);
  } else if (req.controller == "hinf2") {
    check_size("controller.gamma_hinf2", 2, c.gamma_hinf2.size());
    design = make_hinf2_design(c.K_R, c.alpha, c.gamma_hinf2);
  } else {
    throw ConfigError("--controller: unknown controller '" + req.controller + "' (known: " +
                      join(controller_names()) + ")");
  }
  ActuatorModel act;
  AdaptationSettings ad;
  ad.Gamma1 = c.Gamma1;
  ad.phi1_hat0 = c.phi1_hat0;
  ad.phi1_box = Box{c.phi1_box.lower, c.phi1_box.upper};
  ad.e0 = c.e0;
  if (req.actuator == "ideal") {
    act.kind = ActuatorKind::kIdeal;
  } else if (req.actuator == "deadzone") {
    if (!sc.actuator.deadzone)
      throw ConfigError("--actuator deadzone: the scenario has no [actuator.deadzone] section");
    act.kind = ActuatorKind::kDeadzone;
    const DeadzoneSpec& d = *sc.actuator.deadzone;
    for (int i = 0; i < n; ++i) act.deadzone.push_back({d.m_r[i], d.b_r[i], d.m_l[i], d.b_l[i]});
    ad.phi2_box = deadzone_phi2_box(n, c.slope_box, c.mb_r_box, c.mb_l_box);
    ad.phi2_hat0.resize(4 * n);
    for (int i = 0; i < n; ++i)  // (56): [m̂_r, −(m_r b_r)^, m̂_l, −(m_l b_l)^]
      ad.phi2_hat0.segment<4>(4 * i) << c.slope_hat0, -c.mb_hat0, c.slope_hat0, -c.mb_hat0;
  } else if (req.actuator == "backlash") {
    if (!sc.actuator.backlash)
      throw ConfigError("--actuator backlash: the scenario has no [actuator.backlash] section");
    act.kind = ActuatorKind::kBacklash;
    const BacklashSpec& b = *sc.actuator.backlash;
    for (int i = 0; i < n; ++i) act.backlash.push_back({b.m[i], b.b_r[i], b.b_l[i]});
    ad.phi2_box = backlash_phi2_box(n, c.slope_box, c.mb_r_box, c.mb_l_box);
    ad.phi2_hat0.resize(3 * n);
    for (int i = 0; i < n; ++i)  // (61): [m̂, −(m b_r)^, −(m b_l)^]
      ad.phi2_hat0.segment<3>(3 * i) << c.slope_hat0, -c.mb_hat0, -c.mb_hat0;
  } else {
    throw ConfigError("--actuator: unknown actuator '" + req.actuator + "' (known: " +
                      join(actuator_names()) + ")");
  }
  const long n2 = ad.phi2_hat0.size();
  if (n2 > 0 && c.phi2_hat0.size() > 0) {
    if (c.phi2_hat0.size() != n2)
      throw ConfigError("controller.phi2_hat0: the " + req.actuator + " inverse needs " +
                        std::to_string(n2) + " values, the scenario gives " +
                        std::to_string(c.phi2_hat0.size()));
    ad.phi2_hat0 = c.phi2_hat0;
  }
  if (n2 > 0) {
    // Γ2 = γ I sized for the scenario's actuator list: take its leading block (scenario_file.cpp).
    if (c.Gamma2.rows() < n2)
      throw ConfigError("controller.Gamma2: expected at least " + std::to_string(n2) +
                        " rows for the " + req.actuator + " parameters, got " +
                        std::to_string(c.Gamma2.rows()));
    ad.Gamma2 = c.Gamma2.topLeftCorner(n2, n2);
  }
  ControllerGains g;
  g.Lambda = c.Lambda;
  g.kappa = c.kappa;
  g.alpha = c.alpha;
  g.K = c.K;
  g.K_R = c.K_R;
  if (req.exogenous && mode.kind != TimeModeKind::kContinuous)
    throw ConfigError("--disturbance: the exogenous channels are accounted in continuous mode only "
                      "(use --mode continuous or drop the disturbance)");
  auto ctl = std::make_unique<AdaptiveController>(std::move(design), setup.robot, setup.desired,
                                                  setup.partition, g, ad, act, mode);
  if (req.exogenous) ctl->set_exogenous(req.exogenous, setup.constraint);
  return ctl;
}

std::shared_ptr<const ExogenousInput> make_exogenous(const DisturbanceSpec& spec,
                                                     const ScenarioSetup& setup) {
  if (spec.empty()) return nullptr;
  return std::make_shared<SpecExogenousInput>(spec, setup.robot->dof(),
                                              setup.constraint->num_constraints());
}

}  // namespace hinfcon
