#include "hinfcon/analysis/campaign/point_result.h"

#include "hinfcon/common/io.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

#include "hinfcon/common/error.h"

namespace hinfcon::campaign {

namespace {

constexpr const char* kOutcomeNames[kNumOutcomes] = {
    "ran", "smooth fold", "non-smooth fold", "fold", "no solution at start", "solver failure",
    "divergence", "singular partition", "invalid"};
constexpr const char* kMetricNames[kNumMetrics] = {
    "stop_time", "theta_error_rms_tail", "theta_error_max_tail", "lambda_error_rms_tail",
    "dissipation_residual_max", "energy_balance_max_abs", "constraint_residual_max",
    "loop_residual_max", "gain_scale"};
constexpr const char* kMetricUnits[kNumMetrics] = {"s", "rad", "rad", "N", "J", "J", "m", "N", "1"};
constexpr const char* kRecordTag = "R1";

std::string number_or_empty(double x) { return std::isfinite(x) ? format_number(x) : ""; }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

std::string clean_note(const std::string& note) {
  std::string n = note.substr(0, 300);
  for (char& c : n)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return n;
}

}  // namespace

const char* name_of(Outcome o) { return kOutcomeNames[static_cast<int>(o)]; }
const char* name_of(Metric m) { return kMetricNames[static_cast<int>(m)]; }
const char* unit_of(Metric m) { return kMetricUnits[static_cast<int>(m)]; }

std::optional<Metric> metric_named(const std::string& name) {
  for (int k = 0; k < kNumMetrics; ++k)
    if (name == kMetricNames[k]) return static_cast<Metric>(k);
  return std::nullopt;
}

Outcome outcome_of(StopKind k) {
  switch (k) {
    case StopKind::kNone: return Outcome::kRan;
    case StopKind::kSmoothFold: return Outcome::kSmoothFold;
    case StopKind::kNonSmoothFold: return Outcome::kNonSmoothFold;
    case StopKind::kFold: return Outcome::kFold;
    case StopKind::kNoSolutionAtStart: return Outcome::kNoSolutionAtStart;
    case StopKind::kSolverFailure: return Outcome::kSolverFailure;
    case StopKind::kDivergence: return Outcome::kDivergence;
    case StopKind::kSingularPartition: return Outcome::kSingularPartition;
  }
  return Outcome::kSolverFailure;
}

PointResult::PointResult() { metrics.fill(std::numeric_limits<double>::quiet_NaN()); }

std::string table_header_fields() {
  std::string h = "outcome,certified";
  for (const char* m : kMetricNames) h += std::string(",") + m;
  return h;
}

std::string table_fields(const PointResult& r) {
  std::string s = std::string(name_of(r.outcome)) + "," + (r.certified ? "1" : "0");
  for (double m : r.metrics) s += "," + number_or_empty(m);
  return s;
}

std::string encode_record(const std::string& key, const PointResult& r) {
  std::string s = std::string(kRecordTag) + "\t" + key + "\t" + name_of(r.outcome) + "\t" +
                  (r.certified ? "1" : "0");
  for (double m : r.metrics) s += "\t" + number_or_empty(m);
  s += "\t" + format_number(r.wall_s) + "\t" + std::to_string(r.worker) + "\t" + clean_note(r.note);
  return s + "\t" + fnv1a_hex(s);
}

std::optional<std::pair<std::string, PointResult>> decode_record(const std::string& line) {
  const std::vector<std::string> f = split(line, '\t');
  const std::size_t expected = 4 + kNumMetrics + 4;
  if (f.size() != expected || f[0] != kRecordTag) return std::nullopt;
  if (fnv1a_hex(line.substr(0, line.size() - f.back().size() - 1)) != f.back()) return std::nullopt;
  PointResult r;
  int o = 0;
  while (o < kNumOutcomes && f[2] != kOutcomeNames[o]) ++o;
  if (o == kNumOutcomes || (f[3] != "0" && f[3] != "1")) return std::nullopt;
  r.outcome = static_cast<Outcome>(o);
  r.certified = f[3] == "1";
  for (int k = 0; k < kNumMetrics; ++k)
    if (!parse_number(f[4 + k], r.metrics[k])) return std::nullopt;
  if (!parse_number(f[4 + kNumMetrics], r.wall_s)) return std::nullopt;
  r.worker = std::atoi(f[5 + kNumMetrics].c_str());
  r.note = f[6 + kNumMetrics];
  return std::make_pair(f[1], r);
}

}  // namespace hinfcon::campaign
