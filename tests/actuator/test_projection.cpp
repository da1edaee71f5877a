#define BOOST_TEST_MODULE projection
#include <boost/numeric/odeint.hpp>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "common/test_utils.h"
#include "hinfcon/actuator/projection.h"
#include "hinfcon/common/error.h"

using namespace hinfcon;
using hinfcon::test::kRoundoff;
using hinfcon::test::uniform;

namespace {

constexpr int kDim = 6;

bool message_contains(const ConfigError& e, const std::string& part) {
  return std::string(e.what()).find(part) != std::string::npos;
}

Box test_box() {
  Box box{Eigen::VectorXd(kDim), Eigen::VectorXd(kDim)};
  box.lower << 0.5, -5.0, 0.5, 0.0, 0.25, -1.0;
  box.upper << 2.0, 0.0, 2.0, 5.0, 4.0, 1.0;
  return box;
}

// A random point of `box`; each component is put on its lower or upper face with probability
// 1/4 each, or into the boundary layer of the smooth projection with probability 1/4.
Eigen::VectorXd random_point(const Box& box, double layer) {
  Eigen::VectorXd x(box.lower.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double w = box.upper[i] - box.lower[i], pick = uniform(0.0, 1.0);
    if (pick < 0.25)
      x[i] = box.lower[i];
    else if (pick < 0.5)
      x[i] = box.upper[i];
    else if (pick < 0.75)
      x[i] = box.upper[i] - uniform(0.0, layer * w);
    else
      x[i] = uniform(box.lower[i], box.upper[i]);
  }
  return x;
}

Eigen::VectorXd random_inside(const Box& box) {
  Eigen::VectorXd x(box.lower.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = uniform(box.lower[i], box.upper[i]);
  return x;
}

// (θ̂ − θ)ᵀΓ⁻¹Pr{Γy} − (θ̂ − θ)ᵀy: must be ≤ 0 for every θ in property_box.
double property_slack(const Box& box, const ProjectionOptions& opt,
                      const Eigen::VectorXd& theta_hat, const Eigen::VectorXd& theta,
                      const Eigen::VectorXd& gamma, const Eigen::VectorXd& y) {
  const Eigen::VectorXd rate = gamma.cwiseProduct(y);
  Eigen::VectorXd out(rate.size());
  project(box, theta_hat, rate, out, opt);
  const Eigen::VectorXd tilde = theta_hat - theta;
  return tilde.dot(out.cwiseQuotient(gamma)) - tilde.dot(y);
}

}  // namespace

BOOST_AUTO_TEST_CASE(property_holds_at_random_points_for_both_kinds) {
  // Per component the slack is (f − 1) θ̃_i y_i with f ∈ [0, 1], so a violation would be a
  // genuine positive number; the allowance is round-off on O(10) products.
  for (ProjectionKind kind : {ProjectionKind::kSwitching, ProjectionKind::kSmooth}) {
    const ProjectionOptions opt{kind, 0.05};
    const Box box = test_box(), truth_box = property_box(box, opt);
    double worst = -1e300;
    for (int k = 0; k < 20000; ++k) {
      const Eigen::VectorXd theta_hat = random_point(box, opt.layer);
      const Eigen::VectorXd theta = random_inside(truth_box);
      Eigen::VectorXd gamma(kDim), y(kDim);
      for (int i = 0; i < kDim; ++i) {
        gamma[i] = uniform(0.1, 10.0);
        y[i] = uniform(-3.0, 3.0);
      }
      worst = std::max(worst, property_slack(box, opt, theta_hat, theta, gamma, y));
    }
    BOOST_TEST(worst <= kRoundoff);
  }
}

BOOST_AUTO_TEST_CASE(smooth_property_needs_the_truth_outside_the_layer) {
  // Why property_box shrinks the box for kSmooth: with θ̂ in the upper layer, the true θ between
  // θ̂ and the face, and y pushing outward, θ̃ y < 0 and the scaling makes the slack positive.
  Box box{Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 1.0)};
  const ProjectionOptions opt{ProjectionKind::kSmooth, 0.1};
  const Eigen::VectorXd theta_hat = Eigen::VectorXd::Constant(1, 0.95);  // x = 0.5, f = 0.5
  const Eigen::VectorXd theta = Eigen::VectorXd::Constant(1, 0.99);
  const Eigen::VectorXd gamma = Eigen::VectorXd::Ones(1), y = Eigen::VectorXd::Ones(1);
  // Slack (f − 1) θ̃ y = (0.5 − 1)(−0.04)(1) = 0.02 by hand.
  BOOST_TEST(property_slack(box, opt, theta_hat, theta, gamma, y) == 0.02,
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(!property_box(box, opt).contains(theta));
  BOOST_TEST(property_box(box, {ProjectionKind::kSwitching, 0.1}).contains(theta));
}

BOOST_AUTO_TEST_CASE(outward_rates_vanish_on_the_faces) {
  // Invariance of the box (Nagumo): on a face the outward component is zeroed by both kinds; the
  // inward components and the free ones pass unchanged.
  const Box box = test_box();
  Eigen::VectorXd theta_hat = random_inside(box);
  theta_hat[0] = box.upper[0];
  theta_hat[1] = box.lower[1];
  theta_hat[2] = box.upper[2];
  Eigen::VectorXd rate(kDim);
  rate << 1.0, -2.0, -0.5, 0.7, -0.3, 0.0;
  for (ProjectionKind kind : {ProjectionKind::kSwitching, ProjectionKind::kSmooth}) {
    Eigen::VectorXd out(kDim);
    project(box, theta_hat, rate, out, {kind, 0.01});
    BOOST_TEST(out[0] == 0.0);
    BOOST_TEST(out[1] == 0.0);
    BOOST_TEST(out[2] == -0.5);  // at the upper face but pointing inward
    // Components 3, 4 lie inside; those farther than a layer from both faces are unchanged.
    BOOST_TEST(out[5] == 0.0);
  }
  // Beyond a face (numerical overshoot) the switching kind still refuses to go further out.
  theta_hat[0] = box.upper[0] + 1e-9;
  Eigen::VectorXd out(kDim);
  project(box, theta_hat, rate, out, {ProjectionKind::kSwitching, 0.01});
  BOOST_TEST(out[0] == 0.0);
}

BOOST_AUTO_TEST_CASE(smooth_factor_hand_values_and_continuity) {
  // s(x) = x²(3 − 2x): s(½) = ½, s(¼) = 5/32, 1 at and beyond a layer from the face.
  Box box{Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 10.0)};
  const ProjectionOptions opt{ProjectionKind::kSmooth, 0.1};  // layer of width 1
  auto pr = [&](double th, double r) {
    Eigen::VectorXd out(1);
    project(box, Eigen::VectorXd::Constant(1, th), Eigen::VectorXd::Constant(1, r), out, opt);
    return out[0];
  };
  BOOST_TEST(pr(9.5, 2.0) == 1.0, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(pr(9.75, 2.0) == 2.0 * 5.0 / 32.0, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(pr(0.5, -2.0) == -1.0, boost::test_tools::tolerance(kRoundoff));
  BOOST_TEST(pr(8.0, 2.0) == 2.0);
  BOOST_TEST(pr(9.75, -2.0) == -2.0);  // inward: untouched
  // C¹ at both ends of the layer: s'(0) = s'(1) = 0, so the one-sided difference quotients at
  // the layer's inner edge (θ̂ = 9) and at the face vanish like the step h (s'' = ±6).
  const double h = 1e-6;
  BOOST_TEST(std::abs((pr(9.0 + h, 1.0) - pr(9.0, 1.0)) / h) <= 1e-5);
  BOOST_TEST(std::abs((pr(10.0, 1.0) - pr(10.0 - h, 1.0)) / h) <= 1e-5);
}

BOOST_AUTO_TEST_CASE(smooth_projection_keeps_an_integrated_estimate_inside) {
  // θ̂̇ = Pr{Γy} with y pushing out of the box, integrated by RK4: the estimate approaches the
  // face and never crosses it (near the face θ̂̇ ~ 3 r (gap/w)², so the gap decays like 1/t).
  const Box box = test_box();
  const ProjectionOptions opt{ProjectionKind::kSmooth, 0.01};
  Eigen::VectorXd theta(kDim);
  theta = 0.5 * (box.lower + box.upper);
  const Eigen::VectorXd push = (Eigen::VectorXd(kDim) << 3.0, -2.0, 1.0, 4.0, -5.0, 2.0).finished();
  auto f = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd out(kDim);
    project(box, x, push, out, opt);
    return out;
  };
  const double h = 1e-3;
  bool inside = true;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::VectorXd k1 = f(theta), k2 = f(theta + h / 2 * k1), k3 = f(theta + h / 2 * k2),
                          k4 = f(theta + h * k3);
    theta += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    inside = inside && box.contains(theta);
  }
  BOOST_TEST(inside);
  // After 5 s every component is within a tenth of its layer of the face it is pushed to.
  for (int i = 0; i < kDim; ++i) {
    const double face = push[i] > 0 ? box.upper[i] : box.lower[i];
    BOOST_TEST(std::abs(theta[i] - face) <= 0.1 * opt.layer * (box.upper[i] - box.lower[i]));
  }
}

BOOST_AUTO_TEST_CASE(adaptive_integration_keeps_the_smooth_kind_inside) {
  // Why kSmooth is the default: an estimate pushed back and forth against the faces of
  // [−0.1, 0.1] (rate sin t), integrated by an adaptive Dormand–Prince 5(4) pair at tolerance
  // 1e-6. With the smooth kind every accepted state lies in the box; the switching kind's right-
  // hand side jumps on the face, the step that crosses it is accepted within the error tolerance,
  // and the estimate ends up outside by about that tolerance.
  namespace ode = boost::numeric::odeint;
  Box box{Eigen::VectorXd::Constant(1, -0.1), Eigen::VectorXd::Constant(1, 0.1)};
  auto run = [&](ProjectionKind kind) {
    const ProjectionOptions opt{kind, 0.01};
    auto rhs = [&](const std::vector<double>& x, std::vector<double>& dx, double t) {
      Eigen::VectorXd out(1);
      project(box, Eigen::VectorXd::Constant(1, x[0]), Eigen::VectorXd::Constant(1, std::sin(t)),
              out, opt);
      dx[0] = out[0];
    };
    double worst_excursion = -1.0;  // max over accepted states of the distance outside the box
    std::vector<double> x{0.0};
    ode::integrate_adaptive(
        ode::make_controlled(1e-6, 1e-6, ode::runge_kutta_dopri5<std::vector<double>>()), rhs, x,
        0.0, 100.0, 0.01, [&](const std::vector<double>& s, double) {
          worst_excursion = std::max(worst_excursion, std::abs(s[0]) - 0.1);
        });
    return worst_excursion;
  };
  BOOST_TEST(run(ProjectionKind::kSmooth) < 0.0);
  BOOST_TEST(run(ProjectionKind::kSwitching) > 0.0);
}

BOOST_AUTO_TEST_CASE(output_may_alias_the_rate) {
  const Box box = test_box();
  Eigen::VectorXd theta_hat = box.upper, rate = Eigen::VectorXd::Ones(kDim), expected(kDim);
  project(box, theta_hat, rate, expected);
  project(box, theta_hat, rate, rate);
  BOOST_TEST(test::matrices_near(rate, expected, 0.0));
  BOOST_TEST(rate.isZero());
}

BOOST_AUTO_TEST_CASE(misuse_is_refused) {
  const Box box = test_box();
  Eigen::VectorXd out(kDim);
  BOOST_CHECK_EXCEPTION(
      project(box, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(kDim), out), ConfigError,
      [](const ConfigError& e) { return message_contains(e, "expected 6, got 3"); });
  BOOST_CHECK_EXCEPTION(project(box, box.lower, box.lower, out, {ProjectionKind::kSmooth, 0.5}),
                        ConfigError,
                        [](const ConfigError& e) { return message_contains(e, "(0, 0.5)"); });
  Box bad = box;
  bad.upper[3] = bad.lower[3];
  BOOST_CHECK_EXCEPTION(bad.validate("controller.phi2_box"), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "controller.phi2_box: component 4");
  });
  bad.upper.resize(2);
  BOOST_CHECK_EXCEPTION(bad.validate("b"), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "expected 6, got 2");
  });
  BOOST_CHECK_NO_THROW(box.validate("box"));
  BOOST_TEST(box.contains(box.lower));
  BOOST_TEST(!box.contains(box.lower - Eigen::VectorXd::Constant(kDim, 1e-12)));
}
