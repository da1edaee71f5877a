// The HJI check on any serial chain and constraint (issue 20, item 4): the planar arm written as a
// chain against its closed forms, interval enclosures against point values, the Dual gradient of
// the mean-value form against central differences, and the check on the three-link arm, the
// PUMA 560 on a plane and m = 2 constraints against the identities of NOTES and a second
// formulation of the same constraint.
// HjiTerms<DualDW> holds a 70×7 Eigen matrix of 40-component duals (157 kB): above Eigen's
// default stack limit, as in the HJI sources (analysis/CMakeLists.txt).
#ifndef EIGEN_STACK_ALLOCATION_LIMIT
#define EIGEN_STACK_ALLOCATION_LIMIT 524288
#endif
#define BOOST_TEST_MODULE hji_chain
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <memory>
#include <string>

#include "common/scenarios.h"
#include "common/test_utils.h"
#include "hinfcon/analysis/conditions/expression_constraint.h"
#include "hinfcon/analysis/hji/hji_check.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/robot/serial_chain.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

using namespace hinfcon;
using namespace hinfcon::hji;
using hinfcon::test::kCentralStep;
using hinfcon::test::kCentralTol;
using hinfcon::test::uniform;

namespace {

// Two formulations of the same O(10) quantities in double, summed in different orders.
constexpr double kFormulationTol = 1e-10;
// (85)/(100) from its parts against the closed forms of NOTES: sums of O(10) terms in double.
constexpr double kIdentityTol = 1e-10;

constexpr ControllerKind kHinfKinds[] = {ControllerKind::kHinf1, ControllerKind::kHinf2};

const Scenario& wall() {
  static const Scenario s = load_scenario("planar2-wall");
  return s;
}
const Scenario& planar3() {
  static const Scenario s = load_scenario("planar3-wall");
  return s;
}
const ScenarioSetup& planar3_setup() {
  static const ScenarioSetup s = build_setup(planar3());
  return s;
}

// The PUMA 560 with its wrist centre on a plane (tests/common/scenarios.h).
const std::string& kPuma = hinfcon::test::kPumaWristOnPlane;

const Scenario& puma() {
  static const Scenario s = parse_scenario(kPuma, "puma-plane.toml", "puma-plane");
  return s;
}
const ScenarioSetup& puma_setup() {
  static const ScenarioSetup s = build_setup(puma());
  return s;
}

// planar3 with its tool held at the point (1.5, 0.3) by two lines, m = 2: r = 1.
std::vector<Surface> two_lines() { return {LineSurface{1.5, 0.0, 1.0, 0.0}, LineSurface{0.0, 0.3, 0.0, 1.0}}; }

HjiProblem two_line_problem(ControllerKind kind) {
  auto c = std::make_shared<SurfaceSetConstraint>(planar3_setup().robot, two_lines(),
                                                  "x = 1.5, y = 0.3");
  return make_problem(planar3(), planar3_setup(), kind, c);
}

Eigen::VectorXd random_state(const hji::Box& b) {
  Eigen::VectorXd s(b.lower.size());
  for (Eigen::Index i = 0; i < s.size(); ++i) s[i] = uniform(b.lower[i], b.upper[i]);
  return s;
}

// A box of relative half-width `w` around a random state of the default box, away from x = 0,
// with λ̃ free in ±w·10 N and Φ̂1 at the default box's centre.
hji::Box small_box_near(const HjiProblem& pr, double w) {
  const hji::Box d = default_box(planar3(), pr);  // t ∈ [0, 20] s; every desired motion runs on it
  hji::Box b = d;
  const Eigen::VectorXd c = random_state(d);
  const Layout& L = pr.layout;
  for (int i = 0; i < L.phi1_hat(0); ++i) {
    const double half = w * (1.0 + std::fabs(c[i]));
    b.lower[i] = c[i] - half;
    b.upper[i] = c[i] + half;
  }
  b.lower[0] = std::max(0.0, b.lower[0]);
  for (int j = 0; j < L.m; ++j) {
    b.lower[L.lambda_err(j)] = -10.0 * w;
    b.upper[L.lambda_err(j)] = 10.0 * w;
  }
  for (int k = 0; k < L.p; ++k) b.lower[L.phi1_hat(k)] = b.upper[L.phi1_hat(k)] = d.centre()[L.phi1_hat(k)];
  return b;
}

// NOTES: (85) with (88), (89) is −(1+α)²/(4γ1²)‖σ + μ‖²; (100) with (102), (103) is 0.
double hji_closed_form(const HjiProblem& pr, const Eigen::VectorXd& s) {
  const auto* h1 = std::get_if<Hinf1Section>(&pr.model.section);
  if (!h1) return 0.0;
  const Layout& L = pr.layout;
  double n2 = 0.0;
  for (int i = 0; i < L.n; ++i) {
    const double x = s[L.sigma(i)] + s[L.mu(i)];
    n2 += x * x;
  }
  const double a1 = 1.0 + h1->alpha, g1 = h1->gamma[0];
  return -a1 * a1 / (4.0 * g1 * g1) * n2;
}

bool encloses(const Interval& e, double x) { return e.lower() <= x && x <= e.upper(); }

}  // namespace

// (a) The planar2 reference arm as a standard DH chain (frame i at the far end of link i: the
// centre of mass at lc − l = −0.5 m on x_i; out-of-plane moments that do not enter the planar
// dynamics) gives the HJI parts of the closed-form path at the same states: ∂V/∂t, L_fV, L_{g2}V,
// q, (85)/(100) and (93), and Ω1ᵀΦ1 = M ν̇ + C ν + G though the regressors differ (20 chain
// parameters against 5).
BOOST_AUTO_TEST_CASE(planar2_as_a_chain_reproduces_the_closed_form_path) {
  DhTable t;
  t.name = "planar2-dh";
  t.gravity = Vec3::Zero();
  for (int i = 0; i < 2; ++i) {
    DhRow r;
    r.a = 1.0;
    r.link.mass = 1.0;
    r.link.com = Vec3(-0.5, 0.0, 0.0);
    r.link.inertia = Eigen::Vector3d(1e-4, 1.0 / 12, 1.0 / 12).asDiagonal();
    t.rows.push_back(r);
  }
  const auto chain = make_serial_chain(t);
  ScenarioSetup setup = build_setup(wall());
  const ScenarioSetup planar_setup = setup;
  setup.robot = chain;
  setup.constraint = make_line_constraint(chain, {1.2, 0.0}, {1.0, 0.0});
  Scenario sc = wall();
  sc.controller.parameters = Phi1Coordinates::kFull;
  const ParamVec phi = chain->parameters();
  sc.controller.phi1_box.lower = 0.5 * phi;
  sc.controller.phi1_box.upper = 2.0 * phi;
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem pa = make_problem(wall(), planar_setup, kind);
    const HjiProblem pc = make_problem(sc, setup, kind);
    BOOST_TEST(std::holds_alternative<ChainModel<double>>(pc.model.robot));
    BOOST_TEST(pc.layout.p == 20);
    const hji::Box box = default_box(wall(), pa);
    for (int trial = 0; trial < 30; ++trial) {
      Eigen::VectorXd sa = random_state(box);
      sa[kLambdaErr] = uniform(-3.0, 3.0);
      Eigen::VectorXd sc_state = Eigen::VectorXd::Zero(pc.layout.size());
      sc_state.head(kPhi1Hat) = sa.head(kPhi1Hat);
      const HjiTerms<double> a = evaluate(pa, sa), c = evaluate(pc, sc_state);
      const double tol = kFormulationTol * (1.0 + point_scale(a));
      BOOST_TEST_CONTEXT(name_of(kind) << " trial " << trial) {
        BOOST_TEST(test::matrices_near(c.q_full, a.q_full, kFormulationTol));
        BOOST_TEST(test::matrices_near(c.qd_full, a.qd_full, kFormulationTol));
        BOOST_TEST(std::fabs(c.dVdt - a.dVdt) <= tol);
        BOOST_TEST(std::fabs(c.LfV - a.LfV) <= tol);
        BOOST_TEST(test::matrices_near(c.Lg2V, a.Lg2V, tol));
        BOOST_TEST(std::fabs(c.q - a.q) <= tol);
        BOOST_TEST(std::fabs(c.hji - a.hji) <= tol, c.hji << " vs " << a.hji);
        BOOST_TEST(std::fabs(c.closed - a.closed) <= tol);
        const Vec ta = a.Omega1.transpose() * pa.model.phi, tc = c.Omega1.transpose() * phi;
        BOOST_TEST(test::matrices_near(tc, ta, kFormulationTol * (1.0 + ta.norm())));
        BOOST_TEST(std::fabs(a.dVdt) > 1e-6);  // the parts do not vanish
      }
    }
  }
}

// (b) The enclosure over a small box contains the point values at random points of it, on the
// three-link arm (m = 1), on two lines (m = 2) and on the PUMA 560 with a plane (n = 6).
BOOST_AUTO_TEST_CASE(enclosures_contain_the_point_values) {
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem problems[] = {make_problem(planar3(), planar3_setup(), kind),
                                   two_line_problem(kind),
                                   make_problem(puma(), puma_setup(), kind)};
    for (const HjiProblem& pr : problems) {
      BOOST_TEST_CONTEXT(name_of(kind) << " n = " << pr.layout.n << ", m = " << pr.layout.m) {
        // Relative half-width 1e-4: the chain's recursions on intervals overestimate by a factor
        // of 50–100 (the natural extension of (100), 0 identically, is ±0.08 W at 1e-4 in θ̇¹
        // on planar3); the enclosure stays finite and is what is tested here.
        const hji::Box b = small_box_near(pr, 1e-4);
        bool ok = false;
        const HjiTerms<Interval> e = enclose(pr, b, ok);
        BOOST_REQUIRE(ok);
        BOOST_TEST(e.hji.lower() <= e.hji.upper());
        for (int trial = 0; trial < 40; ++trial) {
          const HjiTerms<double> h = evaluate(pr, random_state(b));
          BOOST_TEST(encloses(e.hji, h.hji), e.hji.lower() << " " << h.hji << " " << e.hji.upper());
          BOOST_TEST(encloses(e.closed, h.closed));
          for (int i = 0; i < pr.layout.n; ++i)
            for (int j = 0; j < pr.layout.n; ++j) BOOST_TEST(encloses(e.Rinv(i, j), h.Rinv(i, j)));
        }
      }
    }
  }
}

namespace {

// The state as a Dual over its coordinates θ¹, θ̇¹, σ, μ, λ̃ (directions 0 … 2r+2n+m−1), with
// θ² = θ²(θ¹) (dθ²/dθ¹ = −J2⁻¹J1) and θ̇_r¹, θ̈_r¹ through (25) and NOTES (33): the total
// derivative along each coordinate, as central differences of evaluate() see it.
HjiPoint<DualDW> dual_point(const HjiProblem& pr, const Eigen::VectorXd& s) {
  const Layout& L = pr.layout;
  const HjiModel& md = pr.model;
  Vec q, qd;
  state_on_manifold(pr, s, q, qd);
  VecC psi;
  MatCN J;
  pr.setup.constraint->value_and_jacobian(q, psi, J);
  MatCN J1;
  MatC J2;
  split_jacobian(pr.setup.partition, J, J1, J2);
  const MatCN X = -SmallSolver(J2).solve(J1);
  DesiredState d;
  pr.setup.desired->evaluate(s[0], d);
  HjiPoint<DualDW> x;
  const int r = L.r();
  x.theta1.resize(r);
  x.theta_dot1.resize(r);
  x.qr1.resize(r);
  x.ar1.resize(r);
  x.theta2.resize(L.m);
  x.lambda_err.resize(L.m);
  x.sigma.resize(L.n);
  x.mu.resize(L.n);
  for (int k = 0; k < r; ++k) {
    const int j = md.independent[k];
    x.theta1[k] = DualDW(q[j], L.theta1(k) - 1);
    x.theta_dot1[k] = DualDW(s[L.theta_dot1(k)], L.theta_dot1(k) - 1);
    x.qr1[k] = DualDW(d.theta_dot[j] - md.Lambda * (q[j] - d.theta[j]));     // (25)
    x.qr1[k].v[L.theta1(k) - 1] = -md.Lambda;
    x.ar1[k] = DualDW(d.theta_ddot[j] - md.Lambda * (s[L.theta_dot1(k)] - d.theta_dot[j]));
    x.ar1[k].v[L.theta_dot1(k) - 1] = -md.Lambda;
  }
  for (int j = 0; j < L.m; ++j) {
    x.theta2[j] = DualDW(q[md.dependent[j]]);
    for (int k = 0; k < r; ++k) x.theta2[j].v[L.theta1(k) - 1] = X(j, k);
    x.lambda_err[j] = DualDW(s[L.lambda_err(j)], L.lambda_err(j) - 1);
  }
  for (int i = 0; i < L.n; ++i) {
    x.sigma[i] = DualDW(s[L.sigma(i)], L.sigma(i) - 1);
    x.mu[i] = DualDW(s[L.mu(i)], L.mu(i) - 1);
  }
  return x;
}

}  // namespace

// (c) The Dual gradient of (85)/(100) and (93) that the mean-value form uses, through the chain's
// dynamics, against central differences of the point evaluation (θ² re-solved at every step), on
// the three-link arm, on two lines and on the PUMA 560.
BOOST_AUTO_TEST_CASE(dual_gradient_matches_central_differences) {
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem problems[] = {make_problem(planar3(), planar3_setup(), kind),
                                   two_line_problem(kind),
                                   make_problem(puma(), puma_setup(), kind)};
    for (const HjiProblem& pr : problems) {
      const Layout& L = pr.layout;
      const hji::Box box = default_box(planar3(), pr);
      for (int trial = 0; trial < 3; ++trial) {
        Eigen::VectorXd s = random_state(box);
        for (int j = 0; j < L.m; ++j) s[L.lambda_err(j)] = uniform(-3.0, 3.0);
        HjiTerms<DualDW> hd;
        hji_terms(pr.model, *pr.law, dual_point(pr, s), hd);
        const double scale = point_scale(evaluate(pr, s));
        BOOST_TEST(std::fabs(hd.hji.a - evaluate(pr, s).hji) <= kIdentityTol * (1.0 + scale));
        for (int k = 0; k < L.phi1_hat(0) - 1; ++k) {
          Eigen::VectorXd sp = s, sm = s;
          sp[k + 1] += kCentralStep;
          sm[k + 1] -= kCentralStep;
          const HjiTerms<double> p = evaluate(pr, sp), m = evaluate(pr, sm);
          const double fd_closed = (p.closed - m.closed) / (2.0 * kCentralStep);
          const double fd_dVdt = (p.dVdt - m.dVdt) / (2.0 * kCentralStep);
          const double fd_dist = (p.dist - m.dist) / (2.0 * kCentralStep);
          BOOST_TEST_CONTEXT(name_of(kind) << " n = " << L.n << ", m = " << L.m << ", d/d "
                                           << L.names()[k + 1]) {
            // Central differences: truncation ~h² and rounding ~eps·scale/h (kCentralTol).
            const double tol = kCentralTol * (1.0 + scale);
            BOOST_TEST(std::fabs(hd.closed.v[k] - fd_closed) <= tol, hd.closed.v[k] << " vs " << fd_closed);
            BOOST_TEST(std::fabs(hd.dVdt.v[k] - fd_dVdt) <= tol, hd.dVdt.v[k] << " vs " << fd_dVdt);
            BOOST_TEST(std::fabs(hd.dist.v[k] - fd_dist) <= tol);
          }
        }
      }
    }
  }
}

// (d) The check as `check hji` runs it on the three-link arm, on the PUMA 560 with a plane and on
// m = 2 (two lines, and the same as the expressions 'x - 1.5; y - 0.3' of --constraint): at every
// sample (85)/(100) equals its closed form of NOTES, the implemented v is the minimiser, so (93)
// equals (85)/(100) (closed ≥ hji with equality at v = −½R⁻¹(L_{g2}V)ᵀ), and q, R ≻ 0.
BOOST_AUTO_TEST_CASE(check_runs_on_general_arms_with_the_identities) {
  for (const ControllerKind kind : kHinfKinds) {
    auto expr = conditions::make_expression_constraint("x - 1.5; y - 0.3", *planar3_setup().robot);
    const HjiProblem problems[] = {make_problem(planar3(), planar3_setup(), kind),
                                   make_problem(puma(), puma_setup(), kind),
                                   two_line_problem(kind),
                                   make_problem(planar3(), planar3_setup(), kind, expr)};
    for (const HjiProblem& pr : problems) {
      BOOST_TEST_CONTEXT(name_of(kind) << " n = " << pr.layout.n << ", m = " << pr.layout.m) {
        const hji::Box box = default_box(planar3(), pr);
        const SampleSummary s = check_samples(pr, box, 100);
        BOOST_TEST(s.count == 100);
        BOOST_TEST(s.non_finite == 0);
        BOOST_TEST(s.optimality.value <= kIdentityTol);
        BOOST_TEST(s.q_neg.value < 0.0);
        BOOST_TEST(s.R_neg.value < 0.0);
        for (int trial = 0; trial < 20; ++trial) {
          Eigen::VectorXd st = random_state(box);
          for (int j = 0; j < pr.layout.m; ++j) st[pr.layout.lambda_err(j)] = uniform(-3.0, 3.0);
          const HjiTerms<double> h = evaluate(pr, st);
          const double tol = kIdentityTol * (1.0 + point_scale(h));
          BOOST_TEST(std::fabs(h.hji - hji_closed_form(pr, st)) <= tol, h.hji);
          BOOST_TEST(std::fabs(h.closed - h.hji) <= tol);
          BOOST_TEST(std::fabs(h.dVdt) > 1e-6);  // the parts do not vanish separately
        }
      }
    }
    // A flipped v: (93) exceeds (85)/(100) by σᵀR⁻¹σ (from −¼ to +¾ σᵀR⁻¹σ), on the chain.
    HjiProblem pr = make_problem(planar3(), planar3_setup(), kind);
    pr.law = make_mutated_law(pr.model.section, LawMutation::kFlippedSign);
    const Eigen::VectorXd st = random_state(default_box(planar3(), pr));
    const HjiTerms<double> h = evaluate(pr, st);
    Vec sigma(3);
    for (int i = 0; i < 3; ++i) sigma[i] = st[pr.layout.sigma(i)];
    const double sRs = sigma.dot(h.Rinv * sigma);
    BOOST_TEST(std::fabs(h.closed - h.hji - sRs) <= kIdentityTol * (1.0 + sRs));
  }
}

// The same m = 2 constraint in two formulations (the templated lines with the closed-form J̇p of
// the HJI terms, and GiNaC's symbolic expressions on doubles), and with its two equations
// relabelled, gives the same HJI parts at the same states: the HJI does not depend on how Ψ is
// written, only on the manifold.
BOOST_AUTO_TEST_CASE(shipped_spatial_scenario_with_the_identities) {
  // lib/scenarios/puma560-plane.toml as `check hji --scenario puma560-plane` reads it: its box has
  // more coordinates than the Halton primes (hji_check.h), the rest hashed. The identities as
  // above: hji against its closed form ((85): −(1+α)²/(4γ1²)‖σ+μ‖²; (100): 0) and closed = hji.
  const Scenario sc = load_scenario("puma560-plane");
  const ScenarioSetup setup = build_setup(sc);
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem pr = make_problem(sc, setup, kind);
    BOOST_TEST_CONTEXT(name_of(kind)) {
      const hji::Box box = default_box(sc, pr);
      BOOST_TEST(box.lower.size() > kHaltonCoordinates);
      const SampleSummary s = check_samples(pr, box, 100);
      BOOST_TEST(s.count == 100);
      BOOST_TEST(s.non_finite == 0);
      BOOST_TEST(s.optimality.value <= kIdentityTol);
      for (int trial = 0; trial < 10; ++trial) {
        const Eigen::VectorXd st = random_state(box);
        const HjiTerms<double> h = evaluate(pr, st);
        const double tol = kIdentityTol * (1.0 + point_scale(h));
        BOOST_TEST(std::fabs(h.hji - hji_closed_form(pr, st)) <= tol, h.hji);
        BOOST_TEST(std::fabs(h.closed - h.hji) <= tol);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(m2_formulations_and_relabelling_agree) {
  const auto& robot = *planar3_setup().robot;
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem lines = two_line_problem(kind);
    const HjiProblem expr = make_problem(
        planar3(), planar3_setup(), kind,
        conditions::make_expression_constraint("x - 1.5; y - 0.3", robot));
    const HjiProblem swapped = make_problem(
        planar3(), planar3_setup(), kind,
        conditions::make_expression_constraint("y - 0.3; x - 1.5", robot));
    BOOST_TEST(lines.model.templated());
    BOOST_TEST(!expr.model.templated());
    BOOST_TEST(lines.model.independent == expr.model.independent);
    BOOST_TEST(lines.model.independent == swapped.model.independent);
    const hji::Box box = default_box(planar3(), lines);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd st = random_state(box);  // λ̃ = 0: the labels of λ do not matter
      const HjiTerms<double> a = evaluate(lines, st), b = evaluate(expr, st),
                             c = evaluate(swapped, st);
      const double tol = kFormulationTol * (1.0 + point_scale(a));
      BOOST_TEST_CONTEXT(name_of(kind) << " trial " << trial) {
        BOOST_TEST(test::matrices_near(a.q_full, b.q_full, kFormulationTol));
        BOOST_TEST(test::matrices_near(a.qd_full, b.qd_full, kFormulationTol));
        for (const HjiTerms<double>* o : {&b, &c}) {
          BOOST_TEST(std::fabs(o->dVdt - a.dVdt) <= tol);
          BOOST_TEST(std::fabs(o->LfV - a.LfV) <= tol);
          BOOST_TEST(std::fabs(o->dist - a.dist) <= tol);
          BOOST_TEST(std::fabs(o->hji - a.hji) <= tol);
          BOOST_TEST(std::fabs(o->closed - a.closed) <= tol);
          BOOST_TEST(test::matrices_near(o->Omega1, a.Omega1, tol));
        }
      }
    }
  }
}

// The manifold motion of a chain: J and J̇ of the templated surfaces (J̇p in closed form) against
// the library's constraint (J̇p by a Jet seeded with θ̇, serial_chain.h), on the PUMA 560.
BOOST_AUTO_TEST_CASE(chain_constraint_kinematics_against_the_library) {
  const HjiProblem pr = make_problem(puma(), puma_setup(), ControllerKind::kHinf2);
  const hji::Box box = default_box(puma(), pr);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd st = random_state(box);
    const HjiTerms<double> h = evaluate(pr, st);
    ConstraintEval c;
    pr.setup.constraint->evaluate(h.q_full, h.qd_full, c);
    HjiPoint<double> x;
    const Layout& L = pr.layout;
    x.theta1.resize(L.r());
    x.theta_dot1.resize(L.r());
    for (int k = 0; k < L.r(); ++k) {
      x.theta1[k] = h.q_full[pr.model.independent[k]];
      x.theta_dot1[k] = h.qd_full[pr.model.independent[k]];
    }
    x.theta2.resize(1);
    x.theta2[0] = h.q_full[pr.model.dependent[0]];
    Motion<double> mo;
    manifold_motion(pr.model, x, mo);
    Mat L_lib, Ld_lib;
    lagrangian_basis(pr.setup.partition, c, L_lib, Ld_lib);
    BOOST_TEST(test::matrices_near(mo.J, c.J, kFormulationTol));
    BOOST_TEST(test::matrices_near(mo.L, L_lib, kFormulationTol));
    BOOST_TEST(test::matrices_near(mo.Ld, Ld_lib, kFormulationTol));
    BOOST_TEST(std::fabs(c.psi[0]) <= 1e-12);
  }
}


// The certificate on a chain: a box of relative half-width 1e-5 around a random state (away from
// x = 0) is proved on the three-link arm, on two lines and on the PUMA 560, for (85) strictly
// below 0 (it is −(1+α)²/(4γ1²)‖σ + μ‖² < 0 there) and for (100) within the margin (0
// identically, so only the margin proves it). Boxes of 1e-3 that the planar arm proves are not
// proved on planar3 within 400 boxes: the chain's interval recursions are loose (README).
BOOST_AUTO_TEST_CASE(certificate_on_small_boxes_of_chains) {
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem problems[] = {make_problem(planar3(), planar3_setup(), kind),
                                   two_line_problem(kind),
                                   make_problem(puma(), puma_setup(), kind)};
    for (const HjiProblem& pr : problems) {
      BOOST_TEST_CONTEXT(name_of(kind) << " n = " << pr.layout.n << ", m = " << pr.layout.m) {
        CertifyOptions o;
        o.max_boxes = 50;
        o.max_seconds = 600.0;  // the box budget binds
        const CertifySummary c = certify(pr, small_box_near(pr, 1e-5), o);
        BOOST_TEST(c.termination == "proved", c.termination << " after " << c.boxes);
        BOOST_TEST(!c.counterexample);
        BOOST_TEST(c.R_pd_failed == 0);
        if (kind == ControllerKind::kHinf1) BOOST_TEST(c.max_upper < 0.0);
      }
    }
  }
}
