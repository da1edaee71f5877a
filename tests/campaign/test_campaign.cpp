// Campaigns (issue 19): the designs against their defining properties, the campaign file, the
// journal's records, the scheduler model against closed forms, and the driver: the same table for
// any number of threads, nothing recomputed from a journal, the boundary found by bisection.
#ifndef BOOST_TEST_MODULE
#define BOOST_TEST_MODULE campaign
#endif
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "hinfcon/analysis/campaign/outputs.h"
#include "hinfcon/analysis/campaign/sampling.h"
#include "hinfcon/analysis/campaign/scheduler_model.h"
#include "hinfcon/common/error.h"
#include "hinfcon/scenario/scenario_file.h"

using namespace hinfcon;
using namespace hinfcon::campaign;

namespace {

// Every elementary interval [j/b^k, (j+1)/b^k) of every axis holds exactly one of b^k points.
void check_stratified(const UnitPoints& p, int base) {
  const int n = static_cast<int>(p.size());
  for (std::size_t d = 0; d < p[0].size(); ++d) {
    std::vector<int> count(n, 0);
    for (const auto& x : p) ++count[static_cast<int>(std::floor(x[d] * n))];
    for (int j = 0; j < n; ++j) BOOST_TEST_REQUIRE(count[j] == 1, "axis " << d << " cell " << j << " base " << base);
  }
}

const char* kCampaign = R"(
[campaign]
name = "unit"
scenario = "planar2-wall"
controllers = ["hinf1", "hinf2"]
[base.numerics]
T = 0.5
[base.disturbance]
terms = [{ channel = "torque", component = 2, kind = "const", amplitude = 0.0 }]
[[axis]]
key = "start.path_parameter"
values = [0.1, 0.2, 0.3]
[[axis]]
key = "disturbance.terms[1].amplitude"
values = [0.0, 1.0]
[boundary]
axis = "start.path_parameter"
iterations = 6
)";

// A stand-in for the closed loop: it exists for y(0) < 0.2 + 0.01 a (a the disturbance), folds
// beyond, and its cost depends on nothing.
PointResult fake_run(const Job& j) {
  const Scenario sc = parse_scenario(j.scenario_text, "fake", "fake");
  PointResult r;
  const double y0 = *sc.start.path_parameter, a = sc.disturbance.terms.at(0).args.at(0);
  r.outcome = y0 < 0.2 + 0.01 * a ? Outcome::kRan : Outcome::kSmoothFold;
  r.certified = r.outcome != Outcome::kRan;
  r.metric(Metric::kStopTime) = r.outcome == Outcome::kRan ? NAN : 1.0 / y0;
  r.metric(Metric::kGainScale) = y0 * (j.controller == "hinf1" ? 1.0 : 2.0);
  r.wall_s = 1e-3;
  return r;
}

std::string temp_path(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("hinfcon-test-campaign-" + name);
  std::filesystem::remove(p);
  return p.string();
}

}  // namespace

BOOST_AUTO_TEST_CASE(splitmix_reference_value) {
  SplitMix64 g(0);  // the reference implementation's first output for seed 0
  BOOST_TEST(g.next() == 0xe220a8397b1dcdafULL);
}

BOOST_AUTO_TEST_CASE(sobol_first_points_and_nets) {
  const UnitPoints p = sobol(8, 2);
  const std::set<std::pair<double, double>> want = {
      {0, 0}, {0.5, 0.5}, {0.25, 0.75}, {0.75, 0.25}, {0.125, 0.625}, {0.625, 0.125},
      {0.375, 0.375}, {0.875, 0.875}};
  std::set<std::pair<double, double>> got;
  for (const auto& x : p) got.insert({x[0], x[1]});
  BOOST_TEST((got == want));
  check_stratified(sobol(64, kSobolMaxDim), 2);
  check_stratified(sobol(64, kSobolMaxDim, 64), 2);  // every block of 2^k points
  // Dimensions 1 and 2 form a (0, 6, 2)-net: every elementary box of area 1/64 holds one point.
  const UnitPoints q = sobol(64, 2);
  for (int a = 0; a <= 6; ++a) {
    std::vector<int> count(64, 0);
    for (const auto& x : q)
      ++count[static_cast<int>(std::floor(x[0] * (1 << a))) * (1 << (6 - a)) +
              static_cast<int>(std::floor(x[1] * (1 << (6 - a))))];
    for (int c : count) BOOST_TEST_REQUIRE(c == 1);
  }
  BOOST_CHECK_THROW(sobol(4, kSobolMaxDim + 1), ConfigError);
}

BOOST_AUTO_TEST_CASE(halton_radical_inverse) {
  BOOST_TEST(radical_inverse(1, 2) == 0.5);
  BOOST_TEST(radical_inverse(3, 2) == 0.75);
  BOOST_TEST(radical_inverse(5, 3) == 7.0 / 9.0, boost::test_tools::tolerance(1e-15));  // 12₃ → 0.21₃
  const UnitPoints h = halton(9, 2);
  BOOST_TEST(h[0][0] == 0.5);
  BOOST_TEST(h[0][1] == 1.0 / 3.0, boost::test_tools::tolerance(1e-15));
  std::vector<int> cell(9, 0);  // the first 3² points stratify base 3
  for (int i = 0; i < 9; ++i) ++cell[static_cast<int>(std::floor(radical_inverse(i, 3) * 9 + 1e-9))];
  for (int c : cell) BOOST_TEST(c == 1);
}

BOOST_AUTO_TEST_CASE(latin_hypercube_strata_and_seed) {
  const UnitPoints a = latin_hypercube(50, 4, 7), b = latin_hypercube(50, 4, 7),
                   c = latin_hypercube(50, 4, 8);
  check_stratified(a, 50);
  BOOST_TEST((a == b));
  BOOST_TEST((a != c));
}

BOOST_AUTO_TEST_CASE(keys_and_campaign_file) {
  const auto k = parse_key("disturbance.terms[1].amplitude");
  BOOST_TEST_REQUIRE(k.size() == 3u);
  BOOST_TEST(k[1].name == "terms");
  BOOST_TEST(k[1].index == 1);
  BOOST_CHECK_THROW(parse_key("a..b"), ConfigError);
  BOOST_CHECK_THROW(parse_key("a[0]"), ConfigError);
  const CampaignSpec s = parse_campaign(kCampaign, "unit.toml", ".");
  const auto pts = campaign_points(s);
  BOOST_TEST_REQUIRE(pts.size() == 6u);
  BOOST_TEST(pts[1][0] == 0.1);  // the last axis fastest
  BOOST_TEST(pts[1][1] == 1.0);
  const Scenario sc = parse_scenario(point_scenario_text(s, {0.25, 1.5}), "p", "p");
  BOOST_TEST(*sc.start.path_parameter == 0.25);
  BOOST_TEST(sc.disturbance.terms.at(0).args.at(0) == 1.5);
  BOOST_TEST(sc.numerics.T == 0.5);
  // A key that is not in the base scenario fails with its name.
  std::string bad = kCampaign;
  bad = bad.substr(0, bad.find("[boundary]"));
  bad.replace(bad.find("start.path_parameter\"\nvalues"), 20, "start.path_paramtr");
  try {
    parse_campaign(bad, "bad.toml", ".");
    BOOST_FAIL("expected a ConfigError");
  } catch (const ConfigError& e) {
    BOOST_TEST(std::string(e.what()).find("start.path_paramtr") != std::string::npos, e.what());
  }
}

BOOST_AUTO_TEST_CASE(records_round_trip_and_damage) {
  PointResult r;
  r.outcome = Outcome::kNonSmoothFold;
  r.certified = true;
  r.metric(Metric::kStopTime) = 0.1 + 0.2;  // not short in decimal
  r.metric(Metric::kGainScale) = 1e-300;
  r.wall_s = 0.25;
  r.note = "a\tb\nc";
  const std::string line = encode_record("k1", r);
  const auto back = decode_record(line);
  BOOST_TEST_REQUIRE(back.has_value());
  BOOST_TEST(back->first == "k1");
  BOOST_TEST(table_fields(back->second) == table_fields(r));
  BOOST_TEST(!decode_record(line.substr(0, line.size() - 3)).has_value());
  std::string flipped = line;
  flipped[line.find("0.30000000000000004")] = '1';
  BOOST_TEST(!decode_record(flipped).has_value());
  // A journal whose last line was cut by a kill: the intact records are read, the cut one skipped.
  const std::string path = temp_path("journal.tsv");
  {
    Journal j(path);
    j.append("k1", r);
  }
  {
    std::ofstream out(path, std::ios::app);
    out << encode_record("k2", r).substr(0, 20);
  }
  Journal j(path);
  BOOST_TEST(j.size() == 1u);
  BOOST_TEST(j.damaged() == 1u);
  j.append("k3", r);
  BOOST_TEST(Journal(path).size() == 2u);
}

BOOST_AUTO_TEST_CASE(scheduler_model_closed_forms) {
  const SchedulerModel ideal{0.0, 0.0, 0.0};
  BOOST_TEST(predict_scaling({2.0}, 4, 40, ideal).efficiency == 1.0);
  // One run more than ranks: two rounds for one extra run.
  BOOST_TEST(predict_scaling({1.0}, 8, 9, ideal).efficiency == 9.0 / 16.0, boost::test_tools::tolerance(1e-12));
  // The master is the bottleneck when its service time exceeds cost / ranks.
  const ScalingPrediction p = predict_scaling({1e-3}, 100, 10000, SchedulerModel{0.0, 1e-4, 0.0});
  BOOST_TEST(p.makespan_s >= 10000 * 1e-4);
  BOOST_TEST(p.efficiency < 0.11);
}

BOOST_AUTO_TEST_CASE(driver_is_executor_independent_and_resumes) {
  const CampaignSpec s = parse_campaign(kCampaign, "unit.toml", ".");
  const std::string j1 = temp_path("j1.tsv"), j3 = temp_path("j3.tsv");
  ThreadExecutor one(1, fake_run), three(3, fake_run);
  Journal journal1(j1), journal3(j3);
  const CampaignResult a = run_campaign(s, one, journal1), b = run_campaign(s, three, journal3);
  BOOST_TEST(table_csv(s, a) == table_csv(s, b));
  BOOST_TEST(boundary_csv(s, a) == boundary_csv(s, b));
  BOOST_TEST(summary_text(s, a) == summary_text(s, b));
  BOOST_TEST(a.computed == a.rows.size() + 6u * a.brackets.size());
  // Restarted on its journal: nothing recomputed, the same outputs.
  Journal again(j1);
  const CampaignResult c = run_campaign(s, three, again);
  BOOST_TEST(c.computed == 0u);
  BOOST_TEST(table_csv(s, c) == table_csv(s, a));
  BOOST_TEST(boundary_csv(s, c) == boundary_csv(s, a));
  // Brackets: y(0) between 0.1 and 0.2 (a = 0: boundary 0.2) and 0.2–0.3 (a = 1: 0.21), per law;
  // six halvings of 0.1 leave 0.1/64.
  BOOST_TEST_REQUIRE(a.brackets.size() == 4u);
  for (const Bracket& br : a.brackets) {
    const double edge = 0.2 + 0.01 * br.x[1];
    BOOST_TEST(br.exists_at < edge);
    BOOST_TEST(br.breaks_at >= edge);
    BOOST_TEST(br.breaks_at - br.exists_at <= 0.1 / 64 + 1e-12);
  }
}
