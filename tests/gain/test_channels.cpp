#define BOOST_TEST_MODULE exogenous_channels
// Issue 7, exogenous disturbance channels of the closed loop (control/exogenous.h) on the
// reference scenario planar2-wall (rtol 1e-8, atol 1e-10), and the gain evaluation
// (analysis/gain/closed_loop_gain.h).
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <memory>
#include <string>

#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/common/error.h"
#include "hinfcon/control/exogenous.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

// The energy balance is an identity, so E(t) is integration error. Measured at rtol 1e-8 over
// T = 3 s with one channel on: 4.5e-9 … 2.1e-8 (hinf1, hinf2; torque, force, velocity; the
// undisturbed runs of tests/control spread 2.3e-9 … 1.24e-8); bound 4e-8, twice the largest.
constexpr double kEnergyBalanceTol = 4e-8;
// D(t) ≤ 0 up to integration error (tests/control uses the same 1e-8).
constexpr double kDissipationTol = 1e-8;
// An accounting integral ∫‖w‖² is an ODE state under the integrator's error control (rtol 1e-8
// per step, about 1e3 steps over 3 s): measured relative error 5.6e-9 … 1.2e-8; bound 1e-7.
// A small integral (the velocity channel's, 3.3e-4) is held by atol = 1e-10 instead (rtol |y| is
// 3e-12 there): its absolute error was below 3.3e-11 and became 3.5e-11 when a change of the
// loop solve moved CVODES's steps (rounding level); the bound adds 10 atol.
constexpr double kIntegralRelTol = 1e-7;
constexpr double kIntegralAbsTol = 1e-9;
// A zero disturbance changes the state vector's length (four accounting states more), hence
// CVODES's error norm and its steps: the physical signals then agree to integration error. At
// rtol 1e-8 over 3 s the largest difference in θ, λ, τ is measured at about 1e-8 … 1e-7 of their
// scale; 1e-6 (absolute, on O(1)…O(10) signals) is the bound. The torque passes the velocity
// through the high-gain stabilizer (v = −½R⁻¹σ, R⁻¹ ⪰ K_R = 20 I plus Ω1ᵀΩ1/γ²) and the dead-zone
// inverse's slope: its difference was measured at 1.2e-5 N m (hinf1, joint 1); bound 1e-4 N m.
constexpr double kZeroInputTol = 1e-6;
constexpr double kZeroInputTorqueTol = 1e-4;

struct Run {
  Trajectory traj;
  ClosedLoopSpec loop;
};

Run run(const std::string& controller, const std::string& spec, double T = 3.0,
        bool attach = true) {
  const Scenario sc = load_scenario("planar2-wall");
  ScenarioSetup st = build_setup(sc);
  st.options.T = T;
  st.options.root_count_every = 0;
  const DisturbanceSpec d = parse_disturbance_spec(spec);
  ControllerRequest req{controller, "deadzone", false, nullptr};
  if (attach) req.exogenous = std::make_shared<SpecExogenousInput>(d, 2, 1);
  Run r;
  r.loop = make_closed_loop(sc, st, req);
  Simulator sim(r.loop, st.options);
  r.traj = sim.run(st.q0, st.qd0);
  BOOST_REQUIRE_MESSAGE(!r.traj.stopped_early, r.traj.stop_message);
  return r;
}

double max_of(const Trajectory& tr, const std::string& c) {
  double m = -INFINITY;
  for (double v : tr.series(c)) m = std::max(m, v);
  return m;
}

double last(const Trajectory& tr, const std::string& c) { return tr.rows.back()[tr.column(c)]; }

}  // namespace

BOOST_AUTO_TEST_CASE(zero_disturbance_changes_nothing_at_an_instant) {
  // Bitwise: the same instant through the controller without and with an all-zero input on
  // every channel (the velocity channel recomputes L̇ at θ̇ + 0 with the same functions).
  const Scenario sc = load_scenario("planar2-wall");
  const ScenarioSetup st = build_setup(sc);
  const ClosedLoopSpec plain =
      make_closed_loop(sc, st, ControllerRequest{"hinf2", "deadzone", false});
  const ClosedLoopSpec zero = make_closed_loop(
      sc, st,
      ControllerRequest{"hinf2", "deadzone", false,
                        std::make_shared<SpecExogenousInput>(
                            parse_disturbance_spec(
                                "torque1:const(0);torque2:sine(0,1);force1:step(0,0.5);"
                                "velocity1:const(0);velocity2:pulse(0,0.1,0.2)"),
                            2, 1)});
  Simulator sa(plain, st.options), sb(zero, st.options);
  const ClosedLoop &la = sa.closed_loop(), &lb = sb.closed_loop();
  BOOST_TEST(lb.num_states() == la.num_states() + 4);
  const int r = 1;
  Eigen::VectorXd ya(sa.state_size()), yb(sb.state_size());
  Measurement m0;
  m0.q = st.q0;
  m0.qd = st.qd0;
  st.constraint->evaluate(m0.q, m0.qd, m0.c);
  lagrangian_basis(st.partition, m0.c, m0.L, m0.L_dot);
  la.initial_states(m0, ya.data() + 2 * r);
  lb.initial_states(m0, yb.data() + 2 * r);
  ya[0] = yb[0] = st.q0[st.partition.independent[0]] + 0.01;
  ya[1] = yb[1] = 0.3;  // a moving arm, so the velocity channel's path is exercised
  yb.head(ya.size()) = ya;
  sa.set_continuation(st.q0);
  sb.set_continuation(st.q0);
  Simulator::Instant ia = sa.make_instant(), ib = sb.make_instant();
  sa.solve_instant(0.05, ya.data(), ia);
  sb.solve_instant(0.05, yb.data(), ib);
  BOOST_TEST(ia.lambda[0] == ib.lambda[0]);
  for (int i = 0; i < 2; ++i) {
    BOOST_TEST(ia.tau[i] == ib.tau[i]);
    BOOST_TEST(ia.qdd[i] == ib.qdd[i]);
  }
  Eigen::VectorXd za(la.num_states()), zb(lb.num_states());
  la.rates(ia, za.data());
  lb.rates(ib, zb.data());
  for (int k = 0; k < za.size(); ++k) BOOST_TEST(za[k] == zb[k]);
  for (int k = 0; k < 4; ++k) BOOST_TEST(zb[za.size() + k] == 0.0);
}

BOOST_AUTO_TEST_CASE(zero_disturbance_changes_the_run_only_by_integration_error) {
  for (const char* c : {"hinf1", "hinf2"}) {
    const Run a = run(c, "none", 3.0, false);
    const Run b = run(c, "torque1:const(0);force1:const(0);velocity2:const(0)");
    BOOST_REQUIRE(a.traj.rows.size() == b.traj.rows.size());
    for (const char* col : {"theta1", "theta2", "lambda1", "tau1", "tau2", "int_z2", "int_d2"}) {
      double worst = 0.0;
      const auto sa = a.traj.series(col), sb = b.traj.series(col);
      for (size_t i = 0; i < sa.size(); ++i) worst = std::max(worst, std::abs(sa[i] - sb[i]));
      const double tol = col[0] == 't' && col[1] == 'a' ? kZeroInputTorqueTol : kZeroInputTol;
      BOOST_TEST_CONTEXT(c << " " << col) { BOOST_TEST(worst <= tol); }
    }
    BOOST_TEST(last(b.traj, "int_w_tau2") == 0.0);
    BOOST_TEST(last(b.traj, "int_pi_vel") == 0.0);
  }
}

BOOST_AUTO_TEST_CASE(energy_balance_stays_an_identity_with_each_channel) {
  for (const char* c : {"hinf1", "hinf2"})
    for (const char* spec : {"torque1:sine(2,0.5);torque2:step(1,1.5)", "force1:sine(3,1.3)",
                             "velocity1:sine(0.05,1);velocity2:pulse(0.03,0.5,1.5)"}) {
      const Run r = run(c, spec);
      BOOST_TEST_CONTEXT(c << " " << spec) {
        BOOST_TEST(r.traj.max_abs("energy_balance") <= kEnergyBalanceTol);
        BOOST_TEST(max_of(r.traj, "dissipation_residual") <= kDissipationTol);
      }
    }
}

BOOST_AUTO_TEST_CASE(a_newton_cycle_at_a_dead_zone_kink_is_resolved_inside_its_bracket) {
  // One of the worst-case search's disturbances (hinf1, pwc torques): at t = 0 Newton from
  // λ_d = −5 N steps to −5.3217 N, where G = λ − λ_plant(τ(λ)) has changed sign (G(−5) = +2.93 N,
  // G(−5.3217) = −0.51 N), then cycles between three iterates across the dead-zone's kinks.
  // The run used to stop there as a fold (counted as ρ = 0 by the search); the root inside the
  // bracket exists and is now found.
  const Run r = run("hinf1",
                    "torque1:pwc(0,2,1.008991453427473,1.927717610045614,0.7563395274891115,"
                    "-0.7594793730132614,-0.6994005601236839);torque2:pwc(0,2,-2.972147585171347,"
                    "2.0358246993850817,1.1278488034156755,-2.0877839634980817,0.1367232393625835)",
                    0.1);
  BOOST_TEST(!r.traj.stopped_early, r.traj.stop_message);
  const std::vector<double>& row0 = r.traj.rows.front();
  const double lam0 = row0[r.traj.column("lambda1")];
  BOOST_TEST(lam0 > -5.3218);
  BOOST_TEST(lam0 < -5.0);
  BOOST_TEST(row0[r.traj.column("loop_residual")] <= 1e-10);
  BOOST_TEST(row0[r.traj.column("loop_slope")] > 0.0);  // an upward crossing: the physical branch
}

BOOST_AUTO_TEST_CASE(channel_energy_matches_the_closed_form_of_a_sine) {
  // ∫₀ᵀ A² sin²(2πft + φ) dt = A² [T/2 − (sin(4πfT + 2φ) − sin 2φ)/(8πf)]
  const double A = 1.5, f = 0.7, ph = 0.3, T = 3.0;
  const double exact =
      A * A * (T / 2 - (std::sin(4 * kPi * f * T + 2 * ph) - std::sin(2 * ph)) / (8 * kPi * f));
  const std::string s = "(1.5,0.7,0.3)";
  for (const char* ch : {"torque2", "force1", "velocity1"}) {
    const Run r = run("hinf2", std::string(ch) + ":sine" + (ch[0] == 'v' ? "(0.015,0.7,0.3)" : s));
    const std::string col = ch[0] == 't' ? "int_w_tau2" : ch[0] == 'f' ? "int_w_force2" : "int_w_vel2";
    const double want = ch[0] == 'v' ? exact / 1e4 : exact;  // amplitude 0.015 = 1.5/100
    BOOST_TEST_CONTEXT(ch) {
      BOOST_TEST(std::abs(last(r.traj, col) - want) <= kIntegralRelTol * want + kIntegralAbsTol);
    }
  }
}

BOOST_AUTO_TEST_CASE(gain_evaluation_reads_the_integrated_inequality) {
  const Scenario sc = load_scenario("planar2-wall");
  const Run r = run("hinf2", "torque1:sine(2,0.5)");
  const Run ref = run("hinf2", "none", 3.0, false);
  const DisturbanceSpec d = parse_disturbance_spec("torque1:sine(2,0.5)");
  const gain::ClosedLoopGain g =
      gain::evaluate_gain(r.traj, r.loop.law->adaptive()->design(), d, &ref.traj);
  // Y from the columns; c² Σγ²W = Y − Π by definition of c; D(T) = Y − Π − Σγ²W.
  const double Y = last(r.traj, "int_z2") + last(r.traj, "storage") - r.traj.rows[0][r.traj.column("storage")];
  BOOST_TEST(std::abs(g.output_energy - Y) <= 1e-12 * std::abs(Y));
  BOOST_TEST(std::abs(g.scale * g.scale * g.weighted_energy - Y) <= 1e-12 * std::abs(Y));
  BOOST_TEST(std::abs(last(r.traj, "dissipation_residual") - (Y - g.weighted_energy)) <=
             kEnergyBalanceTol + 1e-12 * g.weighted_energy);
  BOOST_TEST(g.holds);
  BOOST_TEST(g.scale < 1.0);
  BOOST_REQUIRE(g.exogenous.size() == 1u);
  BOOST_TEST(g.exogenous[0].incremental_gain.has_value());
  // (107): γ1 weighs Φ̃1, γ2 weighs d (NOTES: Section VII renumbers)
  BOOST_TEST(g.channels.size() == 2u);
  BOOST_TEST(g.channels[1].name == "d");
  BOOST_TEST(g.channels[1].gamma == 1.0);
  BOOST_CHECK_THROW(
      gain::inequality_channels(*make_design(sc.controller, ControllerKind::kAdaptive)),
      ConfigError);
}

BOOST_AUTO_TEST_CASE(bad_disturbance_specs_are_clear_errors) {
  auto msg = [](const std::string& s) {
    try {
      parse_disturbance_spec(s);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  BOOST_TEST(msg("torq1:sine(1,1)").find("unknown channel") != std::string::npos);
  BOOST_TEST(msg("torque0:sine(1,1)").find("1-based") != std::string::npos);
  BOOST_TEST(msg("torque1:sine(1)").find("sine takes") != std::string::npos);
  BOOST_TEST(msg("torque1:wobble(1)").find("unknown disturbance kind") != std::string::npos);
  BOOST_TEST(msg("torque1:pulse(1,2,1)").find("end > start") != std::string::npos);
  BOOST_TEST(msg("torque1:step(1,x)").find("not a number") != std::string::npos);
  BOOST_TEST(parse_disturbance_spec("none").empty());
  BOOST_CHECK_THROW(SpecExogenousInput(parse_disturbance_spec("force2:const(1)"), 2, 1),
                    ConfigError);
  // round trip of the grammar
  const std::string s = "torque1:sine(0.5,1,0);force1:pwc(0,2,1,-1);velocity2:fourier(0,2,0,1,2)";
  BOOST_TEST(parse_disturbance_spec(s).spec() == s);
}

BOOST_AUTO_TEST_CASE(scenario_disturbance_table_is_read_and_checked) {
  std::string text = builtin_scenario_text("planar2-wall");
  const Scenario ok = parse_scenario(
      text + "\n[disturbance]\nterms = [{ channel = \"torque\", component = 2, kind = \"sine\", "
             "amplitude = 0.5, frequency = 1.0 }]\n",
      "t.toml", "t");
  BOOST_TEST(ok.disturbance.spec() == "torque2:sine(0.5,1,0)");
  const Scenario off = parse_scenario(
      text + "\n[disturbance]\nenabled = false\nterms = [{ channel = \"force\", component = 1, "
             "kind = \"step\", amplitude = 1, time = 2 }]\n",
      "t.toml", "t");
  BOOST_TEST(off.disturbance.empty());
  try {
    parse_scenario(text + "\n[disturbance]\nterms = [{ channel = \"force\", component = 2, kind "
                          "= \"const\", amplitude = 1 }]\n",
                   "t.toml", "t");
    BOOST_FAIL("expected a ConfigError");
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    BOOST_TEST(m.find("t.toml:") == 0u);
    BOOST_TEST(m.find("disturbance.terms[1].component") != std::string::npos);
  }
}
