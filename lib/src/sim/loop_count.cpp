// The force loop's root count at recorded samples (ForceLoop::count_roots, force_loop.h): how
// many roots G has in a window around the accepted one, scanned cell by cell with the cells cut at
// the actuator's kinks; and the dense sign-change count the tests compare it with.
#include "hinfcon/sim/force_loop.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace hinfcon {

// Why the cells are cut at the kinks of G: with a dead-zone plant G is smooth only between the
// breakpoints' λ, and there two roots can lie close together on either side of a kink, in a cell
// whose two ends the slope-flip test alone cannot tell apart. Seen at t = 2.6 s of hinf2 and
// t = 10.0 s of hinf1 (planar2-wall, dead-zone): one 0.6 N cell held three roots, a falling one
// and a close pair (falling and rising, 0.013–0.018 N apart) straddling a kink, with kinks at
// both ends of the stretch of positive slope between them (hinf2: roots at 4.0947, 4.1127 and
// 4.3634 N, kinks at 4.0977 and 4.3213 N; hinf1: roots at −5.1463, −4.7306 and −4.7178 N, kinks
// at −4.9883 and −4.7233 N). G changed sign across the cell, so it was counted as one root, and
// its slope was negative at both ends (it is positive only between the two kinks, where the
// joint's command lies in the dead band), so no test of the ends could see the other two.
// Between kinks G is as smooth as τ_d (for the paper's laws without an inverse exactly quadratic
// in λ, loop_scan.cpp), so on each smooth piece of a cell the test is exact when the piece has at
// most one extremum; every kink inside a cell (an event function of the actuator changes sign
// between its ends) is bracketed by bisection on that event's sign, the cell is cut into the
// smooth pieces left and right of the brackets, each counted by the test, and each bracket (a
// sliver of 2^-bisections of the cell) by the sign change of G across it. A kink whose event
// returns to its sign within one cell (τ_d,i crossing a breakpoint twice) is not seen.
namespace {

// One scan of count_roots: G, G' and the kinks' event functions at a point, the count on a smooth
// piece and on a cell cut at its kinks (the comment above count_roots says why).
class KinkedScan {
 public:
  struct Point {
    double l = 0.0, g = 0.0, dg = 0.0;
  };
  KinkedScan(LoopFunction& G, bool fast, int bisections, std::vector<double>& ev_mid,
             std::vector<std::pair<double, double>>& brackets)
      : G_(G), fast_(fast), bisections_(bisections), ls_(1), g_(1), D_(1, 1), ev_mid_(ev_mid),
        brackets_(brackets) {}

  // G, G' and the kinks' event functions at l
  void at(double l, Point& p, std::vector<double>& ev) {
    p.l = l;
    if (fast_) {
      G_.scan_point(l, p.g, p.dg, ev);
      return;
    }
    ls_[0] = l;
    G_.residual_and_slope(ls_, g_, D_);
    p.dg = D_(0, 0);
    p.g = g_[0];
    G_.kinks(ls_, ev);
  }

  // The roots on a piece [a, b] of a cell with no kink inside: a sign change, else two where the
  // slope flips and G at the extremum (bisection on the sign of G') has the other sign.
  int smooth_piece(const Point& a, const Point& b) {
    if ((a.g > 0.0) != (b.g > 0.0)) return 1;
    if ((a.dg > 0.0) == (b.dg > 0.0)) return 0;
    double lo = a.l, hi = b.l;
    Point mid;
    for (int it = 0; it < bisections_; ++it) {
      at(0.5 * (lo + hi), mid, ev_mid_);
      if ((mid.dg > 0.0) == (a.dg > 0.0))
        lo = mid.l;
      else
        hi = mid.l;
    }
    return (mid.g > 0.0) != (b.g > 0.0) ? 2 : 0;
  }

  // The roots in the cell [prev, cur] with the event values ev_prev, ev at its ends.
  int cell(const Point& prev, const Point& cur, const std::vector<double>& ev_prev,
           const std::vector<double>& ev) {
    brackets_.clear();
    for (size_t j = 0; j < ev.size() && j < ev_prev.size(); ++j) {
      if ((ev[j] > 0.0) == (ev_prev[j] > 0.0)) continue;
      double lo = prev.l, hi = cur.l;  // the kink of event j, by bisection on its sign
      Point mid;
      for (int it = 0; it < bisections_; ++it) {
        at(0.5 * (lo + hi), mid, ev_mid_);
        if ((ev_mid_[j] > 0.0) == (ev_prev[j] > 0.0))
          lo = mid.l;
        else
          hi = mid.l;
      }
      brackets_.push_back({lo, hi});
    }
    if (brackets_.empty()) return smooth_piece(prev, cur);
    std::sort(brackets_.begin(), brackets_.end());
    int roots = 0;
    Point left = prev, pl, ph;
    for (size_t b = 0; b < brackets_.size(); ++b) {
      const double lo = std::max(brackets_[b].first, left.l);
      double hi = brackets_[b].second;  // overlapping brackets (kinks in one sliver) merged
      while (b + 1 < brackets_.size() && brackets_[b + 1].first <= hi)
        hi = std::max(hi, brackets_[++b].second);
      if (lo > left.l) {
        at(lo, pl, ev_mid_);
        roots += smooth_piece(left, pl);
      } else {
        pl = left;
      }
      at(hi, ph, ev_mid_);
      if ((pl.g > 0.0) != (ph.g > 0.0)) ++roots;
      left = ph;
    }
    return roots + smooth_piece(left, cur);
  }

 private:
  LoopFunction& G_;
  const bool fast_;
  const int bisections_;
  VecC ls_, g_;
  MatC D_;
  std::vector<double>& ev_mid_;
  std::vector<std::pair<double, double>>& brackets_;
};

}  // namespace

int ForceLoop::count_roots(LoopFunction& G, double root, bool through_law,
                           bool* used_scan) const {
  const double W = 20.0 + 2.0 * std::abs(root);
  // the same G and G', without the law's command at every point where the loop function has a
  // cheaper evaluation (a paper law: loop_scan.cpp)
  const bool fast = !through_law && G.prepare_scan(root - W, root + W);
  if (used_scan) *used_scan = fast;
  ScanScratch& x = scan_scratch_;
  KinkedScan scan(G, fast, opt_.bisections, x.ev_mid, x.brackets);
  std::vector<double>& ev_prev = x.ev_prev;
  std::vector<double>& ev = x.ev;
  KinkedScan::Point prev, cur;
  int roots = 0;
  for (int k = 0; k <= opt_.root_grid; ++k) {
    scan.at(root - W + 2.0 * W * k / opt_.root_grid, cur, ev);
    if (k > 0) roots += scan.cell(prev, cur, ev_prev, ev);
    prev = cur;
    ev_prev.swap(ev);
  }
  return roots;
}

int ForceLoop::count_sign_changes(LoopFunction& G, double root, int points) const {
  const double W = 20.0 + 2.0 * std::abs(root);
  VecC l(1), g(1);
  int changes = 0;
  double g_prev = 0.0;
  for (int k = 0; k <= points; ++k) {
    l[0] = root - W + 2.0 * W * k / points;
    G.residual(l, g);
    if (k > 0 && (g[0] > 0.0) != (g_prev > 0.0)) ++changes;
    g_prev = g[0];
  }
  return changes;
}

}  // namespace hinfcon
