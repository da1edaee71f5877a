#define BOOST_TEST_MODULE time_modes
// The sampled-data and force-sensor time modes (control/controller.h) on the reference scenario
// planar2-wall with hinf2 on the dead-zone: both converge to the continuous-mode run, their
// energy balance stays an identity, the large-error start runs through sampled, bad settings are
// refused. Horizon 2 s (two periods of y_d) to keep the suite short.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <map>
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

constexpr double kT = 2.0;

struct ModeRun {
  std::string controller = "hinf2";
  std::string mode = "continuous";
  double Ts = 1e-3, bandwidth = 2.0 * M_PI * 100.0;
  std::string sample_force = "solved";
  double y0 = 0.10, tol_scale = 1.0;
};

Trajectory simulate(const ModeRun& r) {
  Scenario sc = load_scenario("planar2-wall");
  sc.start.path_parameter = r.y0;
  sc.numerics.mode = parse_kind<TimeModeKind>(r.mode, "mode");
  sc.numerics.Ts = r.Ts;
  sc.numerics.sensor_bandwidth = r.bandwidth;
  sc.numerics.sample_force = parse_kind<SampleForce>(r.sample_force, "sample_force");
  ScenarioSetup st = build_setup(sc);
  st.options.T = kT;
  st.options.rtol *= r.tol_scale;
  st.options.atol *= r.tol_scale;
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{r.controller, "deadzone", false}),
                st.options);
  return sim.run(st.q0, st.qd0);
}

const Trajectory& continuous() {
  static const Trajectory t = simulate(ModeRun{});
  return t;
}

// Largest |θ − θ_c| and |λ − λ_c| against the continuous run on the common 100 Hz grid, over
// samples with t ≥ t_from.
struct Deviation {
  double theta = 0.0, lambda = 0.0;
};
Deviation deviation(const Trajectory& a, double t_from = 0.0) {
  const Trajectory& c = continuous();
  BOOST_REQUIRE(!a.stopped_early);
  BOOST_REQUIRE_EQUAL(a.rows.size(), c.rows.size());
  const int th1 = a.column("theta1"), th2 = a.column("theta2"), l = a.column("lambda1");
  Deviation d;
  for (size_t k = 0; k < a.rows.size(); ++k) {
    BOOST_REQUIRE_CLOSE(a.rows[k][0], c.rows[k][0], 1e-9);
    if (a.rows[k][0] < t_from) continue;
    d.theta = std::max({d.theta, std::abs(a.rows[k][th1] - c.rows[k][th1]),
                        std::abs(a.rows[k][th2] - c.rows[k][th2])});
    d.lambda = std::max(d.lambda, std::abs(a.rows[k][l] - c.rows[k][l]));
  }
  return d;
}

}  // namespace

// Sample-and-hold of the continuous law is first order in Ts: measured over 2 s,
// max|Δθ| = 3.90e-4, 1.95e-4, 9.74e-5 rad and max|Δλ| = 4.23e-3, 2.11e-3, 1.05e-3 N at
// Ts = 2, 1, 0.5 ms, i.e. Δθ ≈ 0.195 rad/s · Ts and Δλ ≈ 2.11 N/s · Ts, ratio 2.00 per halving.
// The tolerances: halving ratio within [1.8, 2.2] (first order, 10 %), and the constants with a
// factor 1.5 of margin.
constexpr double kHalvingRatioLo = 1.8, kHalvingRatioHi = 2.2;
constexpr double kSampledThetaPerTs = 1.5 * 0.195;  // rad/s
constexpr double kSampledLambdaPerTs = 1.5 * 2.11;  // N/s

BOOST_AUTO_TEST_CASE(sampled_converges_to_continuous_at_first_order_in_Ts) {
  ModeRun r;
  r.mode = "sampled";
  r.Ts = 2e-3;
  const Deviation d2 = deviation(simulate(r));
  r.Ts = 1e-3;
  const Deviation d1 = deviation(simulate(r));
  BOOST_TEST_MESSAGE("sampled: Ts 2 ms dtheta " << d2.theta << " dlambda " << d2.lambda
                                                << "; Ts 1 ms dtheta " << d1.theta
                                                << " dlambda " << d1.lambda);
  BOOST_TEST(d2.theta / d1.theta >= kHalvingRatioLo);
  BOOST_TEST(d2.theta / d1.theta <= kHalvingRatioHi);
  BOOST_TEST(d2.lambda / d1.lambda >= kHalvingRatioLo);
  BOOST_TEST(d2.lambda / d1.lambda <= kHalvingRatioHi);
  BOOST_TEST(d1.theta <= kSampledThetaPerTs * 1e-3);
  BOOST_TEST(d1.lambda <= kSampledLambdaPerTs * 1e-3);
}

// The sample instants, found one at a time as the run goes (Law::next_sample), are every k·Ts in
// (0, T) once: the held-input law has no actuator events, so each restart of the integrator is a
// sample instant, and T itself ends the run without one. Closed forms: T/Ts − 1 = 1999 instants
// at Ts = 1 ms (T = 2 s on the grid), floor(T/Ts) = 6666 at Ts = 0.3 ms (off the grid).
BOOST_AUTO_TEST_CASE(sampled_restarts_at_every_sample_instant_once) {
  ModeRun r;
  r.mode = "sampled";
  r.Ts = 1e-3;
  BOOST_TEST(simulate(r).stats.restarts == 1999);
  r.Ts = 0.3e-3;
  BOOST_TEST(simulate(r).stats.restarts == 6666);
}

// The sensor lag is first order in 1/ω_s: measured max|Δθ| = 7.74e-4 and 2.59e-4 rad at ω_s =
// 1000 and 3000 rad/s (ratio 2.99 for a factor 3), Δθ ≈ 0.77 rad/s / ω_s. λ is compared after
// 0.1 s: f_m(0) = Jᵀλ_d(0) differs from the solved loop's force, and that start transient
// (time constant about 1/(12 ω_s) with the loop slope of 4..14) is not a lag effect.
// Tolerances: ratio within [2.7, 3.3] (10 %), the constant with a factor 1.5 of margin.
constexpr double kSensorRatioLo = 2.7, kSensorRatioHi = 3.3;
constexpr double kSensorThetaTimesBandwidth = 1.5 * 0.77;  // rad/s

BOOST_AUTO_TEST_CASE(sensor_converges_to_continuous_as_the_bandwidth_grows) {
  ModeRun r;
  r.mode = "sensor";
  r.bandwidth = 1000.0;
  const Trajectory slow = simulate(r);
  const Deviation d1 = deviation(slow), d1l = deviation(slow, 0.1);
  r.bandwidth = 3000.0;
  const Trajectory fast = simulate(r);
  const Deviation d3 = deviation(fast), d3l = deviation(fast, 0.1);
  BOOST_TEST_MESSAGE("sensor: 1000 rad/s dtheta " << d1.theta << " dlambda(t>=0.1) "
                                                  << d1l.lambda << "; 3000 rad/s dtheta "
                                                  << d3.theta << " dlambda " << d3l.lambda);
  BOOST_TEST(d1.theta / d3.theta >= kSensorRatioLo);
  BOOST_TEST(d1.theta / d3.theta <= kSensorRatioHi);
  BOOST_TEST(d1l.lambda / d3l.lambda >= kSensorRatioLo);
  BOOST_TEST(d1l.lambda / d3l.lambda <= kSensorRatioHi);
  BOOST_TEST(d3.theta <= kSensorThetaTimesBandwidth / 3000.0);
}

// The energy balance E(t) stays an identity with the hold error and the sensor error as explicit
// terms. Measured at the reference tolerances (rtol 1e-8): sampled Ts = 1 ms 5.4e-7 (each sample
// is a restart of the Adams method at order 1, 2000 of them), falling to 6.6e-9 at rtol 1e-10,
// i.e. integration error; sensor at 2π·100 rad/s 1e-8 order. Bounds: twice the measured values.
constexpr double kSampledEnergyTol = 1.1e-6;
constexpr double kSampledEnergyTightTol = 1.4e-8;  // rtol 1e-10, atol 1e-12
constexpr double kSensorEnergyTol = 5e-8;

BOOST_AUTO_TEST_CASE(energy_balance_is_integration_error_in_both_modes) {
  ModeRun r;
  r.mode = "sampled";
  const Trajectory s = simulate(r);
  BOOST_TEST(!s.stopped_early, s.stop_message);
  BOOST_TEST(s.max_abs("energy_balance") <= kSampledEnergyTol);
  BOOST_TEST(s.max_abs("hold_err1") > 0.0);  // the hold error is there, and accounted for
  r.tol_scale = 0.01;
  BOOST_TEST(simulate(r).max_abs("energy_balance") <= kSampledEnergyTightTol);
  ModeRun w;
  w.mode = "sensor";
  const Trajectory e = simulate(w);
  BOOST_TEST(!e.stopped_early, e.stop_message);
  BOOST_TEST(e.max_abs("energy_balance") <= kSensorEnergyTol);
  BOOST_TEST(e.max_abs("sensor_err1") > 0.0);
}

BOOST_AUTO_TEST_CASE(large_initial_error_runs_through_sampled_at_1ms) {
  // Issue 5: from y(0) = 0.20 the sampled mode (Ts = 1 ms) runs through for hinf1 and hinf2.
  for (const char* c : {"hinf1", "hinf2"}) {
    ModeRun r;
    r.controller = c;
    r.mode = "sampled";
    r.y0 = 0.20;
    const Trajectory tr = simulate(r);
    BOOST_TEST_CONTEXT(c) {
      BOOST_TEST(!tr.stopped_early, tr.stop_message);
      BOOST_TEST(tr.rows.back()[0] == kT);
      BOOST_TEST(tr.max_abs("psi1") <= 1e-9);
    }
  }
}

BOOST_AUTO_TEST_CASE(causal_sampled_loop_diverges_with_rigid_contact) {
  // sample_force = held: u_k from the force under the previous input makes the discrete loop
  // λ_{k+1} = λ_plant(τ(λ_k)), multiplier −(slope − 1) with slope 4..14 here: |multiplier| ≥ 3,
  // so the run blows up within a few samples whatever Ts (measured: stop at t = 6 ms for 1 ms).
  ModeRun r;
  r.mode = "sampled";
  r.sample_force = "held";
  const Trajectory tr = simulate(r);
  BOOST_TEST(tr.stopped_early);
  BOOST_TEST(tr.stop_time < 0.05);
  // stopped by the simulator's divergence guard (SimOptions::divergence_limit), with the time
  BOOST_TEST(tr.stop_message.find("diverged") != std::string::npos, tr.stop_message);
}

BOOST_AUTO_TEST_CASE(bad_mode_settings_are_refused) {
  auto expect = [](Scenario sc, const std::string& field) {
    const ScenarioSetup st = build_setup(sc);
    BOOST_CHECK_EXCEPTION(make_closed_loop(sc, st, ControllerRequest{"hinf2", "deadzone", false}),
                          ConfigError, [&](const ConfigError& e) {
                            return std::string(e.what()).find(field) != std::string::npos;
                          });
  };
  const Scenario base = load_scenario("planar2-wall");
  for (double ts : {0.0, -1e-3}) {
    Scenario sc = base;
    sc.numerics.mode = TimeModeKind::kSampled;
    sc.numerics.Ts = ts;
    expect(sc, "numerics.Ts");
  }
  Scenario sc = base;
  sc.numerics.mode = TimeModeKind::kSensor;
  sc.numerics.sensor_bandwidth = 0.0;
  expect(sc, "numerics.sensor_bandwidth");
  // An unknown mode can no longer be put into a Scenario (numerics.mode is a TimeModeKind): it is
  // refused where it is read, by the file check below.

  // The scenario file: file:line: field: what.
  const std::string text = builtin_scenario_text("planar2-wall");
  const int numerics_line = [&] {
    int line = 1;
    for (char ch : text) line += ch == '\n';
    return line;  // the appended key lands on the line after the last one
  }();
  auto file_error = [&](const std::string& key_value, const std::string& what) {
    try {
      parse_scenario(text + key_value + "\n", "modes.toml", "modes");
      BOOST_ERROR("no ConfigError for " + key_value);
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      BOOST_TEST(msg.find("modes.toml:" + std::to_string(numerics_line) + ": numerics.") == 0,
                 msg);
      BOOST_TEST(msg.find(what) != std::string::npos, msg);
    }
  };
  file_error("Ts = 0.0", "numerics.Ts: must be in [1e-06, 10] s, got 0");
  file_error("Ts = -0.001", "must be in [1e-06, 10] s");
  file_error("sensor_bandwidth = -5.0", "numerics.sensor_bandwidth: must be in (0, 1e+07] rad/s");
  file_error("mode = \"discrete\"", "unknown time mode 'discrete'");
  file_error("sample_force = \"late\"", "expected solved or held");
  const Scenario ok = parse_scenario(text + "mode = \"sampled\"\nTs = 0.002\n", "ok.toml", "ok");
  BOOST_TEST((ok.numerics.mode == TimeModeKind::kSampled));
  BOOST_TEST(ok.numerics.Ts == 0.002);
}
