#define BOOST_TEST_MODULE integrators
// The explicit embedded Runge–Kutta pairs of ARKODE ERKStep (Dormand–Prince 5(4), Verner 6(5)) beside CVODES (sim/integrator.h):
// (1) a kinked scalar problem with closed-form kink times and solution, run through the same
// stop/flip/restart sequence as Simulator::run, locates every kink with the root finding;
// (2) a recoverable right-hand-side failure is retried with smaller steps as CVODES does, so the
// accepted steps close in on the failure instead of stopping one step before it;
// (3) on the reference runs (planar2-wall, computed torque on the ideal actuator and the four laws
// on the dead-zone and the backlash) dopri5, the explicit pair the measurements favour
// (sim/integrator.cpp), agrees with CVODES Adams to 1e-6 on θ and λ, with the same events. (Verner
// 6(5) needs more than the 500,000 steps per interval for the backlash at rtol 1e-11.)
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "hinfcon/common/error.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/integrator.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

const IntegratorMethod kAll[] = {IntegratorMethod::kAdams, IntegratorMethod::kBdf,
                                 IntegratorMethod::kDormandPrince, IntegratorMethod::kVerner};

// y' = D(cos t) with the dead-zone D(u) = u - b (u > b), 0 (|u| ≤ b), u + b (u < -b) of (47)
// with equal slopes and b = 1/2; the events are cos t = ±b, at t = π/3, 2π/3, 4π/3, 5π/3, …
// Closed form: Y(t) = ∫0^t D(cos s) ds.
constexpr double kB = 0.5;
double dz(double u) { return u > kB ? u - kB : (u < -kB ? u + kB : 0.0); }
double closed_form(double t) {
  // Y over one period 2π is 0 by symmetry; within a period piecewise.
  const double P = 2.0 * M_PI;
  const double k = std::floor(t / P);
  const double s = t - k * P;
  const double a = M_PI / 3.0, b = 2.0 * M_PI / 3.0, c = 4.0 * M_PI / 3.0, d = 5.0 * M_PI / 3.0;
  auto seg = [](double lo, double hi, double off) {  // ∫ cos s - off ds
    return std::sin(hi) - std::sin(lo) - off * (hi - lo);
  };
  if (s <= a) return seg(0.0, s, kB);
  double y = seg(0.0, a, kB);
  if (s <= b) return y;
  if (s <= c) return y + seg(b, s, -kB);
  y += seg(b, c, -kB);
  if (s <= d) return y;
  return y + seg(d, s, kB);
}

// The input u = cos t is a state (c, s)' = (-s, c), as the closed loop's u is a function of its
// state: an input given as a function of t alone would let CVODES step across a flat stretch of
// y' = 0 and over both crossings of cos t = -1/2 in one step (an even number of sign changes
// inside a step is invisible to any root finding on the step's ends; seen with Adams and BDF).
struct Kinked final : Integrator::Callbacks {
  int rhs(double, const double* y, double* yd) override {
    yd[0] = dz(y[1]);
    yd[1] = -y[2];
    yd[2] = y[1];
    return 0;
  }
  int roots(double, const double* y, double* g) override {
    g[0] = y[1] - kB;
    g[1] = y[1] + kB;
    return 0;
  }
};

}  // namespace

// The root's time is located to 100 ε (|t| + |h|) (cvRcheck3/arkRootCheck3) on the integrated
// c(t), whose global error at rtol 1e-12, atol 1e-14 over 10 s is below 1e-10; the time error is
// that over |c'| = |sin t| = sin(π/3) at every crossing, so 1e-8 leaves a factor 50. The state
// y at T: the same integration error summed over six kinks, 1e-8.
constexpr double kRootTimeTol = 1e-8;
constexpr double kKinkedStateTol = 1e-8;

BOOST_AUTO_TEST_CASE(every_kink_of_a_dead_zone_is_located_at_its_closed_form_time) {
  const double T = 10.0;
  std::vector<double> expected;  // cos t = ±1/2 on (0, T)
  for (int k = 0; k < 4; ++k)
    for (double base : {M_PI / 3.0, 2.0 * M_PI / 3.0, 4.0 * M_PI / 3.0, 5.0 * M_PI / 3.0}) {
      const double t = base + 2.0 * M_PI * k;
      if (t < T) expected.push_back(t);
    }
  BOOST_REQUIRE_EQUAL(expected.size(), 6u);
  std::sort(expected.begin(), expected.end());
  for (IntegratorMethod m : kAll) {
    BOOST_TEST_CONTEXT(name_of(m)) {
      Kinked cb;
      Integrator::Settings s;
      s.method = m;
      s.rtol = 1e-12;
      s.atol = 1e-14;
      s.num_roots = 2;
      s.min_step = 1e-14;
      const double y0[3] = {0.0, 1.0, 0.0};  // y, c = cos t, s = sin t
      auto integ = make_integrator(3, 0.0, y0, s, cb);
      std::vector<double> found;
      double t = 0.0;
      while (t < T) {
        const Integrator::Outcome o = integ->step(T, t);
        BOOST_REQUIRE(o != Integrator::Outcome::kFailed);
        if (o == Integrator::Outcome::kRoot) {
          found.push_back(t);
          integ->flip_root_directions();  // as Simulator::Run::restart
          integ->reinit(t, integ->y());
        }
        if (o == Integrator::Outcome::kStop) break;
      }
      BOOST_CHECK_EQUAL(found.size(), expected.size());
      for (size_t k = 0; k < std::min(found.size(), expected.size()); ++k)
        BOOST_CHECK_SMALL(found[k] - expected[k], kRootTimeTol);
      BOOST_CHECK_SMALL(integ->y()[0] - closed_form(T), kKinkedStateTol);
      // The dense output inside the last step against the closed form.
      double yd[3] = {0.0, 0.0, 0.0};
      const double tm = T - 0.5 * integ->stats().last_step;
      integ->dense_output(tm, yd);
      BOOST_CHECK_SMALL(yd[0] - closed_form(tm), kKinkedStateTol);
      BOOST_CHECK_SMALL(yd[1] - std::cos(tm), kKinkedStateTol);
    }
  }
}

namespace {
// y' = 1, a recoverable failure (> 0) at every stage beyond t = 1: the solution cannot be continued
// past 1, as a loop without a root beyond a fold (sim/simulator.h).
struct FailsBeyondOne final : Integrator::Callbacks {
  int rhs(double t, const double*, double* yd) override {
    yd[0] = 1.0;
    return t > 1.0 ? 1 : 0;
  }
  int roots(double, const double*, double*) override { return 0; }
};
}  // namespace

// CVODES retries a recoverable failure with h/4 up to 10 times per step (cvodes.c); the same for
// ERKStep (erkstep.h). Without the retries ERKStep stops at the first failed stage, whole steps
// before t = 1 (seen with the retries disabled: t = 0.12 for dopri5, 0.67 for verner6); with them
// the accepted steps close in on 1, and the failure is reported within 1e-4 of it.
constexpr double kApproachTol = 1e-4;

BOOST_AUTO_TEST_CASE(a_recoverable_stage_failure_is_retried_with_smaller_steps) {
  for (IntegratorMethod m : kAll) {
    BOOST_TEST_CONTEXT(name_of(m)) {
      FailsBeyondOne cb;
      Integrator::Settings s;
      s.method = m;
      s.min_step = 1e-13;
      const double y0 = 0.0;
      auto integ = make_integrator(1, 0.0, &y0, s, cb);
      double t = 0.0;
      Integrator::Outcome o = Integrator::Outcome::kStep;
      for (int k = 0; k < 100000 && o == Integrator::Outcome::kStep; ++k) o = integ->step(2.0, t);
      BOOST_CHECK(o == Integrator::Outcome::kFailed);
      BOOST_CHECK_LE(t, 1.0);
      BOOST_CHECK_GT(t, 1.0 - kApproachTol);
      BOOST_CHECK_SMALL(integ->y()[0] - t, 1e-12);  // y = t exactly for every pair
    }
  }
}

namespace {

// The reference run of a controller and actuator on planar2-wall (20 s, the scenario's start),
// with the method and the tolerances given.
Trajectory reference_run(ControllerKind c, ActuatorKind a, IntegratorMethod m, double rtol,
                         double atol) {
  Scenario sc = load_scenario("planar2-wall");
  sc.numerics.method = m;
  ScenarioSetup st = build_setup(sc);
  BOOST_REQUIRE(st.options.method == m);
  BOOST_REQUIRE_EQUAL(st.options.T, 20.0);
  st.options.rtol = rtol;
  st.options.atol = atol;
  st.options.root_count_every = 0;
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{c, a, false}), st.options);
  return sim.run(st.q0, st.qd0);
}

struct Difference {
  double theta = 0.0, lambda = 0.0;
};
Difference difference(const Trajectory& a, const Trajectory& b) {
  BOOST_REQUIRE(!a.stopped_early);
  BOOST_REQUIRE(!b.stopped_early);
  BOOST_REQUIRE_EQUAL(a.rows.size(), b.rows.size());
  const int th1 = a.column(Signal::kTheta, 0), th2 = a.column(Signal::kTheta, 1),
            l = a.column(Signal::kLambda, 0);
  Difference d;
  for (size_t k = 0; k < a.rows.size(); ++k) {
    BOOST_REQUIRE_EQUAL(a.rows[k][0], b.rows[k][0]);  // the same output grid
    d.theta = std::max({d.theta, std::abs(a.rows[k][th1] - b.rows[k][th1]),
                        std::abs(a.rows[k][th2] - b.rows[k][th2])});
    d.lambda = std::max(d.lambda, std::abs(a.rows[k][l] - b.rows[k][l]));
  }
  return d;
}

}  // namespace

// The bound of the issue: 1e-6 on θ (rad) and λ (N). Both integrators are run at rtol 1e-11,
// atol 1e-13, three decades below the default 1e-8/1e-10: there the two solutions differ by at
// most 4e-10 rad and 4.3e-8 N (measured over the nine runs; the largest on the backlash), so the
// bound has a margin of 20 and tests the agreement of two converged solutions, kinks included.
// At the default tolerances hinf2/dead-zone differs by 3.0e-8 rad and 1.6e-7 N, within a factor 6
// of the bound: the bound would then measure the runs' own accuracy. At rtol 1e-4 the comparison
// fails (checked below, so it is not vacuous).
constexpr double kAgreement = 1e-6;
constexpr double kTightRtol = 1e-11, kTightAtol = 1e-13;

BOOST_AUTO_TEST_CASE(explicit_pairs_agree_with_cvodes_on_the_reference_runs) {
  // Computed torque is the baseline on the ideal actuator only (control/factory.h); the four laws
  // with the dead-zone (47) and the backlash (51).
  std::vector<std::pair<ControllerKind, ActuatorKind>> runs = {
      {ControllerKind::kComputedTorque, ActuatorKind::kIdeal}};
  for (ControllerKind c : {ControllerKind::kAdaptive, ControllerKind::kAdaptiveInverse,
                           ControllerKind::kHinf1, ControllerKind::kHinf2})
    for (ActuatorKind a : {ActuatorKind::kDeadzone, ActuatorKind::kBacklash}) runs.push_back({c, a});
  for (const auto& [c, a] : runs) {
      const Trajectory ref =
          reference_run(c, a, IntegratorMethod::kAdams, kTightRtol, kTightAtol);
      {
        const IntegratorMethod m = IntegratorMethod::kDormandPrince;
        BOOST_TEST_CONTEXT(name_of(c) << "/" << name_of(a) << " " << name_of(m)) {
          const Trajectory erk = reference_run(c, a, m, kTightRtol, kTightAtol);
          const Difference d = difference(erk, ref);
          BOOST_TEST_MESSAGE(name_of(c) << "/" << name_of(a) << " " << name_of(m)
                                        << ": max|dtheta| = " << d.theta
                                        << ", max|dlambda| = " << d.lambda << ", events "
                                        << erk.stats.events << " vs " << ref.stats.events
                                        << ", rhs " << erk.stats.rhs_evals << " vs "
                                        << ref.stats.rhs_evals);
          BOOST_CHECK_LE(d.theta, kAgreement);
          BOOST_CHECK_LE(d.lambda, kAgreement);
          // The kinks: the same crossings located by both root findings.
          BOOST_CHECK_EQUAL(erk.stats.events, ref.stats.events);
          BOOST_CHECK_EQUAL(erk.stats.restarts, ref.stats.restarts);
        }
      }
    }
}

BOOST_AUTO_TEST_CASE(the_agreement_bound_is_not_vacuous) {
  const Trajectory ref = reference_run(ControllerKind::kHinf2, ActuatorKind::kDeadzone,
                                       IntegratorMethod::kAdams, kTightRtol, kTightAtol);
  const Trajectory loose = reference_run(ControllerKind::kHinf2, ActuatorKind::kDeadzone,
                                         IntegratorMethod::kDormandPrince, 1e-4, 1e-6);
  const Difference d = difference(loose, ref);
  BOOST_CHECK_GT(std::max(d.theta, d.lambda), kAgreement);
}

BOOST_AUTO_TEST_CASE(the_method_is_read_from_the_scenario_and_unknown_names_are_refused) {
  Scenario sc = load_scenario("planar2-wall");
  BOOST_CHECK(!sc.numerics.method);
  BOOST_CHECK(build_setup(sc).options.method == default_integrator(TimeModeKind::kContinuous));
  sc.numerics.mode = TimeModeKind::kSensor;
  BOOST_CHECK(build_setup(sc).options.method == IntegratorMethod::kBdf);  // stiff: BDF
  sc.numerics.method = IntegratorMethod::kDormandPrince;
  BOOST_CHECK(build_setup(sc).options.method == IntegratorMethod::kDormandPrince);
  const std::string text = load_scenario("planar2-wall").text;
  auto with_numerics = [&](const std::string& line) {
    const size_t at = text.find("[numerics]");
    BOOST_REQUIRE(at != std::string::npos);
    std::string t = text;
    t.insert(t.find('\n', at) + 1, line + "\n");
    return parse_scenario(t, "test.toml", "test");
  };
  BOOST_CHECK(with_numerics("method = \"dopri5\"").numerics.method ==
              IntegratorMethod::kDormandPrince);
  BOOST_CHECK_EXCEPTION(with_numerics("method = \"rk4\""), ConfigError, [](const ConfigError& e) {
    const std::string w = e.what();
    return w.find("numerics.method") != std::string::npos &&
           w.find("unknown integrator method 'rk4'") != std::string::npos &&
           w.find("adams, bdf, dopri5, verner6") != std::string::npos;
  });
}
