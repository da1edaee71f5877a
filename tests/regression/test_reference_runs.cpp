#define BOOST_TEST_MODULE reference_runs
// Behaviour preserved across refactors (issue 14): the runs of reference_runs.txt, made with the
// `hinfcon` command line as a user makes them, against the metrics recorded before the change
// (reference_metrics.json). Reordered arithmetic moves CVODES's step sequence, which moves these
// figures at the integration-error level of rtol 1e-8; anything larger is a change of behaviour:
//   - the tail RMS errors, the final estimates Φ̂1(T), Φ̂2(T) and the running integrals agree to
//     kRelTol = 1e-6 relative;
//   - the tail maxima (a maximum over samples, not an average) to kRelTolMax = 2e-5: measured on
//     the recorded build, changing rtol by one part in 1e9 (1e-8 → 1.000000001e-8) moves
//     lambda_error_max_tail of adaptive-inverse/backlash by 1.2e-5 relative, and its tail RMS by
//     2e-7 to 5e-7.
// The energy balance and D(t) max are themselves integration error and are checked by their own
// tests, not here.
//
// To record the reference (only before a refactor, knowingly; HINFCON_REFERENCE_BINARY names the
// hinfcon of the commit before the change, default the one of this build):
//   HINFCON_RECORD_REFERENCE=1 ./build/tests/test_regression_reference_runs
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kRelTol = 1e-6, kRelTolMax = 2e-5;
// Figures agree when |a − b| ≤ max(kRelTol·max(|a|, |b|), kAbsFloor): a figure below kAbsFloor =
// rtol/10 is itself integration error of the O(1) states (computed torque's tail error, 1.5e-9).
constexpr double kAbsFloor = 1e-9;

const char* const kScalarKeys[] = {"theta_error_rms_tail", "lambda_error_rms_tail", "int_f_err2",
                                   "int_phi1_err2", "int_d2", "int_z2"};
const char* const kMaxKeys[] = {"theta_error_max_tail", "lambda_error_max_tail"};
const char* const kVectorKeys[] = {"phi1_hat_final", "phi2_hat_final"};

fs::path source(const std::string& rel) { return fs::path(HINFCON_SOURCE_DIR) / rel; }

// One run of reference_runs.txt: its arguments and its relative tolerance.
struct ReferenceRun {
  std::string args;
  double rel = kRelTol;
};

std::vector<ReferenceRun> reference_runs() {
  std::ifstream in(source("tests/regression/reference_runs.txt"));
  BOOST_REQUIRE_MESSAGE(in, "cannot read tests/regression/reference_runs.txt");
  std::vector<ReferenceRun> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    ReferenceRun r;
    if (line.rfind("noise=", 0) == 0) {
      const size_t sp = line.find(' ');
      r.rel = std::stod(line.substr(6, sp - 6));
      line = line.substr(sp + 1);
    }
    r.args = line;
    out.push_back(r);
  }
  return out;
}

// Quotes each whitespace-separated argument for the shell.
std::string quoted(const std::string& args) {
  std::istringstream is(args);
  std::string word, out;
  while (is >> word) out += " '" + word + "'";
  return out;
}

json simulate(const std::string& args, const fs::path& dir) {
  const char* bin = std::getenv("HINFCON_REFERENCE_BINARY");
  const std::string cmd = (bin ? std::string(bin) : std::string(HINFCON_BINARY_DIR) + "/hinfcon") +
                          " simulate --out '" +
                          dir.string() + "'" + quoted(args) + " > '" + dir.string() + ".log' 2>&1";
  const int rc = std::system(cmd.c_str());
  BOOST_REQUIRE_MESSAGE(rc == 0, "hinfcon simulate" << quoted(args) << " exited with " << rc);
  std::ifstream in(dir / "summary.json");
  BOOST_REQUIRE_MESSAGE(in, "no summary.json for" << quoted(args));
  return json::parse(in);
}

json metrics_of(const json& summary) {
  json m;
  const json& met = summary.at("metrics");
  for (const char* k : kScalarKeys)
    if (met.contains(k)) m[k] = met[k];
  for (const char* k : kMaxKeys)
    if (met.contains(k)) m[k] = met[k];
  for (const char* k : kVectorKeys)
    if (met.contains(k)) m[k] = met[k];
  m["stopped_early"] = summary.at("stopped_early");
  return m;
}

bool near(double a, double b, double scale, double rel = kRelTol) {
  return std::abs(a - b) <= std::max(rel * std::max({std::abs(a), std::abs(b), scale}), kAbsFloor);
}

// One scalar figure of a run against its reference.
void compare_scalar(const json& a, const json& b, const char* key, double rel) {
  BOOST_TEST_CONTEXT(key) {
    BOOST_TEST(a.contains(key) == b.contains(key));
    if (!a.contains(key) || !b.contains(key)) return;
    const double x = a[key], y = b[key];
    BOOST_TEST(near(x, y, 0.0, rel), "reference " << x << ", now " << y);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(reference_runs_keep_their_metrics) {
  const fs::path work = fs::temp_directory_path() / ("hinfcon-reference-" + std::to_string(::getpid()));
  fs::create_directories(work);
  const std::vector<ReferenceRun> runs = reference_runs();
  BOOST_REQUIRE(!runs.empty());
  json recorded = json::array();
  for (size_t k = 0; k < runs.size(); ++k)
    recorded.push_back({{"args", runs[k].args},
                        {"metrics", metrics_of(simulate(runs[k].args, work / std::to_string(k)))}});
  fs::remove_all(work);
  const fs::path ref_path = source("tests/regression/reference_metrics.json");
  if (const char* rec = std::getenv("HINFCON_RECORD_REFERENCE"); rec && std::string(rec) == "1") {
    std::ofstream(ref_path) << recorded.dump(1) << "\n";  // doubles round-trip (17 digits)
    BOOST_TEST_MESSAGE("recorded " << ref_path);
    return;
  }
  std::ifstream in(ref_path);
  BOOST_REQUIRE_MESSAGE(in, "cannot read " << ref_path);
  const json ref = json::parse(in);
  BOOST_REQUIRE_EQUAL(ref.size(), recorded.size());
  for (size_t k = 0; k < ref.size(); ++k) {
    const json& a = ref[k]["metrics"];
    const json& b = recorded[k]["metrics"];
    BOOST_TEST_CONTEXT("simulate " << runs[k].args) {
      BOOST_TEST(ref[k]["args"].get<std::string>() == runs[k].args);
      BOOST_TEST(a["stopped_early"] == b["stopped_early"]);
      for (const char* key : kScalarKeys) compare_scalar(a, b, key, runs[k].rel);
      for (const char* key : kMaxKeys) compare_scalar(a, b, key, std::max(kRelTolMax, runs[k].rel));
      for (const char* key : kVectorKeys) {
        BOOST_TEST_CONTEXT(key) {
          BOOST_TEST(a.contains(key) == b.contains(key));
          if (!a.contains(key) || !b.contains(key)) continue;
          const std::vector<double> x = a[key], y = b[key];
          BOOST_REQUIRE_EQUAL(x.size(), y.size());
          double scale = 0.0;  // an entry is compared relative to the vector's largest
          for (double v : x) scale = std::max(scale, std::abs(v));
          for (size_t i = 0; i < x.size(); ++i)
            BOOST_TEST(near(x[i], y[i], scale, runs[k].rel),
                       "entry " << i << ": reference " << x[i] << ", now " << y[i]);
        }
      }
    }
  }
}
