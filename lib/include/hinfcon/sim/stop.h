#pragma once
// Why a run stopped, typed (issue 15): the report decides from the kind, never from the message.
//   smooth fold         the continued root's slope fell to 0 like √(t* − t) (a saddle-node: the
//                       physical and the spurious root merged), the branch is gone beyond t*;
//   non-smooth fold     the continued root ran into a kink of G (a dead-zone breakpoint) beyond
//                       which the slope is not positive (a border collision), its slope still
//                       away from 0;
//   fold                the continued root is gone, but neither the square-root law nor a kink
//                       explains it (reported as such, with the evidence);
//   no solution at start  no root with positive slope at a fresh start (t0, a jump of λ_d);
//   solver failure      anything else that failed (an integrator failure with the slope away from
//                       0, a local loop solve with no global stage, a configuration that did not
//                       solve): never counted as a fold;
//   divergence, singular partition  the closed loop diverged; J2 became singular (Theorem 1,
//                       condition 2).
// A fold or "no solution" is certified when interval enclosures proved that no root continues
// the branch (or exists at the start) on the global stage's window (sim/force_loop.h).
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "hinfcon/common/kinds.h"
#include "hinfcon/sim/force_loop.h"

namespace hinfcon {

enum class StopKind {
  kNone, kSmoothFold, kNonSmoothFold, kFold, kNoSolutionAtStart, kSolverFailure, kDivergence,
  kSingularPartition,
};
HINFCON_DEFINE_KINDS(StopKind, "stop", 8, {StopKind::kNone, "none"},
                     {StopKind::kSmoothFold, "smooth fold"},
                     {StopKind::kNonSmoothFold, "non-smooth fold"}, {StopKind::kFold, "fold"},
                     {StopKind::kNoSolutionAtStart, "no solution at start"},
                     {StopKind::kSolverFailure, "solver failure"},
                     {StopKind::kDivergence, "divergence"},
                     {StopKind::kSingularPartition, "singular partition"});

// A fold of the force loop (smooth, non-smooth or unclassified).
inline bool is_fold(StopKind k) {
  return k == StopKind::kSmoothFold || k == StopKind::kNonSmoothFold || k == StopKind::kFold;
}

struct StopInfo {
  StopKind kind = StopKind::kNone;
  double time = 0.0;
  std::string reason;    // the error's message
  std::string evidence;  // how the kind was decided
  bool certified = false;
  std::vector<BranchPoint> history;  // the branch's last accepted roots (oldest first)
  LoopRoots remaining;               // every root the global stage found at the stop
  double jump = std::numeric_limits<double>::quiet_NaN();  // to the nearest positive root left
  LoopKink kink;                                           // non-smooth fold: where
  double t_star = std::numeric_limits<double>::quiet_NaN();  // smooth fold: extrapolated time
};

// The kind of the error that stopped a run at time t, from the error and the loop's history.
StopInfo classify_stop(const std::exception& e, double t, const ForceLoop& loop);

// Smooth-fold evidence in a branch history up to t_stop: the squared slope falls linearly to 0
// (s² ≈ b (t* − t)) over the last points; t* or NaN when it does not.
double square_root_fold_time(const std::vector<BranchPoint>& history, double t_stop,
                             std::string* fit = nullptr);

}  // namespace hinfcon
