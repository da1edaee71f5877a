#define BOOST_TEST_MODULE reproduce
// `hinfcon reproduce`: the verdict rules on data made to fail, the answer files and their
// comparison, the self-contained HTML, and the quick reproduction itself compared with the
// committed answers under experiments/answers/ (as SUNDIALS compares its examples' .out files).
// A change that moves a reproduced claim fails `quick_reproduction_matches_the_committed_answers`;
// regenerate with `./build/hinfcon reproduce --quick --out out/report` and copy
// out/report/answers/*.txt to experiments/answers/ knowingly.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/reports/answers.h"
#include "hinfcon/reports/claims.h"
#include "hinfcon/reports/report.h"
#include "hinfcon/reports/residual.h"
#include "hinfcon/sim/stop.h"

using namespace hinfcon;
using namespace hinfcon::reports;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  BOOST_REQUIRE_MESSAGE(in, "cannot read " << p);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A trajectory with columns t, dissipation_residual, energy_balance, storage sampled at 100 Hz.
Trajectory synthetic_run(double (*D)(double), double (*E)(double)) {
  Trajectory tr;
  for (Signal s : {Signal::kTime, Signal::kDissipationResidual, Signal::kEnergyBalance,
                   Signal::kStorage})
    tr.columns.add(s);
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k;
    tr.rows.push_back({t, D(t), E(t), 1.0});
  }
  return tr;
}

const ClaimText kText{"test claim", "(96)", "test"};

}  // namespace

// ---- verdict rules: computed from the data, so a failing run must give "fails" ----

BOOST_AUTO_TEST_CASE(dissipation_claim_fails_on_a_run_with_positive_D) {
  const Trajectory good = synthetic_run([](double t) { return -t * t; },
                                        [](double t) { return 1e-10 * std::sin(t); });
  const Trajectory bad = synthetic_run([](double t) { return t > 5.0 ? 0.1 * (t - 5.0) : -t; },
                                       [](double t) { return 1e-10 * std::sin(t); });
  const Claim ok = dissipation_claim(kText, {{"good", &good}});
  BOOST_TEST(verdict_text(ok.verdict) == "holds");
  const Claim fail = dissipation_claim(kText, {{"good", &good}, {"bad", &bad}});
  BOOST_TEST(verdict_text(fail.verdict) == "fails");
  BOOST_TEST(fail.reason.find("bad") != std::string::npos);
  BOOST_TEST(fail.measured.find("0.5") != std::string::npos);  // max D = 0.1 (10 − 5)
}

BOOST_AUTO_TEST_CASE(dissipation_claim_allows_D_at_the_integration_error) {
  // D = +1e-9 with E ~ 1e-9: within 10 max|E|, integration error, not a violation.
  const Trajectory tr = synthetic_run([](double) { return 1e-9; },
                                      [](double t) { return 1e-9 * std::cos(t); });
  BOOST_TEST(verdict_text(dissipation_claim(kText, {{"r", &tr}}).verdict) == "holds");
}

BOOST_AUTO_TEST_CASE(energy_balance_claim_needs_convergence_with_the_tolerance) {
  const Trajectory loose = synthetic_run([](double) { return 0.0; },
                                         [](double t) { return 1e-8 * std::sin(t); });
  const Trajectory tight = synthetic_run([](double) { return 0.0; },
                                         [](double t) { return 1e-10 * std::sin(t); });
  const Trajectory stuck = synthetic_run([](double) { return 0.0; },
                                         [](double t) { return 0.9e-8 * std::sin(t); });
  const Claim ok = energy_balance_claim(kText, {{"loose", &loose}}, 1e-8, {"loose", &loose},
                                        {"tight", &tight}, 100.0);
  BOOST_TEST(verdict_text(ok.verdict) == "holds");
  // The same error at 100x tighter tolerances is not integration error: a modelling mismatch.
  const Claim bad = energy_balance_claim(kText, {{"loose", &loose}}, 1e-8, {"loose", &loose},
                                         {"stuck", &stuck}, 100.0);
  BOOST_TEST(verdict_text(bad.verdict) == "fails");
  const Trajectory big = synthetic_run([](double) { return 0.0; },
                                       [](double t) { return 1e-3 * std::sin(t); });
  BOOST_TEST(verdict_text(energy_balance_claim(kText, {{"big", &big}}, 1e-8, {"loose", &loose},
                                               {"tight", &tight}, 100.0)
                              .verdict) == "fails");
}

BOOST_AUTO_TEST_CASE(decay_claim_separates_decay_from_a_persistent_error) {
  Series decaying, slow, persistent;
  for (int k = 0; k <= 6000; ++k) {
    const double t = 0.01 * k;
    decaying.t.push_back(t);
    decaying.y.push_back(0.1 * std::exp(-0.2 * t) * std::cos(3 * t));
    slow.t.push_back(t);
    slow.y.push_back(0.01 * std::pow(std::max(t, 1e-3), -0.3) * std::sin(3.141592653589793 * t));
    persistent.t.push_back(t);
    persistent.y.push_back(0.1 * std::exp(-t) + 0.01 * std::sin(3.141592653589793 * t));
  }
  BOOST_TEST(verdict_text(decay_claim(kText, decaying, 10.0, 2.0).verdict) == "holds");
  const Claim s = decay_claim(kText, slow, 10.0, 2.0);
  BOOST_TEST(verdict_text(s.verdict) == "holds");
  BOOST_TEST(s.measured.find("t^(-0.3") != std::string::npos, s.measured);
  BOOST_TEST(verdict_text(decay_claim(kText, persistent, 10.0, 2.0).verdict) == "fails");
  const Envelope e = window_envelope(persistent, 10.0, 2.0);
  BOOST_TEST(e.t.size() == 25u);
  BOOST_TEST(e.t.front() == 11.0, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(loglog_fit_recovers_a_power_law) {
  const std::vector<double> x{5, 10, 20, 40, 80};
  std::vector<double> inverse;
  for (double v : x) inverse.push_back(3.0 / v);
  const LogLogFit f = fit_loglog(x, inverse);
  BOOST_TEST(f.slope == -1.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.intercept == std::log10(3.0), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.slope_se < 1e-12);
  BOOST_CHECK_THROW(fit_loglog({1.0}, {1.0}), ConfigError);
  BOOST_CHECK_THROW(fit_loglog({1.0, 2.0}, {1.0, -1.0}), ConfigError);
}

// ---- every rule returns each verdict it can return (issue 16: a rule that cannot fail is a
// defect) ----

BOOST_AUTO_TEST_CASE(bound_claim_returns_holds_fails_and_inconclusive) {
  BOOST_TEST(verdict_text(bound_claim(kText, "x", 0.5, Bound::kAtMost, 1.0, "W", "").verdict) ==
             "holds");
  BOOST_TEST(verdict_text(bound_claim(kText, "x", 1.5, Bound::kAtMost, 1.0, "W", "").verdict) ==
             "fails");
  BOOST_TEST(verdict_text(bound_claim(kText, "x", 1.5, Bound::kAbove, 1.0, "", "").verdict) ==
             "holds");
  BOOST_TEST(verdict_text(bound_claim(kText, "x", 1.0, Bound::kAbove, 1.0, "", "").verdict) ==
             "fails");
  // never holds on non-finite evidence: -inf (an empty maximum), NaN (nothing measured)
  for (double bad : {-INFINITY, INFINITY, NAN})
    for (Bound b : {Bound::kAtMost, Bound::kAbove})
      BOOST_TEST(verdict_text(bound_claim(kText, "x", bad, b, 1.0, "", "").verdict) ==
                 "inconclusive");
  const Claim c = bound_claim(kText, "max LHS", 2.0, Bound::kAtMost, 1.0, "W", "why");
  BOOST_TEST(c.measured == "max LHS = 2 W > 1 W");
}

namespace {

Trajectory stopped_run(StopKind kind, bool certified, double t) {
  Trajectory tr;
  tr.columns.add(Signal::kTime);
  tr.rows.push_back({0.0});
  tr.stopped_early = true;
  tr.stop_time = t;
  tr.stop.kind = kind;
  tr.stop.time = t;
  tr.stop.certified = certified;
  tr.stop.evidence = "test evidence";
  return tr;
}

}  // namespace

BOOST_AUTO_TEST_CASE(existence_claim_fails_only_on_a_certified_fold) {
  Trajectory through;
  through.columns.add(Signal::kTime);
  through.rows.push_back({0.0});
  const Trajectory fold = stopped_run(StopKind::kSmoothFold, true, 0.044);
  const Trajectory start = stopped_run(StopKind::kNoSolutionAtStart, true, 0.0);
  const Trajectory guess = stopped_run(StopKind::kFold, false, 0.01);
  const Trajectory diverged = stopped_run(StopKind::kDivergence, false, 0.05);
  BOOST_TEST(verdict_text(existence_claim(kText, {{"a", &through}, {"b", &through}}).verdict) ==
             "holds");
  const Claim f = existence_claim(kText, {{"y0 = 0.2", &through}, {"y0 = 0.3", &fold}});
  BOOST_TEST(verdict_text(f.verdict) == "fails");
  BOOST_TEST(f.measured.find("y0 = 0.3: smooth fold at t = 0.044 s (certified)") == 0u,
             f.measured);
  BOOST_TEST(f.measured.find("runs through up to y0 = 0.2") != std::string::npos);
  BOOST_TEST(verdict_text(existence_claim(kText, {{"s", &start}}).verdict) == "fails");
  BOOST_TEST(verdict_text(existence_claim(kText, {{"g", &guess}, {"f", &fold}}).verdict) ==
             "inconclusive");  // the first stop decides, and it is not certified
  BOOST_TEST(verdict_text(existence_claim(kText, {{"d", &diverged}}).verdict) == "inconclusive");
}

BOOST_AUTO_TEST_CASE(residual_region_claim_decides_on_stationary_tails_only) {
  // lhs <= release + dterm on every point, releases small against the d term: holds
  const TailBalance a{"K = 10", 7.5, 10.0, 0.010, 0.012, 0.001};
  const TailBalance b{"K = 20", 7.5, 10.0, 0.004, 0.006, -0.001};
  BOOST_TEST(verdict_text(residual_region_claim(kText, {a, b}, "").verdict) == "holds");
  // a point whose tail still releases storage: inconclusive, still transient
  const TailBalance transient{"K = 80", 7.5, 10.0, 0.040, 0.0001, 0.045};
  const Claim t = residual_region_claim(kText, {a, transient}, "");
  BOOST_TEST(verdict_text(t.verdict) == "inconclusive");
  BOOST_TEST(t.reason.find("still transient") != std::string::npos);
  BOOST_TEST(t.reason.find("K = 80") != std::string::npos);
  // the integrated inequality violated beyond the 1 % quadrature tolerance: fails, even if
  // another point is transient
  const TailBalance violated{"K = 40", 7.5, 10.0, 0.020, 0.010, 0.001};
  BOOST_TEST(verdict_text(residual_region_claim(kText, {violated, transient}, "").verdict) ==
             "fails");
  // within the tolerance: lhs 0.5 % above the right side
  const TailBalance edge{"K = 5", 7.5, 10.0, 1.005 * 0.011, 0.010, 0.001};
  BOOST_TEST(verdict_text(residual_region_claim(kText, {edge}, "").verdict) == "holds");
  BOOST_TEST(verdict_text(residual_region_claim(kText, {}, "").verdict) == "inconclusive");
}

// tail_balance against closed forms: constant σ, μ (the trapezoidal rule is exact), a storage
// and ∫‖d‖² linear in t.
BOOST_AUTO_TEST_CASE(tail_balance_integrates_the_residual_inequalities) {
  Trajectory tr;
  for (Signal s : {Signal::kTime, Signal::kStorage, Signal::kIntD2}) tr.columns.add(s);
  tr.columns.add(Signal::kSigma, 2);
  tr.columns.add(Signal::kMu, 2);
  tr.columns.add(Signal::kV, 2);
  tr.columns.add(Signal::kPhi1Error, 1);
  const double a = 0.3, b = -0.4, m = 0.1, k = 7.0;  // σ = (a, b), μ = (m, 0), v = −k σ
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    // t, S = 2 − 0.01 t, ∫‖d‖² = 0.5 t, σ, μ, v, Φ̃1 = 1 − 0.05 t
    tr.rows.push_back({t, 2.0 - 0.01 * t, 0.5 * t, a, b, m, 0.0, -k * a, -k * b, 1.0 - 0.05 * t});
  }
  const double s2 = a * a + b * b, alpha = 1.0, dt = 10.0 - 7.5;
  ResidualForm v;
  v.alpha = alpha;
  v.lambda_K = 20.0;
  const TailBalance bv = tail_balance(tr, v, 7.5, "V");
  BOOST_TEST(bv.t0 == 7.5, boost::test_tools::tolerance(1e-12));
  // (79): ℓ = (1+α)‖μ‖² + (λ/2)‖σ‖², δ = ‖d‖²/(2λ)
  BOOST_TEST(bv.lhs == ((1 + alpha) * m * m + 10.0 * s2) * dt, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(bv.dterm == 0.5 * dt / 40.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(bv.release == 0.01 * dt, boost::test_tools::tolerance(1e-9));
  ResidualForm h;
  h.law = ResidualForm::Law::kHinf;
  h.alpha = alpha;
  h.gamma_d = 0.5;
  h.Gamma1_inverse = Eigen::MatrixXd::Constant(1, 1, 0.5);  // Γ1 = 2
  const TailBalance bh = tail_balance(tr, h, 7.5, "H");
  // (94): ℓ = −σᵀv − ‖σ‖²/(4γ²) + (1+α)‖μ‖², δ = γ²‖d‖²; S = V3 + ½Φ̃1ᵀΓ1⁻¹Φ̃1
  BOOST_TEST(bh.lhs == (k * s2 - s2 / (4 * 0.25) + (1 + alpha) * m * m) * dt,
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(bh.dterm == 0.25 * 0.5 * dt, boost::test_tools::tolerance(1e-12));
  const double e0 = 1.0 - 0.05 * 7.5, e1 = 1.0 - 0.05 * 10.0;
  BOOST_TEST(bh.release == 0.01 * dt + 0.25 * (e0 * e0 - e1 * e1),
             boost::test_tools::tolerance(1e-9));
  BOOST_CHECK_THROW(tail_balance(tr, v, 9.95, "one sample"), ConfigError);
}

BOOST_AUTO_TEST_CASE(compensation_claim_needs_a_margin_over_the_spread) {
  BOOST_TEST(verdict_text(compensation_claim(kText, "rms", {0.5, 0.6, 0.55}).verdict) == "holds");
  BOOST_TEST(verdict_text(compensation_claim(kText, "rms", {1.1, 1.3, 0.9}).verdict) == "fails");
  // mean < 1 but one case worse, or a margin within 2 SE: inconclusive
  BOOST_TEST(verdict_text(compensation_claim(kText, "rms", {0.5, 0.6, 1.05}).verdict) ==
             "inconclusive");
  BOOST_TEST(verdict_text(compensation_claim(kText, "rms", {0.97, 0.999, 0.90}).verdict) ==
             "inconclusive");
  BOOST_TEST(verdict_text(compensation_claim(kText, "rms", {0.5}).verdict) == "inconclusive");
  BOOST_TEST(verdict_text(compensation_claim(kText, "rms", {1.2}).verdict) == "fails");
  BOOST_CHECK_THROW(compensation_claim(kText, "rms", {}), ConfigError);
}

BOOST_AUTO_TEST_CASE(claim_kinds_are_counted_and_failed_assumptions_are_design_findings) {
  Report r;
  Section s;
  ClaimText paper = kText, assumption = kText, impl = kText;
  assumption.kind = ClaimKind::kAssumption;
  impl.kind = ClaimKind::kImplementation;
  s.claims.push_back(bound_claim(paper, "x", 0.5, Bound::kAtMost, 1.0, "", ""));
  s.claims.push_back(bound_claim(paper, "x", 2.0, Bound::kAtMost, 1.0, "", ""));
  s.claims.push_back(bound_claim(assumption, "x", 2.0, Bound::kAtMost, 1.0, "", ""));
  s.claims.push_back(bound_claim(impl, "x", 0.5, Bound::kAtMost, 1.0, "", ""));
  r.sections.push_back(s);
  const ClaimCounts c = count_claims(r);
  BOOST_TEST(c.total() == 4);
  BOOST_TEST(c.of(ClaimKind::kPaper, Verdict::kFails) == 1);
  BOOST_TEST(c.of(ClaimKind::kAssumption, Verdict::kFails) == 1);
  BOOST_TEST(counts_text(c) ==
             "paper claims: 2 (1 holds, 1 fails); assumptions: 1 (1 fails: design findings); "
             "implementation checks: 1 (1 holds)");
  BOOST_TEST(verdict_label(Verdict::kFails, ClaimKind::kAssumption) == "fails (design finding)");
  BOOST_TEST(verdict_label(Verdict::kFails, ClaimKind::kPaper) == "fails");
}

BOOST_AUTO_TEST_CASE(answer_files_round_trip_and_compare_to_the_stated_digits) {
  AnswerFile a;
  a.number("slope", -1.02134567, 4);
  a.order("energy", 2.3e-9);
  a.text("verdict", "holds");
  const AnswerFile b = AnswerFile::parse(a.to_text("header line"), "a.txt");
  BOOST_TEST(compare_answers(a, b).empty());

  AnswerFile c;
  c.number("slope", -1.0216, 4);  // same to 4 digits (one unit in the last place)
  c.order("energy", 9.0e-9);      // same decade ± 1
  c.text("verdict", "holds");
  BOOST_TEST(compare_answers(b, c).empty());

  AnswerFile d;
  d.number("slope", -1.031, 4);
  d.order("energy", 5e-7);
  d.text("verdict", "fails");
  const auto diff = compare_answers(b, d);
  BOOST_TEST(diff.size() == 3u);

  AnswerFile e;
  e.number("slope", -1.0213, 4);
  e.text("extra", "x");
  const auto missing = compare_answers(b, e);
  BOOST_TEST(missing.size() == 3u);  // energy and verdict missing, extra unexpected
}

BOOST_AUTO_TEST_CASE(below_answers_bound_the_magnitude_only) {
  // A quantity that is zero but for integration error: the committed value is shown, the bound
  // is what is compared, whatever the sign and decade of the new value.
  AnswerFile a;
  a.below("min_D", -1.8e-9, 1e-8);
  const AnswerFile b = AnswerFile::parse(a.to_text("h"), "a.txt");
  BOOST_TEST(compare_answers(a, b).empty());
  BOOST_TEST(b.entries().front().bound == 1e-8);
  AnswerFile ok, too_big, nan;
  ok.below("min_D", 3e-11, 1e-8);
  too_big.below("min_D", -2e-8, 1e-8);
  nan.below("min_D", std::nan(""), 1e-8);
  BOOST_TEST(compare_answers(b, ok).empty());
  BOOST_TEST(compare_answers(b, too_big).size() == 1u);
  BOOST_TEST(compare_answers(b, nan).size() == 1u);
  AnswerFile as_digits;
  as_digits.number("min_D", -1.8e-9, 4);
  BOOST_TEST(compare_answers(b, as_digits).size() == 1u);  // the rule is part of the answer
  BOOST_TEST(compare_answers(as_digits, b).size() == 1u);  // both ways
  BOOST_CHECK_THROW(AnswerFile::parse("x = 1 ; below\n", "f"), ConfigError);
  BOOST_CHECK_THROW(AnswerFile::parse("x = 1 ; below -1\n", "f"), ConfigError);
}

BOOST_AUTO_TEST_CASE(answer_file_errors_name_the_line) {
  try {
    AnswerFile::parse("# c\nx = 1 ; digits 3\ny = abc ; digits 2\n", "f.txt");
    BOOST_FAIL("expected a ConfigError");
  } catch (const ConfigError& e) {
    BOOST_TEST(std::string(e.what()).find("f.txt:3:") == 0u);
  }
  BOOST_CHECK_THROW(AnswerFile::parse("x = 1 ; digits 3\nx = 2 ; digits 3\n", "f"), ConfigError);
  BOOST_CHECK_THROW(AnswerFile::parse("x = 1 ; bogus\n", "f"), ConfigError);
  BOOST_CHECK_THROW(AnswerFile::parse("no equals sign\n", "f"), ConfigError);
}

// ---- HTML ----

BOOST_AUTO_TEST_CASE(inline_svg_drops_namespaces_and_prefixes_ids) {
  const std::string svg =
      "<?xml version=\"1.0\"?>\n<svg viewBox=\"0 0 10 10\"\n xmlns=\"http://www.w3.org/2000/svg\"\n"
      " xmlns:xlink=\"http://www.w3.org/1999/xlink\">\n<defs><path id='gpPt1' d='M0,0'/></defs>\n"
      "<use xlink:href='#gpPt1'/><g clip-path=\"url(#c1)\"><clipPath id=\"c1\"/></g></svg>\n";
  const std::string s = inline_svg(svg, "f3-");
  BOOST_TEST(s.rfind("<svg", 0) == 0u);
  BOOST_TEST(s.find("http") == std::string::npos);
  BOOST_TEST(s.find("id='f3-gpPt1'") != std::string::npos);
  BOOST_TEST(s.find("xlink:href='#f3-gpPt1'") != std::string::npos);
  BOOST_TEST(s.find("url(#f3-c1)") != std::string::npos);
  BOOST_TEST(s.find("id=\"f3-c1\"") != std::string::npos);
  BOOST_TEST(html_escaped("a<b & \"c\">") == "a&lt;b &amp; &quot;c&quot;&gt;");
}

// ---- the quick reproduction ----

BOOST_AUTO_TEST_CASE(quick_reproduction_matches_the_committed_answers,
                     *boost::unit_test::timeout(900)) {
  const fs::path exe = fs::path(HINFCON_BINARY_DIR) / "hinfcon";
  BOOST_REQUIRE_MESSAGE(fs::exists(exe), exe << " is missing: build the hinfcon target first");
  const fs::path out = fs::path(HINFCON_BINARY_DIR) / "test-reproduce" / "report";
  // the test's own output: removed first, so that a report left by an older build (without the
  // output-directory marker) does not make `reproduce` refuse the directory
  fs::remove_all(out);
  const std::string cmd = "'" + exe.string() + "' reproduce --quick --out '" + out.string() + "'";
  BOOST_TEST_MESSAGE("running " << cmd);
  BOOST_REQUIRE_EQUAL(std::system(cmd.c_str()), 0);

  // Answers: the same files, every entry agreeing under its rule.
  const fs::path committed = fs::path(HINFCON_SOURCE_DIR) / "experiments" / "answers";
  std::set<std::string> expected_files, got_files;
  for (const auto& f : fs::directory_iterator(committed)) expected_files.insert(f.path().filename());
  for (const auto& f : fs::directory_iterator(out / "answers")) got_files.insert(f.path().filename());
  BOOST_TEST(expected_files == got_files, boost::test_tools::per_element());
  for (const std::string& name : expected_files) {
    if (!got_files.count(name)) continue;
    const AnswerFile want = AnswerFile::parse(slurp(committed / name), (committed / name).string());
    const AnswerFile got = AnswerFile::parse(slurp(out / "answers" / name), name);
    for (const std::string& d : compare_answers(want, got)) BOOST_ERROR(name << ": " << d);
  }

  // Markdown: every png it links exists.
  const std::string md = slurp(out / "index.md");
  const std::regex md_link(R"re(\]\((figures/[^)]+\.png)\))re");
  int md_figures = 0;
  for (auto it = std::sregex_iterator(md.begin(), md.end(), md_link); it != std::sregex_iterator();
       ++it) {
    ++md_figures;
    BOOST_TEST(fs::exists(out / (*it)[1].str()), "missing " << (*it)[1].str());
  }
  BOOST_TEST(md_figures > 0);

  // HTML: one inlined svg per figure, each from a file that exists, and no external reference.
  const std::string html = slurp(out / "index.html");
  const std::regex data_fig(R"re(data-figure="([^"]+)")re");
  int html_figures = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), data_fig);
       it != std::sregex_iterator(); ++it) {
    ++html_figures;
    BOOST_TEST(fs::exists(out / (*it)[1].str()), "missing " << (*it)[1].str());
  }
  BOOST_TEST(html_figures == md_figures);
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
  BOOST_TEST(svgs == static_cast<std::size_t>(html_figures));
  BOOST_TEST(html.find("http://") == std::string::npos);
  BOOST_TEST(html.find("https://") == std::string::npos);
  const std::regex external(R"re((src|href)\s*=\s*["'](?!#)[^"']*["'])re", std::regex::icase);
  BOOST_TEST(!std::regex_search(html, external), "the page references a file or URL");
  BOOST_TEST(html.find("<link") == std::string::npos);
  BOOST_TEST(html.find("<script") == std::string::npos);

  // Headless Chromium (only where it is installed): the page renders offline to a screenshot.
  if (std::system("command -v chromium >/dev/null 2>&1") == 0) {
    const fs::path png = out.parent_path() / "screenshot.png";
    const std::string render = "bash '" + std::string(HINFCON_SOURCE_DIR) +
                               "/tests/reproduce/render_check.sh' '" + (out / "index.html").string() +
                               "' '" + png.string() + "'";
    BOOST_TEST(std::system(render.c_str()) == 0, render);
    BOOST_TEST(fs::exists(png));
    if (fs::exists(png)) BOOST_TEST(fs::file_size(png) > 50000u, "screenshot looks blank");
  } else {
    BOOST_TEST_MESSAGE("chromium not installed: render check skipped");
  }
}
