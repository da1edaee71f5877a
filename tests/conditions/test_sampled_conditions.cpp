// Theorem 1's conditions on sampled manifolds of any (n, m) (sampled_conditions.h) and constraint
// expressions in the tool point of a serial chain, each against an independent value: the closed
// forms of the three-link planar arm (l = 1 m, tool at the end of link 3), the chain's own
// kinematics (chain_dynamics.h), finite differences, JL = 0 and the vertex enumeration.
#define BOOST_TEST_MODULE sampled_conditions
#include "conditions/conditions_tests.h"
#include "hinfcon/analysis/conditions/sampled_conditions.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/robot/builtin_robots.h"

namespace {

// Samples are solved by Newton to |Ψ| ≤ 1e-9 at worst (sampled_conditions.cpp, kPsiTol); in
// practice to round-off. The polish onto the singular set converges to |F| ≤ 1e-14.
constexpr double kOnManifold = 1e-9;
constexpr double kSingular = 1e-9;

// Closed forms of the planar three-link arm: tool point and the absolute link angles.
double px(const Vec& q) { return std::cos(q[0]) + std::cos(q[0] + q[1]) + std::cos(q[0] + q[1] + q[2]); }
double py(const Vec& q) { return std::sin(q[0]) + std::sin(q[0] + q[1]) + std::sin(q[0] + q[1] + q[2]); }

Partition partition(std::vector<int> independent, std::vector<int> dependent) {
  Partition P;
  P.independent = std::move(independent);
  P.dependent = std::move(dependent);
  return P;
}

ConditionsOptions options_of(const Scenario& sc, const ScenarioSetup& setup, const Partition& P) {
  ConditionsOptions o = conditions_options(sc, setup);
  o.partition = P;
  return o;
}

}  // namespace

BOOST_AUTO_TEST_CASE(tool_point_symbols_are_the_chains_kinematics) {
  // x, y, z of the expression against the chain's own forward kinematics (a second formulation:
  // the Newton–Euler code's poses), for the planar arm and the spatial PUMA 560.
  // The planar arm's z is constant (its p_z = 0), so there it enters with x.
  for (const std::string name : {"planar3", "puma560"}) {
    const auto robot = make_builtin_robot(name);
    const int n = robot->dof();
    const bool planar = robot->task_dim() == 2;
    const auto c = make_expression_constraint(
        planar ? "x - 0.1; y + 0.2" : "x - 0.1; y + 0.2; z - 0.3", *robot);
    const auto cz = make_expression_constraint("z + x", *robot);
    for (int trial = 0; trial < 10; ++trial) {
      Vec q(n), qd(n);
      for (int k = 0; k < n; ++k) {
        q[k] = uniform(-kPi, kPi);
        qd[k] = uniform(-2, 2);
      }
      TaskKinematics k;
      robot->kinematics(q, qd, k);
      ConstraintEval e;
      c->evaluate(q, qd, e);
      const int rows = planar ? 2 : 3;
      const Eigen::Vector3d expected(k.p[0] - 0.1, k.p[1] + 0.2, k.p[2] - 0.3);
      BOOST_TEST(matrices_near(e.psi, expected.head(rows), kRoundoff));
      // J = Jp and J̇ = J̇p row by row (Ψ is p minus constants); J̇ sums products of sines and
      // cosines over the chain: 10× round-off.
      BOOST_TEST(matrices_near(e.J, k.Jp.topRows(rows), kRoundoff));
      BOOST_TEST(matrices_near(e.J_dot, k.Jp_dot.topRows(rows), 10 * kRoundoff));
      cz->evaluate(q, qd, e);
      BOOST_TEST(std::abs(e.psi[0] - (k.p[2] + k.p[0])) < kRoundoff);
    }
  }
  // The planar arm in closed form.
  const auto c = make_expression_constraint("x - 1.5", *make_builtin_robot("planar3"));
  Vec q(3);
  q << 0.3, -0.7, 1.1;
  VecC psi;
  MatCN J;
  c->value_and_jacobian(q, psi, J);
  BOOST_TEST(std::abs(psi[0] - (px(q) - 1.5)) < kRoundoff);
  BOOST_TEST(c->describe().find("x, y, z of the tool point of planar3") != std::string::npos);
  BOOST_TEST(hinfcon::test::config_error([]() {
               make_expression_constraint("x - w", *make_builtin_robot("planar3"));
             }).find("known: q1, theta1, q2, theta2, q3, theta3, x, y, z, pi") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(two_equations_give_J_and_L_with_JL_zero) {
  // m = 2 on the planar arm: the tool held at (1.5, 0.3). J against central differences (step
  // and tolerance of test_utils.h), J̇ likewise along θ̇, and L (15) against JL = 0 (16).
  const auto robot = make_builtin_robot("planar3");
  const auto c = make_expression_constraint("x - 1.5; y - 0.3", *robot);
  BOOST_TEST(c->num_constraints() == 2);
  const Partition P = partition({0}, {1, 2});
  for (int trial = 0; trial < 20; ++trial) {
    Vec q(3), qd(3);
    q << uniform(-kPi, kPi), uniform(-kPi, kPi), uniform(0.3, 2.8);
    qd << uniform(-2, 2), uniform(-2, 2), uniform(-2, 2);
    ConstraintEval e, ep, em;
    c->evaluate(q, qd, e);
    BOOST_TEST(std::abs(e.psi[0] - (px(q) - 1.5)) < kRoundoff);
    BOOST_TEST(std::abs(e.psi[1] - (py(q) - 0.3)) < kRoundoff);
    BOOST_TEST(matrices_near(e.J, central_jacobian(*c, q), kCentralTol));
    c->evaluate(q + kCentralStep * qd, qd, ep);
    c->evaluate(q - kCentralStep * qd, qd, em);
    BOOST_TEST(matrices_near(e.J_dot, (ep.J - em.J) / (2 * kCentralStep), kCentralTol * qd.norm()));
    Mat L, L_dot;
    lagrangian_basis(P, e, L, L_dot);
    BOOST_TEST(L.rows() == 3);
    BOOST_TEST(L.cols() == 1);
    BOOST_TEST(L(0, 0) == 1.0);
    BOOST_TEST((e.J * L).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + L.norm()));  // (16)
    // det J2 = det ∂(x, y)/∂(q2, q3) = sin q3 (l2 = l3 = 1).
    const Condition2Point c2 = condition2_at(e.J, P, 1e-9);
    BOOST_TEST(std::abs(std::abs(c2.det_J2) - std::abs(std::sin(q[2]))) < kRoundoff);
  }
}

BOOST_AUTO_TEST_CASE(sphere_on_the_spatial_arm_gives_J_and_L_with_JL_zero) {
  // The PUMA 560's tool point on a sphere of radius 0.6 m about the base origin (n = 6, m = 1),
  // θ² = q2 (the shoulder; q6 turns the tool point about itself, J2 = 0 there): J against
  // central differences and L (15) against JL = 0 (16).
  const auto robot = make_builtin_robot("puma560");
  const auto c = make_expression_constraint("x^2 + y^2 + z^2 - 0.36", *robot);
  const Partition P = partition({0, 2, 3, 4, 5}, {1});
  for (int trial = 0; trial < 10; ++trial) {
    Vec q(6), qd(6);
    for (int k = 0; k < 6; ++k) {
      q[k] = uniform(-kPi, kPi);
      qd[k] = uniform(-2, 2);
    }
    TaskKinematics k;
    robot->kinematics(q, qd, k);
    ConstraintEval e, ep, em;
    c->evaluate(q, qd, e);
    BOOST_TEST(std::abs(e.psi[0] - (k.p.squaredNorm() - 0.36)) < kRoundoff);
    BOOST_TEST(matrices_near(e.J, central_jacobian(*c, q), kCentralTol));
    BOOST_TEST(std::abs(e.J(0, 5)) < kRoundoff);  // the tool point lies on joint 6's axis
    if (std::abs(e.J(0, 1)) < 1e-3) continue;     // J2 near singular: L is ill-conditioned
    Mat L, L_dot;
    lagrangian_basis(P, e, L, L_dot);
    BOOST_TEST(L.cols() == 5);
    BOOST_TEST((e.J * L).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + L.norm()));  // (16)
  }
}

BOOST_AUTO_TEST_CASE(three_link_wall_singular_set_is_the_closed_form) {
  // Ψ = x − 1.5 on the planar arm, θ¹ = (q1, q2), θ² = q3: J2 = ∂x/∂q3 = −sin φ, φ = q1 + q2 + q3,
  // so σ_min(J2) = |sin φ| and J2 is singular where link 3 is horizontal.
  const Scenario sc = load_scenario("planar3-wall");
  const ScenarioSetup setup = build_setup(sc);
  const Partition P = partition({0, 1}, {2});
  SampleOptions so;
  so.partition = P;
  so.samples = 400;
  const SampledManifold man = sample_manifold(*setup.constraint, setup.q0, so);
  // The branch reaches about half of the θ¹ box.
  BOOST_TEST(man.samples.size() > 100u);
  BOOST_TEST(man.samples.size() + man.unreached.size() == 401u);
  const double branch = std::sin(setup.q0.sum());
  for (const ManifoldSample& s : man.samples) {
    BOOST_TEST(std::abs(px(s.q) - 1.5) < kOnManifold);
    BOOST_TEST(std::sin(s.q.sum()) * branch > 0.0);  // one branch: link 3's side of the wall
  }
  // θ¹ without any solution, |1.5 − x2(θ¹)| > 1 (x2: the tip of link 2), is never reached.
  int solvable = 0;
  for (const Vec& t : man.unreached)
    solvable += std::abs(1.5 - std::cos(t[0]) - std::cos(t[0] + t[1])) <= 1.0;
  BOOST_TEST(solvable == 0);  // and every solvable θ¹ of the box is reached (the branch's set)
  const SampledConditionsReport r = check_sampled_conditions(
      *setup.robot, *setup.constraint, man, options_of(sc, setup, P));
  for (std::size_t i = 0; i < man.samples.size(); ++i)
    BOOST_TEST(std::abs(r.points[i].c2.margin - std::abs(std::sin(man.samples[i].q.sum()))) <
               kRoundoff);
  BOOST_TEST(!r.c2_holds);
  BOOST_TEST_REQUIRE(!r.singular.empty());
  for (const SingularPoint& p : r.singular) {
    BOOST_TEST(p.polished);
    BOOST_TEST(std::abs(px(p.q) - 1.5) < kOnManifold);
    BOOST_TEST(std::abs(std::sin(p.q.sum())) < kSingular);
    // Link 3 horizontal: the tip of link 2 at x = 1.5 ± 1.
    BOOST_TEST(std::abs(std::abs(1.5 - std::cos(p.q[0]) - std::cos(p.q[0] + p.q[1])) - 1.0) <
               kSingular);
  }
  BOOST_TEST(r.min_margin <= kSingular);
  BOOST_TEST(r.c1_holds);
  BOOST_TEST(r.c1_max <= 1.0 + 1e-12);  // ‖(LᵀL)⁻¹Lᵀ‖ = 1/σ_min(L) ≤ 1, to rounding
}

BOOST_AUTO_TEST_CASE(tool_on_a_point_singular_where_links_2_and_3_align) {
  // m = 2: the tool held at (1.5, 0.3), θ¹ = q1, a closed curve of self-motion. det J2 = sin q3:
  // singular where links 2 and 3 align (q3 = 0; q3 = π would put the elbow on the tool, which
  // is 1.53 m from the base, not 1 m).
  const Scenario sc = load_scenario("planar3-wall");
  const ScenarioSetup setup = build_setup(sc);
  const auto c = make_expression_constraint("x - 1.5; y - 0.3", *setup.robot);
  const Partition P = partition({0}, {1, 2});
  Vec start(3);
  start << 0.0, 0.9, 0.8;
  const Vec seed = project_onto(*c, start);
  BOOST_TEST(std::abs(px(seed) - 1.5) < kOnManifold);
  BOOST_TEST(std::abs(py(seed) - 0.3) < kOnManifold);
  SampleOptions so;
  so.partition = P;
  so.samples = 300;
  const SampledManifold man = sample_manifold(*c, seed, so);
  const SampledConditionsReport r =
      check_sampled_conditions(*setup.robot, *c, man, options_of(sc, setup, P));
  BOOST_TEST(man.samples.size() > 20u);
  for (std::size_t i = 0; i < man.samples.size(); ++i) {
    const Vec& q = man.samples[i].q;
    BOOST_TEST(std::abs(px(q) - 1.5) < kOnManifold);
    BOOST_TEST(std::abs(py(q) - 0.3) < kOnManifold);
    BOOST_TEST(std::abs(std::abs(r.points[i].c2.det_J2) - std::abs(std::sin(q[2]))) < kRoundoff);
  }
  BOOST_TEST_REQUIRE(!r.singular.empty());
  for (const SingularPoint& p : r.singular) {
    BOOST_TEST(std::abs(std::sin(p.q[2])) < kSingular);
    BOOST_TEST(std::cos(p.q[2]) > 0.0);  // q3 = 0, not π
    BOOST_TEST(std::abs(px(p.q) - 1.5) < kOnManifold);
    BOOST_TEST(std::abs(py(p.q) - 0.3) < kOnManifold);
  }
  BOOST_TEST(!r.c2_holds);
  // The report is valid JSON with every sample and the singular points.
  const nlohmann::json j = nlohmann::json::parse(sampled_conditions_json(r, std::nullopt, {}));
  BOOST_TEST(j["manifold"]["samples"].size() == man.samples.size());
  BOOST_TEST(j["condition2"]["singular_points"].size() == r.singular.size());
}

BOOST_AUTO_TEST_CASE(box_search_equals_vertex_enumeration) {
  // The alternation of condition3_over_box against the enumeration of the 32 vertices of the
  // planar2-wall box (theorem_conditions.h's box_vertices and condition3_at: a second code path).
  const Scenario sc = load_scenario("planar2-wall");
  const ScenarioSetup setup = build_setup(sc);
  const ConditionsOptions o = conditions_options(sc, setup);
  const std::vector<BoxVertex> vertices = box_vertices(o.box_lower, o.box_upper);
  for (int trial = 0; trial < 30; ++trial) {
    Vec q(2);
    q << uniform(-kPi, kPi), uniform(-kPi, kPi);
    double exact = INFINITY;
    for (const BoxVertex& v : vertices)
      exact = std::min(exact, condition3_at(*setup.robot, q, v.phi, o.alpha, o.kappa));
    const BoxMinimum searched =
        condition3_over_box(*setup.robot, q, o.box_lower, o.box_upper, o.alpha, o.kappa, 0);
    const BoxMinimum enumerated =
        condition3_over_box(*setup.robot, q, o.box_lower, o.box_upper, o.alpha, o.kappa, 16);
    BOOST_TEST(!searched.enumerated);
    BOOST_TEST(enumerated.enumerated);
    BOOST_TEST(std::abs(enumerated.value - exact) < 1e-9 * (1.0 + std::abs(exact)));
    BOOST_TEST(std::abs(searched.value - exact) < 1e-9 * (1.0 + std::abs(exact)));
    BOOST_TEST(searched.lower_bound <= exact + 1e-9);
    // The value is attained at the vertex reported.
    BOOST_TEST(std::abs(searched.value - condition3_at(*setup.robot, q, searched.vertex.phi,
                                                       o.alpha, o.kappa)) < 1e-9);
  }
}

BOOST_AUTO_TEST_CASE(planar3_wall_end_to_end) {
  // The whole check on planar3-wall as shipped (the command's path): its partition, its 30-
  // parameter box (2^30 vertices: searched) and its desired path, which the scenario file says
  // keeps |∂Ψ/∂θ3| = |sin φ| ≥ 0.93. Its laws keep Φ̂1 in the consistent set, over which the
  // command checks condition 3 (test_consistent_condition3.cpp); the box kept in the file is
  // checked here, as the box set of a scenario with phi1_projection = "box" would be.
  const Scenario sc = load_scenario("planar3-wall");
  const ScenarioSetup setup = build_setup(sc);
  ConditionsOptions o = conditions_options(sc, setup);
  o.set = Condition3Set::kBox;
  SampleOptions so;
  so.partition = o.partition;
  so.samples = 200;
  const SampledConditionsReport r = check_sampled_conditions(
      *setup.robot, *setup.constraint, sample_manifold(*setup.constraint, setup.q0, so), o);
  const SampledPath p =
      check_sampled_path(*setup.robot, *setup.constraint, *setup.desired, sc.numerics.T, o);
  BOOST_TEST(p.on_constraint);
  double sampled = 1.0;
  for (const Vec& q : p.theta) sampled = std::min(sampled, std::abs(std::sin(q.sum())));
  BOOST_TEST(p.min_margin <= sampled);
  BOOST_TEST(p.min_margin > sampled - 1e-6);
  BOOST_TEST(p.min_margin >= 0.93);
  // Condition 3 on the path: the value found is attained at its vertex, and the true Φ1 (inside
  // the box) gives a larger λ_min ((1+α)I + κM ≻ 0).
  BOOST_TEST(p.min_lower_bound <= p.min_lambda);
  BOOST_TEST(r.min_lower_bound <= r.min_lambda);
  BOOST_TEST(r.at_true.value() > 0.0);
  BOOST_TEST(r.box_holds_true.value());
  BOOST_TEST(std::abs(r.min_lambda - condition3_at(*setup.robot, r.at_min_lambda,
                                                   r.worst_vertex.phi, o.alpha, o.kappa)) < 1e-9);
  const std::string summary = sampled_conditions_summary(r, p, {});
  BOOST_TEST(summary.find("dimension r = 2 (n = 3, m = 1)") != std::string::npos, summary);
  BOOST_TEST_MESSAGE(summary);
}
