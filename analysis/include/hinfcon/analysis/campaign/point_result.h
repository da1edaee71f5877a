#pragma once
// What one campaign point gives (issue 19): how the run ended and the metrics of its summary.json,
// with the journal's text form (one line per point, checked by a checksum so a line cut by a kill
// is never read back).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "hinfcon/common/io.h"  // fnv1a_hex
#include "hinfcon/sim/stop.h"

namespace hinfcon::campaign {

// How a point's run ended: the stop kinds of sim/stop.h (kNone = ran to T) and kInvalid for a
// point whose scenario or controller could not be built (a ConfigError, e.g. (91) violated).
enum class Outcome {
  kRan, kSmoothFold, kNonSmoothFold, kFold, kNoSolutionAtStart, kSolverFailure, kDivergence,
  kSingularPartition, kInvalid,
};
inline constexpr int kNumOutcomes = 9;
const char* name_of(Outcome o);
Outcome outcome_of(StopKind k);
// The closed loop exists on [0, T] (the run ran) / provably broke down (a fold or no solution at
// the start); every other outcome decides nothing about existence.
inline bool exists(Outcome o) { return o == Outcome::kRan; }
inline bool breaks_down(Outcome o) {
  return o == Outcome::kSmoothFold || o == Outcome::kNonSmoothFold || o == Outcome::kFold ||
         o == Outcome::kNoSolutionAtStart;
}

// The metrics of a point, in table order: the stop time, summary.json's metrics (tail = last
// quarter of the horizon) and, for hinf1/hinf2, the common γ scale c of (96)/(107) on the
// existing horizon (analysis/gain/closed_loop_gain.h; c ≤ 1 ⇔ the inequality holds).
enum class Metric {
  kStopTime, kThetaErrorRmsTail, kThetaErrorMaxTail, kLambdaErrorRmsTail,
  kDissipationResidualMax, kEnergyBalanceMaxAbs, kConstraintResidualMax, kLoopResidualMax,
  kGainScale,
};
inline constexpr int kNumMetrics = 9;
const char* name_of(Metric m);
const char* unit_of(Metric m);  // "s", "rad", "N", "J", "m", "1"
std::optional<Metric> metric_named(const std::string& name);

struct PointResult {
  Outcome outcome = Outcome::kInvalid;
  bool certified = false;  // a fold or no solution at start proved by interval enclosures
  std::array<double, kNumMetrics> metrics;  // NaN: not available (e.g. no tail, not an H∞ law)
  double wall_s = 0.0;  // cost of the point (not in the table: it differs between runs)
  int worker = 0;       // the thread or rank that ran it (not in the table)
  std::string note;     // the error of an invalid point or a solver failure (first 300 chars)

  PointResult();
  double metric(Metric m) const { return metrics[static_cast<int>(m)]; }
  double& metric(Metric m) { return metrics[static_cast<int>(m)]; }
};

// "outcome,certified,<metrics…>" with format_number (shortest round trip); missing metrics empty.
std::string table_fields(const PointResult& r);
std::string table_header_fields();

// The journal line of a finished point (no newline): its key, the fields, the cost and a checksum.
std::string encode_record(const std::string& key, const PointResult& r);
// The key and result of a journal line; nullopt for a damaged or foreign line.
std::optional<std::pair<std::string, PointResult>> decode_record(const std::string& line);

}  // namespace hinfcon::campaign
