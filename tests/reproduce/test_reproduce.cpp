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

BOOST_AUTO_TEST_CASE(loglog_fit_and_scaling_claim) {
  const std::vector<double> x{5, 10, 20, 40, 80};
  std::vector<double> inverse, sqrt_inverse;
  for (double v : x) {
    inverse.push_back(3.0 / v);
    sqrt_inverse.push_back(3.0 / std::sqrt(v));
  }
  const LogLogFit f = fit_loglog(x, inverse);
  BOOST_TEST(f.slope == -1.0, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.intercept == std::log10(3.0), boost::test_tools::tolerance(1e-12));
  BOOST_TEST(f.slope_se < 1e-12);
  BOOST_TEST(verdict_text(scaling_claim(kText, f, -1.0, "K").verdict) == "holds");
  // A residual that shrinks only like K^-1/2 does not satisfy r <= c K^-1.
  BOOST_TEST(verdict_text(scaling_claim(kText, fit_loglog(x, sqrt_inverse), -1.0, "K").verdict) ==
             "fails");
  BOOST_CHECK_THROW(fit_loglog({1.0}, {1.0}), ConfigError);
  BOOST_CHECK_THROW(fit_loglog({1.0, 2.0}, {1.0, -1.0}), ConfigError);
}

BOOST_AUTO_TEST_CASE(improvement_claim_compares) {
  BOOST_TEST(verdict_text(improvement_claim(kText, "rms", 0.1, 0.2, "rad").verdict) == "holds");
  BOOST_TEST(verdict_text(improvement_claim(kText, "rms", 0.3, 0.2, "rad").verdict) == "fails");
}

// ---- answer files ----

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
