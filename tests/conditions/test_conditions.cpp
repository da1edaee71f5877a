#define BOOST_TEST_MODULE conditions
#include <cstdio>
#include <memory>

#include "conditions/conditions_tests.h"
#include "hinfcon/analysis/conditions/manifold_trace.h"
#include "hinfcon/constraint/surfaces.h"

namespace {

// Singular and bifurcation points are located by a bracketed root solve to |Δs| ≤ 1e-14 on a
// curve corrected to a few ulps: 1e-10 leaves a wide margin and is what the checker promises.
constexpr double kLocateTol = 1e-10;

std::shared_ptr<const Planar2Arm> arm() {
  static auto a = std::make_shared<const Planar2Arm>(Planar2Params{});
  return a;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

double wrap(double a) { return a - 2.0 * kPi * std::round(a / (2.0 * kPi)); }

double angle_distance(const Vec& a, const Vec& b) {
  return std::hypot(wrap(a[0] - b[0]), wrap(a[1] - b[1]));
}

// Reference settings: the planar2-wall scenario's partition θ¹ = q1, α, κ and Φ1 box.
ConditionsOptions reference_options() {
  const Scenario sc = load_scenario("planar2-wall");
  ConditionsOptions o;
  o.partition = build_setup(sc).partition;
  o.alpha = sc.controller.alpha;
  o.kappa = sc.controller.kappa;
  o.box_lower = sc.controller.phi1_box.lower;
  o.box_upper = sc.controller.phi1_box.upper;
  o.phi_true = arm()->parameters();
  return o;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_CASE(expressions_match_the_builtin_line_and_circle) {
  // Same formulation as the built-in surfaces: Ψ = n·(p − p0) and Ψ = |p − c| − r.
  const std::pair<std::shared_ptr<Constraint>, std::shared_ptr<Constraint>> pairs[] = {
      {make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0}),
       make_expression_constraint("x - 1.2", *arm())},
      {make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0}),
       make_expression_constraint("cos(theta1) + cos(theta1 + q2) - 1.2", *arm())},
      {make_circle_constraint(arm(), {0.8, 0.1}, 0.5),
       make_expression_constraint("sqrt((x - 0.8)^2 + (y - 0.1)^2) - 0.5", *arm())}};
  for (const auto& [builtin, expression] : pairs)
    for (int trial = 0; trial < 20; ++trial) {
      Vec q(2), qd(2);
      q << uniform(-kPi, kPi), uniform(0.3, 2.5);
      qd << uniform(-3, 3), uniform(-3, 3);
      ConstraintEval a, b;
      builtin->evaluate(q, qd, a);
      expression->evaluate(q, qd, b);
      BOOST_TEST(matrices_near(a.psi, b.psi, kRoundoff));
      BOOST_TEST(matrices_near(a.J, b.J, kRoundoff));
      // J̇ of the circle carries 1/|p − c| factors: 10× round-off.
      BOOST_TEST(matrices_near(a.J_dot, b.J_dot, 10 * kRoundoff));
    }
}

BOOST_AUTO_TEST_CASE(expression_jacobians_match_finite_differences) {
  const auto c = make_expression_constraint(
      "(x - 0.8)^2 + y^2 - 0.25 + 0.1*sin(q1)*exp(q2/3) + atan2(y, x)/5 + abs(q1)^3/7", *arm());
  BOOST_TEST(c->program_size() > 0);
  BOOST_TEST(c->jacobian_text().size() == 2u);
  const double h = kCentralStep;
  for (int trial = 0; trial < 20; ++trial) {
    Vec q(2), qd(2);
    q << uniform(0.2, 1.5), uniform(0.3, 2.5);
    qd << uniform(-3, 3), uniform(-3, 3);
    ConstraintEval e, ep, em;
    c->evaluate(q, qd, e);
    MatCN J_fd(1, 2);
    for (int k = 0; k < 2; ++k) {
      Vec dq = Vec::Zero(2);
      dq[k] = h;
      c->evaluate(q + dq, qd, ep);
      c->evaluate(q - dq, qd, em);
      J_fd(0, k) = (ep.psi[0] - em.psi[0]) / (2 * h);
    }
    BOOST_TEST(matrices_near(e.J, J_fd, kCentralTol));
    c->evaluate(q + h * qd, qd, ep);  // J̇ = d/dt J(θ + t θ̇) at t = 0
    c->evaluate(q - h * qd, qd, em);
    BOOST_TEST(matrices_near(e.J_dot, (ep.J - em.J) / (2 * h), kCentralTol * qd.norm()));
  }
}

BOOST_AUTO_TEST_CASE(wall_margin_is_the_closed_form_and_its_singular_points_are_exact) {
  const auto wall = make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0});
  const ConditionsReport r =
      check_conditions(*arm(), *wall, trace_manifold(*wall, TraceOptions{}), reference_options());
  BOOST_TEST(r.trace.components.size() == 1u);
  BOOST_TEST(r.trace.components[0].closed);
  BOOST_TEST(r.trace.size() > 100u);
  for (std::size_t i = 0; i < r.trace.components[0].points.size(); ++i) {
    const Vec& q = r.trace.components[0].points[i].q;
    const PointConditions& p = r.points[0][i];
    BOOST_TEST(std::abs(std::cos(q[0]) + std::cos(q[0] + q[1]) - 1.2) < kRoundoff);
    // Condition-2 margin |det J2| = |l2 sin(θ1 + θ2)| (J2 = ∂x/∂θ2).
    BOOST_TEST(std::abs(p.c2.margin - std::abs(std::sin(q[0] + q[1]))) < kRoundoff);
    // Condition 1: L = [1; X], so ‖(LᵀL)⁻¹Lᵀ‖ = 1/√(1 + X²) ≤ 1.
    if (std::isfinite(p.c1))
      BOOST_TEST(std::abs(p.c1 - 1.0 / std::sqrt(1.0 + p.c2.norm_X * p.c2.norm_X)) < kRoundoff);
  }
  BOOST_TEST(r.c1.holds);
  BOOST_TEST(r.c1.max_norm <= 1.0);
  // det J2 = 0 where link 2 is horizontal: elbow at (0.2, ±√0.96), θ1 + θ2 = 0.
  BOOST_TEST(!r.c2.holds);
  BOOST_TEST_REQUIRE(r.c2.singular_points.size() == 2u);
  for (const double sign : {1.0, -1.0}) {
    Vec expected(2);
    expected << std::atan2(sign * std::sqrt(0.96), 0.2), -std::atan2(sign * std::sqrt(0.96), 0.2);
    double best = 1.0;
    for (const CurvePoint& p : r.c2.singular_points)
      best = std::min(best, angle_distance(p.q, expected));
    BOOST_TEST(best < kLocateTol);
  }
  // Two branches θ2(θ1), elbow up and down, each over θ1 between the two turning points.
  BOOST_TEST_REQUIRE(r.c2.branches.size() == 2u);
  for (const Branch& b : r.c2.branches) {
    BOOST_TEST(std::abs(b.theta1_lower + std::atan2(std::sqrt(0.96), 0.2)) < kLocateTol);
    BOOST_TEST(std::abs(b.theta1_upper - std::atan2(std::sqrt(0.96), 0.2)) < kLocateTol);
  }
  BOOST_TEST(r.c2.unbounded);
  // The best partition switches where |∂Ψ/∂θ1| = |∂Ψ/∂θ2|, and never loses rank on the wall.
  BOOST_TEST(!r.c2.switches.empty());
  for (const PartitionSwitch& s : r.c2.switches) {
    VecC psi;
    MatCN J;
    wall->value_and_jacobian(s.at.q, psi, J);
    BOOST_TEST(std::abs(std::abs(J(0, 0)) - std::abs(J(0, 1))) < kLocateTol);
  }
  BOOST_TEST(r.c2.min_best_margin > 0.1);
  BOOST_TEST(r.trace.branch_points.empty());
}

BOOST_AUTO_TEST_CASE(circle_through_a_singular_configuration_is_located) {
  // At θ* link 2 points along the circle's outward normal at the end effector: J2 = n·∂p/∂θ2 = 0.
  Vec star(2);
  star << 0.3, 1.2;
  const Eigen::Vector2d elbow(std::cos(star[0]), std::sin(star[0]));
  const Eigen::Vector2d u(std::cos(star[0] + star[1]), std::sin(star[0] + star[1]));
  const Eigen::Vector2d centre = elbow + u - 0.5 * u;
  const std::string text =
      "(x - " + num(centre.x()) + ")^2 + (y - " + num(centre.y()) + ")^2 - 0.25";
  const std::shared_ptr<Constraint> circles[] = {make_expression_constraint(text, *arm()),
                                                 make_circle_constraint(arm(), centre, 0.5)};
  for (const auto& c : circles) {
    const ConditionsReport r =
        check_conditions(*arm(), *c, trace_manifold(*c, TraceOptions{}), reference_options());
    double best = 1.0;
    for (const CurvePoint& p : r.c2.singular_points)
      best = std::min(best, angle_distance(p.q, star));
    BOOST_TEST(best < kLocateTol);
    BOOST_TEST(!r.c2.holds);
  }
}

BOOST_AUTO_TEST_CASE(circle_tangent_to_the_workspace_boundary_has_a_bifurcation_point) {
  // Inside the reach circle |p| = 2 and touching it at (2, 0): the elbow-up and elbow-down
  // preimages cross at θ = (0, 0), where J = 0.
  const auto c = make_expression_constraint("(x - 1.5)^2 + y^2 - 0.25", *arm());
  const ManifoldTrace t = trace_manifold(*c, TraceOptions{});
  BOOST_TEST_REQUIRE(t.branch_points.size() == 1u);
  BOOST_TEST(t.branch_points[0].q.norm() < kLocateTol);
  BOOST_TEST(t.branch_points[0].component >= 0);
  const ConditionsReport r = check_conditions(*arm(), *c, t, reference_options());
  BOOST_TEST(r.c2.min_best_margin < 1e-9);  // no partition helps at a bifurcation point
}

BOOST_AUTO_TEST_CASE(indefinite_mass_matrix_at_a_box_vertex_fails_condition_3_there) {
  // M̂ = [a + b + 2c cos θ2, b + c cos θ2; b + c cos θ2, b]: det M̂ = ab − c² cos² θ2 < 0 when the
  // box lets Φ1₃ = c grow against Φ1₁ Φ1₂ = ab. Φ1₄, Φ1₅ (gravity only) are held fixed.
  ConditionsOptions o = reference_options();
  const ParamVec phi = arm()->parameters();
  o.box_lower = 0.9 * phi;
  o.box_upper = 1.1 * phi;
  o.box_upper[2] = 3.0 * phi[2];
  o.box_lower[3] = o.box_upper[3] = phi[3];
  o.box_lower[4] = o.box_upper[4] = phi[4];
  const auto wall = make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0});
  const ConditionsReport r = check_conditions(*arm(), *wall, trace_manifold(*wall, {}), o);
  BOOST_TEST(r.c3.vertices.size() == 8u);
  BOOST_TEST(!r.c3.holds);
  BOOST_TEST(r.c3.min_lambda < 0.0);
  const BoxVertex& worst = r.c3.vertices[r.c3.vertex].vertex;
  BOOST_TEST(vertex_text(worst) == "[lo, lo, hi, lo, lo]");
  // The refined minimum is the value at its location, below every sample.
  BOOST_TEST(std::abs(r.c3.min_lambda -
                      condition3_at(*arm(), r.c3.at.q, worst.phi, o.alpha, o.kappa)) < kRoundoff);
  for (const auto& pts : r.points)
    for (const PointConditions& p : pts) BOOST_TEST(p.lambda >= r.c3.min_lambda);
  // The wall reaches the stretched arm θ2 = 0, where |cos θ2| and so the indefiniteness peak.
  Vec stretched(2);
  stretched << std::acos(0.6), 0.0;
  BOOST_TEST(std::abs(r.c3.min_lambda -
                      condition3_at(*arm(), stretched, worst.phi, o.alpha, o.kappa)) < 1e-9);
  // Vertices with Φ1₃ at its lower end keep M̂ positive definite.
  for (const VertexResult& v : r.c3.vertices)
    BOOST_TEST((v.min_lambda > 0.0) == !v.vertex.upper[2]);
  BOOST_TEST(r.c3.at_true.value() > 0.0);
  BOOST_TEST(r.c3.box_holds_true.value());
  BOOST_TEST(contains(conditions_summary(r, {}), "condition 3  FAILS"));
}

BOOST_AUTO_TEST_CASE(reference_desired_path_margins) {
  const Scenario sc = load_scenario("planar2-wall");
  const ScenarioSetup setup = build_setup(sc);
  const ConditionsOptions o = reference_options();
  const PathResult p =
      check_desired_path(*setup.robot, *setup.constraint, *setup.desired, sc.numerics.T, o);
  BOOST_TEST(p.on_constraint);
  BOOST_TEST(p.max_abs_psi < kRoundoff);
  // Condition-2 margin |sin(θ1 + θ2)| along y_d(t) = 0.25 sin(πt), at its sampled minimum.
  double sampled = 1.0;
  for (const Vec& q : p.theta) sampled = std::min(sampled, std::abs(std::sin(q[0] + q[1])));
  BOOST_TEST(p.min_margin <= sampled);
  BOOST_TEST(p.min_margin > sampled - 1e-6);
  BOOST_TEST(std::abs(p.min_margin - std::abs(std::sin(p.q_min_margin[0] + p.q_min_margin[1]))) <
             kRoundoff);
  // The reference box [0.25, 4] × Φ1 reaches indefinite M̂ on the path (paper/NOTES.md).
  BOOST_TEST(p.min_lambda < 0.0);
  BOOST_TEST(!p.good);
  // A constraint the path does not lie on is reported as such.
  const auto other =
      make_expression_constraint("x - 1.3", dynamic_cast<const Planar2Arm&>(*setup.robot));
  BOOST_TEST(!check_desired_path(*setup.robot, *other, *setup.desired, 1.0, o).on_constraint);
}

BOOST_AUTO_TEST_CASE(joint_locked_constraint_is_singular_for_its_own_partition) {
  // Ψ = q1 − 0.5: J2 = ∂Ψ/∂q2 ≡ 0 for θ¹ = q1, while θ¹ = q2 is perfect. Ψ is not 2π-periodic
  // in q1, so q1's window has ends; q2 wraps and the trace is one closed loop.
  const auto c = make_expression_constraint("q1 - 0.5", *arm());
  BOOST_TEST(!is_periodic(*c, 0));
  BOOST_TEST(is_periodic(*c, 1));
  const ConditionsReport r =
      check_conditions(*arm(), *c, trace_manifold(*c, {}), reference_options());
  BOOST_TEST(r.trace.components.size() == 1u);
  BOOST_TEST(r.trace.components[0].closed);
  BOOST_TEST(std::abs(r.trace.length() - 2 * kPi) < 1e-9);
  BOOST_TEST(std::abs(r.c2.singular_length - r.trace.length()) < 1e-9);
  BOOST_TEST(!r.c2.holds);
  BOOST_TEST(r.c2.partitions.size() == 2u);
  BOOST_TEST(r.c2.partitions[r.points[0][0].best].independent[0] == 1);
  BOOST_TEST(std::abs(r.c2.min_best_margin - 1.0) < kRoundoff);
}

BOOST_AUTO_TEST_CASE(bounded_region_stops_at_its_ends) {
  const auto wall = make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0});
  TraceOptions o;
  o.region = parse_region("q1=-pi/4:pi/4", 2);
  BOOST_TEST(std::abs(o.region.lower + kPi / 4) < kRoundoff);
  const ManifoldTrace t = trace_manifold(*wall, o);
  BOOST_TEST(!t.windows[0].periodic);
  BOOST_TEST(t.windows[1].periodic);
  BOOST_TEST(!t.components.empty());
  for (const TraceComponent& comp : t.components) {
    BOOST_TEST(!comp.closed);
    BOOST_TEST(comp.start_end == "boundary");
    BOOST_TEST(comp.finish_end == "boundary");
    BOOST_TEST(std::abs(std::abs(comp.points.front().q[0]) - kPi / 4) < kLocateTol);
    BOOST_TEST(std::abs(std::abs(comp.points.back().q[0]) - kPi / 4) < kLocateTol);
    for (const TracePoint& p : comp.points) BOOST_TEST(std::abs(p.q[0]) <= kPi / 4 + kLocateTol);
  }
}

BOOST_AUTO_TEST_CASE(deep_nesting_and_huge_exact_numbers_are_one_line_errors) {
  // Issue 18: GiNaC's recursive parser overflowed the stack on these (SIGSEGV), and its exact
  // arithmetic computes 9^(9^9) in full. The parser (expression_parser.h) allows 64 levels of
  // parentheses, calls and unary signs, and bounds exponents and exact numbers.
  const auto make = [](const std::string& text) {
    return [text]() { make_expression_constraint(text, *arm()); };
  };
  const auto one_line = [](const std::string& e) { return e.find('\n') == std::string::npos; };
  // Ψ and J of two texts agree at a few configurations (GiNaC orders the terms of each
  // constraint by its own symbols, so printed forms and rounding may differ).
  const auto same_constraint = [](const std::string& a, const std::string& b) {
    const auto ca = make_expression_constraint(a, *arm()), cb = make_expression_constraint(b, *arm());
    double worst = 0.0;
    for (double s : {-0.7, 0.2, 1.3}) {
      Vec q(2), qd(2);
      q << s, 0.5 - s;
      qd << 0.3, -0.1;
      ConstraintEval ea, eb;
      ca->evaluate(q, qd, ea);
      cb->evaluate(q, qd, eb);
      worst = std::max({worst, (ea.psi - eb.psi).cwiseAbs().maxCoeff(),
                        (ea.J - eb.J).cwiseAbs().maxCoeff(),
                        (ea.J_dot - eb.J_dot).cwiseAbs().maxCoeff()});
    }
    return worst <= 1e-14;
  };
  std::string e = config_error(make(std::string(10000, '(') + "x - 1.2" + std::string(10000, ')')));
  BOOST_TEST(contains(e, "nested too deeply at column 65"), e);
  BOOST_TEST(contains(e, "(20007 characters)"), e);  // the text is abbreviated in the message
  BOOST_TEST((one_line(e) && e.size() < 300), e);
  e = config_error(make(std::string(50000, '-') + "x"));
  BOOST_TEST(contains(e, "nested too deeply at column 65"), e);
  e = config_error(make("x" + std::string(3000, '*') + "-x"));  // not a nesting: a syntax error
  BOOST_TEST(contains(e, "syntax error at column 3"), e);
  std::string deep_minus;  // a unary sign after each operator opens a level in GiNaC's grammar
  for (int i = 0; i < 30000; ++i) deep_minus += "x*-";
  e = config_error(make(deep_minus + "x"));
  BOOST_TEST(contains(e, "nested too deeply"), e);
  e = config_error([]() {
    parse_region("q1=" + std::string(5000, '(') + "0" + std::string(5000, ')') + ":1", 2);
  });
  BOOST_TEST(contains(e, "nested too deeply"), e);
  BOOST_TEST((one_line(e) && e.size() < 300), e);
  // 64 levels are read, and give the expression without the parentheses.
  BOOST_TEST(same_constraint(std::string(63, '(') + "x - 1.2" + std::string(63, ')'), "x - 1.2"));
  BOOST_TEST(contains(config_error(make("9^(9^9) + x")), "the exponent at column 2 can exceed"));
  BOOST_TEST(contains(config_error(make("(2*x)^(10^12)")), "can exceed 10000 in magnitude"));
  BOOST_TEST(contains(config_error(make("((x*3)^1000)^1000")), "exact numbers of more than"));
  BOOST_TEST(contains(config_error(make("x - 1e999")), "number '1E+999' at column 5 is out of"));
  BOOST_TEST(contains(config_error(make("x - 8e-88888888888")), "is out of range"));
  BOOST_TEST(contains(config_error(make("x^2^3")), "a power of a power needs parentheses"));
  BOOST_TEST(contains(config_error(make("x/(q1 - q1)")), "division by zero at column 2"));
  BOOST_TEST(contains(config_error(make("x - 0^q1")), "0 to a power that is not a positive"));
  // Within the limits exact powers are still exact: 3^40 - 3^40 cancels to 0.
  BOOST_TEST(same_constraint("x - 1 + 3^40 - 3^40", "x - 1"));
  BOOST_TEST(!same_constraint("x - 1 + 3^40 - 3^40 + 1e-9", "x - 1"));  // the check can fail
}

BOOST_AUTO_TEST_CASE(bad_input_gets_clear_errors) {
  const auto make = [](const std::string& text) {
    return [text]() { make_expression_constraint(text, *arm()); };
  };
  std::string e = config_error(make("x - z"));
  BOOST_TEST(contains(e, "unknown symbol 'z' at column 5"), e);
  BOOST_TEST(contains(e, "known: q1, theta1, q2, theta2, x, y, pi"), e);
  e = config_error(make("x +* 2"));
  BOOST_TEST(contains(e, "syntax error at column 4"), e);
  e = config_error(make("(x - 1.2"));
  BOOST_TEST(contains(e, "unclosed '(' at column 1"), e);
  e = config_error(make("x - 1.2)"));
  BOOST_TEST(contains(e, "unmatched ')' at column 8"), e);
  e = config_error(make("foo(x) - 1"));
  BOOST_TEST(contains(e, "unknown function 'foo' at column 1"), e);
  e = config_error(make("atan2(y) - 1"));
  BOOST_TEST(contains(e, "takes 2 argument(s), got 1"), e);
  e = config_error(make("x - 1.2.3"));
  BOOST_TEST(contains(e, "malformed number '1.2.3' at column 5"), e);
  e = config_error(make("x - 1.2; y"));
  BOOST_TEST(contains(e, "m = 2 equations on n = 2 joints"), e);
  e = config_error(make("x - 1.2;"));
  BOOST_TEST(contains(e, "empty expression at column 9"), e);
  e = config_error(make("pi - 3"));
  BOOST_TEST(contains(e, "does not depend on the joint angles"), e);

  const auto far = make_expression_constraint("x - 5", *arm());
  e = config_error([&far]() { trace_manifold(*far, {}); });
  BOOST_TEST(contains(e, "is never satisfied in the region"), e);
  BOOST_TEST(contains(e, "min |Psi| = 3"), e);

  BOOST_TEST(contains(config_error([]() { parse_region("q3=0:1", 2); }), "not one of q1..q2"));
  BOOST_TEST(contains(config_error([]() { parse_region("q1=1:0", 2); }), "must be below"));
  BOOST_TEST(contains(config_error([]() { parse_region("q1=0:7", 2); }), "wider than a full turn"));
  BOOST_TEST(contains(config_error([]() { parse_region("q1=0:z", 2); }), "unknown symbol 'z'"));
  BOOST_TEST(contains(config_error([]() { parse_region("q1", 2); }), "expected JOINT=LOWER:UPPER"));

  ConditionsOptions o = reference_options();
  o.kappa = -1.0;
  const auto wall = make_line_constraint(arm(), {1.2, 0.0}, {1.0, 0.0});
  BOOST_TEST(
      contains(config_error([&]() { o.validate(*arm(), *wall); }), "kappa must be positive"));
}

BOOST_AUTO_TEST_CASE(partitions_vertices_and_text) {
  BOOST_TEST(all_partitions(3, 1).size() == 3u);
  BOOST_TEST(all_partitions(4, 2).size() == 6u);
  Partition P;
  P.independent = {0};
  P.dependent = {1};
  BOOST_TEST(partition_text(P) == "theta1 = [q1], theta2 = [q2]");
  ParamVec lo(3), hi(3);
  lo << 1, 2, 3;
  hi << 2, 2, 4;
  const std::vector<BoxVertex> v = box_vertices(lo, hi);
  BOOST_TEST(v.size() == 4u);  // component 2 is fixed
  BOOST_TEST(vertex_text(v[3]) == "[hi, lo, hi]");
  BOOST_TEST(v[3].phi[0] == 2.0);
  BOOST_TEST(v[3].phi[2] == 4.0);
  BOOST_TEST(std::abs(parse_angle("-pi/2", "angle") + kPi / 2) < kRoundoff);
}

BOOST_AUTO_TEST_CASE(report_json_summary_and_figure_script) {
  const Scenario sc = load_scenario("planar2-wall");
  const ScenarioSetup setup = build_setup(sc);
  const ConditionsOptions o = reference_options();
  ConditionsReport r =
      check_conditions(*setup.robot, *setup.constraint, trace_manifold(*setup.constraint, {}), o);
  r.path = check_desired_path(*setup.robot, *setup.constraint, *setup.desired, sc.numerics.T, o);
  ConditionsProvenance from;
  from.scenario = sc.name;
  from.constraint = setup.constraint->describe();
  from.constraint_source = "scenario";
  const nlohmann::json j = nlohmann::json::parse(conditions_json(r, from));
  BOOST_TEST(j["condition1"]["holds"].get<bool>());
  BOOST_TEST(!j["condition2"]["holds"].get<bool>());
  BOOST_TEST(j["condition2"]["singular_points"].size() == 2u);
  BOOST_TEST(j["condition3"]["vertices"].size() == 32u);
  BOOST_TEST(j["manifold"]["components"][0]["points"].size() == r.trace.size());
  BOOST_TEST(j["desired_path"]["on_constraint"].get<bool>());
  const std::string summary = conditions_summary(r, from);
  BOOST_TEST(contains(summary, "condition 1  holds"), summary);
  BOOST_TEST(contains(summary, "2 singular point(s)"), summary);
  const std::string script = conditions_figure_script(r, from);
  BOOST_TEST(contains(script, "set xlabel 'q1 (rad)'"));
  BOOST_TEST(contains(script, "set ylabel 'q2 (rad)'"));
  BOOST_TEST(contains(script, "singular: det J_2 = 0"));
  BOOST_TEST(contains(script, "desired path"));
}
