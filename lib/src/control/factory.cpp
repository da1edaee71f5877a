#include "hinfcon/control/factory.h"

#include "hinfcon/common/error.h"
#include "hinfcon/control/computed_torque.h"
#include "hinfcon/control/controller.h"
#include "hinfcon/control/designs.h"

namespace hinfcon {

std::unique_ptr<ClosedLoopLaw> make_controller(const Scenario& sc, const ScenarioSetup& setup,
                                               const ControllerRequest& req) {
  const ControllerSpec& c = sc.controller;
  const int n = setup.robot->dof();
  TimeMode mode;  // numerics.mode, Ts, sensor_bandwidth (checked again by the controller)
  mode.kind = sc.numerics.mode;
  mode.Ts = sc.numerics.Ts;
  mode.sensor_bandwidth = sc.numerics.sensor_bandwidth;
  mode.sample_force = sc.numerics.sample_force;
  if (req.controller == ControllerKind::kComputedTorque) {
    if (req.exogenous)
      throw ConfigError("--disturbance: the exogenous channels are implemented for the adaptive "
                        "controllers (adaptive, adaptive-inverse, hinf1, hinf2), not computed-torque");
    if (mode.kind != TimeModeKind::kContinuous)
      throw ConfigError("--mode: computed-torque is a baseline in continuous mode only");
    if (req.actuator != ActuatorKind::kIdeal)
      throw ConfigError("--actuator: computed-torque is a baseline on the ideal actuator only");
    return std::make_unique<ComputedTorque>(setup.robot, setup.desired, setup.partition,
                                            ComputedTorqueGains{c.ct_kp, c.ct_kd, c.ct_kf});
  }
  std::unique_ptr<ControllerDesign> design;
  switch (req.controller) {
    case ControllerKind::kAdaptive: design = make_adaptive_design(c.K, c.alpha); break;
    case ControllerKind::kAdaptiveInverse:
      design = make_adaptive_inverse_design(c.K, c.alpha);
      break;
    case ControllerKind::kHinf1:
      check_size("controller.gamma_hinf1", 3, c.gamma_hinf1.size());
      design = make_hinf1_design(c.K_R, c.alpha, c.gamma_hinf1, req.allow_violation);
      break;
    case ControllerKind::kHinf2:
      check_size("controller.gamma_hinf2", 2, c.gamma_hinf2.size());
      design = make_hinf2_design(c.K_R, c.alpha, c.gamma_hinf2);
      break;
    case ControllerKind::kComputedTorque: break;  // returned above
  }
  ActuatorModel act;
  AdaptationSettings ad;
  ad.Gamma1 = c.Gamma1;
  ad.phi1_hat0 = c.phi1_hat0;
  ad.phi1_box = Box{c.phi1_box.lower, c.phi1_box.upper};
  ad.e0 = c.e0;
  const std::string actuator = name_of(req.actuator);
  if (req.actuator == ActuatorKind::kIdeal) {
    act.kind = ActuatorKind::kIdeal;
  } else if (req.actuator == ActuatorKind::kDeadzone) {
    if (!sc.actuator.deadzone)
      throw ConfigError("--actuator deadzone: the scenario has no [actuator.deadzone] section");
    act.kind = ActuatorKind::kDeadzone;
    const DeadzoneSpec& d = *sc.actuator.deadzone;
    for (int i = 0; i < n; ++i) act.deadzone.push_back({d.m_r[i], d.b_r[i], d.m_l[i], d.b_l[i]});
    ad.phi2_box = deadzone_phi2_box(n, c.slope_box, c.mb_r_box, c.mb_l_box);
    ad.phi2_hat0.resize(4 * n);
    for (int i = 0; i < n; ++i)  // (56): [m̂_r, −(m_r b_r)^, m̂_l, −(m_l b_l)^]
      ad.phi2_hat0.segment<4>(4 * i) << c.slope_hat0, -c.mb_hat0, c.slope_hat0, -c.mb_hat0;
  } else {
    if (!sc.actuator.backlash)
      throw ConfigError("--actuator backlash: the scenario has no [actuator.backlash] section");
    act.kind = ActuatorKind::kBacklash;
    const BacklashSpec& b = *sc.actuator.backlash;
    for (int i = 0; i < n; ++i) act.backlash.push_back({b.m[i], b.b_r[i], b.b_l[i]});
    ad.phi2_box = backlash_phi2_box(n, c.slope_box, c.mb_r_box, c.mb_l_box);
    ad.phi2_hat0.resize(3 * n);
    for (int i = 0; i < n; ++i)  // (61): [m̂, −(m b_r)^, −(m b_l)^]
      ad.phi2_hat0.segment<3>(3 * i) << c.slope_hat0, -c.mb_hat0, -c.mb_hat0;
  }
  const long n2 = ad.phi2_hat0.size();
  if (n2 > 0 && c.phi2_hat0.size() > 0) {
    if (c.phi2_hat0.size() != n2)
      throw ConfigError("controller.phi2_hat0: the " + actuator + " inverse needs " +
                        std::to_string(n2) + " values, the scenario gives " +
                        std::to_string(c.phi2_hat0.size()));
    ad.phi2_hat0 = c.phi2_hat0;
  }
  if (n2 > 0) {
    // Γ2 = γ I sized for the scenario's actuator list: take its leading block (scenario_file.cpp).
    if (c.Gamma2.rows() < n2)
      throw ConfigError("controller.Gamma2: expected at least " + std::to_string(n2) +
                        " rows for the " + actuator + " parameters, got " +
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
