#include "hinfcon/control/factory.h"

#include <algorithm>
#include <cmath>

#include "hinfcon/common/error.h"
#include "hinfcon/control/adaptive_law.h"
#include "hinfcon/control/computed_torque.h"
#include "hinfcon/control/section3_adaptive.h"
#include "hinfcon/control/section5_adaptive_inverse.h"
#include "hinfcon/control/section6_hinf1.h"
#include "hinfcon/control/section7_hinf2.h"
#include "hinfcon/modes/sampled.h"
#include "hinfcon/modes/sensor.h"
#include "hinfcon/robot/base_parameters.h"

namespace hinfcon {

std::unique_ptr<Design> make_design(const ControllerSpec& c, ControllerKind kind,
                                    bool allow_violation) {
  switch (kind) {
    case ControllerKind::kAdaptive: return make_adaptive_design(c.K, c.alpha);
    case ControllerKind::kAdaptiveInverse: return make_adaptive_inverse_design(c.K, c.alpha);
    case ControllerKind::kHinf1:
      check_size("controller.gamma_hinf1", 3, c.gamma_hinf1.size());
      return make_hinf1_design(c.K_R, c.alpha, c.gamma_hinf1, allow_violation);
    case ControllerKind::kHinf2:
      check_size("controller.gamma_hinf2", 2, c.gamma_hinf2.size());
      return make_hinf2_design(c.K_R, c.alpha, c.gamma_hinf2);
    case ControllerKind::kComputedTorque: break;
  }
  throw ConfigError("--controller: computed-torque is a baseline, not one of the paper's section "
                    "laws");
}

namespace {

// Φ̂2(0), its box and Γ2 for the inverse of `kind` (nothing for the ideal actuator).
void inverse_settings(const ControllerSpec& c, ActuatorKind kind, int n, AdaptationSettings& ad) {
  if (kind == ActuatorKind::kIdeal) return;
  const bool dz = kind == ActuatorKind::kDeadzone;
  if (dz) {
    ad.phi2_box = deadzone_phi2_box(n, c.slope_box, c.mb_r_box, c.mb_l_box);
    ad.phi2_hat0.resize(4 * n);
    for (int i = 0; i < n; ++i)  // (56): [m̂_r, −(m_r b_r)^, m̂_l, −(m_l b_l)^]
      ad.phi2_hat0.segment<4>(4 * i) << c.slope_hat0, -c.mb_hat0, c.slope_hat0, -c.mb_hat0;
  } else {
    ad.phi2_box = backlash_phi2_box(n, c.slope_box, c.mb_r_box, c.mb_l_box);
    ad.phi2_hat0.resize(3 * n);
    for (int i = 0; i < n; ++i)  // (61): [m̂, −(m b_r)^, −(m b_l)^]
      ad.phi2_hat0.segment<3>(3 * i) << c.slope_hat0, -c.mb_hat0, -c.mb_hat0;
  }
  const std::string actuator = name_of(kind);
  const long n2 = ad.phi2_hat0.size();
  if (c.phi2_hat0.size() > 0) {
    if (c.phi2_hat0.size() != n2)
      throw ConfigError("controller.phi2_hat0: the " + actuator + " inverse needs " +
                        std::to_string(n2) + " values, the scenario gives " +
                        std::to_string(c.phi2_hat0.size()));
    ad.phi2_hat0 = c.phi2_hat0;
  }
  // Γ2 = γ I sized for the scenario's actuator list: take its leading block (scenario_file.cpp).
  if (c.Gamma2.rows() < n2)
    throw ConfigError("controller.Gamma2: expected at least " + std::to_string(n2) +
                      " rows for the " + actuator + " parameters, got " +
                      std::to_string(c.Gamma2.rows()));
  ad.Gamma2 = c.Gamma2.topLeftCorner(n2, n2);
}

// The base-coordinate image of the scenario's Φ̂1(0), box and Γ1 (all given for the full Φ1):
//   Φ̂_b(0) = K Φ̂1(0), exact (K is linear; for phi1_hat0_scale s it is s Φ_b);
//   the box: from the relative form, [s0 Φ_b, s1 Φ_b] component-wise (sorted) widened by the
//     margin, as the full box is formed from Φ1; from an absolute full box, the smallest box
//     holding its image under K (interval arithmetic: K⁺ and K⁻ take the upper and lower ends);
//   Γ1: base parameter k is Φ1,i + Σ β Φ1,dependent with i = independent[k] (base_parameters.h),
//     and takes Γ1,ii.
void map_to_base(const ControllerSpec& c, const BaseParameterModel& base, AdaptationSettings& ad) {
  const BaseParameters& b = base.base();
  const Eigen::MatrixXd& K = b.base_from_full;
  const Eigen::VectorXd phi_b = base.parameters();
  ad.phi1_hat0 = K * c.phi1_hat0;
  if (c.phi1_box_relative) {
    const Eigen::VectorXd lo = c.phi1_box_scale[0] * phi_b, hi = c.phi1_box_scale[1] * phi_b;
    ad.phi1_box = Box{lo.cwiseMin(hi).array() - c.phi1_box_margin,
                      lo.cwiseMax(hi).array() + c.phi1_box_margin};
  } else {
    const Eigen::MatrixXd Kp = K.cwiseMax(0.0), Km = K.cwiseMin(0.0);
    ad.phi1_box = Box{Kp * c.phi1_box.lower + Km * c.phi1_box.upper,
                      Kp * c.phi1_box.upper + Km * c.phi1_box.lower};
  }
  ad.Gamma1 = Eigen::MatrixXd::Zero(b.rank, b.rank);
  for (int k = 0; k < b.rank; ++k) ad.Gamma1(k, k) = c.Gamma1(b.independent[k], b.independent[k]);
}

// Γ1 scaled per parameter (Gamma1_scaling = "nominal"): Γ1,jj ← Γ1,jj ρ_j² with
// ρ_j = max(|Φ̂1,j(0)| / ‖Φ̂1(0)‖∞, floor). Why the square: with Φ̂1 = diag(Φ̂1(0)) r the law
// Φ̂̇1 = −Γ1Ω1σ is the law ṙ = −Γ1' (diag(Φ̂1(0))Ω1)σ of the relative estimate r with the scalar
// gain Γ1' = Γ1/‖Φ̂1(0)‖∞², whose regressor rows are each parameter's share of the torque: a mass
// of 0.5 kg and a moment of 5e-5 kg m² then change by comparable fractions of themselves, where
// Γ1 = γ I moves both by comparable absolute amounts and wipes out the small one. The floor keeps
// the zero entries of Φ̂1(0) (a chain's products of inertia) adapting, slowly.
void scale_gamma1(const ControllerSpec& c, AdaptationSettings& ad) {
  const double top = ad.phi1_hat0.cwiseAbs().maxCoeff();
  if (!(top > 0.0))
    throw ConfigError("controller.Gamma1_scaling: \"nominal\" needs a non-zero Phi1_hat(0)");
  for (Eigen::Index j = 0; j < ad.phi1_hat0.size(); ++j) {
    const double rho = std::max(std::abs(ad.phi1_hat0[j]) / top, c.Gamma1_floor);
    ad.Gamma1(j, j) *= rho * rho;
  }
}

}  // namespace

std::shared_ptr<const RobotModel> law_robot(const Scenario& sc, const ScenarioSetup& setup) {
  Phi1Coordinates k = sc.controller.parameters;
  if (k == Phi1Coordinates::kAuto)
    k = std::dynamic_pointer_cast<const Planar2Arm>(setup.robot) ? Phi1Coordinates::kFull
                                                                 : Phi1Coordinates::kBase;
  if (k == Phi1Coordinates::kFull) return setup.robot;
  return std::make_shared<BaseParameterModel>(setup.robot);
}

namespace {

// The law of Sections III–VII with the scenario's time mode around it, on `robot` (law_robot).
std::unique_ptr<Law> make_paper_law(const Scenario& sc, const ScenarioSetup& setup,
                                    const ControllerRequest& req,
                                    const std::shared_ptr<const RobotModel>& robot) {
  const ControllerSpec& c = sc.controller;
  AdaptationSettings ad;
  ad.Gamma1 = c.Gamma1;
  ad.phi1_hat0 = c.phi1_hat0;
  ad.phi1_box = Box{c.phi1_box.lower, c.phi1_box.upper};
  if (const auto* base = dynamic_cast<const BaseParameterModel*>(robot.get()))
    map_to_base(c, *base, ad);
  if (c.Gamma1_nominal_scaling) scale_gamma1(c, ad);
  if (c.phi1_projection == Phi1Projection::kConsistent) {
    // δ_i a fraction of Φ̂1(0)'s own margin: the projection property holds for true values at
    // least δ_i inside the consistent set (actuator/projection.h).
    ConsistencyProjection cp;
    cp.links = robot->dof();
    check_size("controller.phi1_projection = consistent: parameters (10 per link)",
               10L * cp.links, ad.phi1_hat0.size());
    const Eigen::VectorXd lam = pseudo_inertia_min_eigenvalues(ad.phi1_hat0, cp.links);
    for (int i = 0; i < cp.links; ++i)
      if (!(lam[i] > 0.0))
        throw ConfigError("controller.phi1_hat0: link " + std::to_string(i + 1) +
                          " of Phi1_hat(0) is not strictly physically consistent (smallest "
                          "pseudo-inertia eigenvalue " + format_number(lam[i]) +
                          "), so the consistency layer would be empty");
    cp.layer = c.consistency_layer * lam;
    ad.phi1_consistency = cp;
  }
  ad.e0 = c.e0;
  auto design = make_design(c, req.controller, req.allow_violation);
  if (design->uses_inverse()) inverse_settings(c, req.actuator, setup.robot->dof(), ad);
  auto law = std::make_unique<AdaptiveLaw>(std::move(design), robot, setup.desired,
                                           setup.partition, ControllerGains{c.Lambda, c.kappa, c.alpha},
                                           ad, req.actuator);
  switch (sc.numerics.mode) {
    case TimeModeKind::kContinuous: return law;
    case TimeModeKind::kSampled:
      return std::make_unique<SampledLaw>(std::move(law), sc.numerics.Ts, sc.numerics.sample_force);
    case TimeModeKind::kSensor:
      return std::make_unique<SensorLaw>(std::move(law), sc.numerics.sensor_bandwidth);
  }
  return law;
}

}  // namespace

Actuator make_actuator(const Scenario& sc, ActuatorKind kind, int n) {
  switch (kind) {
    case ActuatorKind::kIdeal: return Actuator();
    case ActuatorKind::kDeadzone: {
      if (!sc.actuator.deadzone)
        throw ConfigError("--actuator deadzone: the scenario has no [actuator.deadzone] section");
      const DeadzoneSpec& d = *sc.actuator.deadzone;
      check_size("actuator.deadzone joints", n, static_cast<long>(d.m_r.size()));
      std::vector<DeadzoneParams> p;
      for (int i = 0; i < n; ++i) p.push_back({d.m_r[i], d.b_r[i], d.m_l[i], d.b_l[i]});
      return Actuator::deadzone(std::move(p));
    }
    case ActuatorKind::kBacklash: {
      if (!sc.actuator.backlash)
        throw ConfigError("--actuator backlash: the scenario has no [actuator.backlash] section");
      const BacklashSpec& b = *sc.actuator.backlash;
      check_size("actuator.backlash joints", n, static_cast<long>(b.m.size()));
      std::vector<BacklashParams> p;
      for (int i = 0; i < n; ++i) p.push_back({b.m[i], b.b_r[i], b.b_l[i]});
      return Actuator::backlash(std::move(p));
    }
  }
  return Actuator();
}

ClosedLoopSpec make_closed_loop(const Scenario& sc, const ScenarioSetup& setup,
                                const ControllerRequest& req) {
  const ControllerSpec& c = sc.controller;
  setup.desired->reserve_horizon(setup.options.T);  // a run's evaluations allocate nothing
  ClosedLoopSpec spec;
  spec.plant = setup.plant();
  spec.exogenous = req.exogenous;
  if (req.controller == ControllerKind::kComputedTorque) {
    if (req.exogenous)
      throw ConfigError("--disturbance: the exogenous channels are implemented for the adaptive "
                        "controllers (adaptive, adaptive-inverse, hinf1, hinf2), not computed-torque");
    if (sc.numerics.mode != TimeModeKind::kContinuous)
      throw ConfigError("--mode: computed-torque is a baseline in continuous mode only");
    if (req.actuator != ActuatorKind::kIdeal)
      throw ConfigError("--actuator: computed-torque is a baseline on the ideal actuator only");
    spec.law = std::make_shared<ComputedTorque>(setup.robot, setup.desired, setup.partition,
                                                ComputedTorqueGains{c.ct_kp, c.ct_kd, c.ct_kf});
    return spec;
  }
  spec.plant.actuator = make_actuator(sc, req.actuator, setup.robot->dof());
  if (req.exogenous && sc.numerics.mode != TimeModeKind::kContinuous)
    throw ConfigError("--disturbance: the exogenous channels are accounted in continuous mode only "
                      "(use --mode continuous or drop the disturbance)");
  // The plant is the same body described in the law's coordinates (its M, C, G are the full
  // model's), so that the accounting's Φ̃1 = Φ̂1 − Φ1 (sim/accounting.h) compares like with like.
  spec.plant.robot = law_robot(sc, setup);
  spec.law = make_paper_law(sc, setup, req, spec.plant.robot);
  return spec;
}

std::shared_ptr<const ExogenousInput> make_exogenous(const DisturbanceSpec& spec,
                                                     const ScenarioSetup& setup) {
  if (spec.empty()) return nullptr;
  return std::make_shared<SpecExogenousInput>(spec, setup.robot->dof(),
                                              setup.constraint->num_constraints());
}

}  // namespace hinfcon
