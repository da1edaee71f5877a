#define BOOST_TEST_MODULE dae_crosscheck
// Issue 5: "an independent second formulation inside the tests agrees on θ and λ to 1e-6 over
// the run". The Simulator (coordinate partitioning: θ¹, θ̇¹, z on CVODES Adams; θ² by Newton on
// Ψ = 0; the force loop F(λ) = 0 by Newton at every evaluation) against the index-1 DAE in the
// full coordinates on IDAS (BDF; λ an unknown of the corrector, no separate loop solve; kinks
// located by IDAS's own root finder): tests/sim/dae_closed_loop.h. Both run the same law object
// on the reference scenario planar2-wall, and are compared at the Simulator's 100 Hz outputs.
#include <boost/test/unit_test.hpp>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/control/factory.h"
#include "hinfcon/robot/planar2.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"
#include "sim/dae_closed_loop.h"

using namespace hinfcon;
using hinfcon::test::DaeOptions;
using hinfcon::test::DaeResult;
using hinfcon::test::run_dae;

namespace {

// Horizon: the reference run's T = 20 s, so "over the run" is literal: the start transient
// (y(0) = 0.10 vs y_d(0) = 0; time constants 1/Λ = 0.2 s, 1/κ = 0.05 s), ten periods of
// y_d = 0.25 sin(πt), the λ_d step at 10 s and all 40 dead-zone kinks of hinf2. Both formulations
// together take about 0.3 s (adaptive) and 1.5 s (hinf2) here, so the test stays at a few
// seconds; a 4 s horizon would cut that by five but leave out the λ_d step and the late part of
// the run, where the DAE's drift is largest.
constexpr double kHorizon = 20.0;
// Both integrators at rtol 1e-10, atol 1e-12, two decades tighter than the reference runs
// (1e-8/1e-10), so that each side's global error is far below the comparison tolerance.
// Measured over 20 s: the Simulator at 1e-10 is within 5e-10 rad / 4.5e-9 N of itself at 1e-12;
// the DAE is the less accurate side (its unstabilised drift |Ψ| reaches 6e-8 m), and the two
// differ by ≤ 9e-8 (θ) and ≤ 2.3e-8 (λ), falling about tenfold per decade of tolerance
// (convergence to one solution, not a shared bias). At the reference 1e-8 the DAE's drift alone
// (1.8e-6 m) exceeds the agreement tolerance, which is why neither side runs there.
constexpr double kRtol = 1e-10, kAtol = 1e-12;
// Issue 5's acceptance: θ (rad) and λ (N) agree to 1e-6, absolute, at every common output time.
constexpr double kAgreeTol = 1e-6;
// Drift of the unstabilised DAE: |Ψ| (m) and |Jθ̇| (m/s) at the outputs, the accumulated
// integration error of θ and θ̇ (measured ≤ 6.1e-8 and ≤ 4.8e-9 over 20 s). 2e-7 keeps it a
// factor 5 below the agreement tolerance, so drift cannot decide the comparison.
constexpr double kDriftTol = 2e-7;
// Consistency of every (re)start of the DAE: |F| (N·m, m/s², rates of z) at IDACalcIC's values,
// measured ≤ 1.3e-11; 1e-10 still means λ and θ̈ consistent to ~1e-10.
constexpr double kIcResidualTol = 1e-10;
// Two event times of one kink agree to the state agreement divided by |dg/dt| (measured
// ≤ 1e-8 s); 1e-6 s is far below the 10 ms between outputs.
constexpr double kEventTimeTol = 1e-6;

struct Case {
  std::string controller, actuator;
  double T = kHorizon, rtol = kRtol, atol = kAtol;
  // When set, replaces the plant's link-2 mass in the DAE only (the comparison must notice).
  double dae_m2_scale = 1.0;
  // When > 0, λ_d steps at this time instead of at 10 s.
  double lambda_step_time = -1.0;
};

struct Comparison {
  double theta = 0.0, lambda = 0.0, theta_dot = 0.0;  // max |DAE − ODE| over common times
  double t_theta = 0.0, t_lambda = 0.0;
  size_t samples = 0;
  Trajectory ode;
  DaeResult dae;
  std::vector<std::pair<double, int>> ode_crossings;  // (output time after it, joint) of u − b
  double ode_wall = 0.0, dae_wall = 0.0;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Comparison compare(const Case& k) {
  Scenario sc = load_scenario("planar2-wall");
  if (k.lambda_step_time > 0.0) sc.task.lambda_d.time.back() = k.lambda_step_time;
  ScenarioSetup st = build_setup(sc);
  st.options.T = k.T;
  st.options.rtol = k.rtol;
  st.options.atol = k.atol;
  st.options.root_count_every = 0;  // a grid scan of the loop for the summary, not needed here
  const ClosedLoopSpec loop =
      make_closed_loop(sc, st, ControllerRequest{k.controller, k.actuator, false});

  Comparison c;
  auto w0 = std::chrono::steady_clock::now();
  Simulator sim(loop, st.options);
  c.ode = sim.run(st.q0, st.qd0);
  c.ode_wall = seconds_since(w0);
  BOOST_REQUIRE_MESSAGE(!c.ode.stopped_early, c.ode.stop_message);

  // The DAE starts from the same θ(0), θ̇(0), which must already be consistent (the reference
  // start is on the wall at rest), so neither side's start-up projection enters.
  {
    ConstraintEval e;
    st.constraint->evaluate(st.q0, st.qd0, e);
    BOOST_REQUIRE(e.psi.lpNorm<Eigen::Infinity>() <= 1e-14);
    BOOST_REQUIRE((e.J * st.qd0).lpNorm<Eigen::Infinity>() <= 1e-14);
  }
  std::shared_ptr<const RobotModel> robot = st.robot;
  if (k.dae_m2_scale != 1.0) {
    Planar2Params p = sc.robot.planar2;
    p.m2 *= k.dae_m2_scale;
    robot = std::make_shared<const Planar2Arm>(p);
  }
  DaeOptions dopt;
  dopt.rtol = k.rtol;
  dopt.atol = k.atol;
  const int ct = c.ode.column("t");
  for (size_t i = 1; i < c.ode.rows.size(); ++i) dopt.out_times.push_back(c.ode.rows[i][ct]);
  w0 = std::chrono::steady_clock::now();
  Plant dae_plant = loop.plant;  // the DAE's plant: the same, or with link 2 heavier
  dae_plant.robot = robot;
  const ClosedLoop dae_loop(dae_plant, *loop.law, loop.exogenous);
  c.dae = run_dae(dae_loop, st.q0, st.qd0, dopt);
  c.dae_wall = seconds_since(w0);

  BOOST_REQUIRE_EQUAL(c.dae.samples.size(), c.ode.rows.size());
  const int n = st.robot->dof(), m = st.constraint->num_constraints();
  const int cq = c.ode.column("theta1"), cqd = c.ode.column("theta_dot1"),
            cl = c.ode.column("lambda1");
  for (size_t i = 0; i < c.ode.rows.size(); ++i) {
    const auto& row = c.ode.rows[i];
    const auto& s = c.dae.samples[i];
    BOOST_REQUIRE_SMALL(s.t - row[ct], 1e-13);
    for (int j = 0; j < n; ++j) {
      const double dq = std::abs(s.q[j] - row[cq + j]);
      if (dq > c.theta) c.theta = dq, c.t_theta = s.t;
      c.theta_dot = std::max(c.theta_dot, std::abs(s.qd[j] - row[cqd + j]));
    }
    for (int j = 0; j < m; ++j) {
      const double dl = std::abs(s.lambda[j] - row[cl + j]);
      if (dl > c.lambda) c.lambda = dl, c.t_lambda = s.t;
    }
  }
  c.samples = c.ode.rows.size();
  // Kinks seen by the Simulator: sign changes of u_i − b_ri, u_i − b_li between its outputs.
  if (k.actuator == "deadzone") {
    const DeadzoneSpec& dz = *sc.actuator.deadzone;
    for (int j = 0; j < n; ++j) {
      const auto u = c.ode.series("u" + std::to_string(j + 1));
      for (size_t i = 1; i < u.size(); ++i)
        for (double b : {dz.b_r[j], dz.b_l[j]})
          if ((u[i] > b) != (u[i - 1] > b)) c.ode_crossings.emplace_back(c.ode.rows[i][ct], j);
    }
  }
  std::string et;
  for (double te : c.dae.event_times) et += " " + std::to_string(te);
  BOOST_TEST_MESSAGE(k.controller
                     << " on " << k.actuator << ", T = " << k.T << ", rtol " << k.rtol
                     << ", atol " << k.atol << ": max|dtheta| = " << c.theta << " (t = "
                     << c.t_theta << "), max|dlambda| = " << c.lambda << " (t = " << c.t_lambda
                     << "), max|dtheta_dot| = " << c.theta_dot << "; DAE |psi| " << c.dae.psi_max
                     << ", |J qd| " << c.dae.psi_dot_max << ", IC residual "
                     << c.dae.ic_residual_max << "; events ODE " << c.ode.stats.events
                     << " (grid crossings " << c.ode_crossings.size() << "), DAE "
                     << c.dae.events << " at" << et << "; steps ODE " << c.ode.stats.steps
                     << " (rhs " << c.ode.stats.rhs_evals << "), DAE " << c.dae.steps << " (res "
                     << c.dae.res_evals << ", jac " << c.dae.jac_evals << "); wall ODE "
                     << c.ode_wall << " s, DAE " << c.dae_wall << " s");
  return c;
}

void check_agreement(const Comparison& c, const Case& k) {
  BOOST_TEST(c.theta <= kAgreeTol, "max |theta_DAE - theta_ODE| = " << c.theta << " rad at t = "
                                                                    << c.t_theta);
  BOOST_TEST(c.lambda <= kAgreeTol, "max |lambda_DAE - lambda_ODE| = " << c.lambda
                                                                       << " N at t = "
                                                                       << c.t_lambda);
  BOOST_TEST(c.dae.psi_max <= kDriftTol);
  BOOST_TEST(c.dae.psi_dot_max <= kDriftTol);
  BOOST_TEST(c.dae.ic_residual_max <= kIcResidualTol);
  BOOST_TEST(c.samples == static_cast<size_t>(std::lround(k.T * 100)) + 1);  // 100 Hz, both ends
}

// Every kink the Simulator's outputs show (a sign change of u − b between two outputs) is one
// DAE event in that output interval, and the DAE has no other events: both formulations see the
// same non-smooth points. (The Simulator's own event count is not compared: it reports one kink
// many times over, at times a few 1e-15 s apart, restarting CVODES each time — 129 events for
// these 40 kinks at rtol 1e-10, 76 of them for the first kink alone.)
void check_kinks(const Comparison& c) {
  BOOST_TEST(!c.ode_crossings.empty());
  BOOST_TEST(c.dae.events == static_cast<long>(c.ode_crossings.size()));
  for (const auto& [t_after, joint] : c.ode_crossings) {
    int hits = 0;
    for (double te : c.dae.event_times)
      if (te > t_after - 0.01 - kEventTimeTol && te <= t_after + kEventTimeTol) ++hits;
    BOOST_TEST(hits >= 1, "no DAE event in the output interval ending at t = "
                              << t_after << " (joint " << joint + 1 << ")");
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(adaptive_on_the_ideal_actuator) {
  const Case k{"adaptive", "ideal"};
  const Comparison c = compare(k);
  check_agreement(c, k);
  BOOST_TEST(c.ode.stats.events == 0);  // an ideal actuator has no kinks
  BOOST_TEST(c.dae.events == 0);
}

BOOST_AUTO_TEST_CASE(hinf2_on_the_deadzone_with_kinks_located) {
  const Case k{"hinf2", "deadzone"};
  const Comparison c = compare(k);
  check_agreement(c, k);
  check_kinks(c);
  BOOST_TEST(c.ode.stats.restarts >= 1);  // the λ_d step at 10 s (and the kinks)
}

BOOST_AUTO_TEST_CASE(adaptive_inverse_with_an_early_lambda_d_step) {
  // A third controller, the adaptive inverse (Section V) on the dead-zone, on a short run with the
  // λ_d step moved from 10 s to 1.5 s, i.e. right after the start transient: λ, τ and θ̈ jump
  // there. The Simulator restarts and solves the loop afresh from λ_d (multiplier_guess at the new
  // input_time); the DAE stops, moves input_time and re-solves λ, y' by IDACalcIC.
  const Case k{"adaptive-inverse", "deadzone", 3.0, kRtol, kAtol, 1.0, 1.5};
  const Comparison c = compare(k);
  check_agreement(c, k);
  check_kinks(c);
  BOOST_TEST(c.ode.stats.restarts >= 1);
  // λ follows its desired step (α f̃ and κ f̃ in τ): a jump of about −3 N within one output.
  const auto lam = c.ode.series("lambda1");
  const size_t i = static_cast<size_t>(std::lround(1.5 * 100));
  BOOST_TEST(lam[i + 1] - lam[i - 1] < -1.0);
}

BOOST_AUTO_TEST_CASE(the_comparison_notices_a_small_plant_change) {
  // The test can fail: the same comparison with link 2's mass 0.1 % heavier in the DAE's plant
  // only (the law unchanged) breaks both agreement bounds within 1 s (measured max |Δθ| =
  // 1.2e-5 rad, max |Δλ| = 3.5e-5 N; 1e-4 gives 1.2e-6 and 3.5e-6). Perturbing the DAE's λ
  // instead, by feeding the law λ_d in place of the multiplier being solved, fails the cases
  // above by 1e-3 to 1.5e-2 rad and about 1 N; dropping J̇θ̇ from F4 lets Ψ drift to 0.85 m.
  const Case k{"adaptive", "ideal", 1.0, kRtol, kAtol, 1.0 + 1e-3};
  const Comparison c = compare(k);
  BOOST_TEST(c.theta > kAgreeTol, "max |dtheta| = " << c.theta);
  BOOST_TEST(c.lambda > kAgreeTol, "max |dlambda| = " << c.lambda);
}

