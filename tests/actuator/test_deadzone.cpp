#define BOOST_TEST_MODULE deadzone
#include <ceres/jet.h>

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <string>

#include "common/test_utils.h"
#include "hinfcon/actuator/deadzone.h"
#include "hinfcon/common/error.h"

using namespace hinfcon;
using hinfcon::test::kRoundoff;
using hinfcon::test::uniform;

namespace {

// Joint 1 of the reference scenario (../shared/scenarios/planar2-wall.md).
const DeadzoneParams kJoint1{1.2, 2.0, 0.9, -1.5};

bool message_contains(const ConfigError& e, const std::string& part) {
  return std::string(e.what()).find(part) != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_CASE(deadzone_hand_values) {
  // (47) by hand: 1.2 (3 − 2) = 1.2, 0.9 (−2.5 + 1.5) = −0.9, zero in the band and at its ends.
  BOOST_TEST(deadzone(kJoint1, 3.0) == 1.2, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(deadzone(kJoint1, -2.5) == -0.9, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(deadzone(kJoint1, 0.7) == 0.0);
  BOOST_TEST(deadzone(kJoint1, 2.0) == 0.0);
  BOOST_TEST(deadzone(kJoint1, -1.5) == 0.0);
  // (48) by hand: (1.2 + 2.4)/1.2 = 3, (−0.9 − 1.35)/0.9 = −2.5, and 0 at τ = 0.
  BOOST_TEST(deadzone_inverse(kJoint1, 1.2) == 3.0, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(deadzone_inverse(kJoint1, -0.9) == -2.5, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(deadzone_inverse(kJoint1, 0.0) == 0.0);
  const Eigen::Vector4d phi(1.2, -2.4, 0.9, 1.35);  // (56)
  BOOST_TEST(test::matrices_near(kJoint1.phi(), phi, kRoundoff));
}

BOOST_AUTO_TEST_CASE(deadzone_of_inverse_is_identity) {
  // DZ(DZ⁻¹(τ)) = τ for τ ≠ 0: two affine maps and their inverses, exact up to round-off relative
  // to the breakpoint products (|m b| ≤ 2.4 here).
  for (int k = 0; k < 1000; ++k) {
    const double tau = uniform(-10.0, 10.0);
    if (tau == 0.0) continue;
    BOOST_TEST(deadzone(kJoint1, deadzone_inverse(kJoint1, tau)) == tau,
               boost::test_tools::tolerance(kRoundoff));
  }
}

BOOST_AUTO_TEST_CASE(switches_are_tanh) {
  // (54): χ_r + χ_l = 1, χ(0) = ½, and the logistic form equals ½(1 ± tanh(τ/e0)).
  for (double tau : {-3.0, -0.2, 0.0, 0.05, 0.4, 2.0}) {
    const double e0 = 0.2;
    BOOST_TEST(chi_r(tau, e0) + chi_l(tau, e0) == 1.0, boost::test_tools::tolerance(kRoundoff));
    // Absolute comparison: ½(1 + tanh x) itself cancels for x ≪ 0 (that is why (54) is
    // evaluated in logistic form), so only its absolute error is at round-off level.
    BOOST_TEST(std::abs(chi_r(tau, e0) - 0.5 * (1.0 + std::tanh(tau / e0))) <= kRoundoff);
  }
  BOOST_TEST(chi_r(0.0, 0.3) == 0.5);
  BOOST_CHECK_EXCEPTION(chi_r(1.0, 0.0), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "e0 must be positive");
  });
}

BOOST_AUTO_TEST_CASE(smooth_inverse_tends_to_exact_at_the_predicted_rate) {
  // With a = τ − φ̂[1], b = τ − φ̂[3], (53) minus (48) is, for τ > 0, exactly (b/m̂_l − a/m̂_r) χ_l(τ),
  // and χ_l(τ) = 1/(1 + e^{2τ/e0}) ~ e^{−2τ/e0}: the error decays exponentially in 1/e0 with rate
  // 2|τ| (by symmetry (a/m̂_r − b/m̂_l) χ_r(τ) for τ < 0).
  const Eigen::Vector4d phi = kJoint1.phi();
  int rates_checked = 0;
  for (double tau : {0.3, -0.5, 0.8}) {
    const double a = tau - phi[1], b = tau - phi[3];
    double previous_log_error = NAN, previous_inv_e0 = NAN;
    for (double e0 : {0.4, 0.2, 0.1, 0.05, 0.025}) {
      const double err = smooth_deadzone_inverse(phi, tau, e0) - deadzone_inverse(kJoint1, tau);
      const double predicted = tau > 0.0 ? (b / phi[2] - a / phi[0]) * chi_l(tau, e0)
                                         : (a / phi[0] - b / phi[2]) * chi_r(tau, e0);
      // err is a difference of O(5) numbers: its absolute round-off is about 5 · 2.2e-16.
      BOOST_TEST(std::abs(err - predicted) <= 1e-14);
      // The rate is measured only where err is resolved (≫ round-off) and x = 2|τ|/e0 ≥ 3: since
      // ln(1 + e^x) = x + ln(1 + e^{−x}), the measured −Δln|err|/Δ(1/e0) then differs from 2|τ|
      // by at most ln(1 + e^{−3})/3 = 1.6 % relative, hence the 2 % tolerance.
      const bool resolved = std::abs(predicted) > 1e-10 && 2.0 * std::abs(tau) / e0 >= 3.0;
      if (resolved && !std::isnan(previous_log_error)) {
        const double rate =
            -(std::log(std::abs(err)) - previous_log_error) / (1.0 / e0 - previous_inv_e0);
        BOOST_TEST(rate == 2.0 * std::abs(tau), boost::test_tools::tolerance(0.02));
        ++rates_checked;
      }
      previous_log_error = resolved ? std::log(std::abs(err)) : NAN;
      previous_inv_e0 = 1.0 / e0;
    }
  }
  BOOST_TEST(rates_checked >= 5);
}

BOOST_AUTO_TEST_CASE(residual_epsilon_reproduces_55) {
  // (55) τ_d = φ̂ᵀω + ε. Expanding (53) in (57) gives the closed form
  //   ε = χ_r χ_l (m̂_r − m̂_l)(a/m̂_r − b/m̂_l),  a = τ_d − φ̂[1], b = τ_d − φ̂[3],
  // so ε = 0 for equal slopes and ε → 0 away from τ_d = 0 as e0 → 0.
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector4d phi_hat(uniform(0.5, 2.0), uniform(-5.0, 0.0), uniform(0.5, 2.0),
                                  uniform(0.0, 5.0));
    const double tau_d = uniform(-4.0, 4.0), e0 = uniform(0.05, 1.0);
    const double eps = deadzone_inverse_residual(phi_hat, tau_d, e0);
    const double a = tau_d - phi_hat[1], b = tau_d - phi_hat[3];
    const double closed = chi_r(tau_d, e0) * chi_l(tau_d, e0) * (phi_hat[0] - phi_hat[2]) *
                          (a / phi_hat[0] - b / phi_hat[2]);
    // Terms are at most |u|·m̂ ≈ 20; a relative round-off of 1e-15 on each gives ≤ 1e-13.
    BOOST_TEST(std::abs(eps - closed) <= 1e-13);
    const double u = smooth_deadzone_inverse(phi_hat, tau_d, e0);
    BOOST_TEST(std::abs(tau_d - phi_hat.dot(deadzone_regressor(u, tau_d, e0)) - eps) <= 1e-13);
  }
  const Eigen::Vector4d equal_slopes(1.3, -2.0, 1.3, 1.0);
  BOOST_TEST(std::abs(deadzone_inverse_residual(equal_slopes, 0.1, 0.2)) <= 1e-14);
}

BOOST_AUTO_TEST_CASE(regressor_hand_values) {
  // (57) at τ_d = 0: χ_r = χ_l = ½.
  const Eigen::Vector4d w = deadzone_regressor(3.0, 0.0, 0.2);
  BOOST_TEST(test::matrices_near(w, Eigen::Vector4d(1.5, 0.5, 1.5, 0.5), kRoundoff));
}

BOOST_AUTO_TEST_CASE(disturbance_is_64_with_the_true_parameters) {
  // (69) d = τ − τ_d − ωᵀ(φ − φ̂) equals (64) with the true φ: DZ(u) − φᵀω − ε (NOTES).
  const Eigen::Vector4d phi_hat(1.0, -1.0, 1.0, 1.0);
  for (double tau_d : {-3.0, -0.4, 0.0, 0.3, 2.5}) {
    const double e0 = 0.2;
    const double u = smooth_deadzone_inverse(phi_hat, tau_d, e0);
    const double expected = deadzone(kJoint1, u) -
                            kJoint1.phi().dot(deadzone_regressor(u, tau_d, e0)) -
                            deadzone_inverse_residual(phi_hat, tau_d, e0);
    BOOST_TEST(std::abs(deadzone_disturbance(kJoint1, phi_hat, u, tau_d, e0) - expected) <= 1e-13);
  }
  // With φ̂ = φ and |τ_d| ≫ e0 the smooth inverse is the exact one up to χ ~ e^{−2|τ_d|/e0}, so
  // d = DZ(u) − τ_d is of the order |u| m e^{−2|τ_d|/e0} ≤ 5 · 2 · e^{−40} ≈ 4e-17 at τ_d = ±4.
  for (double tau_d : {-4.0, 4.0}) {
    const double u = smooth_deadzone_inverse(kJoint1.phi(), tau_d, 0.2);
    BOOST_TEST(std::abs(deadzone_disturbance(kJoint1, kJoint1.phi(), u, tau_d, 0.2)) <= 1e-14);
  }
}

BOOST_AUTO_TEST_CASE(template_model_differentiates) {
  // The template form of (47) on ceres::Jet: ∂τ/∂m_r = u − b_r and ∂τ/∂b_r = −m_r on the right
  // branch, ∂τ/∂m_l = u − b_l and ∂τ/∂b_l = −m_l on the left one (exact, no rounding).
  using J = ceres::Jet<double, 4>;
  const J m_r(1.2, 0), b_r(2.0, 1), m_l(0.9, 2), b_l(-1.5, 3);
  const J right = deadzone(m_r, b_r, m_l, b_l, J(3.5));
  BOOST_TEST(right.a == deadzone(kJoint1, 3.5));
  BOOST_TEST(test::matrices_near(right.v, Eigen::Vector4d(1.5, -1.2, 0.0, 0.0), 0.0));
  const J left = deadzone(m_r, b_r, m_l, b_l, J(-2.0));
  BOOST_TEST(test::matrices_near(left.v, Eigen::Vector4d(0.0, 0.0, -0.5, -0.9), kRoundoff));
}

BOOST_AUTO_TEST_CASE(inverse_derivative_and_slope_match_central_differences) {
  // d/dτ_d of (53) against central differences across the tanh switch (|τ_d| of a few e0, where
  // the χ_r χ_l term matters) and beyond it. Step h = 1e-5: truncation h²/6 |u'''| ≲ 1e-7 for
  // |u'''| ~ 1/e0³ = 125 here, rounding ε|u|/h ~ 1e-10; 1e-6 bounds both.
  constexpr double kTol = 1e-6;
  const Eigen::Vector4d phi_hat(1.1, -2.5, 0.8, 1.1);  // [m̂_r, −(m_r b_r)^, m̂_l, −(m_l b_l)^]
  const double e0 = 0.2, h = 1e-5;
  for (double tau_d = -1.5; tau_d <= 1.5; tau_d += 0.0625) {
    const double fd = (smooth_deadzone_inverse(phi_hat, tau_d + h, e0) -
                       smooth_deadzone_inverse(phi_hat, tau_d - h, e0)) /
                      (2.0 * h);
    BOOST_TEST_CONTEXT("tau_d = " << tau_d) {
      BOOST_TEST(std::abs(smooth_deadzone_inverse_derivative(phi_hat, tau_d, e0) - fd) <= kTol);
      // Both from one evaluation of χ (the force loop's form): the same bits as the two apart.
      double derivative = NAN;
      BOOST_TEST(smooth_deadzone_inverse(phi_hat, tau_d, e0, derivative) ==
                 smooth_deadzone_inverse(phi_hat, tau_d, e0));
      BOOST_TEST(derivative == smooth_deadzone_inverse_derivative(phi_hat, tau_d, e0));
    }
  }
  // (47): the branch slopes, and 0 inside the band; at a kink the branch deadzone() takes.
  BOOST_TEST(deadzone_slope(kJoint1, 3.0) == kJoint1.m_r);
  BOOST_TEST(deadzone_slope(kJoint1, kJoint1.b_r) == kJoint1.m_r);
  BOOST_TEST(deadzone_slope(kJoint1, 0.3) == 0.0);
  BOOST_TEST(deadzone_slope(kJoint1, -4.0) == kJoint1.m_l);
  for (double u : {-3.0, -0.5, 0.7, 2.5}) {
    const double fd = (deadzone(kJoint1, u + h) - deadzone(kJoint1, u - h)) / (2.0 * h);
    BOOST_TEST(std::abs(deadzone_slope(kJoint1, u) - fd) <= kTol);
  }
}

BOOST_AUTO_TEST_CASE(bad_parameters_are_refused) {
  BOOST_CHECK_EXCEPTION(
      (DeadzoneParams{1.0, -0.1, 1.0, -1.0}.validate("actuator.deadzone joint 1")), ConfigError,
      [](const ConfigError& e) {
        return message_contains(e, "actuator.deadzone joint 1") &&
               message_contains(e, "b_r = -0.1");
      });
  BOOST_CHECK_THROW((DeadzoneParams{0.0, 1.0, 1.0, -1.0}.validate("x")), ConfigError);
  BOOST_CHECK_THROW((DeadzoneParams{1.0, 1.0, 1.0, NAN}.validate("x")), ConfigError);
  BOOST_CHECK_NO_THROW(kJoint1.validate("x"));
  BOOST_CHECK_EXCEPTION(smooth_deadzone_inverse(Eigen::Vector4d(0.0, 0.0, 1.0, 0.0), 1.0, 0.2),
                        ConfigError,
                        [](const ConfigError& e) { return message_contains(e, "(65)"); });
}

BOOST_AUTO_TEST_CASE(phi2_box_in_regressor_coordinates) {
  // Reference scenario: slope [0.5, 2], (m_r b_r) ∈ [0, 5], (m_l b_l) ∈ [−5, 0]; in (56) the
  // components −(m_r b_r) ∈ [−5, 0] and −(m_l b_l) ∈ [0, 5], repeated per joint.
  const Box box = deadzone_phi2_box(2, {0.5, 2.0}, {0.0, 5.0}, {-5.0, 0.0});
  Eigen::VectorXd lower(8), upper(8);
  lower << 0.5, -5.0, 0.5, 0.0, 0.5, -5.0, 0.5, 0.0;
  upper << 2.0, 0.0, 2.0, 5.0, 2.0, 0.0, 2.0, 5.0;
  BOOST_TEST(test::matrices_near(box.lower, lower, 0.0));
  BOOST_TEST(test::matrices_near(box.upper, upper, 0.0));
  // The reference scenario's true φ2 lies inside it.
  Eigen::VectorXd phi(8);
  phi << kJoint1.phi(), DeadzoneParams{1.0, 1.0, 1.1, -1.2}.phi();
  BOOST_TEST(box.contains(phi));
  BOOST_CHECK_EXCEPTION(
      deadzone_phi2_box(2, {0.0, 2.0}, {0.0, 5.0}, {-5.0, 0.0}), ConfigError,
      [](const ConfigError& e) { return message_contains(e, "strictly positive"); });
}
