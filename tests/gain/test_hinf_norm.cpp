#define BOOST_TEST_MODULE hinf_norm
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

#include "common/linear_systems.h"
#include "common/test_utils.h"
#include "hinfcon/analysis/gain/hinf_norm.h"
#include "hinfcon/analysis/gain/linear_system.h"
#include "hinfcon/common/error.h"

using namespace hinfcon;
using namespace hinfcon::gain;

using test::second_order;

namespace {

// The bisection returns the midpoint of a certified bracket of relative width 2e-10.
constexpr double kNormTol = 1e-8;

LinearSystem first_order(double a) {
  LinearSystem s;
  s.A = Eigen::MatrixXd::Constant(1, 1, -a);
  s.B = Eigen::MatrixXd::Ones(1, 1);
  s.C = Eigen::MatrixXd::Ones(1, 1);
  s.D = Eigen::MatrixXd::Zero(1, 1);
  return s;
}

LinearSystem block_diagonal(const LinearSystem& a, const LinearSystem& b) {
  const auto diag = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(x.rows() + y.rows(), x.cols() + y.cols());
    m.topLeftCorner(x.rows(), x.cols()) = x;
    m.bottomRightCorner(y.rows(), y.cols()) = y;
    return m;
  };
  return {diag(a.A, b.A), diag(a.B, b.B), diag(a.C, b.C), diag(a.D, b.D), {}};
}

double resonance_peak(double zeta) { return 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta)); }

bool contains(const std::exception& e, const std::string& part) {
  const bool ok = std::string(e.what()).find(part) != std::string::npos;
  if (!ok) BOOST_TEST_MESSAGE("message was: " << e.what());
  return ok;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(HINFCON_BINARY_DIR) + "/test_hinf_norm_" + name + ".toml";
  std::ofstream(path) << text;
  return path;
}

// Expects parse_linear_system(text) to throw a ConfigError containing every part.
void expect_file_error(const std::string& text, std::initializer_list<std::string> parts) {
  try {
    parse_linear_system(text, "sys.toml");
    BOOST_ERROR("no error for:\n" << text);
  } catch (const ConfigError& e) {
    for (const std::string& p : parts) BOOST_TEST(contains(e, p), "missing '" << p << "'");
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(first_order_norm_is_one_over_a) {
  for (const double a : {0.01, 0.5, 2.0, 100.0}) {
    const HinfNorm r = hinf_norm(first_order(a));
    BOOST_TEST(std::abs(r.norm * a - 1.0) <= kNormTol, "a = " << a << ": " << r.norm);
    BOOST_TEST(r.peak_frequency == 0.0);
  }
}

BOOST_AUTO_TEST_CASE(second_order_norm_is_the_resonance_peak) {
  double worst = 0.0, worst_lower = 0.0;
  for (const double zeta : {0.001, 0.05, 0.2, 0.5, 0.7})
    for (const double wn : {1.0, 3.0, 250.0}) {
      const HinfNorm r = hinf_norm(second_order(zeta, wn));
      const double exact = resonance_peak(zeta);
      worst = std::max(worst, std::abs(r.norm / exact - 1.0));
      worst_lower = std::max(worst_lower, std::abs(r.lower / exact - 1.0));
      BOOST_TEST(std::abs(r.norm / exact - 1.0) <= kNormTol,
                 "zeta = " << zeta << ", wn = " << wn << ": " << r.norm << " vs " << exact);
      // The peak is flat: σ(ω) ≈ γ(1 − c (ω − ω_r)²), so a 1e-10 accuracy in γ fixes ω to ~1e-5ζ.
      const double w_r = wn * std::sqrt(1.0 - 2.0 * zeta * zeta);
      BOOST_TEST(std::abs(r.peak_frequency / w_r - 1.0) <= 1e-4,
                 "zeta = " << zeta << ": peak " << r.peak_frequency << " vs " << w_r);
      BOOST_TEST(r.iterations <= 10);
      BOOST_TEST(r.lower <= exact * (1 + 1e-14));
      BOOST_TEST(r.upper >= exact * (1 - 1e-14));
      BOOST_TEST(r.upper == r.lower * (1 + 2e-10));
    }
  BOOST_TEST_MESSAGE("second order: worst relative error of the norm "
                     << worst << ", of its lower bound " << worst_lower);
}

BOOST_AUTO_TEST_CASE(second_order_without_a_peak_has_its_norm_at_zero_frequency) {
  for (const double zeta : {0.75, 1.0, 3.0}) {
    const HinfNorm r = hinf_norm(second_order(zeta, 2.0));
    BOOST_TEST(std::abs(r.norm - 1.0) <= kNormTol, "zeta = " << zeta << ": " << r.norm);
  }
}

BOOST_AUTO_TEST_CASE(mimo_diagonal_norm_is_the_largest_channel) {
  LinearSystem s = block_diagonal(first_order(2.0), second_order(0.1, 2.0));
  BOOST_TEST(std::abs(hinf_norm(s).norm / resonance_peak(0.1) - 1.0) <= kNormTol);
  // A feedthrough on channel 1: 3 + 1/(s + 2) peaks at ω = 0 with 3.5 < 5.03; with 6 + …, 6.5.
  s.D(0, 0) = 3.0;
  BOOST_TEST(std::abs(hinf_norm(s).norm / resonance_peak(0.1) - 1.0) <= kNormTol);
  s.D(0, 0) = 6.0;
  const HinfNorm r = hinf_norm(s);
  BOOST_TEST(std::abs(r.norm / 6.5 - 1.0) <= kNormTol);
  BOOST_TEST(r.peak_frequency == 0.0);
}

BOOST_AUTO_TEST_CASE(norm_reached_at_infinite_frequency) {
  // G = 2 − 1/(s + 1) = (2s + 1)/(s + 1): |G| rises from 1 at ω = 0 to 2 as ω → ∞.
  LinearSystem s = first_order(1.0);
  s.C(0, 0) = -1.0;
  s.D(0, 0) = 2.0;
  const HinfNorm r = hinf_norm(s);
  BOOST_TEST(std::abs(r.norm / 2.0 - 1.0) <= kNormTol);
  BOOST_TEST(std::isinf(r.peak_frequency));
  BOOST_TEST(max_singular_value(s, std::numeric_limits<double>::infinity()) == 2.0);
}

BOOST_AUTO_TEST_CASE(non_square_system_matches_a_refined_frequency_sweep) {
  // A fixed random stable system with 4 states, 2 inputs, 3 outputs and a feedthrough.
  LinearSystem s;
  s.A = Eigen::MatrixXd::NullaryExpr(4, 4, [] { return test::uniform(-1, 1); });
  s.A -= (s.A.eigenvalues().real().maxCoeff() + 0.3) * Eigen::MatrixXd::Identity(4, 4);
  s.B = Eigen::MatrixXd::NullaryExpr(4, 2, [] { return test::uniform(-1, 1); });
  s.C = Eigen::MatrixXd::NullaryExpr(3, 4, [] { return test::uniform(-1, 1); });
  s.D = Eigen::MatrixXd::NullaryExpr(3, 2, [] { return test::uniform(-0.3, 0.3); });
  const HinfNorm r = hinf_norm(s);
  // Log grid, then golden-section refinement around the best grid point.
  double best = 0.0, w_best = 0.0;
  for (int i = 0; i <= 4000; ++i) {
    const double w = std::pow(10.0, -3.0 + 6.0 * i / 4000.0);
    const double sv = max_singular_value(s, w);
    if (sv > best) best = sv, w_best = w;
  }
  double lo = w_best / 1.01, hi = w_best * 1.01;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 200; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (max_singular_value(s, a) > max_singular_value(s, b))
      hi = b;
    else
      lo = a;
  }
  const double refined =
      std::max({best, max_singular_value(s, 0.5 * (lo + hi)), max_singular_value(s, 0.0),
                max_singular_value(s, std::numeric_limits<double>::infinity())});
  BOOST_TEST(std::abs(r.norm / refined - 1.0) <= kNormTol, r.norm << " vs sweep " << refined);
  // The reported peak is where σ_max attains the norm.
  BOOST_TEST(std::abs(max_singular_value(s, r.peak_frequency) / r.norm - 1.0) <= 2e-10);
  // Scaling G scales the norm.
  s.C *= 7.0;
  s.D *= 7.0;
  BOOST_TEST(std::abs(hinf_norm(s).norm / (7.0 * r.norm) - 1.0) <= kNormTol);
}

BOOST_AUTO_TEST_CASE(looser_tolerance_is_honoured) {
  const HinfNorm r = hinf_norm(second_order(0.05, 1.0), {1e-3, 100});
  BOOST_TEST(std::abs(r.norm / resonance_peak(0.05) - 1.0) <= 1e-3);
}

BOOST_AUTO_TEST_CASE(zero_system_has_norm_zero) {
  LinearSystem s = second_order(0.3, 1.0);
  s.C.setZero();
  BOOST_TEST(hinf_norm(s).norm == 0.0);
}

BOOST_AUTO_TEST_CASE(unstable_or_marginal_a_gives_an_infinite_norm_error) {
  LinearSystem unstable = first_order(-0.1);  // pole at +0.1
  LinearSystem integrator = first_order(0.0);
  LinearSystem oscillator = second_order(0.0, 1.0);  // poles ±i
  for (const LinearSystem* s : {&unstable, &integrator, &oscillator}) {
    try {
      hinf_norm(*s);
      BOOST_ERROR("no error for A =\n" << s->A);
    } catch (const ConfigError& e) {
      BOOST_TEST(contains(e, "the H∞ norm is infinite: A has an eigenvalue with real part ≥ 0"));
      BOOST_TEST(contains(e, "λ = "));
    }
  }
  try {
    hinf_norm(unstable);
  } catch (const ConfigError& e) {
    BOOST_TEST(contains(e, "λ = 0.1 + 0i"));
  }
}

BOOST_AUTO_TEST_CASE(bad_options_are_rejected) {
  BOOST_CHECK_THROW(hinf_norm(first_order(1.0), {0.0, 100}), ConfigError);
  BOOST_CHECK_THROW(hinf_norm(first_order(1.0), {1e-10, 0}), ConfigError);
}

BOOST_AUTO_TEST_CASE(file_reads_matrices_and_defaults_d_to_zero) {
  const std::string path = write_temp("ok",
                                      "# 1/(s^2 + 0.1 s + 1)\n"
                                      "A = [[0, 1], [-1, -0.1]]\n"
                                      "B = [[0], [1]]\n"
                                      "C = [[1, 0]]\n");
  const LinearSystem s = read_linear_system(path);
  BOOST_TEST(s.states() == 2);
  BOOST_TEST(s.inputs() == 1);
  BOOST_TEST(s.outputs() == 1);
  BOOST_TEST(s.D.rows() == 1);
  BOOST_TEST(s.D(0, 0) == 0.0);
  BOOST_TEST(!s.has_storage());
  BOOST_TEST(s.A(1, 1) == -0.1);
  BOOST_TEST(std::abs(hinf_norm(s).norm / resonance_peak(0.05) - 1.0) <= kNormTol);
  std::remove(path.c_str());
}

BOOST_AUTO_TEST_CASE(file_reads_storage) {
  const LinearSystem s = parse_linear_system(
      "A = [[-1]]\nB = [[1]]\nC = [[1]]\nD = [[0.5]]\nP = [[2.5]]\n", "sys.toml");
  BOOST_TEST(s.has_storage());
  BOOST_TEST(s.P(0, 0) == 2.5);
  BOOST_TEST(s.D(0, 0) == 0.5);
}

BOOST_AUTO_TEST_CASE(file_errors_name_file_line_and_field) {
  const std::string ok_b = "B = [[0], [1]]\n", ok_c = "C = [[1, 0]]\n";
  expect_file_error("B = [[1]]\nC = [[1]]\n", {"sys.toml: A: missing"});
  expect_file_error("A = [[0, 1], [-1, -0.1]]\nB = [[1]]\n" + ok_c,
                    {"sys.toml:2: B: expected 2 rows (the states of A)", "got 1x1"});
  expect_file_error("A = [[0, 1], [-1, -0.1]]\n" + ok_b + "C = [[1, 0, 0]]\n",
                    {"sys.toml:3: C: expected 2 columns", "got 1x3"});
  expect_file_error("A = [[0, 1], [-1]]\n" + ok_b + ok_c,
                    {"sys.toml:1: A: row 2: expected 2 entries (as row 1), got 1"});
  expect_file_error("A = [[0, 1],\n     [-1, nan]]\n" + ok_b + ok_c,
                    {"sys.toml:2: A(2,2): expected a finite number, got nan"});
  expect_file_error("A = [[0, 1], [-1, 'x']]\n" + ok_b + ok_c,
                    {"sys.toml:1: A(2,2): expected a number"});
  expect_file_error("A = [[0, 1, 2], [-1, 0, 1]]\n" + ok_b + ok_c,
                    {"sys.toml:1: A: expected a square matrix", "got 2x3"});
  expect_file_error("A = 3\n" + ok_b + ok_c,
                    {"sys.toml:1: A: expected a matrix as an array of rows"});
  expect_file_error("A = [[0, 1], [-1, -0.1]]\n" + ok_b + ok_c + "D = [[0, 0]]\n",
                    {"sys.toml:4: D: expected 1x1", "got 1x2"});
  expect_file_error("A = [[0, 1], [-1, -0.1]]\n" + ok_b + ok_c + "P = [[1, 2], [3, 1]]\n",
                    {"sys.toml:4: P: expected a symmetric matrix", "P(2,1) = 3 but P(1,2) = 2"});
  expect_file_error("A = [[-1]]\nB = [[1]]\nC = [[1]]\nE = [[1]]\n",
                    {"sys.toml:4: E: unknown field (known: A, B, C, D, P)"});
  expect_file_error("A = [[-1]]\nB = [[1]\n", {"sys.toml:2: TOML syntax"});
  BOOST_CHECK_THROW(read_linear_system("/nonexistent/sys.toml"), ConfigError);
}

BOOST_AUTO_TEST_CASE(validate_catches_programmatic_mistakes) {
  LinearSystem s = first_order(1.0);
  s.D.resize(2, 1);
  s.D.setZero();
  BOOST_CHECK_THROW(hinf_norm(s), ConfigError);
  s = first_order(1.0);
  s.B(0, 0) = std::numeric_limits<double>::quiet_NaN();
  try {
    s.validate("here");
    BOOST_ERROR("no error");
  } catch (const ConfigError& e) {
    BOOST_TEST(contains(e, "here: B: expected finite entries"));
  }
}
