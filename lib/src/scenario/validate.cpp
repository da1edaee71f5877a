// The checks of a scenario that need the built models: the start on the constraint, J2 regular
// there, the desired motion feasible on [0, T].
#include "section_readers.h"

#include <Eigen/LU>
#include <cmath>
#include <memory>

#include "hinfcon/common/error.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/desired.h"

namespace hinfcon::detail {
namespace {

// A start this far off Ψ = 0 is refused unless start.project = true.
constexpr double kOnConstraintTol = 1e-9;
// |det J2| below this at the start makes the reduced model (19) ill-posed.
constexpr double kSingularJ2 = 1e-9;
// Reach test |cos θ2| ≤ 1 − margin: at |cos θ2| = 1 the arm is stretched or folded, Jp is singular
// and θ̇_d = Jp⁻¹ṗ_d is unbounded.
constexpr double kReachMargin = 1e-6;
constexpr int kPathSamples = 2001;

// cos θ2 of the inverse kinematics of p; |cos θ2| ≤ 1 − kReachMargin means reachable.
double elbow_cosine(const Planar2Params& a, const Eigen::Vector2d& p) {
  return (p.squaredNorm() - a.l1 * a.l1 - a.l2 * a.l2) / (2.0 * a.l1 * a.l2);
}

std::string reach_problem(const Planar2Params& a, const Eigen::Vector2d& p) {
  const double c2 = elbow_cosine(a, p);
  if (std::abs(c2) <= 1.0 - kReachMargin) return "";
  return "the point (" + format_approx(p.x()) + ", " + format_approx(p.y()) + ") at distance " +
         format_approx(p.norm()) + " from the base is out of reach of links " + format_number(a.l1) + " and " +
         format_number(a.l2) + " (|cos theta2| = " + format_approx(std::abs(c2)) + ", needs <= 1 - " +
         format_number(kReachMargin) + ")";
}

// The start θ(0) of start.theta, checked to be on the constraint (or projected when allowed).
Vec checked_start_theta(const TomlTable& start, const Scenario& sc, const Constraint& c) {
  Vec q = *sc.start.theta;
  VecC psi;
  MatCN J;
  c.value_and_jacobian(q, psi, J);
  const double off = psi.lpNorm<Eigen::Infinity>();
  if (off > kOnConstraintTol) {
    if (!sc.start.project)
      start.fail("theta", "theta(0) = " + format_vector(q) + " is off the constraint: |Psi| = " +
                              format_approx(off) + " > " + format_number(kOnConstraintTol) +
                              " (set start.project = true to project it onto Psi = 0)");
    try {
      solve_dependent(c, sc.constraint.partition ? *sc.constraint.partition : best_partition(J),
                      q);
    } catch (const ConfigError& e) {
      start.fail("theta", std::string("cannot project theta(0) onto the constraint: ") + e.what());
    }
  }
  return q;
}

// The path form (planar2): the start and every sample of s(t) within reach.
Vec check_path_form(const TomlTable& start, const TomlTable& task, const Scenario& sc,
                    const Constraint& c) {
  const auto arm = std::make_shared<const Planar2Arm>(sc.robot.planar2);
  const DesiredTrajectory desired(arm, sc.constraint, sc.task);
  const Planar2Params& a = sc.robot.planar2;
  Vec q(arm->dof());
  if (sc.start.path_parameter) {
    Eigen::Vector2d p, pd, pdd;
    desired.point(*sc.start.path_parameter, 0.0, 0.0, p, pd, pdd);
    const std::string problem = reach_problem(a, p);
    if (!problem.empty())
      start.fail("path_parameter",
                 "start at s = " + format_number(*sc.start.path_parameter) + ": " + problem);
    q = desired.theta_at(*sc.start.path_parameter);
  } else {
    q = checked_start_theta(start, sc, c);
  }
  // Sample s(t) on [0, T]; the first unreachable sample is named.
  for (int k = 0; k < kPathSamples; ++k) {
    const double t = sc.numerics.T * k / (kPathSamples - 1);
    double s, sd, sdd;
    desired.path_parameter(t, s, sd, sdd);
    Eigen::Vector2d p, pd, pdd;
    desired.point(s, 0.0, 0.0, p, pd, pdd);
    const std::string problem = reach_problem(a, p);
    if (!problem.empty())
      task.fail("path", "the desired path leaves the workspace at t = " + format_number(t) +
                            " s (s = " + format_approx(s) + "): " + problem);
  }
  return q;
}

// The joint form (any robot): θ_d(0) found, the continuation regular on every sample of [0, T].
Vec check_joint_form(const TomlTable& start, const TomlTable& task, const Scenario& sc,
                     const std::shared_ptr<const RobotModel>& robot,
                     const std::shared_ptr<const Constraint>& c) {
  const TomlTable joint = task.table("joint");
  const char* key = sc.task.joint->guess ? "guess" : "offset";
  Vec q;
  if (sc.start.theta) q = checked_start_theta(start, sc, *c);
  const Vec reference = reference_configuration(sc, robot);
  const Partition P = scenario_partition(sc, *c, reference);
  std::shared_ptr<const DesiredTrajectory> desired;
  try {
    desired = build_desired(sc, robot, c, P, reference);
  } catch (const NumericalError& e) {
    joint.fail(key, std::string("cannot find theta_d(0) on the constraint from the guess ") +
                        format_vector(reference) + " (" + e.flag() +
                        "); give task.joint.guess near a solution");
  }
  DesiredState d;
  for (int k = 0; k < kPathSamples; ++k) {
    const double t = sc.numerics.T * k / (kPathSamples - 1);
    try {
      desired->evaluate(t, d);
    } catch (const NumericalError& e) {
      joint.fail("amplitude", "the desired motion fails at t = " + format_number(t) + " s: " + e.what());
    }
    if (k == 0 && sc.start.desired) q = d.theta;
  }
  return q;
}

}  // namespace

void check_motion(const TomlTable& top, const Scenario& sc) {
  const TomlTable start = top.table("start"), constraint = top.table("constraint"),
              task = top.table("task");
  const std::shared_ptr<const RobotModel> robot = build_robot(sc.robot);
  const std::shared_ptr<const Constraint> c = build_constraint(sc.constraint, robot);
  const Vec q = sc.task.joint ? check_joint_form(start, task, sc, robot, c)
                              : check_path_form(start, task, sc, *c);
  const char* start_key = sc.start.path_parameter ? "path_parameter"
                          : sc.start.theta        ? "theta"
                                                  : "desired";
  // A physically inconsistent link is accepted (robot/serial_chain.h) while M(θ) is positive
  // definite where the run starts.
  try {
    check_mass_matrix(*robot, q, "the start configuration");
  } catch (const ConfigError& e) {
    start.fail(start_key, e.what());
  }
  VecC psi;
  MatCN J;
  c->value_and_jacobian(q, psi, J);
  const Partition P = sc.constraint.partition ? *sc.constraint.partition : best_partition(J);
  MatCN J1;
  MatC J2;
  split_jacobian(P, J, J1, J2);
  const double det = J2.determinant();
  if (!(std::abs(det) >= kSingularJ2)) {
    const std::string what = "J2 is singular at the start theta = " + format_vector(q) +
                             " (|det J2| = " + format_approx(std::abs(det)) + " < " + format_number(kSingularJ2) +
                             ")";
    if (sc.constraint.partition) constraint.fail("theta1", what + "; choose other independent joints");
    start.fail(start_key, what + " for every partition; choose another start");
  }
}

}  // namespace hinfcon::detail
