#define BOOST_TEST_MODULE backlash
#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "common/test_utils.h"
#include "hinfcon/actuator/backlash.h"
#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/common/error.h"

using namespace hinfcon;
using hinfcon::test::kRoundoff;
using hinfcon::test::uniform;

namespace {

// Joint 1 of the reference scenario's backlash variant (../shared/scenarios/planar2-wall.md).
const BacklashParams kJoint1{1.1, 1.0, -0.8};
const double kGap = kJoint1.b_r - kJoint1.b_l;  // 1.8, the loop width in u

bool message_contains(const ConfigError& e, const std::string& part) {
  return std::string(e.what()).find(part) != std::string::npos;
}

// Play output along a sampled input, starting from output tau0.
std::vector<double> play(const std::vector<double>& u, double tau0) {
  std::vector<double> tau(u.size());
  double prev = tau0;
  for (std::size_t k = 0; k < u.size(); ++k) prev = tau[k] = backlash_step(kJoint1, prev, u[k]);
  return tau;
}

// Drives the exact inverse (52) and then the play operator (51) along a torque path: the play's
// output must reproduce the path. Returns the worst deviation.
double round_trip_error(const std::vector<double>& tau_path) {
  // Start on the right branch with the play's output already at the path's first value.
  double u = tau_path[0] / kJoint1.m + kJoint1.b_r, out = tau_path[0], worst = 0.0;
  for (std::size_t k = 1; k < tau_path.size(); ++k) {
    u = backlash_inverse_step(kJoint1, u, tau_path[k], tau_path[k] - tau_path[k - 1]);
    out = backlash_step(kJoint1, out, u);
    worst = std::max(worst, std::abs(out - tau_path[k]));
  }
  return worst;
}

}  // namespace

BOOST_AUTO_TEST_CASE(play_step_hand_values) {
  // Band at u = 2: [1.1 (2 − 1), 1.1 (2 + 0.8)] = [1.1, 3.08].
  BOOST_TEST(backlash_step(kJoint1, 0.0, 2.0) == 1.1, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(backlash_step(kJoint1, 5.0, 2.0) == 3.08, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(backlash_step(kJoint1, 2.0, 2.0) == 2.0);
  BOOST_TEST(test::matrices_near(kJoint1.phi(), Eigen::Vector3d(1.1, -1.1, 0.88), kRoundoff));
}

BOOST_AUTO_TEST_CASE(inverse_round_trip_monotone_path) {
  std::vector<double> path;
  for (int k = 0; k <= 500; ++k) path.push_back(-3.0 + 6.0 * k / 500);
  // Exact up to round-off: the inverse and the play are affine maps of O(3) numbers.
  BOOST_TEST(round_trip_error(path) <= kRoundoff);
}

BOOST_AUTO_TEST_CASE(inverse_round_trip_reversing_path) {
  // Three reversals of different amplitude and a plateau (τ̇ = 0 holds u, (52) last case).
  std::vector<double> path;
  for (int k = 0; k <= 3000; ++k) {
    const double t = 6.0 * k / 3000;
    path.push_back(t < 4.0 ? 2.0 * std::sin(3.0 * t) + 0.5 * std::sin(7.0 * t) : path.back());
  }
  BOOST_TEST(round_trip_error(path) <= kRoundoff);
}

BOOST_AUTO_TEST_CASE(inverse_jumps_across_the_gap_on_reversal) {
  // (52), third and fourth cases: from the left branch a rising torque needs u(t−) + (b_r − b_l),
  // from the right branch a falling one needs u(t−) − (b_r − b_l).
  const double tau = 0.7;
  const double u_left = tau / kJoint1.m + kJoint1.b_l, u_right = tau / kJoint1.m + kJoint1.b_r;
  BOOST_TEST(backlash_inverse_step(kJoint1, u_left, tau, 1.0) == u_left + kGap,
             boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(backlash_inverse_step(kJoint1, u_right, tau, -1.0) == u_right - kGap,
             boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(backlash_inverse_step(kJoint1, 0.123, tau, 0.0) == 0.123);
}

BOOST_AUTO_TEST_CASE(play_is_rate_independent) {
  // The same sinusoid u = 3 sin(ω t) at ω and at ω/3, both sampled every Δt = 1e-3 s: the slow
  // run passes the same path points as the fast one (every third sample) plus two more between
  // them, and both grids hold the turning points (a multiple of four samples per period). The
  // outputs at the common points must agree to round-off.
  const double omega = 2.0 * M_PI, dt = 1e-3;
  std::vector<double> fast, slow;
  for (int k = 0; k <= 2000; ++k) fast.push_back(3.0 * std::sin(omega * k * dt));
  for (int k = 0; k <= 6000; ++k) slow.push_back(3.0 * std::sin(omega / 3.0 * k * dt));
  const std::vector<double> tau_fast = play(fast, 0.0), tau_slow = play(slow, 0.0);
  double worst = 0.0;
  for (int k = 0; k <= 2000; ++k) worst = std::max(worst, std::abs(tau_fast[k] - tau_slow[3 * k]));
  BOOST_TEST(worst <= kRoundoff);
}

BOOST_AUTO_TEST_CASE(loop_width_is_the_gap) {
  // On a slow sinusoid of amplitude 3 (beyond both breakpoints) the output crosses τ* = 0.5 on
  // the rising branch at u = τ*/m + b_r and on the falling one at u = τ*/m + b_l: the loop's width
  // at any height it covers is b_r − b_l. Both branches are affine in u, so interpolating u at the
  // crossing is exact up to round-off.
  std::vector<double> u;
  for (int k = 0; k <= 4000; ++k) u.push_back(3.0 * std::sin(2.0 * M_PI * k / 2000.0));
  const std::vector<double> tau = play(u, 0.0);
  const double level = 0.5;
  std::vector<double> rising, falling;
  for (std::size_t k = 1; k < u.size(); ++k)
    if ((tau[k - 1] - level) * (tau[k] - level) < 0.0) {
      const double cross =
          u[k - 1] + (level - tau[k - 1]) * (u[k] - u[k - 1]) / (tau[k] - tau[k - 1]);
      (tau[k] > tau[k - 1] ? rising : falling).push_back(cross);
    }
  BOOST_TEST_REQUIRE(rising.size() == 2u);
  BOOST_TEST_REQUIRE(falling.size() == 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    BOOST_TEST(rising[i] - falling[i] == kGap, boost::test_tools::tolerance(kRoundoff));
    BOOST_TEST(rising[i] == level / kJoint1.m + kJoint1.b_r,
               boost::test_tools::tolerance(kRoundoff));
  }
}

BOOST_AUTO_TEST_CASE(output_stays_between_the_branches) {
  // A random walk in u from an output outside the band: after the first step the output lies in
  // [m(u − b_r), m(u − b_l)] at every sample (a clamp: exactly, no tolerance).
  double u = 0.0, tau = 10.0;
  for (int k = 0; k < 20000; ++k) {
    u += uniform(-0.3, 0.3);
    tau = backlash_step(kJoint1, tau, u);
    BOOST_TEST_REQUIRE(tau >= kJoint1.m * (u - kJoint1.b_r));
    BOOST_TEST_REQUIRE(tau <= kJoint1.m * (u - kJoint1.b_l));
  }
}

BOOST_AUTO_TEST_CASE(relaxation_error_bound_along_a_sinusoid) {
  // τ̇ = (clamp(τ, band) − τ)/relax against the exact play along u = 3 sin(π t) over two periods,
  // integrated by RK4 with h = relax/20 (the right-hand side is Lipschitz with constant 1/relax,
  // so h/relax = 0.05 keeps the integration error far below the bound). The exact play is sampled
  // on the same grid, which holds the turning points (t = ½ + k).
  const double relax = 2e-3, h = relax / 20.0, omega = M_PI, amplitude = 3.0;
  const double bound = relax * kJoint1.m * amplitude * omega;  // relax · m · sup|u̇|
  auto u = [&](double t) { return amplitude * std::sin(omega * t); };
  auto f = [&](double t, double tau) { return backlash_relaxed_rate(kJoint1, tau, u(t), relax); };
  double tau = 0.0, exact = 0.0, worst = 0.0;
  const int steps = static_cast<int>(std::lround(4.0 / h));
  for (int k = 0; k < steps; ++k) {
    const double t = k * h;
    const double k1 = f(t, tau), k2 = f(t + h / 2, tau + h / 2 * k1),
                 k3 = f(t + h / 2, tau + h / 2 * k2), k4 = f(t + h, tau + h * k3);
    tau += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    exact = backlash_step(kJoint1, exact, u(t + h));
    worst = std::max(worst, std::abs(tau - exact));
  }
  BOOST_TEST(worst <= bound);
  // The bound is sharp: near u = 0 the input moves at nearly its top speed for ≫ relax, so the lag
  // comes within O(relax ω) of relax · m · |u̇|.
  BOOST_TEST(worst >= 0.95 * bound);
}

BOOST_AUTO_TEST_CASE(relaxation_is_still_inside_the_band) {
  // Inside the band the relaxed state does not move: (51) keeps τ(t−).
  BOOST_TEST(backlash_relaxed_rate(kJoint1, 0.3, 0.5, 1e-3) == 0.0);
  // Below the band it climbs at (distance)/relax: band at u = 2 starts at 1.1.
  BOOST_TEST(backlash_relaxed_rate(kJoint1, 0.1, 2.0, 0.5) == 2.0,
             boost::test_tools::tolerance(kRoundoff));
  BOOST_CHECK_EXCEPTION(backlash_relaxed_rate(kJoint1, 0.0, 0.0, 0.0), ConfigError,
                        [](const ConfigError& e) { return message_contains(e, "positive"); });
}

BOOST_AUTO_TEST_CASE(smooth_inverse_satisfies_60_exactly) {
  // (60): τ_d = φ̂ᵀω with ε = 0, for any estimate with a positive slope.
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d phi_hat(uniform(0.5, 2.0), uniform(-5.0, 0.0), uniform(0.0, 5.0));
    const double tau_d = uniform(-4.0, 4.0), tau_d_dot = uniform(-3.0, 3.0), e0 = 0.2;
    const double u = smooth_backlash_inverse(phi_hat, tau_d, tau_d_dot, e0);
    BOOST_TEST(std::abs(phi_hat.dot(backlash_regressor(u, tau_d_dot, e0)) - tau_d) <= 1e-13);
  }
  // By hand at τ̇_d = 0 (χ_r = χ_l = ½) with the true φ: u = (0.55 + 0.55 − 0.44)/1.1 = 0.6.
  BOOST_TEST(smooth_backlash_inverse(kJoint1.phi(), 0.55, 0.0, 0.2) == 0.6,
             boost::test_tools::tolerance(kRoundoff));
  BOOST_CHECK_THROW(smooth_backlash_inverse(Eigen::Vector3d(-1.0, 0.0, 0.0), 0.0, 0.0, 0.2),
                    ConfigError);
}

BOOST_AUTO_TEST_CASE(smooth_inverse_tends_to_exact) {
  // With φ̂ = φ and τ̇ > 0, (59) minus (52) is exactly −(b_r − b_l) χ_l(τ̇) = −gap/(1 + e^{2τ̇/e0}).
  for (double e0 : {0.4, 0.1, 0.02}) {
    const double tau = 0.4, tau_dot = 0.5;
    const double err = smooth_backlash_inverse(kJoint1.phi(), tau, tau_dot, e0) -
                       backlash_inverse_step(kJoint1, 0.0, tau, tau_dot);
    BOOST_TEST(std::abs(err + kGap * chi_l(tau_dot, e0)) <= 1e-14);
  }
}

BOOST_AUTO_TEST_CASE(smooth_inverse_drives_the_play_onto_the_path) {
  // With φ̂ = φ, u = τ_d/m + b_r χ_r + b_l χ_l puts both τ_d and the play's output in the band
  // [m(u − b_r), m(u − b_l)] of width m(b_r − b_l), so |d| = |τ − τ_d| ≤ m(b_r − b_l) always
  // (a bound for (66)). Away from reversals, once |τ̇_d| ≥ 5 e0, the play is engaged and
  // |d| = m(b_r − b_l) χ(−|τ̇_d|) ≤ m(b_r − b_l)/(1 + e^{10}).
  const double e0 = 0.2, dt = 1e-4;
  const double wide = kJoint1.m * kGap, engaged = wide / (1.0 + std::exp(10.0));
  double tau = 0.0, worst_any = 0.0, worst_engaged = 0.0;
  int engaged_samples = 0;
  for (int k = 0; k <= 100000; ++k) {
    const double t = k * dt;
    const double tau_d = 1.5 * std::sin(2.0 * t) + 0.3 * std::sin(5.0 * t);
    const double tau_d_dot = 3.0 * std::cos(2.0 * t) + 1.5 * std::cos(5.0 * t);
    const double u = smooth_backlash_inverse(kJoint1.phi(), tau_d, tau_d_dot, e0);
    tau = backlash_step(kJoint1, tau, u);
    const double d = backlash_disturbance(kJoint1, kJoint1.phi(), tau, u, tau_d, tau_d_dot, e0);
    BOOST_TEST_REQUIRE(std::abs(d - (tau - tau_d)) <= 1e-13);  // φ̂ = φ in (69)
    worst_any = std::max(worst_any, std::abs(d));
    if (t > 1.0 && std::abs(tau_d_dot) >= 5.0 * e0) {
      worst_engaged = std::max(worst_engaged, std::abs(d));
      ++engaged_samples;
    }
  }
  BOOST_TEST(worst_any <= wide);
  BOOST_TEST(worst_engaged <= engaged);
  BOOST_TEST(engaged_samples > 50000);
}

BOOST_AUTO_TEST_CASE(disturbance_is_64_with_the_true_parameters) {
  // (69) with an estimate that is off: d = τ − τ_d − ωᵀ(φ − φ̂) = τ − φᵀω (τ_d = φ̂ᵀω by (60)).
  const Eigen::Vector3d phi_hat(0.8, -0.5, 0.3);
  const double tau_d = 0.9, tau_d_dot = -0.4, e0 = 0.2, tau = 0.25;
  const double u = smooth_backlash_inverse(phi_hat, tau_d, tau_d_dot, e0);
  BOOST_TEST(backlash_disturbance(kJoint1, phi_hat, tau, u, tau_d, tau_d_dot, e0) ==
                 tau - kJoint1.phi().dot(backlash_regressor(u, tau_d_dot, e0)),
             boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(bad_parameters_and_boxes_are_refused) {
  BOOST_CHECK_EXCEPTION((BacklashParams{1.0, 0.5, 0.2}.validate("actuator.backlash joint 2")),
                        ConfigError, [](const ConfigError& e) {
                          return message_contains(e, "actuator.backlash joint 2") &&
                                 message_contains(e, "b_l < 0 < b_r");
                        });
  BOOST_CHECK_THROW((BacklashParams{-1.0, 0.5, -0.2}.validate("x")), ConfigError);
  BOOST_CHECK_NO_THROW(kJoint1.validate("x"));
  // (61) coordinates: [m̂, −(m b_r)^, −(m b_l)^] with (m b_r) ∈ [0, 5], (m b_l) ∈ [−5, 0].
  const Box box = backlash_phi2_box(1, {0.5, 2.0}, {0.0, 5.0}, {-5.0, 0.0});
  BOOST_TEST(test::matrices_near(box.lower, Eigen::Vector3d(0.5, -5.0, 0.0), 0.0));
  BOOST_TEST(test::matrices_near(box.upper, Eigen::Vector3d(2.0, 0.0, 5.0), 0.0));
  BOOST_TEST(box.contains(kJoint1.phi()));
  BOOST_CHECK_EXCEPTION(backlash_phi2_box(2, {-0.5, 2.0}, {0.0, 5.0}, {-5.0, 0.0}), ConfigError,
                        [](const ConfigError& e) { return message_contains(e, "(65)"); });
  BOOST_CHECK_EXCEPTION(backlash_phi2_box(2, {0.5, 2.0}, {3.0, 1.0}, {-5.0, 0.0}), ConfigError,
                        [](const ConfigError& e) { return message_contains(e, "component 2"); });
}
