#define BOOST_TEST_MODULE hji
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <iterator>
#include <limits>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/analysis/hji/hji_check.h"
#include "hinfcon/analysis/hji/report.h"
#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/control/adaptive_law.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/robot/base_parameters.h"
#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/robot/chain_dynamics.h"
#include "hinfcon/robot/maths_visitor.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"

using namespace hinfcon;
using namespace hinfcon::hji;
using hinfcon::test::kCentralStep;
using hinfcon::test::kCentralTol;
using hinfcon::test::uniform;

namespace {

// The law against the controller: the same double operations in another order, on O(10) numbers.
constexpr double kLawTol = 1e-11;
// (85)/(100) from its parts against the closed forms: sums of O(10) terms in double.
constexpr double kIdentityTol = 1e-11;
// What the checker treats as 0 (its default --tol, in W).
constexpr double kCheckTol = 1e-9;

const Scenario& wall() {
  static const Scenario s = load_scenario("planar2-wall");
  return s;
}
const ScenarioSetup& wall_setup() {
  static const ScenarioSetup s = build_setup(wall());
  return s;
}

Eigen::VectorXd random_state(const hji::Box& b) {
  Eigen::VectorXd s(kNumCoords);
  for (int i = 0; i < kNumCoords; ++i) s[i] = uniform(b.lower[i], b.upper[i]);
  return s;
}

// A small box near the reference run at t = 0.5 s, away from x = [σ; μ] = 0 (where every HJI
// term vanishes and no relative margin can be met).
hji::Box small_box(const HjiProblem& pr) {
  hji::Box b = default_box(wall(), pr);
  DesiredState d;
  pr.setup.desired->evaluate(0.5, d);
  const int k = pr.model.independent.at(0);
  auto set = [&](int i, double lo, double hi) {
    b.lower[i] = lo;
    b.upper[i] = hi;
  };
  set(kT, 0.5, 0.501);
  set(kTheta1, d.theta[k], d.theta[k] + 0.001);
  set(kThetaDot1, d.theta_dot[k], d.theta_dot[k] + 0.002);
  set(kSigma1, 0.05, 0.051);
  set(kSigma2, -0.03, -0.029);
  set(kMu1, 0.01, 0.0105);
  set(kMu2, -0.01, -0.0095);
  set(kLambdaErr, 0.0, 0.0);
  return b;
}

constexpr ControllerKind kHinfKinds[] = {ControllerKind::kHinf1, ControllerKind::kHinf2};

const Hinf1Section& hinf1_of(const HjiProblem& pr) { return std::get<Hinf1Section>(pr.model.section); }
const Hinf2Section& hinf2_of(const HjiProblem& pr) { return std::get<Hinf2Section>(pr.model.section); }

}  // namespace

BOOST_AUTO_TEST_CASE(halton_radical_inverse) {
  BOOST_TEST(halton(1, 0) == 0.5);
  BOOST_TEST(halton(2, 0) == 0.25);
  BOOST_TEST(halton(3, 0) == 0.75);
  BOOST_TEST(std::fabs(halton(1, 1) - 1.0 / 3) < 1e-15);
  BOOST_TEST(std::fabs(halton(5, 1) - 7.0 / 9) < 1e-15);  // 5 = 12₃ → 0.21₃
  BOOST_TEST(std::fabs(halton(1, kHaltonCoordinates - 1) - 1.0 / 409) < 1e-15);  // the 80th prime
}

BOOST_AUTO_TEST_CASE(hashed_coordinates_beyond_the_primes) {
  // Coordinates from kHaltonCoordinates on (a spatial arm's box: 92 on the PUMA 560 plane) are a
  // hash: in [0, 1), reproducible, with the mean 1/2 and variance 1/12 of a uniform variable and
  // uncorrelated with each other and with a radical inverse. Over N = 20000 points the standard
  // error of a mean is 0.29/√N = 2.0e-3, of a correlation 1/√N = 7.1e-3; the bounds are 5 of them.
  constexpr long kN = 20000;
  const int a = kHaltonCoordinates, b = kHaltonCoordinates + 11, c = 3;
  double sa = 0, saa = 0, sab = 0, sb = 0, sac = 0, sc = 0;
  for (long n = 1; n <= kN; ++n) {
    const double xa = halton(n, a), xb = halton(n, b), xc = halton(n, c);
    BOOST_REQUIRE((xa >= 0.0 && xa < 1.0 && xb >= 0.0 && xb < 1.0));
    sa += xa;
    saa += xa * xa;
    sb += xb;
    sab += xa * xb;
    sc += xc;
    sac += xa * xc;
  }
  BOOST_TEST(halton(7, a) == halton(7, a));
  BOOST_TEST(halton(7, a) != halton(7, b));
  const double ma = sa / kN, mb = sb / kN, mc = sc / kN, va = saa / kN - ma * ma;
  BOOST_TEST(std::fabs(ma - 0.5) < 5 * 2.0e-3);
  BOOST_TEST(std::fabs(va - 1.0 / 12) < 5 * 1.5e-3);  // σ(x²) ≈ 0.30 → 2.1e-3 on E[x²]
  BOOST_TEST(std::fabs((sab / kN - ma * mb) * 12) < 5 * 7.1e-3);
  BOOST_TEST(std::fabs((sac / kN - ma * mc) * 12) < 5 * 7.1e-3);
}

BOOST_AUTO_TEST_CASE(law_matches_the_controller_at_random_states) {
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem pr = make_problem(wall(), wall_setup(), kind);
    ControllerRequest req;
    req.controller = kind;
    const ClosedLoopSpec loop = make_closed_loop(wall(), wall_setup(), req);
    const AdaptiveLaw* ac = loop.law->adaptive();
    BOOST_REQUIRE(ac);
    const hji::Box box = default_box(wall(), pr);
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd st = random_state(box);
      Measurement m;
      state_on_manifold(pr, st, m.q, m.qd);
      m.t = m.input_time = st[kT];
      pr.setup.constraint->evaluate(m.q, m.qd, m.c);
      lagrangian_basis(pr.setup.partition, m.c, m.L, m.L_dot);
      std::vector<double> z(ac->num_states(), 1.0);  // Φ̂2 = 1 (v does not depend on it)
      const int n = 2, p = kP;
      z[0] = st[kMu1];  // state layout: μ, Φ̂1, Φ̂2, … (adaptive_law.h)
      z[1] = st[kMu2];
      for (int k = 0; k < p; ++k) z[n + k] = st[kPhi1Hat + k];
      m.z.assign(z.data(), static_cast<int>(z.size()));
      VecC lambda(1);
      lambda[0] = pr.setup.desired->lambda_d(m.t)[0] + uniform(-3.0, 3.0);
      const ControllerSignals s = ac->evaluate(m, lambda);
      st[kSigma1] = s.sigma[0];
      st[kSigma2] = s.sigma[1];
      st[kLambdaErr] = lambda[0] - s.lambda_d[0];
      const HjiTerms<double> h = evaluate(pr, st, &m.q);
      BOOST_TEST(test::matrices_near(h.Omega1, s.Omega1, kLawTol * (1.0 + s.Omega1.norm())));
      BOOST_TEST(test::matrices_near(h.v, s.v, kLawTol * (1.0 + s.v.norm())));
      BOOST_TEST(test::matrices_near(h.Rinv, s.Rinv, kLawTol * (1.0 + s.Rinv.norm())));
      BOOST_TEST(std::fabs(h.q - s.q) <= kLawTol * (1.0 + std::fabs(s.q)));
    }
  }
}

BOOST_AUTO_TEST_CASE(v0_gradient_against_central_differences) {
  const HjiProblem pr = make_problem(wall(), wall_setup(), ControllerKind::kHinf2);
  for (int trial = 0; trial < 10; ++trial) {
    double x[6];
    for (double& xi : x) xi = uniform(-1.0, 1.0);
    double grad[6];
    storage_gradient(pr.model, x, x + 2, x + 4, grad);
    for (int k = 0; k < 6; ++k) {
      double xp[6], xm[6];
      std::copy(x, x + 6, xp);
      std::copy(x, x + 6, xm);
      xp[k] += kCentralStep;
      xm[k] -= kCentralStep;
      const double fd = (storage_v0(pr.model, xp, xp + 2, xp + 4) -
                         storage_v0(pr.model, xm, xm + 2, xm + 4)) / (2.0 * kCentralStep);
      BOOST_TEST(std::fabs(grad[k] - fd) <= kCentralTol, "component " << k);
    }
  }
}

// The HJI from its parts against the closed forms of NOTES: (100) with (102), (103) is 0
// identically; (85) with (88), (89) is −(1+α)²/(4γ1²)‖σ + μ‖² (the slack of (86) → (87)).
BOOST_AUTO_TEST_CASE(hji_from_parts_equals_the_closed_forms) {
  for (const ControllerKind kind : kHinfKinds) {
    const std::string name = name_of(kind);
    const HjiProblem pr = make_problem(wall(), wall_setup(), kind);
    const hji::Box box = default_box(wall(), pr);
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::VectorXd st = random_state(box);
      st[kLambdaErr] = uniform(-3.0, 3.0);
      const HjiTerms<double> h = evaluate(pr, st);
      double expected = 0.0;
      if (kind == ControllerKind::kHinf1) {
        const double a1 = 1.0 + hinf1_of(pr).alpha, g1 = hinf1_of(pr).gamma[0];
        const double s0 = st[kSigma1] + st[kMu1], s1 = st[kSigma2] + st[kMu2];
        expected = -a1 * a1 / (4.0 * g1 * g1) * (s0 * s0 + s1 * s1);
      }
      BOOST_TEST(std::fabs(h.hji - expected) <= kIdentityTol, name << " hji " << h.hji);
      BOOST_TEST(std::fabs(h.closed - expected) <= kIdentityTol, name << " closed " << h.closed);
      BOOST_TEST(std::fabs(h.dVdt) > 1e-6);  // the parts do not vanish separately
    }
  }
}

BOOST_AUTO_TEST_CASE(reference_designs_pass_on_samples_and_a_run) {
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem pr = make_problem(wall(), wall_setup(), kind);
    const SampleSummary s = check_samples(pr, default_box(wall(), pr), 300);
    BOOST_TEST(s.count == 300);
    BOOST_TEST(s.hji.value <= kCheckTol);
    BOOST_TEST(s.closed.value <= kCheckTol);
    BOOST_TEST(s.q_neg.value < 0.0);
    BOOST_TEST(s.R_neg.value < 0.0);
    const RunSamples run = check_run(wall(), pr, 0.3);
    BOOST_TEST(!run.stopped_early);
    BOOST_TEST(run.summary.count >= 30);
    BOOST_TEST(run.summary.closed.value <= kCheckTol);
    BOOST_TEST(run.summary.v_mismatch <= kLawTol * 100);  // |v| ~ 100 on the run's start
  }
}

BOOST_AUTO_TEST_CASE(enclosure_contains_sampled_values) {
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem pr = make_problem(wall(), wall_setup(), kind);
    hji::Box b = small_box(pr);
    b.lower[kLambdaErr] = -0.1;
    b.upper[kLambdaErr] = 0.1;
    bool ok = false;
    const HjiTerms<Interval> e = enclose(pr, b, ok);
    BOOST_REQUIRE(ok);
    BOOST_TEST(e.hji.lower() <= e.hji.upper());
    for (int trial = 0; trial < 200; ++trial) {
      const HjiTerms<double> h = evaluate(pr, random_state(b));
      BOOST_TEST(e.hji.lower() <= h.hji);
      BOOST_TEST(h.hji <= e.hji.upper());
      BOOST_TEST(e.closed.lower() <= h.closed);
      BOOST_TEST(h.closed <= e.closed.upper());
      for (int k = 0; k < 4; ++k)
        BOOST_TEST((e.Rinv(k / 2, k % 2).lower() <= h.Rinv(k / 2, k % 2) &&
                    h.Rinv(k / 2, k % 2) <= e.Rinv(k / 2, k % 2).upper()));
    }
  }
}

BOOST_AUTO_TEST_CASE(certified_small_box_is_proved_for_the_reference_designs) {
  for (const ControllerKind kind : kHinfKinds) {
    const std::string name = name_of(kind);
    const HjiProblem pr = make_problem(wall(), wall_setup(), kind);
    CertifyOptions o;
    o.max_boxes = 4000;
    o.max_seconds = 600.0;  // the box budget binds; wall time depends on the machine's load
    const CertifySummary c = certify(pr, small_box(pr), o);
    BOOST_TEST(c.termination == "proved", name << ": " << c.termination << " after " << c.boxes);
    BOOST_TEST(std::fabs(c.proved_fraction - 1.0) < 1e-12);
    BOOST_TEST(!c.counterexample);
    BOOST_TEST(c.R_pd_failed == 0);
    BOOST_TEST(c.q_pd_failed == 0);
    // (85) is −(1+α)²/(4γ1²)‖σ + μ‖² < 0 on this box: proved without the margin. (100) is 0
    // identically: its enclosure straddles 0 and only the margin proves it.
    if (kind == ControllerKind::kHinf1) BOOST_TEST(c.max_upper < 0.0);
    if (kind == ControllerKind::kHinf2) BOOST_TEST(c.max_upper > 0.0);
  }
}

BOOST_AUTO_TEST_CASE(flipped_sign_in_v_fails_at_a_named_state) {
  HjiProblem pr = make_problem(wall(), wall_setup(), ControllerKind::kHinf2);
  pr.law = make_mutated_law(pr.model.section, LawMutation::kFlippedSign);
  const SampleSummary s = check_samples(pr, default_box(wall(), pr), 50);
  BOOST_TEST(s.closed.value > 1e-3);
  BOOST_TEST(s.optimality.value > 1e-3);
  BOOST_TEST(s.hji.value <= kCheckTol);  // (100) itself uses R only: only the v-form catches it
  const CertifySummary c = certify(pr, small_box(pr), CertifyOptions{});
  BOOST_TEST(c.counterexample);
  BOOST_REQUIRE(c.cex_state.size() == kNumCoords);
  BOOST_TEST(c.cex_closed > kCheckTol);
  // At the named state the closed form exceeds (100) by σᵀR⁻¹σ (from −¼ to +¾ σᵀR⁻¹σ).
  const HjiTerms<double> h = evaluate(pr, c.cex_state);
  const double s0 = c.cex_state[kSigma1], s1 = c.cex_state[kSigma2];
  const double sRs = s0 * (h.Rinv(0, 0) * s0 + h.Rinv(0, 1) * s1) +
                     s1 * (h.Rinv(1, 0) * s0 + h.Rinv(1, 1) * s1);
  BOOST_TEST(std::fabs(h.closed - h.hji - sRs) <= kIdentityTol * (1.0 + sRs));
  HjiReport r;
  r.samples = s;
  r.section = 7;
  decide(r);
  BOOST_TEST(r.verdict == "fail");
  BOOST_TEST(r.failures.front().find("sigma1=") != std::string::npos);
}

// Issue 18: a check never passes on no states or on residuals that are not finite.
BOOST_AUTO_TEST_CASE(no_pass_on_empty_or_non_finite_evidence) {
  const HjiProblem pr = make_problem(wall(), wall_setup(), ControllerKind::kHinf2);
  HjiReport none;
  none.section = 7;
  none.samples = check_samples(pr, default_box(wall(), pr), 0);
  decide(none);
  BOOST_TEST(none.verdict == "invalid");
  BOOST_TEST(none.invalid.front().find("no state was checked") != std::string::npos);
  HjiReport huge;
  huge.section = 7;
  huge.samples = check_samples(pr, parse_box("theta_dot1=-1e200:1e200", default_box(wall(), pr)), 50);
  BOOST_TEST(huge.samples.count == 50);
  BOOST_TEST(huge.samples.non_finite > 0);
  decide(huge);
  BOOST_TEST(huge.verdict == "invalid");
  BOOST_TEST(huge.invalid.front().find("not finite, the first at t=") != std::string::npos);
  BOOST_CHECK_EXCEPTION(parse_box("sigma1=-1e308:1e308", default_box(wall(), pr)), ConfigError,
                        [](const ConfigError& e) {
                          return std::string(e.what()).find("overflows a double") !=
                                 std::string::npos;
                        });
}

BOOST_AUTO_TEST_CASE(wrong_R_fails_at_a_named_state) {
  HjiProblem pr = make_problem(wall(), wall_setup(), ControllerKind::kHinf2);
  pr.law = make_mutated_law(pr.model.section, LawMutation::kWrongR);
  const SampleSummary s = check_samples(pr, default_box(wall(), pr), 50);
  BOOST_TEST(s.hji.value > 1e-3);
  BOOST_TEST(s.closed.value > 1e-3);
  // At the worst sample, (100) = ¼‖Ω1σ‖²/γ1² (the uncancelled Φ̃1 channel).
  const HjiTerms<double> h = evaluate(pr, s.hji.state);
  const double s0 = s.hji.state[kSigma1], s1 = s.hji.state[kSigma2];
  double w2 = 0.0;
  for (int k = 0; k < kP; ++k) {
    const double c = h.Omega1(k, 0) * s0 + h.Omega1(k, 1) * s1;
    w2 += c * c;
  }
  const double g1 = hinf2_of(pr).gamma[0];
  BOOST_TEST(std::fabs(h.hji - 0.25 * w2 / (g1 * g1)) <= kIdentityTol * (1.0 + w2));
  const CertifySummary c = certify(pr, small_box(pr), CertifyOptions{});
  BOOST_TEST(c.counterexample);
  BOOST_TEST(c.cex_hji > kCheckTol);
}

BOOST_AUTO_TEST_CASE(gamma1_violating_91_fails_with_q_indefinite) {
  Scenario sc = wall();
  sc.controller.gamma_hinf1[0] = 0.9;  // γ1² = 0.81 < (1 + α)/2 = 1
  HjiProblem pr = make_problem(sc, wall_setup(), ControllerKind::kHinf1);
  const Condition91 c91 = condition91(pr);
  BOOST_TEST(c91.applies);
  BOOST_TEST(!c91.holds);
  BOOST_TEST(std::fabs(c91.bound - 1.0) < 1e-15);
  const SampleSummary s = check_samples(pr, default_box(sc, pr), 50);
  // q = ¼σᵀK_Rσ + (1+α)(1 − (1+α)/(2γ1²))‖μ‖² (88): the μ eigenvalue is 2(1 − 1/0.81).
  BOOST_TEST(std::fabs(-s.q_neg.value - 2.0 * (1.0 - 1.0 / 0.81)) < 1e-12);
  BOOST_TEST(std::fabs(s.q_direction.head<2>().norm()) < 1e-12);  // along μ
  HjiReport r;
  r.section = 6;
  r.c91 = c91;
  r.samples = s;
  decide(r);
  BOOST_TEST(r.verdict == "fail");
  BOOST_TEST(r.failures.size() >= 2u);
  bool named = false;
  for (const auto& f : r.failures) named |= f.find("q(x) is not positive definite") != std::string::npos &&
                                             f.find("theta1=") != std::string::npos;
  BOOST_TEST(named);
  const CertifySummary c = certify(pr, small_box(pr), CertifyOptions{});
  BOOST_TEST(c.q_pd_failed == c.proved_boxes);
  BOOST_TEST(c.proved_boxes > 0);
}

BOOST_AUTO_TEST_CASE(bad_input_is_a_one_line_error) {
  const HjiProblem pr = make_problem(wall(), wall_setup(), ControllerKind::kHinf2);
  const hji::Box b = default_box(wall(), pr);
  BOOST_CHECK_THROW(parse_box("theta9=0:1", b), ConfigError);
  BOOST_CHECK_THROW(parse_box("theta1=1:0", b), ConfigError);
  BOOST_CHECK_THROW(parse_box("theta1", b), ConfigError);
  BOOST_CHECK_THROW(parse_box("sigma1=a:1", b), ConfigError);
  BOOST_CHECK_THROW(parse_slice("sigma1=0:1", b), ConfigError);
  for (const ControllerKind kind : {ControllerKind::kAdaptive, ControllerKind::kAdaptiveInverse,
                                    ControllerKind::kComputedTorque})
    BOOST_CHECK_EXCEPTION(make_problem(wall(), wall_setup(), kind), ConfigError,
                          [](const ConfigError& e) {
                            return std::string(e.what()).find("must be hinf1 or hinf2") !=
                                   std::string::npos;
                          });
  const hji::Box c = parse_box("sigma1=-0.1:0.2,t=3", b);
  BOOST_TEST(c.lower[kSigma1] == -0.1);
  BOOST_TEST(c.upper[kSigma1] == 0.2);
  BOOST_TEST(c.lower[kT] == 3.0);
  BOOST_TEST(c.upper[kT] == 3.0);
}

namespace {

// σ, μ and Ω1 (5×2) of the law's inputs, as one point of R^14.
constexpr int kLawInputs = 4 + 2 * kP;

template <class T>
void law_inputs(const double* x, VecN<T>& sigma, VecN<T>& mu, MatPN<T>& W) {
  sigma.resize(2);
  mu.resize(2);
  W.resize(kP, 2);
  for (int i = 0; i < 2; ++i) {
    sigma[i] = T(x[i]);
    mu[i] = T(x[2 + i]);
    for (int k = 0; k < kP; ++k) W(k, i) = T(x[4 + k + kP * i]);
  }
}

// A box of law inputs around a random point, of relative half-width `radius`.
void random_law_box(double radius, double* lo, double* hi) {
  for (int j = 0; j < kLawInputs; ++j) {
    const double c = j < 4 ? uniform(-0.5, 0.5) : uniform(-5.0, 5.0);
    lo[j] = c - radius * (1.0 + std::fabs(c));
    hi[j] = c + radius * (1.0 + std::fabs(c));
  }
}

bool encloses(const Interval& e, double x) { return e.lower() <= x && x <= e.upper(); }

}  // namespace

// The section's stabiliser template on Interval (through the HJI's wrapper, so all interval code
// runs in the analysis' rounding-math translation units) encloses its double evaluation at every
// point of the box (the inclusion property of interval extensions), and is tight on a point box.
BOOST_AUTO_TEST_CASE(section_law_on_intervals_encloses_the_double_law) {
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem pr = make_problem(wall(), wall_setup(), kind);
    for (int trial = 0; trial < 20; ++trial) {
      double lo[kLawInputs], hi[kLawInputs];
      random_law_box(trial == 0 ? 0.0 : 0.05, lo, hi);
      VecN<Interval> si(2), mi(2);
      MatPN<Interval> Wi(kP, 2);
      for (int i = 0; i < 2; ++i) {
        si[i] = Interval(lo[i], hi[i]);
        mi[i] = Interval(lo[2 + i], hi[2 + i]);
        for (int k = 0; k < kP; ++k) {
          const int j = 4 + k + kP * i;
          Wi(k, i) = Interval(lo[j], hi[j]);
        }
      }
      Stabilizer<Interval> e;
      pr.law->stabilizer(si, mi, Wi, e);
      for (int sample = 0; sample < 50; ++sample) {
        double x[kLawInputs];
        for (int j = 0; j < kLawInputs; ++j) x[j] = uniform(lo[j], hi[j]);
        Vec s, m;
        Regressor W;
        law_inputs(x, s, m, W);
        Stabilizer<double> d;
        pr.law->stabilizer(s, m, W, d);
        for (int i = 0; i < 2; ++i) {
          BOOST_TEST(encloses(e.v[i], d.v[i]), name_of(kind) << " v" << i);
          for (int j = 0; j < 2; ++j) BOOST_TEST(encloses(e.Rinv(i, j), d.Rinv(i, j)));
        }
        BOOST_TEST(encloses(e.q, d.q));
        BOOST_TEST(encloses(e.vRv, d.vRv));
      }
      if (trial == 0)  // a point box: only the outward rounding separates the bounds
        BOOST_TEST(e.q.upper() - e.q.lower() <= 1e-13 * (1.0 + std::fabs(e.q.lower())));
    }
  }
}

// The Dual derivative of v (92)/(105) and of q through the section's template against central
// differences of its double evaluation, along σ, μ and five entries of Ω1.
BOOST_AUTO_TEST_CASE(dual_derivative_of_v_matches_central_differences) {
  const int omega_dir[kDirs - 4] = {4, 4 + 1 + kP, 4 + 2, 4 + 3 + kP, 4 + 4};  // Ω1(k, k mod 2)
  int input_of_dir[kDirs] = {0, 1, 2, 3};
  std::copy(std::begin(omega_dir), std::end(omega_dir), input_of_dir + 4);
  for (const ControllerKind kind : kHinfKinds) {
    const HjiProblem pr = make_problem(wall(), wall_setup(), kind);
    for (int trial = 0; trial < 10; ++trial) {
      double x[kLawInputs], unused[kLawInputs];
      random_law_box(0.0, x, unused);
      VecN<DualD> s, m;
      MatPN<DualD> W;
      law_inputs(x, s, m, W);
      for (int k = 0; k < kDirs; ++k) {
        const int j = input_of_dir[k];
        DualD& seed = j < 2 ? s[j] : j < 4 ? m[j - 2] : W((j - 4) % kP, (j - 4) / kP);
        seed.v[k] = 1.0;
      }
      Stabilizer<DualD> dual;
      pr.law->stabilizer(s, m, W, dual);
      const auto at = [&](int j, double h) {
        double y[kLawInputs];
        std::copy(x, x + kLawInputs, y);
        y[j] += h;
        Vec sd, md;
        Regressor Wd;
        law_inputs(y, sd, md, Wd);
        Stabilizer<double> out;
        pr.law->stabilizer(sd, md, Wd, out);
        return out;
      };
      for (int k = 0; k < kDirs; ++k) {
        const Stabilizer<double> p = at(input_of_dir[k], kCentralStep);
        const Stabilizer<double> n = at(input_of_dir[k], -kCentralStep);
        for (int i = 0; i < 2; ++i) {
          const double fd = (p.v[i] - n.v[i]) / (2.0 * kCentralStep);
          BOOST_TEST(std::fabs(dual.v[i].v[k] - fd) <= kCentralTol * (1.0 + std::fabs(fd)),
                     name_of(kind) << " dv" << i << "/d" << k);
        }
        const double fq = (p.q - n.q) / (2.0 * kCentralStep);
        BOOST_TEST(std::fabs(dual.q.v[k] - fq) <= kCentralTol * (1.0 + std::fabs(fq)));
      }
    }
  }
}

namespace {

struct SeenMaths final : RobotMathsVisitor {
  std::string seen;
  ParamVec phi;
  void visit(const Planar2Maths&, const ParamVec& p) override {
    seen = "planar2";
    phi = p;
  }
  void visit(const ChainModel<double>& c, const ParamVec& p) override {
    seen = "chain of " + std::to_string(c.n);
    phi = p;
  }
  void unsupported(const RobotModel& r) override { seen = "unsupported " + r.name(); }
};

struct SeenSurface final : SurfaceVisitor {
  std::string seen;
  void visit(const LineSurface&) override { seen = "line"; }
  void visit(const CircleSurface&) override { seen = "circle"; }
  void visit(const PlaneSurface&) override { seen = "plane"; }
  void visit(const SphereSurface&) override { seen = "sphere"; }
  void unsupported(const Constraint& c) override { seen = "unsupported " + c.name(); }
};

template <class Visitable, class Visitor>
std::string seen_by(const Visitable& x, Visitor v) {
  x.accept(v);
  return v.seen;
}

struct JointWall {  // θ1 + θ2 − 1 = 0, not a task-space surface
  template <class T>
  void operator()(const T* q, T* psi) const {
    psi[0] = q[0] + q[1] - lift<T>(1.0);
  }
};

struct UserSurface {  // a task-space surface the library does not know
  template <class T>
  void operator()(const T* p, T* psi) const {
    psi[0] = p[0] * p[1];
  }
};

bool says(const ConfigError& e, const char* text) {
  return std::string(e.what()).find(text) != std::string::npos;
}

}  // namespace

// The visitors reach each robot's and surface's templated maths (maths_visitor.h,
// surface_visitor.h); anything else is reported as unsupported.
BOOST_AUTO_TEST_CASE(robots_and_surfaces_hand_their_maths_to_visitors) {
  const auto& arm = wall_setup().robot;
  SeenMaths planar;
  arm->accept(planar);
  BOOST_TEST(planar.seen == "planar2");
  BOOST_TEST(test::matrices_near(planar.phi, arm->parameters(), 0.0));
  const auto puma = make_builtin_robot("puma560");
  BOOST_TEST(seen_by(*puma, SeenMaths{}) == "chain of 6");
  BOOST_TEST(seen_by(BaseParameterModel(arm), SeenMaths{}) == "unsupported planar2-base");
  BOOST_TEST(seen_by(*make_line_constraint(arm, {1.2, 0.0}, {1.0, 0.0}), SeenSurface{}) == "line");
  BOOST_TEST(seen_by(*make_circle_constraint(arm, {0.0, 0.0}, 1.5), SeenSurface{}) == "circle");
  BOOST_TEST(seen_by(*make_plane_constraint(puma, {0.0, 0.0, 0.3}, {0.0, 0.0, 1.0}),
                     SeenSurface{}) == "plane");
  BOOST_TEST(seen_by(*make_sphere_constraint(puma, {0.0, 0.0, 0.0}, 0.5), SeenSurface{}) ==
             "sphere");
  BOOST_TEST(seen_by(JointSpaceConstraint<JointWall, 2, 1>({}, "joint wall", "q1 + q2 = 1"),
                     SeenSurface{}) == "unsupported joint wall");
  BOOST_TEST(seen_by(TaskSpaceConstraint<UserSurface, 2, 1>(arm, {}, "saddle", "x y = 0"),
                     SeenSurface{}) == "unsupported saddle");
}

// make_problem reaches the arm and the surface through the visitors: a circle is checked like
// the line; a constraint without templated Ψ has point values only (certify says so); a robot
// without templated maths is a ConfigError saying what is supported.
BOOST_AUTO_TEST_CASE(problem_takes_a_circle_and_rejects_other_robots_and_surfaces) {
  ScenarioSetup setup = wall_setup();
  const HjiProblem line = make_problem(wall(), setup, ControllerKind::kHinf2);
  BOOST_TEST(line.model.surfaces.size() == 1u);
  BOOST_TEST(std::holds_alternative<LineSurface>(line.model.surfaces.at(0)));
  // A large circle tangent to the wall at y = 0; (100) is 0 identically on any surface.
  setup.constraint = make_circle_constraint(setup.robot, {1.2 + 10.0, 0.0}, 10.0);
  const HjiProblem circle = make_problem(wall(), setup, ControllerKind::kHinf2);
  BOOST_TEST(std::holds_alternative<CircleSurface>(circle.model.surfaces.at(0)));
  BOOST_TEST(std::get<CircleSurface>(circle.model.surfaces.at(0)).r == 10.0);
  for (int trial = 0; trial < 10; ++trial) {
    const HjiTerms<double> h = evaluate(circle, random_state(default_box(wall(), circle)));
    BOOST_TEST(std::fabs(h.hji) <= kIdentityTol, "hji " << h.hji);
    BOOST_TEST(std::fabs(h.dVdt) > 1e-6);
  }
  setup.constraint =
      std::make_shared<JointSpaceConstraint<JointWall, 2, 1>>(JointWall{}, "joint wall", "");
  setup.q0 << 0.3, 0.7;  // on θ1 + θ2 = 1
  const HjiProblem joint = make_problem(wall(), setup, ControllerKind::kHinf2);
  BOOST_TEST(!joint.model.templated());
  for (int trial = 0; trial < 10; ++trial) {  // point values through the constraint's doubles
    const HjiTerms<double> h = evaluate(joint, random_state(default_box(wall(), joint)));
    BOOST_TEST(std::fabs(h.hji) <= kIdentityTol, "hji " << h.hji);
  }
  BOOST_CHECK_EXCEPTION(certify(joint, small_box(joint), CertifyOptions{}), ConfigError,
                        [](const ConfigError& e) { return says(e, "has point values only"); });
  setup = wall_setup();
  setup.robot = std::make_shared<BaseParameterModel>(wall_setup().robot);
  BOOST_CHECK_EXCEPTION(make_problem(wall(), setup, ControllerKind::kHinf2), ConfigError,
                        [](const ConfigError& e) { return says(e, "has no templated M, C"); });
}
