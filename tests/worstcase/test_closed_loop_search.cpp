#define BOOST_TEST_MODULE closed_loop_worst_case
// Issue 7 on the reference scenario planar2-wall: a budgeted worst-case search over the actuator
// torque channel (pwc, K = 3 per joint, T = 2 s, 12 evaluations in 2 starts) finds no disturbance
// that breaks the integrated inequality (96) (hinf1) or (107) (hinf2), and its best ratio is the
// same for 1 and 2 threads.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "common/test_utils.h"
#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/analysis/worstcase/closed_loop_response.h"
#include "hinfcon/analysis/worstcase/search.h"
#include "hinfcon/common/error.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;
using namespace hinfcon::worstcase;

namespace {

ClosedLoopSubject subject(const std::string& controller) {
  ClosedLoopSubject s;
  s.scenario = load_scenario("planar2-wall");
  s.controller = parse_kind<ControllerKind>(controller, "controller");
  return s;
}

DisturbanceBasis basis() {
  DisturbanceBasis b;
  b.kind = BasisKind::kPiecewiseConstant;
  b.terms = 3;
  b.horizon = 2.0;
  return b;
}

SearchSummary search(const ClosedLoopResponse& sys, int threads) {
  SearchOptions o;
  o.algorithm = Algorithm::kBobyqa;
  o.starts = 2;
  o.budget_evaluations = 12;
  o.threads = threads;
  o.seed = 7;
  o.energy = 10.0;  // (N m)² s, about the size of a 2 N m torque for 2 s
  o.validate(sys);
  return search_worst_case(sys, o);
}

}  // namespace

BOOST_AUTO_TEST_CASE(budgeted_search_does_not_break_the_inequality_and_is_reproducible) {
  for (const char* c : {"hinf1", "hinf2"}) {
    BOOST_TEST_CONTEXT(c) {
      const ClosedLoopResponse sys(subject(c), basis());
      BOOST_TEST(sys.basis().channels == 2);  // torque 1, 2
      const SearchSummary one = search(sys, 1);
      const SearchSummary two = search(sys, 2);
      BOOST_TEST(one.evaluations == 12);
      // fixed seed: bit-identical whatever the thread count (search.h)
      BOOST_TEST(one.ratio == two.ratio);
      BOOST_TEST((one.coefficients.array() == two.coefficients.array()).all());
      // the bound of the closed loop is ratio = c² ≤ 1
      BOOST_TEST(one.ratio > 0.0);
      BOOST_TEST(one.ratio <= 1.0);
      // the integrated inequality at the found worst case, from an independent run of it
      const Scenario sc = load_scenario("planar2-wall");
      ScenarioSetup st = build_setup(sc);
      st.options.T = 2.0;
      const DisturbanceSpec d = sys.disturbance(one.coefficients);
      const ClosedLoopSpec loop =
          make_closed_loop(sc, st, ControllerRequest{c, "deadzone", false, make_exogenous(d, st)});
      Simulator sim(loop, st.options);
      const Trajectory tr = sim.run(st.q0, st.qd0);
      BOOST_REQUIRE(!tr.stopped_early);
      const gain::ClosedLoopGain g =
          gain::evaluate_gain(tr, loop.law->adaptive()->design(), d, nullptr);
      BOOST_TEST(g.holds);
      // the torque energy of the worst case is the search's E (pwc basis orthonormal); the
      // accounting integral carries rtol-level integration error
      BOOST_TEST(std::abs(g.exogenous.at(0).energy - 10.0) <= 1e-6 * 10.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(closed_loop_subject_errors) {
  BOOST_CHECK_THROW(ClosedLoopResponse(subject("adaptive"), basis()), ConfigError);
  ClosedLoopSubject s = subject("hinf2");
  s.channels = {ExoChannel::kTorque, ExoChannel::kTorque};
  BOOST_CHECK_THROW(ClosedLoopResponse(s, basis()), ConfigError);
  DisturbanceBasis b = basis();
  b.terms = 0;
  BOOST_CHECK_THROW(ClosedLoopResponse(subject("hinf2"), b), ConfigError);
}

// Issue 16: a run the disturbance makes stop is scored on the solution that exists. An 8 N m
// torque on joint 2 over the middle third of the horizon: when it switches off at t = 4/3 s the
// loop has no root (certified). The score on [0, t_last], t_last = 1.3 s the last sample before
// the stop (the search records at 10 Hz), must be the score of the same disturbance simulated to
// T = 1.3 s, which ends before
// the stop (a second formulation), and the stop is tallied as an existence finding.
BOOST_AUTO_TEST_CASE(a_stopped_run_is_scored_on_its_existing_horizon_and_tallied) {
  const ClosedLoopResponse sys(subject("hinf2"), basis());
  Eigen::VectorXd c = Eigen::VectorXd::Zero(6);  // torque 1: 3 intervals, torque 2: 3 intervals
  c[4] = 8.0 * std::sqrt(2.0 / 3.0);            // φ_k = 1/√Δ on the k-th interval, Δ = 2/3 s
  const double rho = sys.ratio(c);
  const StopTally st = sys.stops();
  BOOST_TEST(sys.failed_runs() == 1);
  BOOST_TEST(st.found);
  BOOST_TEST(st.no_solution + st.folds == 1);
  BOOST_TEST(st.scored_truncated == 1);
  BOOST_TEST(std::abs(st.time - 4.0 / 3.0) <= 1e-9);
  BOOST_TEST(st.disturbance == sys.disturbance(c).spec());

  const Scenario sc = load_scenario("planar2-wall");
  ScenarioSetup setup = build_setup(sc);
  setup.options.T = 1.3;
  const DisturbanceSpec d = sys.disturbance(c);
  const ClosedLoopSpec loop = make_closed_loop(
      sc, setup,
      ControllerRequest{ControllerKind::kHinf2, ActuatorKind::kDeadzone, false, make_exogenous(d, setup)});
  Simulator sim(loop, setup.options);
  const Trajectory shorter = sim.run(setup.q0, setup.qd0);
  BOOST_REQUIRE(!shorter.stopped_early);
  const Design& design = loop.law->adaptive()->design();
  const gain::ClosedLoopGain g = gain::evaluate_gain(shorter, design, d, nullptr);
  BOOST_TEST(rho > 0.0);
  // rtol 1e-8: the two runs' step sequences differ at the end; 1e-6 relative is integration error
  BOOST_TEST(rho == g.scale * g.scale, boost::test_tools::tolerance(1e-6));
  // the whole-horizon scoring refuses a stopped run; the existing-horizon one scores it
  Trajectory stopped = shorter;
  stopped.stopped_early = true;
  BOOST_CHECK_THROW(gain::evaluate_gain(stopped, design, d, nullptr), ConfigError);
  BOOST_TEST(gain::evaluate_gain(stopped, design, d, nullptr, gain::Horizon::kExisting).scale ==
             g.scale);
}

// The incremental-gain objective is the gain plots' measure: for one torque input, ρ = (g/γ_d)²
// with g the incremental gain evaluate_gain computes from the disturbed run and a separate run
// without the input (a second formulation).
BOOST_AUTO_TEST_CASE(incremental_gain_objective_matches_the_gain_of_two_runs) {
  ClosedLoopSubject s = subject("hinf1");
  s.objective = Objective::kIncrementalGain;
  const ClosedLoopResponse sys(s, basis());
  Eigen::VectorXd c(6);
  c << 0.5, -0.3, 0.8, 0.2, 0.6, -0.4;
  const double rho = sys.ratio(c);

  const Scenario sc = load_scenario("planar2-wall");
  ScenarioSetup setup = build_setup(sc);
  setup.options.T = 2.0;
  setup.options.output_rate = 10.0;
  const DisturbanceSpec d = sys.disturbance(c);
  auto run = [&](const DisturbanceSpec& spec) {
    const ClosedLoopSpec loop =
        make_closed_loop(sc, setup, ControllerRequest{ControllerKind::kHinf1, ActuatorKind::kDeadzone,
                                                      false, make_exogenous(spec, setup)});
    Simulator sim(loop, setup.options);
    return std::make_pair(sim.run(setup.q0, setup.qd0), loop.law);
  };
  const auto [with, law] = run(d);
  const auto [without, law0] = run(DisturbanceSpec{});
  BOOST_REQUIRE(!with.stopped_early && !without.stopped_early);
  const gain::ClosedLoopGain g = gain::evaluate_gain(with, law->adaptive()->design(), d, &without);
  const gain::ExogenousChannel& w = g.exogenous.at(0);
  BOOST_REQUIRE(w.incremental_gain.has_value());
  BOOST_TEST(rho > 0.0);
  const double expected = std::pow(*w.incremental_gain / w.gamma, 2);
  // the same arithmetic on independent runs: rtol-level agreement
  BOOST_TEST(rho == expected, boost::test_tools::tolerance(1e-6));
  ClosedLoopSubject two = subject("hinf1");
  two.objective = Objective::kIncrementalGain;
  two.channels = {ExoChannel::kTorque, ExoChannel::kForce};
  BOOST_CHECK_THROW(ClosedLoopResponse(two, basis()), ConfigError);
}

// Issue 17: a search run reuses its thread's set-up (closed loop, law, Simulator) and is reset by
// every run, so its ρ is the ρ of a fresh set-up bit for bit whatever ran on the workspace before:
// a stopping run (the 8 N m torque above, certified stop at 4/3 s), a plain run and the first
// again. Were any state (the force loop's continuation, the law's states, the previous
// disturbance's breakpoints) carried over, the repeat would differ in the last digits.
BOOST_AUTO_TEST_CASE(a_reused_workspace_gives_the_fresh_set_ups_ratio) {
  const ClosedLoopResponse sys(subject("hinf2"), basis());
  Eigen::VectorXd stopping = Eigen::VectorXd::Zero(6), plain(6), other(6);
  stopping[4] = 8.0 * std::sqrt(2.0 / 3.0);
  plain << 0.5, -0.3, 0.8, 0.2, 0.6, -0.4;
  other << -0.4, 0.2, 0.1, 0.5, -0.2, 0.3;
  const auto ws = sys.make_workspace();
  for (const Eigen::VectorXd* c : {&plain, &stopping, &other, &plain, &other}) {
    const double reused = sys.ratio(*c, *ws);
    const double fresh = sys.ratio(*c);
    BOOST_TEST(reused > 0.0);
    BOOST_TEST(reused == fresh);  // bit-identical
  }
}

// The search's runs record at 10 Hz without root counts (closed_loop_response.h); its objective
// reads the accounting integrals at the horizon, which recording does not change: the same
// disturbance run with the scenario's own settings (100 Hz, a root count every 10th sample) scores
// the same ρ to the integration tolerance. The recorded solves re-seed the force loop's Newton
// start, so the two step sequences differ at round-off: rtol = 1e-8 leaves 1e-6 relative.
BOOST_AUTO_TEST_CASE(search_recording_leaves_the_objective_unchanged) {
  for (const char* c : {"hinf1", "hinf2"}) {
    BOOST_TEST_CONTEXT(c) {
      const ClosedLoopResponse sys(subject(c), basis());
      BOOST_TEST(sys.run_options().root_count_every == 0);
      BOOST_TEST(sys.run_options().output_rate == 10.0);
      Eigen::VectorXd coeff(6);
      coeff << 0.5, -0.3, 0.8, 0.2, 0.6, -0.4;
      const double rho = sys.ratio(coeff);

      const Scenario sc = load_scenario("planar2-wall");
      ScenarioSetup full = build_setup(sc);
      full.options.T = 2.0;
      BOOST_REQUIRE(full.options.output_rate > 10.0);  // the scenario records more
      BOOST_REQUIRE(full.options.root_count_every > 0);
      const DisturbanceSpec d = sys.disturbance(coeff);
      const ClosedLoopSpec loop = make_closed_loop(
          sc, full, ControllerRequest{c, "deadzone", false, make_exogenous(d, full)});
      Simulator sim(loop, full.options);
      const Trajectory tr = sim.run(full.q0, full.qd0);
      BOOST_REQUIRE(!tr.stopped_early);
      BOOST_TEST(tr.rows.size() > 10 * 2 + 1);
      const gain::ClosedLoopGain g =
          gain::evaluate_gain(tr, loop.law->adaptive()->design(), d, nullptr);
      BOOST_TEST(rho > 0.0);
      BOOST_TEST(rho == g.scale * g.scale, boost::test_tools::tolerance(1e-6));
    }
  }
}

// With more threads than starts the finite-difference gradient's simulations are spread over the
// evaluator's threads; each is a pure function of its c, so the gradient, and an MMA search that
// uses it, are bit-identical on 1 and 2 threads. The gradient itself is checked against a
// central difference of ratio() taken here (a second formulation of the same quotient).
BOOST_AUTO_TEST_CASE(parallel_finite_difference_gradient_is_thread_independent) {
  const ClosedLoopResponse sys(subject("hinf2"), basis());
  Eigen::VectorXd c(6);
  c << 0.5, -0.3, 0.8, 0.2, 0.6, -0.4;
  const auto one = sys.make_evaluator(1);
  const auto two = sys.make_evaluator(2);
  Eigen::VectorXd g1(6), g2(6);
  const Response r1 = one->evaluate(c, &g1);
  const Response r2 = two->evaluate(c, &g2);
  BOOST_TEST(r1.total() == r2.total());
  BOOST_TEST((g1.array() == g2.array()).all());
  const double h = sys.subject().fd_step * c.norm();
  Eigen::VectorXd cp = c;
  cp[2] += h;
  const double fp = cp.squaredNorm() * sys.ratio(cp);
  cp[2] = c[2] - h;
  const double fm = cp.squaredNorm() * sys.ratio(cp);
  BOOST_TEST(g1[2] == (fp - fm) / (2.0 * h));

  SearchOptions o;
  o.algorithm = Algorithm::kMma;
  o.starts = 1;
  o.budget_evaluations = 3;
  o.seed = 7;
  o.energy = 10.0;
  o.threads = 1;
  const SearchSummary s1 = search_worst_case(sys, o);
  o.threads = 2;
  const SearchSummary s2 = search_worst_case(sys, o);
  BOOST_TEST(s1.ratio == s2.ratio);
  BOOST_TEST((s1.coefficients.array() == s2.coefficients.array()).all());
}
