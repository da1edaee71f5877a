#define BOOST_TEST_MODULE fit
#include <Eigen/LU>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/test_utils.h"
#include "hinfcon/analysis/fit/backlash_fit.h"
#include "hinfcon/analysis/fit/data.h"
#include "hinfcon/analysis/fit/deadzone_fit.h"
#include "hinfcon/analysis/fit/report.h"
#include "hinfcon/common/error.h"

using namespace hinfcon;
using namespace hinfcon::fit;

namespace {

// Joint 1 of the reference scenario (../shared/scenarios/planar2-wall.md).
const DeadzoneParams kDeadzone{1.2, 2.0, 0.9, -1.5};
const BacklashParams kBacklash{1.1, 1.0, -0.8};

// A correct estimator with honest standard errors lands within 3 of them with probability
// 99.7 % per parameter; the seeds are fixed, so a pass is reproducible.
constexpr double kStdErrors = 3.0;

bool message_contains(const ConfigError& e, const std::string& part) {
  const bool ok = std::string(e.what()).find(part) != std::string::npos;
  if (!ok) BOOST_TEST_MESSAGE("message was: " << e.what());
  return ok;
}

// The largest |estimate − truth| / standard error over the parameters.
double worst_z(const FitSummary& s, const Eigen::VectorXd& truth) {
  return ((s.estimate - truth).cwiseQuotient(s.std_error)).cwiseAbs().maxCoeff();
}

Eigen::VectorXd truth_of(const DeadzoneParams& p) {
  return Eigen::Vector4d(p.m_r, p.b_r, p.m_l, p.b_l);
}

SynthOptions synth(std::uint64_t seed, double outliers = 0.0) {
  SynthOptions o;
  o.samples = 2000;
  o.noise = 0.05;
  o.outliers = outliers;
  o.seed = seed;
  return o;
}

FitOptions with_loss(Loss loss) {
  FitOptions o;
  o.loss = loss;
  return o;
}

}  // namespace

BOOST_AUTO_TEST_CASE(deadzone_fit_recovers_known_parameters) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const DeadzoneFit f = fit_deadzone(synth_deadzone(kDeadzone, 1, synth(seed)));
    BOOST_TEST(f.summary.converged);
    BOOST_TEST(worst_z(f.summary, truth_of(kDeadzone)) <= kStdErrors, "seed " << seed);
    // The residuals are the noise: σ̂ within 10 % of 0.05 (its sampling error is 1/√(2N) ≈ 1.6 %
    // for N = 2000, and the robust σ's about 2.6 %).
    BOOST_TEST(f.summary.stats.rms == 0.05, boost::test_tools::tolerance(0.1));
    BOOST_TEST(f.summary.stats.robust_sigma == 0.05, boost::test_tools::tolerance(0.1));
  }
}

BOOST_AUTO_TEST_CASE(deadzone_standard_errors_are_least_squares_theory) {
  // Least squares on the right branch τ = m_r (u − b_r) has Jacobian rows [u − b_r, −m_r], so
  // Cov(m_r, b_r) = s² (JᵀJ)⁻¹ over the samples with u > b_r, s² = Σr²/(N − 4), and the branches
  // do not couple. Computed here by hand from the data and the estimate.
  const DeadzoneSamples d = synth_deadzone(kDeadzone, 1, synth(7));
  const DeadzoneFit f = fit_deadzone(d);
  const double m = f.params.m_r, b = f.params.b_r;
  Eigen::Matrix2d jtj = Eigen::Matrix2d::Zero();
  for (std::size_t k = 0; k < d.u.size(); ++k)
    if (d.u[k] > b) {
      const Eigen::Vector2d row(d.u[k] - b, -m);
      jtj += row * row.transpose();
    }
  const double s2 = f.summary.residuals.squaredNorm() / (static_cast<double>(d.u.size()) - 4.0);
  const Eigen::Matrix2d expected = s2 * jtj.inverse();
  // Both are exact linear algebra on the same numbers: agreement to 1e-9 relative.
  const Eigen::Matrix2d fitted = f.summary.covariance.topLeftCorner(2, 2);
  BOOST_TEST(test::matrices_near(fitted, expected, 1e-9 * expected.norm()));
  BOOST_TEST((f.summary.covariance.topRightCorner<2, 2>().isZero()));
}

BOOST_AUTO_TEST_CASE(robust_standard_errors_cost_about_five_percent_without_outliers) {
  // Huber at a = 1.345 σ and Cauchy at 2.385 σ have asymptotic efficiency 0.95 for Gaussian noise,
  // so their standard errors exceed least squares' by 1/√0.95 = 1.026; allow 0.97–1.12 for the
  // sampling error of the ψ sums at N = 2000.
  const DeadzoneSamples d = synth_deadzone(kDeadzone, 1, synth(11));
  const FitSummary ls = fit_deadzone(d).summary;
  for (Loss loss : {Loss::kHuber, Loss::kCauchy}) {
    const FitSummary robust = fit_deadzone(d, with_loss(loss)).summary;
    for (int i = 0; i < 4; ++i) {
      const double ratio = robust.std_error[i] / ls.std_error[i];
      BOOST_TEST(ratio >= 0.97);
      BOOST_TEST(ratio <= 1.12);
    }
    // The estimated scale is k σ with σ = 0.05 (within the 10 % of the robust σ estimate).
    BOOST_TEST(robust.loss_scale == (loss == Loss::kHuber ? 1.345 : 2.3849) * 0.05,
               boost::test_tools::tolerance(0.1));
  }
}

BOOST_AUTO_TEST_CASE(gross_outliers_need_a_robust_loss) {
  // 5 % one-sided gross errors. Huber and Cauchy recover the truth within 3 of their standard
  // errors (Huber's residual pull ε·a ≈ 0.05 · 0.067 N m stays below one standard error at
  // N = 2000, fit_options.h). Least squares does not: its own standard errors swell with the
  // outliers (so it may still look "within 3" of them), but measured against the precision the
  // data allow, the robust fit's, it is off by more than 10.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const DeadzoneSamples d = synth_deadzone(kDeadzone, 1, synth(seed, 0.05));
    const FitSummary ls = fit_deadzone(d).summary;
    for (Loss loss : {Loss::kHuber, Loss::kCauchy}) {
      const FitSummary robust = fit_deadzone(d, with_loss(loss)).summary;
      BOOST_TEST(worst_z(robust, truth_of(kDeadzone)) <= kStdErrors,
                 "seed " << seed << ", loss " << loss_name(loss));
      BOOST_TEST(robust.stats.beyond_3_sigma >= 100);  // the 100 outliers are flagged
      FitSummary ls_in_robust_units = ls;
      ls_in_robust_units.std_error = robust.std_error;
      BOOST_TEST(worst_z(ls_in_robust_units, truth_of(kDeadzone)) > 10.0, "seed " << seed);
      BOOST_TEST((ls.std_error.array() > 5.0 * robust.std_error.array()).all());
    }
  }
}

BOOST_AUTO_TEST_CASE(backlash_fit_recovers_parameters_from_a_reversing_sinusoid) {
  const Eigen::VectorXd truth = Eigen::Vector3d(kBacklash.m, kBacklash.b_r, kBacklash.b_l);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const BacklashSeries s = synth_backlash(kBacklash, synth(seed));
    const BacklashFit f = fit_backlash(s);
    BOOST_TEST(f.summary.converged);
    BOOST_TEST(worst_z(f.summary, truth) <= kStdErrors, "seed " << seed);
    BOOST_TEST(f.summary.stats.rms == 0.05, boost::test_tools::tolerance(0.1));
    // With outliers, the redescending loss still recovers the truth.
    const BacklashSeries dirty = synth_backlash(kBacklash, synth(seed, 0.05));
    BOOST_TEST(worst_z(fit_backlash(dirty, with_loss(Loss::kCauchy)).summary, truth) <= kStdErrors,
               "seed " << seed << " with outliers");
  }
}

BOOST_AUTO_TEST_CASE(backlash_model_is_the_play_along_the_record) {
  // By hand, m = 1.1, b_r = 1, b_l = −0.8, τ(0) measured 5 (clamped to the band at u = 0, whose
  // top is 0.88): u = 0, 2, 1, −1 gives 0.88, 1.1 (right branch), 1.1 (inside), −0.22 (left).
  const std::vector<double> tau = simulate_backlash(kBacklash, {0.0, 2.0, 1.0, -1.0}, 5.0);
  const std::vector<double> expected{0.88, 1.1, 1.1, -0.22};
  for (std::size_t k = 0; k < tau.size(); ++k)
    BOOST_TEST(tau[k] == expected[k], boost::test_tools::tolerance(test::kRoundoff));
  // Ignoring the hysteresis is not an option: on a reversing sinusoid the loop is 2 N m wide,
  // and the fitted play leaves only the noise.
  const BacklashFit f = fit_backlash(synth_backlash(kBacklash, synth(4)));
  BOOST_TEST(f.summary.stats.max_abs <= 6.0 * 0.05);  // Gaussian tail over 2000 samples
}

BOOST_AUTO_TEST_CASE(csv_round_trip_and_columns) {
  const std::vector<DeadzoneSamples> joints{synth_deadzone(kDeadzone, 1, synth(1)),
                                            synth_deadzone(kDeadzone, 2, synth(2))};
  const std::vector<DeadzoneSamples> back = parse_deadzone_csv(deadzone_csv(joints), "mem");
  BOOST_TEST_REQUIRE(back.size() == 2u);
  for (std::size_t j = 0; j < 2; ++j) {
    BOOST_TEST(back[j].joint == joints[j].joint);
    BOOST_TEST(back[j].u == joints[j].u);  // %.17g round-trips exactly
    BOOST_TEST(back[j].tau == joints[j].tau);
  }
  // Column order is free, extra columns are ignored, comments skipped, one joint without 'joint'.
  const auto one = parse_deadzone_csv("# bench run 3\ntau, extra, u\n1.5, x, 3\n0, y, 1\n", "m");
  BOOST_TEST_REQUIRE(one.size() == 1u);
  BOOST_TEST(one[0].joint == 1);
  BOOST_TEST(one[0].u == (std::vector<double>{3.0, 1.0}));
  const BacklashSeries s = synth_backlash(kBacklash, synth(3));
  const BacklashSeries s2 = parse_backlash_csv(backlash_csv(s), "mem");
  BOOST_TEST(s2.t == s.t);
  BOOST_TEST(s2.tau == s.tau);
}

BOOST_AUTO_TEST_CASE(synthetic_data_is_what_it_says) {
  SynthOptions clean = synth(5);
  clean.noise = 0.0;
  const DeadzoneSamples d = synth_deadzone(kDeadzone, 3, clean);
  BOOST_TEST(d.joint == 3);
  BOOST_TEST_REQUIRE(d.u.size() == 2000u);
  for (std::size_t k = 0; k < d.u.size(); ++k) {
    BOOST_TEST_REQUIRE(d.tau[k] == deadzone(kDeadzone, d.u[k]));
    BOOST_TEST_REQUIRE(d.u[k] >= kDeadzone.b_l - 3.5);  // [b_l − w, b_r + w], w = 3.5
    BOOST_TEST_REQUIRE(d.u[k] <= kDeadzone.b_r + 3.5);
  }
  clean.outliers = 0.05;
  const DeadzoneSamples dirty = synth_deadzone(kDeadzone, 1, clean);
  int gross = 0;
  for (std::size_t k = 0; k < dirty.u.size(); ++k) {
    const double e = dirty.tau[k] - deadzone(kDeadzone, dirty.u[k]);
    BOOST_TEST_REQUIRE(e >= 0.0);  // one-sided
    gross += e > 0.0 ? 1 : 0;
  }
  BOOST_TEST(gross == 100);  // round(0.05 · 2000)
}

BOOST_AUTO_TEST_CASE(bad_data_is_refused_with_a_clear_message) {
  BOOST_CHECK_EXCEPTION(
      parse_deadzone_csv("joint,u\n1,0.5\n", "dz.csv"), ConfigError,
      [](const ConfigError& e) { return message_contains(e, "dz.csv: missing column 'tau'"); });
  BOOST_CHECK_EXCEPTION(
      parse_backlash_csv("u,tau\n0.5,1\n", "bl.csv"), ConfigError,
      [](const ConfigError& e) { return message_contains(e, "bl.csv: missing column 't'"); });
  BOOST_CHECK_EXCEPTION(parse_deadzone_csv("u,tau\n0.5,1\n0.7,nan\n", "dz.csv"), ConfigError,
                        [](const ConfigError& e) {
                          return message_contains(e, "dz.csv:3: column 'tau' is not finite (nan)");
                        });
  BOOST_CHECK_EXCEPTION(parse_deadzone_csv("u,tau\n-inf,1\n", "dz.csv"), ConfigError,
                        [](const ConfigError& e) {
                          return message_contains(e, "dz.csv:2: column 'u' is not finite");
                        });
  BOOST_CHECK_EXCEPTION(
      parse_deadzone_csv("u,tau\n0.5,1x\n", "dz.csv"), ConfigError,
      [](const ConfigError& e) { return message_contains(e, "cannot read '1x' as a number"); });
  BOOST_CHECK_EXCEPTION(
      parse_deadzone_csv("u,tau\n0.5\n", "dz.csv"), ConfigError,
      [](const ConfigError& e) { return message_contains(e, "dz.csv:2: expected 2 fields"); });
  BOOST_CHECK_EXCEPTION(parse_deadzone_csv("joint,u,tau\n0,0.5,1\n", "dz.csv"), ConfigError,
                        [](const ConfigError& e) { return message_contains(e, "joint number"); });
  BOOST_CHECK_EXCEPTION(parse_backlash_csv("t,u,tau\n0,0,0\n0.2,1,0\n0.1,2,0\n", "bl.csv"),
                        ConfigError, [](const ConfigError& e) {
                          return message_contains(e, "bl.csv:4: time stamps must increase");
                        });
  // The same checks guard data built in code.
  DeadzoneSamples nan_data = synth_deadzone(kDeadzone, 1, synth(1));
  nan_data.u[7] = INFINITY;
  BOOST_CHECK_EXCEPTION(fit_deadzone(nan_data), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "column u: sample 8 is not finite");
  });
  BacklashSeries back = synth_backlash(kBacklash, synth(1));
  back.t[10] = back.t[9];
  BOOST_CHECK_EXCEPTION(fit_backlash(back), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "time stamps must increase strictly, sample 11");
  });
}

BOOST_AUTO_TEST_CASE(too_few_samples_are_refused) {
  const DeadzoneSamples three{1, {-3.0, 0.0, 3.0}, {-1.0, 0.0, 1.0}};
  BOOST_CHECK_EXCEPTION(fit_deadzone(three), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "3 samples for 4 parameters");
  });
  const BacklashSeries three_bl{{0.0, 1.0, 2.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 0.0}};
  BOOST_CHECK_EXCEPTION(fit_backlash(three_bl), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "3 samples for 3 parameters");
  });
}

BOOST_AUTO_TEST_CASE(unidentifiable_slopes_are_named) {
  // Only the left half of the data: nothing beyond b_r > 0.
  DeadzoneSamples left = synth_deadzone(kDeadzone, 1, synth(1)), right = left, band = left;
  left.u.clear();
  left.tau.clear();
  right.u.clear();
  right.tau.clear();
  band.u.clear();
  band.tau.clear();
  const DeadzoneSamples all = synth_deadzone(kDeadzone, 1, synth(1));
  for (std::size_t k = 0; k < all.u.size(); ++k) {
    DeadzoneSamples& to = all.u[k] <= 0.0 ? left : right;
    to.u.push_back(all.u[k]);
    to.tau.push_back(all.tau[k]);
    // Positive commands that never leave the dead band, plus the whole left side.
    if (all.u[k] < kDeadzone.b_r) {
      band.u.push_back(all.u[k]);
      band.tau.push_back(all.tau[k]);
    }
  }
  BOOST_CHECK_EXCEPTION(fit_deadzone(left), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "no sample has u > 0") &&
           message_contains(e, "the right slope m_r cannot be identified");
  });
  BOOST_CHECK_EXCEPTION(fit_deadzone(right), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "the left slope m_l cannot be identified");
  });
  BOOST_CHECK_EXCEPTION(fit_deadzone(band), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "the right slope m_r cannot be identified");
  });
  // A right branch that falls instead of rising: m_r is driven onto its positive lower bound.
  DeadzoneSamples falling = all;
  for (std::size_t k = 0; k < falling.u.size(); ++k)
    if (falling.u[k] > kDeadzone.b_r) falling.tau[k] = -0.5 * (falling.u[k] - kDeadzone.b_r);
  BOOST_CHECK_EXCEPTION(fit_deadzone(falling), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "the right slope m_r cannot be identified");
  });
  // A backlash record that never falls, and one whose fall is shorter than the gap b_r − b_l
  // (the left branch is never engaged).
  BacklashSeries rise, short_fall;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.01 * k;
    rise.t.push_back(t);
    rise.u.push_back(3.0 * t);
    short_fall.t.push_back(t);
    short_fall.u.push_back(k < 100 ? 3.0 * t : 3.0 - 0.01 * (k - 100));  // falls by 1 < 1.8
  }
  rise.tau = simulate_backlash(kBacklash, rise.u, 0.0);
  short_fall.tau = simulate_backlash(kBacklash, short_fall.u, 0.0);
  BOOST_CHECK_EXCEPTION(fit_backlash(rise), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "u never falls") && message_contains(e, "b_l cannot be identified");
  });
  BOOST_CHECK_EXCEPTION(fit_backlash(short_fall), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "b_l cannot be identified");
  });
}

BOOST_AUTO_TEST_CASE(options_are_checked) {
  const DeadzoneSamples d = synth_deadzone(kDeadzone, 1, synth(1));
  FitOptions o;
  o.init = {1.0, 1.0, 1.0};
  BOOST_CHECK_EXCEPTION(fit_deadzone(d, o), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "init: expected 4 values (m_r, b_r, m_l, b_l), got 3");
  });
  o.init = {1.0, -1.0, 1.0, -1.0};
  BOOST_CHECK_EXCEPTION(fit_deadzone(d, o), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "init: b_r = -1 lies outside its bounds [0, inf]");
  });
  o = {};
  o.loss_scale = 0.1;
  BOOST_CHECK_EXCEPTION(fit_deadzone(d, o), ConfigError,
                        [](const ConfigError& e) { return message_contains(e, "loss-scale"); });
  BOOST_CHECK_EXCEPTION(parse_loss("l1"), ConfigError, [](const ConfigError& e) {
    return message_contains(e, "expected none, huber or cauchy, got 'l1'");
  });
  // A given guess and bounds are used: a bound that excludes the truth is active at the end.
  o = {};
  o.init = {1.0, 1.0, 1.0, -1.0};
  o.upper = {INFINITY, 1.5, INFINITY, 0.0};
  const FitSummary s = fit_deadzone(d, o).summary;
  BOOST_TEST(s.initial[1] == 1.0);
  BOOST_TEST(s.estimate[1] == 1.5);
  BOOST_TEST(s.at_bound[1]);
  BOOST_TEST(!s.at_bound[0]);
}

BOOST_AUTO_TEST_CASE(reports_hold_the_estimates) {
  std::vector<DeadzoneFit> fits{fit_deadzone(synth_deadzone(kDeadzone, 1, synth(1))),
                                fit_deadzone(synth_deadzone(kDeadzone, 2, synth(2)))};
  Provenance from{"hinfcon fit deadzone --synth", "synthetic",
                  std::vector<Eigen::VectorXd>{truth_of(kDeadzone), truth_of(kDeadzone)}, synth(1)};
  const nlohmann::json j = nlohmann::json::parse(deadzone_fit_json(fits, from));
  BOOST_TEST(j["joints"].size() == 2u);
  const nlohmann::json& m_r = j["joints"][0]["parameters"]["m_r"];
  BOOST_TEST(m_r["estimate"].get<double>() == fits[0].params.m_r);
  BOOST_TEST(m_r["std_error"].get<double>() == fits[0].summary.std_error[0]);
  BOOST_TEST(m_r["true"].get<double>() == 1.2);
  BOOST_TEST(m_r["upper"].is_null());  // +inf
  BOOST_TEST(j["joints"][1]["solver"]["termination"].get<std::string>() == "CONVERGENCE");
  BOOST_TEST(j["joints"][0]["phi2"][1].get<double>() == -fits[0].params.m_r * fits[0].params.b_r);
  // The fragment: Φ̂2(0) in the coordinates of (56), 4 per joint, in order.
  const std::string toml = deadzone_toml_fragment(fits, from);
  const Eigen::Vector4d phi = fits[1].params.phi();
  char tail[64];
  std::snprintf(tail, sizeof tail, "%.17g]\n", phi[3]);
  BOOST_TEST(toml.find("[controller]\nphi2_hat0 = [") != std::string::npos);
  BOOST_TEST(toml.find(tail) != std::string::npos);
  fits[1].joint = 3;
  BOOST_CHECK_EXCEPTION(deadzone_toml_fragment(fits, from), ConfigError,
                        [](const ConfigError& e) { return message_contains(e, "without gaps"); });
  const BacklashFit b = fit_backlash(synth_backlash(kBacklash, synth(1)));
  const nlohmann::json jb = nlohmann::json::parse(backlash_fit_json(b, {"cmd", "bl.csv", {}, {}}));
  BOOST_TEST(jb["joints"][0]["parameters"]["b_l"]["estimate"].get<double>() == b.params.b_l);
  BOOST_TEST(jb["joints"][0]["parameters"]["b_l"].count("true") == 0u);
  BOOST_TEST(backlash_toml_fragment(b, {"cmd", "bl.csv", {}, {}}).find("(61)") !=
             std::string::npos);
}
