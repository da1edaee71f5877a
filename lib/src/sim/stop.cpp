#include "hinfcon/sim/stop.h"

#include <algorithm>
#include <cmath>

#include "hinfcon/common/error.h"
#include "hinfcon/plant/plant.h"
#include "instant_loop.h"

namespace hinfcon {

namespace {

// The square-root test reads the last kFitPoints roots (at least kMinFitPoints).
constexpr int kFitPoints = 12, kMinFitPoints = 4;

}  // namespace

double square_root_fold_time(const std::vector<BranchPoint>& history, double t_stop,
                             std::string* fit) {
  std::vector<BranchPoint> h;
  for (const BranchPoint& p : history)
    if (p.t <= t_stop && p.slope > 0.0) h.push_back(p);
  std::sort(h.begin(), h.end(), [](const BranchPoint& a, const BranchPoint& b) { return a.t < b.t; });
  h.erase(std::unique(h.begin(), h.end(),
                      [](const BranchPoint& a, const BranchPoint& b) { return a.t == b.t; }),
          h.end());
  if (static_cast<int>(h.size()) > kFitPoints) h.erase(h.begin(), h.end() - kFitPoints);
  const int n = static_cast<int>(h.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n < kMinFitPoints) return nan;
  // s² = a + b t by least squares, with t shifted to the last point for conditioning
  const double t1 = h.back().t;
  double st = 0, sy = 0, stt = 0, sty = 0, ymax = 0;
  for (const BranchPoint& p : h) {
    const double x = p.t - t1, y = p.slope * p.slope;
    st += x;
    sy += y;
    stt += x * x;
    sty += x * y;
    ymax = std::max(ymax, y);
  }
  const double det = n * stt - st * st;
  if (!(det > 0.0)) return nan;
  const double b = (n * sty - st * sy) / det, a = (sy - b * st) / n;
  double worst = 0.0;
  for (const BranchPoint& p : h) worst = std::max(worst, std::abs(a + b * (p.t - t1) - p.slope * p.slope));
  const double span = t1 - h.front().t;
  const double t_star = t1 - a / b;
  if (fit)
    *fit = "slope^2 = " + format_number(a) + " + " + format_number(b) + " (t - " +
           format_number(t1) + ") over " + std::to_string(n) + " roots on [" +
           format_number(h.front().t) + ", " + format_number(t1) + "] s, worst misfit " +
           format_number(worst / ymax) + " of the largest slope^2";
  // falling, fits a line to 10 % of its largest value, reaches 0 within half the fitted span
  // after the last root, and the slope has at least halved over the fit
  const bool ok = b < 0.0 && worst <= 0.1 * ymax && t_star >= t1 - 1e-12 &&
                  t_star - t1 <= 0.5 * span && h.back().slope <= 0.5 * h.front().slope;
  return ok ? t_star : nan;
}

namespace {

void classify_branch_end(const LoopError& e, StopInfo& s) {
  s.remaining = e.roots();
  s.certified = e.roots().certified;
  s.kink = e.kink();
  if (const LoopRoot* p = e.roots().physical_nearest(e.lambda_last()))
    s.jump = std::abs(p->lambda - e.lambda_last());
  const LoopKink& k = e.kink();
  const double s_last = s.history.empty() ? 0.0 : s.history.back().slope;
  std::string fit;
  const double t_star = square_root_fold_time(s.history, e.time(), &fit);
  if (k.found && std::min(k.slope_below, k.slope_above) <= 0.0 &&
      std::max(k.slope_below, k.slope_above) > 0.0 && std::isnan(t_star)) {
    s.kind = StopKind::kNonSmoothFold;
    s.evidence = "the continued root (slope " + format_number(s_last) +
                 " at its last solve) ran into a kink of G, " + k.name + ", at lambda = " +
                 format_number(k.lambda) + " N, where the slope changes from " +
                 format_number(k.slope_below) + " to " + format_number(k.slope_above) +
                 " (a border collision)";
  } else if (!std::isnan(t_star)) {
    s.kind = StopKind::kSmoothFold;
    s.t_star = t_star;
    s.evidence = "the slope of the continued root fell to 0 in the square-root way of a "
                 "saddle-node, at t* = " + format_number(t_star) + " s: " + fit;
  } else {
    s.kind = StopKind::kFold;
    s.evidence = "the continued root is gone, but the slope (last " + format_number(s_last) +
                 ") did not fall like a square root" + (fit.empty() ? "" : " (" + fit + ")") +
                 " and no kink of G lies between the last root and its prediction";
  }
  s.evidence += std::string("; ") + (s.certified ? "certified" : "not certified") +
                " that no positive-slope root continues it on the window";
}

}  // namespace

StopInfo classify_stop(const std::exception& err, double t, const ForceLoop& loop) {
  StopInfo s;
  s.reason = err.what();
  s.time = t;
  for (const BranchPoint& p : loop.history())
    if (p.t <= t) s.history.push_back(p);
  const auto* ne = dynamic_cast<const NumericalError*>(&err);
  if (!ne) {
    s.kind = StopKind::kSolverFailure;
    s.evidence = "not a numerical failure of the closed loop (a configuration or model error)";
    return s;
  }
  s.time = ne->time();
  if (const auto* le = dynamic_cast<const LoopError*>(ne)) {
    switch (le->failure()) {
      case LoopFailure::kNoRootAtStart:
        s.kind = StopKind::kNoSolutionAtStart;
        s.remaining = le->roots();
        s.certified = le->roots().certified;
        s.evidence = "no root with positive slope at the fresh start; " + le->roots().describe();
        return s;
      case LoopFailure::kNotConverged:
        s.kind = StopKind::kSolverFailure;
        s.evidence = "the local loop solve failed and there is no global stage for several "
                     "constraints: not certified as a fold";
        return s;
      case LoopFailure::kBranchEnded: classify_branch_end(*le, s); return s;
    }
  }
  if (ne->flag() == sim_detail::kDivergenceFlag) {
    s.kind = StopKind::kDivergence;
    s.evidence = "a plant state, the multiplier or the acceleration left the divergence limit";
  } else if (ne->flag() == kPartitionFlag) {
    s.kind = StopKind::kSingularPartition;
    s.evidence = "J2 singular: Theorem 1, condition 2";
  } else {
    // An integrator failure: a smooth fold ahead when the slope fell like a square root (λ̇ grows
    // without bound there, so the error test can fail before a loop solve does).
    std::string fit;
    const double t_star = square_root_fold_time(s.history, s.time, &fit);
    if (!std::isnan(t_star)) {
      s.kind = StopKind::kSmoothFold;
      s.t_star = t_star;
      s.evidence = "the integrator stopped approaching a saddle-node of the force loop: " + fit;
    } else {
      s.kind = StopKind::kSolverFailure;
      s.evidence = "the integrator failed" +
                   (s.history.empty() ? std::string()
                                      : "; the loop's slope was " +
                                            format_number(s.history.back().slope) +
                                            " at its last root (not falling to 0)");
    }
  }
  return s;
}

}  // namespace hinfcon
