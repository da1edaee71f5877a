// The HJI problem of a scenario (hji_check.h): the section of the controller, and the robot's and
// the surface's templated maths reached through their visitors (robot/maths_visitor.h,
// constraint/surface_visitor.h), so that the interval code below instantiates them in this
// translation unit (compiled with -frounding-math -fno-builtin-sqrt).
#include "hinfcon/analysis/hji/hji_check.h"

#include "hinfcon/common/error.h"
#include "hinfcon/robot/chain_dynamics.h"
#include "hinfcon/robot/maths_visitor.h"

namespace hinfcon::hji {

namespace {

// The check is written for the planar two-link arm (n = 2, p = 5); a serial chain is a visit of
// its own once the terms are written on n joints.
class ArmMaths final : public RobotMathsVisitor {
 public:
  explicit ArmMaths(HjiModel& md) : md_(md) {}
  void visit(const Planar2Maths& maths, const ParamVec& phi) override {
    check_size("check hji: rigid-body parameters of the planar arm", kP, phi.size());
    md_.maths = maths;
    for (int k = 0; k < kP; ++k) md_.phi[k] = phi[k];
  }
  void visit(const ChainModel<double>& chain, const ParamVec&) override {
    throw ConfigError("check hji: supports the planar2 robot only, got a serial chain of " +
                      std::to_string(chain.n) + " joints");
  }
  void unsupported(const RobotModel& robot) override {
    throw ConfigError("check hji: supports the planar2 robot only (its templated M, C and "
                      "regressor), got '" + robot.name() + "'");
  }

 private:
  HjiModel& md_;
};

class PlanarSurface final : public SurfaceVisitor {
 public:
  explicit PlanarSurface(HjiModel& md) : md_(md) {}
  void visit(const LineSurface& s) override { md_.surface = s; }
  void visit(const CircleSurface& s) override { md_.surface = s; }
  void visit(const PlaneSurface&) override { reject("plane"); }
  void visit(const SphereSurface&) override { reject("sphere"); }
  void unsupported(const Constraint& c) override { reject(c.name()); }

 private:
  [[noreturn]] static void reject(const std::string& name) {
    throw ConfigError("check hji: the scenario's constraint '" + name +
                      "' is not a built-in line or circle (the templated Psi of the planar arm's "
                      "task space is needed)");
  }
  HjiModel& md_;
};

// The section of hinf1 | hinf2 with the scenario's gains (make_hinf1_section checks K_R and γ).
HinfSection scenario_section(const ControllerSpec& c, ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kHinf1:
      check_size("controller.gamma_hinf1", 3, c.gamma_hinf1.size());
      return make_hinf1_section(c.K_R, c.alpha, c.gamma_hinf1, /*allow_violation=*/true);
    case ControllerKind::kHinf2:
      check_size("controller.gamma_hinf2", 2, c.gamma_hinf2.size());
      return make_hinf2_section(c.K_R, c.alpha, c.gamma_hinf2);
    case ControllerKind::kComputedTorque:
    case ControllerKind::kAdaptive:
    case ControllerKind::kAdaptiveInverse:
      break;
  }
  throw ConfigError(std::string("check hji: --controller must be hinf1 or hinf2 (the laws with "
                                "an HJI, (85) and (100)), got '") + name_of(kind) + "'");
}

}  // namespace

HjiProblem make_problem(const Scenario& sc, const ScenarioSetup& setup, ControllerKind controller) {
  HjiProblem pr;
  HjiModel& md = pr.model;
  md.section = scenario_section(sc.controller, controller);
  pr.law = make_law(md.section);
  pr.setup = setup;
  ArmMaths arm(md);
  setup.robot->accept(arm);
  md.kappa = sc.controller.kappa;
  md.Lambda = sc.controller.Lambda;
  if (setup.constraint->num_constraints() != 1 || setup.constraint->dof() != 2)
    throw ConfigError("check hji: needs the planar arm with one constraint (n = 2, m = 1), got m = " +
                      std::to_string(setup.constraint->num_constraints()));
  md.i1 = setup.partition.independent.at(0);
  md.i2 = setup.partition.dependent.at(0);
  PlanarSurface surface(md);
  setup.constraint->accept(surface);
  check_size("controller.K_R rows", 2, sc.controller.K_R.rows());
  check_size("controller.K_R cols", 2, sc.controller.K_R.cols());
  return pr;
}

}  // namespace hinfcon::hji
