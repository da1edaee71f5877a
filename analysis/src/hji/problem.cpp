// The HJI problem of a scenario (hji_check.h): the section of the controller, and the robot's and
// the surface's templated maths reached through their visitors (robot/maths_visitor.h,
// constraint/surface_visitor.h), so that the interval code instantiates them in the HJI's
// translation units (compiled with -frounding-math -fno-builtin-sqrt).
#include "hinfcon/analysis/hji/hji_check.h"

#include "hinfcon/analysis/conditions/sampled_conditions.h"
#include "hinfcon/common/error.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/robot/base_parameters.h"
#include "hinfcon/robot/chain_dynamics.h"
#include "hinfcon/robot/maths_visitor.h"

namespace hinfcon::hji {

namespace {

template <class... Ts>
std::shared_ptr<const ChainCasts<Ts...>> cast_all(const ChainModel<double>& chain) {
  auto out = std::make_shared<ChainCasts<Ts...>>();
  ((std::get<ChainModel<Ts>>(out->models) = chain.template cast<Ts>()), ...);
  return out;
}

template <class... Ts>
std::shared_ptr<const ChainCasts<Ts...>> cast_to(const ChainModel<double>& chain,
                                                 const ChainCasts<Ts...>*) {
  return cast_all<Ts...>(chain);
}

// The planar two-link arm (its closed forms, p = 5) or a serial chain (p = 10n).
class ArmMaths final : public RobotMathsVisitor {
 public:
  explicit ArmMaths(HjiModel& md) : md_(md) {}
  void visit(const Planar2Maths& maths, const ParamVec& phi) override {
    check_size("check hji: rigid-body parameters of the planar arm", kP, phi.size());
    md_.robot = maths;
    md_.phi = phi;
  }
  void visit(const ChainModel<double>& chain, const ParamVec& phi) override {
    check_size("check hji: rigid-body parameters of the chain (10 per link)", 10L * chain.n,
               phi.size());
    md_.robot = chain;
    md_.chain = cast_chain(chain);
    md_.phi = phi;
  }
  void unsupported(const RobotModel& robot) override {
    throw ConfigError("check hji: the robot '" + robot.name() +
                      "' has no templated M, C and regressor (planar2 or a serial chain)");
  }

 private:
  HjiModel& md_;
};

// One built-in surface of the scenario's constraint, or none (a constraint without templated Ψ).
class TemplatedSurface final : public SurfaceVisitor {
 public:
  void visit(const LineSurface& s) override { surfaces.push_back(s); }
  void visit(const CircleSurface& s) override { surfaces.push_back(s); }
  void visit(const PlaneSurface& s) override { surfaces.push_back(s); }
  void visit(const SphereSurface& s) override { surfaces.push_back(s); }
  void unsupported(const Constraint&) override {}
  std::vector<Surface> surfaces;
};

std::vector<Surface> surfaces_of(const Constraint& c) {
  if (const auto* set = dynamic_cast<const SurfaceSetConstraint*>(&c)) return set->surfaces();
  TemplatedSurface v;
  c.accept(v);
  return v.surfaces;
}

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

// The law's coordinates of Φ1 (law_robot) and its Φ̂1 box: the scenario's for the full vector;
// for the base parameters Φ_b = KΦ1 the rows of Ω1 they keep and the hull of K times the box.
void law_coordinates(const Scenario& sc, const ScenarioSetup& setup, HjiProblem& pr) {
  const auto law = law_robot(sc, setup);
  const Eigen::VectorXd lo = sc.controller.phi1_box.lower, hi = sc.controller.phi1_box.upper;
  const auto* base = dynamic_cast<const BaseParameterModel*>(law.get());
  if (!base) {
    check_size("controller.phi1_box", pr.model.phi.size(), lo.size());
    pr.phi1_lower = lo;
    pr.phi1_upper = hi;
    return;
  }
  const BaseParameters& b = base->base();
  pr.model.law_rows = b.independent;
  const Eigen::MatrixXd& K = b.base_from_full;
  check_size("controller.phi1_box", K.cols(), lo.size());
  const Eigen::VectorXd c = 0.5 * (lo + hi), w = 0.5 * (hi - lo);
  const Eigen::VectorXd kc = K * c, kw = K.cwiseAbs() * w;
  pr.phi1_lower = kc - kw;
  pr.phi1_upper = kc + kw;
}

}  // namespace

std::shared_ptr<const ChainModels> cast_chain(const ChainModel<double>& chain) {
  return cast_to(chain, static_cast<const ChainModels*>(nullptr));
}

int HjiModel::p_law() const {
  if (!law_rows.empty()) return static_cast<int>(law_rows.size());
  return static_cast<int>(phi.size());
}

SurfaceSetConstraint::SurfaceSetConstraint(std::shared_ptr<const RobotModel> robot,
                                           std::vector<Surface> surfaces, std::string description)
    : Constraint(robot->dof(), static_cast<int>(surfaces.size())), robot_(std::move(robot)),
      surfaces_(std::move(surfaces)), description_(std::move(description)) {
  if (surfaces_.empty() || static_cast<int>(surfaces_.size()) >= robot_->dof())
    throw ConfigError("surfaces: needs 1 to n - 1 = " + std::to_string(robot_->dof() - 1) +
                      " surfaces, got " + std::to_string(surfaces_.size()));
}

void SurfaceSetConstraint::DoEvaluate(const Vec& q, const Vec& qd, ConstraintEval& out,
                                      bool with_dot) const {
  TaskKinematics k;
  robot_->kinematics(q, qd, k);
  const Eigen::Vector3d pd = k.Jp * qd;  // ṗ
  using D1 = Dual<double, 1>;
  using DD = Dual<D1, 3>;
  DD x[3];
  for (int a = 0; a < 3; ++a) {
    D1 c(k.p[a]);
    c.v[0] = pd[a];
    x[a] = DD(c, a);
  }
  for (size_t j = 0; j < surfaces_.size(); ++j) {
    DD y[1];
    std::visit([&](const auto& s) { s(static_cast<const DD*>(x), y); }, surfaces_[j]);
    Eigen::RowVector3d grad, hess_pd;
    for (int a = 0; a < 3; ++a) {
      grad[a] = y[0].v[a].a;
      hess_pd[a] = y[0].v[a].v[0];  // (∇²h ṗ)_a
    }
    out.psi[j] = y[0].a.a;
    out.J.row(j) = grad * k.Jp;
    if (with_dot) out.J_dot.row(j) = hess_pd * k.Jp + grad * k.Jp_dot;
  }
}

HjiProblem make_problem(const Scenario& sc, const ScenarioSetup& setup, ControllerKind controller,
                        std::shared_ptr<const Constraint> constraint) {
  HjiProblem pr;
  HjiModel& md = pr.model;
  md.section = scenario_section(sc.controller, controller);
  pr.law = make_law(md.section);
  pr.setup = setup;
  ArmMaths arm(md);
  setup.robot->accept(arm);
  md.n = setup.robot->dof();
  md.kappa = sc.controller.kappa;
  md.Lambda = sc.controller.Lambda;
  if (constraint) {
    pr.constraint_replaced = true;
    pr.setup.constraint = constraint;
    check_size("check hji: --constraint joints", md.n, constraint->dof());
    VecC psi;
    MatCN J;
    constraint->value_and_jacobian(pr.setup.q0, psi, J);
    if (!(psi.lpNorm<Eigen::Infinity>() <= 1e-9))
      pr.setup.q0 = conditions::project_onto(*constraint, pr.setup.q0);
    constraint->value_and_jacobian(pr.setup.q0, psi, J);
    pr.setup.partition = best_partition(J);
  }
  const Constraint& c = *pr.setup.constraint;
  md.m = c.num_constraints();
  check_size("check hji: constraint joints", md.n, c.dof());
  md.independent = pr.setup.partition.independent;
  md.dependent = pr.setup.partition.dependent;
  md.surfaces = surfaces_of(c);
  if (md.surfaces.empty()) {
    md.runtime = pr.setup.constraint;
  } else {
    check_size("check hji: surfaces of the constraint", md.m, static_cast<long>(md.surfaces.size()));
    if (std::holds_alternative<Planar2Maths>(md.robot))
      for (const Surface& s : md.surfaces)
        if (std::holds_alternative<PlaneSurface>(s) || std::holds_alternative<SphereSurface>(s))
          throw ConfigError("check hji: a plane or sphere needs a spatial robot; the planar2 arm's "
                            "task space is its plane");
  }
  check_size("controller.K_R rows", md.n, sc.controller.K_R.rows());
  check_size("controller.K_R cols", md.n, sc.controller.K_R.cols());
  law_coordinates(sc, setup, pr);
  pr.layout = layout_of(md);
  return pr;
}

}  // namespace hinfcon::hji
