#define BOOST_TEST_MODULE controllers
// Acceptance of issue 5 on the reference scenario planar2-wall (continuous mode, rtol 1e-8,
// atol 1e-10, T = 20 s), and the controllers' own identities at single instants.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <map>
#include <memory>

#include "common/test_utils.h"
#include "hinfcon/common/error.h"
#include "hinfcon/control/adaptive_law.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

struct RunResult {
  Trajectory traj;
  double tail_theta_rms = 0.0, tail_lambda_rms = 0.0;
};

RunResult run(const std::string& controller, const std::string& actuator, double T = 20.0,
              double tol_scale = 1.0, double y0 = 0.10) {
  Scenario sc = load_scenario("planar2-wall");
  sc.start.path_parameter = y0;
  ScenarioSetup st = build_setup(sc);
  st.options.T = T;
  st.options.rtol *= tol_scale;
  st.options.atol *= tol_scale;
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{controller, actuator, false}),
                st.options);
  RunResult r;
  r.traj = sim.run(st.q0, st.qd0);
  const Trajectory& tr = r.traj;
  double se = 0.0, sl = 0.0;
  long cnt = 0;
  for (const auto& row : tr.rows) {
    if (row[0] < 0.75 * T) continue;
    se += std::pow(row[tr.column("theta_err1")], 2) + std::pow(row[tr.column("theta_err2")], 2);
    sl += std::pow(row[tr.column("lambda1")] - row[tr.column("lambda_d1")], 2);
    ++cnt;
  }
  if (cnt) {
    r.tail_theta_rms = std::sqrt(se / cnt);
    r.tail_lambda_rms = std::sqrt(sl / cnt);
  }
  return r;
}

// A short run of a modified reference scenario on the dead-zone actuator.
Trajectory run_short(const Scenario& sc, const std::string& controller, double T) {
  ScenarioSetup st = build_setup(sc);
  st.options.T = T;
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{controller, "deadzone", false}),
                st.options);
  return sim.run(st.q0, st.qd0);
}

double max_of(const Trajectory& tr, const std::string& c) {
  double m = -INFINITY;
  for (double v : tr.series(c)) m = std::max(m, v);
  return m;
}

// One run per (controller, actuator), shared by the test cases.
const RunResult& cached(const std::string& c, const std::string& a) {
  static std::map<std::string, RunResult> cache;
  const std::string key = c + "/" + a;
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, run(c, a)).first;
  return it->second;
}

}  // namespace

// The energy balance is an identity, so E(t) is integration error: measured at rtol 1e-8 it is
// 2.3e-9 (adaptive, ideal) to 1.24e-8 (adaptive, dead-zone), moving by 2–3x as rounding changes
// the step sequence, and it falls to about 2e-9 at rtol 1e-9 (the test below). Issue 5's bound of
// 1e-8 at rtol 1e-8 was below that spread; the decision (issue 14): the bound at rtol 1e-8 is
// 2e-8, the integration error of that tolerance, and the sharp check is its fall under tighter
// tolerances (energy_balance_error_shrinks_with_the_tolerance, and the report's dissipation
// experiment at 100x tighter tolerances).
constexpr double kEnergyBalanceTol = 2e-8;

BOOST_AUTO_TEST_CASE(energy_balance_is_at_integration_error_level) {
  for (const auto& [c, a] : std::vector<std::pair<std::string, std::string>>{
           {"adaptive", "ideal"}, {"adaptive", "deadzone"}, {"adaptive-inverse", "deadzone"},
           {"hinf1", "deadzone"}, {"hinf2", "deadzone"}}) {
    const Trajectory& tr = cached(c, a).traj;
    BOOST_TEST_CONTEXT(c << " on " << a) {
      BOOST_TEST(!tr.stopped_early, tr.stop_message);
      BOOST_TEST(tr.max_abs("energy_balance") <= kEnergyBalanceTol);
      BOOST_TEST(tr.max_abs("psi1") <= 1e-9);
      BOOST_TEST(tr.max_abs("loop_residual") <= 1e-10);
    }
  }
}

BOOST_AUTO_TEST_CASE(dissipation_inequalities_hold) {
  // (42) adaptive on the ideal actuator; (79), (96), (107) with the dead-zone.
  for (const auto& [c, a] : std::vector<std::pair<std::string, std::string>>{
           {"adaptive", "ideal"}, {"adaptive-inverse", "deadzone"}, {"hinf1", "deadzone"},
           {"hinf2", "deadzone"}}) {
    BOOST_TEST_CONTEXT(c << " on " << a) {
      BOOST_TEST(max_of(cached(c, a).traj, "dissipation_residual") <= 1e-8);
    }
  }
}

BOOST_AUTO_TEST_CASE(uncompensated_deadzone_breaks_42_and_compensation_matters) {
  // Section III on a dead-zone: σᵀ(τ − τ_d) enters V̇1, so (42) fails (a result, not a bug), and the
  // adaptive inverse tracks the force clearly better.
  const RunResult& plain = cached("adaptive", "deadzone");
  const RunResult& comp = cached("adaptive-inverse", "deadzone");
  BOOST_TEST(max_of(plain.traj, "dissipation_residual") > 1e-3);
  BOOST_TEST(comp.tail_lambda_rms < 0.5 * plain.tail_lambda_rms,
             "lambda tail rms: inverse " << comp.tail_lambda_rms << " vs plain "
                                         << plain.tail_lambda_rms);
}

BOOST_AUTO_TEST_CASE(halving_tolerances_moves_tail_metrics_by_less_than_one_percent) {
  const RunResult& a = cached("hinf2", "deadzone");
  const RunResult b = run("hinf2", "deadzone", 20.0, 0.5);
  BOOST_TEST(std::abs(a.tail_theta_rms - b.tail_theta_rms) <= 0.01 * a.tail_theta_rms);
  BOOST_TEST(std::abs(a.tail_lambda_rms - b.tail_lambda_rms) <= 0.01 * a.tail_lambda_rms);
}

BOOST_AUTO_TEST_CASE(hinf1_refuses_violated_91) {
  Scenario sc = load_scenario("planar2-wall");
  sc.controller.gamma_hinf1[0] = 0.9;  // γ1² = 0.81 ≤ (1 + α)/2 = 1
  const ScenarioSetup st = build_setup(sc);
  BOOST_CHECK_EXCEPTION(make_closed_loop(sc, st, ControllerRequest{"hinf1", "deadzone", false}),
                        ConfigError, [](const ConfigError& e) {
                          return std::string(e.what()).find("(91)") != std::string::npos;
                        });
  BOOST_CHECK_NO_THROW(make_closed_loop(sc, st, ControllerRequest{"hinf1", "deadzone", true}));
}

BOOST_AUTO_TEST_CASE(energy_balance_error_shrinks_with_the_tolerance) {
  // Integration error, not a modelling error: ten times tighter tolerances, about five times
  // smaller E (measured 1.24e-8 → 2.1e-9 for adaptive on the dead-zone).
  const RunResult tight = run("adaptive", "deadzone", 20.0, 0.1);
  BOOST_TEST(tight.traj.max_abs("energy_balance") <= 5e-9);
}

BOOST_AUTO_TEST_CASE(large_initial_error_keeps_the_physical_root_here) {
  // paper/NOTES.md expects the continuous-time loop of the H∞ laws to fold at t ≈ 0.02 s from
  // y(0) = 0.20. Here it does not: the loop has a second (spurious) root at t = 0, and the
  // physical root's slope det dF/dλ dips to about 2.7 near t = 0.05 s and recovers. This test
  // records that finding; the fold detector itself is tested in sim/test_simulator.cpp.
  for (const char* c : {"hinf1", "hinf2"}) {
    const RunResult r = run(c, "deadzone", 1.0, 1.0, 0.20);
    const Trajectory& tr = r.traj;
    BOOST_TEST_CONTEXT(c) {
      BOOST_TEST(!tr.stopped_early, tr.stop_message);
      BOOST_TEST(tr.rows.front()[tr.column("loop_roots")] == 2.0);
      double slope_min = INFINITY;
      for (double v : tr.series("loop_slope")) slope_min = std::min(slope_min, v);
      BOOST_TEST(slope_min > 1.0);
      BOOST_TEST(slope_min < 4.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(torque_jacobian_matches_central_differences) {
  // The force loop's Newton solve uses the law's own ∂τ/∂λ (adaptive_law.h). Checked against
  // central differences of torque() at generic instants (the start state with θ¹, θ̇¹, μ and the
  // estimates moved off their initial values). Step h = 1e-4 (1 + |λ|): the truncation error
  // h²/6 |τ'''| and the rounding error ε|τ|/h are both below 1e-9 of |∂τ/∂λ| here, so 1e-6
  // relative leaves a wide margin and still catches any missing term of the chain.
  constexpr double kRelTol = 1e-6;
  for (const auto& [c, a] : std::vector<std::pair<std::string, std::string>>{
           {"adaptive", "ideal"}, {"adaptive", "deadzone"}, {"adaptive-inverse", "deadzone"},
           {"hinf1", "deadzone"}, {"hinf2", "deadzone"}}) {
    Scenario sc = load_scenario("planar2-wall");
    ScenarioSetup st = build_setup(sc);
    Simulator sim(make_closed_loop(sc, st, ControllerRequest{c, a, false}), st.options);
    const ClosedLoop& cl = sim.closed_loop();
    const Partition& P = st.partition;
    const int r = static_cast<int>(P.independent.size());
    Eigen::VectorXd y(sim.state_size());
    for (int j = 0; j < r; ++j) {
      y[j] = st.q0[P.independent[j]];
      y[r + j] = st.qd0[P.independent[j]];
    }
    Measurement m0;
    m0.q = st.q0;
    m0.qd = st.qd0;
    st.constraint->evaluate(st.q0, st.qd0, m0.c);
    lagrangian_basis(P, m0.c, m0.L, m0.L_dot);
    cl.initial_states(m0, y.data() + 2 * r);
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::VectorXd yk = y;
      for (int j = 0; j < r; ++j) {
        yk[j] += 0.01 * (trial + 1);
        yk[r + j] += 0.1 * (trial + 1);
      }
      for (int k = 2 * r; k < yk.size() - 6; ++k)  // μ and the estimates (not the accounting)
        yk[k] = yk[k] * (1.0 + 0.02 * (trial + 1)) + 0.005 * (k % 3);
      sim.set_continuation(st.q0);
      Simulator::Instant in = sim.make_instant();
      sim.solve_instant(0.3 * (trial + 1), yk.data(), in);
      Vec tau;
      MatNC dtau;
      BOOST_TEST_CONTEXT(c << " on " << a << ", trial " << trial) {
        BOOST_REQUIRE(cl.torque(in, in.lambda, tau, &dtau, false));
        // The τ of the derivative's evaluation against τ of a fresh instant: a new workspace,
        // prepared from scratch on the same state, shares nothing with `in` (it used to be
        // compared with a second read of the same cached evaluation, which could not fail).
        Simulator::Instant fresh = sim.make_instant();
        fresh.m = in.m;
        cl.prepare(fresh, yk.data() + 2 * r);
        Vec tau_ref;
        cl.torque(fresh, in.lambda, tau_ref, nullptr, false);
        BOOST_TEST((tau - tau_ref).cwiseAbs().maxCoeff() == 0.0);
        const int mc = static_cast<int>(in.lambda.size());
        MatNC fd(tau.size(), mc);
        for (int j = 0; j < mc; ++j) {
          const double h = 1e-4 * (1.0 + std::abs(in.lambda[j]));
          VecC lp = in.lambda, lm = in.lambda;
          lp[j] += h;
          lm[j] -= h;
          Vec tp, tm;
          cl.torque(in, lp, tp, nullptr, false);
          cl.torque(in, lm, tm, nullptr, false);
          fd.col(j) = (tp - tm) / (2.0 * h);
        }
        // The split regressor Ω1⁰ + Σ Δλ_j Ω1ʲ of prepare() against the regressor (36) evaluated
        // directly at the instant's ν̇ and ν (independent of the split; 1e-12: rounding of the
        // split's two regressor calls and products, on entries of order 10).
        const AdaptiveLaw* ac = cl.law().adaptive();
        BOOST_REQUIRE(ac);
        const ControllerSignals sig = ac->evaluate(in.m, in.lambda);
        Regressor direct;
        st.robot->regressor(in.m.q, in.m.qd, sig.nu_dot, sig.nu, direct);
        BOOST_TEST((sig.Omega1 - direct).cwiseAbs().maxCoeff() <=
                   1e-12 * std::max(1.0, direct.cwiseAbs().maxCoeff()));
        const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
        BOOST_TEST((dtau - fd).cwiseAbs().maxCoeff() <= kRelTol * scale,
                   "analytic " << dtau.transpose() << " vs central differences "
                               << fd.transpose());
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(a_fold_on_the_trajectory_stops_the_run_at_its_time) {
  // hinf1 with K_R = 320 I: the loop's physical root vanishes at t ≈ 1.76 ms. Every trial stage
  // beyond the fold fails recoverably, so without a smallest step (SimOptions::min_step) the
  // accepted steps shrank towards it for ever; now the run stops there with the fold's message.
  Scenario sc = load_scenario("planar2-wall");
  sc.controller.K_R = 320.0 * Eigen::MatrixXd::Identity(2, 2);
  const Trajectory tr = run_short(sc, "hinf1", 0.01);
  BOOST_TEST(tr.stopped_early);
  BOOST_TEST(tr.stop_message.find("force loop") != std::string::npos, tr.stop_message);
  BOOST_TEST(tr.stop_time > 1.5e-3);
  BOOST_TEST(tr.stop_time < 2.0e-3);
}

BOOST_AUTO_TEST_CASE(a_failed_chord_solve_falls_back_to_newton_and_the_run_goes_on) {
  // adaptive-inverse with K = 320 I: at t = 3.38 ms the simulator's fast loop solve (chord steps
  // from the secant-predicted start, simulator.cpp) does not converge in its 8 steps; full Newton
  // from the last root finds the physical root there. Without the fallback the run stopped at
  // 3.38 ms as a "fold" (seen when the fallback is removed); the loop has a root all along.
  Scenario sc = load_scenario("planar2-wall");
  sc.controller.K = 320.0 * Eigen::MatrixXd::Identity(2, 2);
  const double T = 0.02;
  const Trajectory tr = run_short(sc, "adaptive-inverse", T);
  BOOST_TEST(!tr.stopped_early, tr.stop_message);
  BOOST_TEST(tr.rows.back()[0] == T);
  BOOST_TEST(tr.max_abs("loop_residual") <= 1e-10);
  double slope_min = INFINITY;
  for (double v : tr.series("loop_slope")) slope_min = std::min(slope_min, v);
  BOOST_TEST(slope_min > 0.0);  // the physical branch (NOTES: Theorem 1, condition 3)
}

BOOST_AUTO_TEST_CASE(recorded_inputs_are_right_continuous_at_the_lambda_d_step) {
  // planar2-wall: λ_d = −5 N on [0, 10) s and −8 N from 10 s. The samples of the step that ends
  // at the jump but lie before it once saw the new value (−8 N at t = 9.99 s on the hinf2
  // reference run). At 1 kHz output every step (about 4 ms) holds samples, so the last one does.
  Scenario sc = load_scenario("planar2-wall");
  ScenarioSetup st = build_setup(sc);
  st.options.T = 10.05;
  st.options.output_rate = 1000.0;
  st.options.root_count_every = 0;
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{"hinf2", "deadzone", false}),
                st.options);
  const Trajectory tr = sim.run(st.q0, st.qd0);
  BOOST_REQUIRE(!tr.stopped_early);
  const int it = tr.column("t"), il = tr.column("lambda_d1");
  int before = 0;
  for (const auto& row : tr.rows) {
    if (row[it] > 9.9505 && row[it] < 10.0) ++before;
    BOOST_TEST_CONTEXT("t = " << row[it]) { BOOST_TEST(row[il] == (row[it] < 10.0 ? -5.0 : -8.0)); }
  }
  BOOST_TEST(before == 49);  // the samples 9.951 … 9.999 s
}
