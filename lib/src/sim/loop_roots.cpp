// The global stage of the force loop: every root of a single-constraint loop on a window, and
// the kinks of G (force_loop.h).
#include <algorithm>
#include <cmath>
#include <limits>

#include "hinfcon/common/error.h"
#include "hinfcon/sim/force_loop.h"

namespace hinfcon {

const LoopRoot* LoopRoots::physical_nearest(double x) const {
  const LoopRoot* best = nullptr;
  for (const LoopRoot& r : roots)
    if (r.slope > 0.0 && (!best || std::abs(r.lambda - x) < std::abs(best->lambda - x))) best = &r;
  return best;
}

std::string LoopRoots::describe() const {
  std::string s = std::to_string(roots.size()) + " root" + (roots.size() == 1 ? "" : "s") +
                  " on [" + format_number(lo) + ", " + format_number(hi) + "] N (" +
                  (certified ? "certified by interval enclosures" : "scanned, not certified") + ")";
  for (size_t k = 0; k < roots.size() && k < 8; ++k)
    s += (k ? ", " : ": ") + format_number(roots[k].lambda) + " (slope " +
         format_number(roots[k].slope) + ")";
  if (roots.size() > 8) s += ", …";
  return s;
}

// Illinois false position on a bracket G(a) G(b) < 0, to the tolerance or to the rounding of λ;
// at a kink of G it still converges, where Newton may cycle.
double ForceLoop::refine(LoopFunction& G, double a, double ga, double b, double gb,
                         int& evals) const {
  VecC l(1), g(1);
  int side = 0;
  double c = a;
  for (int it = 0; it < 200; ++it) {
    c = (a * gb - b * ga) / (gb - ga);
    if (!(c > a && c < b)) c = 0.5 * (a + b);
    l[0] = c;
    G.residual(l, g);
    ++evals;
    if (converged(G, l, std::abs(g[0]))) break;
    if ((g[0] < 0.0) == (ga < 0.0)) {
      a = c;
      ga = g[0];
      if (side == -1) gb *= 0.5;
      side = -1;
    } else {
      b = c;
      gb = g[0];
      if (side == 1) ga *= 0.5;
      side = 1;
    }
    if (b - a <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(a), std::abs(b)))
      break;
  }
  return c;
}

namespace {

// The scan's grid on [lo, hi], graded away from c: cells of kFineCell at c, each the last times
// kGrowth, so a ±5000 N window takes about 60 points a side and the region where the physical
// root is expected is sampled finely.
constexpr double kFineCell = 0.25, kGrowth = 1.15;

std::vector<double> graded_grid(double c, double lo, double hi) {
  std::vector<double> left, right;
  double step = kFineCell, x = c;
  while (x > lo) {
    left.push_back(x);
    x -= step;
    step *= kGrowth;
  }
  left.push_back(lo);
  step = kFineCell;
  x = c + step;
  while (x < hi) {
    right.push_back(x);
    step *= kGrowth;
    x += step;
  }
  right.push_back(hi);
  std::vector<double> grid(left.rbegin(), left.rend());
  grid.insert(grid.end(), right.begin(), right.end());
  return grid;
}

}  // namespace

LoopRoots ForceLoop::isolate(LoopFunction& G, double center, double radius) const {
  LoopRoots out;
  out.lo = center - radius;
  out.hi = center + radius;
  if (!enclose_all(G, out.lo, out.hi, out)) {
    out.roots.clear();
    scan(G, out.lo, out.hi, out);
  }
  std::sort(out.roots.begin(), out.roots.end(),
            [](const LoopRoot& a, const LoopRoot& b) { return a.lambda < b.lambda; });
  VecC l(1), g(1);
  MatC D(1, 1);
  for (LoopRoot& r : out.roots) {  // the slope at each root
    if (r.at_kink) continue;
    l[0] = r.lambda;
    G.residual_and_slope(l, g, D);
    ++out.evaluations;
    r.slope = D(0, 0);
  }
  return out;
}

// Sign changes of G on the graded grid, plus the pairs hidden where G keeps its sign but its
// slope flips (count_roots's test), each root refined in its bracket.
void ForceLoop::scan(LoopFunction& G, double lo, double hi, LoopRoots& out) const {
  const std::vector<double> grid = graded_grid(0.5 * (lo + hi), lo, hi);
  VecC l(1), g(1);
  MatC D(1, 1);
  auto at = [&](double x, double& gx, double& dgx) {
    l[0] = x;
    G.residual_and_slope(l, g, D);
    ++out.evaluations;
    gx = g[0];
    dgx = D(0, 0);
  };
  double xa = grid.front(), ga = 0.0, da = 0.0;
  at(xa, ga, da);
  for (size_t k = 1; k < grid.size(); ++k) {
    const double xb = grid[k];
    double gb = 0.0, db = 0.0;
    at(xb, gb, db);
    if ((ga > 0.0) != (gb > 0.0)) {
      out.roots.push_back({refine(G, xa, ga, xb, gb, out.evaluations), 0.0});
    } else if ((da > 0.0) != (db > 0.0)) {
      double x0 = xa, x1 = xb, xm = xa, gm = ga, dm = da;
      for (int it = 0; it < opt_.bisections + 24; ++it) {  // the extremum to 2^-40 of the cell
        xm = 0.5 * (x0 + x1);
        at(xm, gm, dm);
        if ((dm > 0.0) == (da > 0.0))
          x0 = xm;
        else
          x1 = xm;
      }
      if ((gm > 0.0) != (ga > 0.0)) {
        out.roots.push_back({refine(G, xa, ga, xm, gm, out.evaluations), 0.0});
        out.roots.push_back({refine(G, xm, gm, xb, gb, out.evaluations), 0.0});
      }
    }
    xa = xb;
    ga = gb;
    da = db;
  }
  out.certified = false;
}

// Interval bisection with the monotonicity test: a box whose G-enclosure excludes 0 has no root;
// one whose slope enclosure excludes 0 has at most one, bracketed by the signs at its ends. True
// when the loop function encloses and every box was decided (certified); false when it cannot
// enclose (out untouched) — boxes left undecided at the width limit are kept as candidate roots
// (a double root at a fold) and leave the result uncertified.
bool ForceLoop::enclose_all(LoopFunction& G, double lo, double hi, LoopRoots& out) const {
  Range gr, dr;
  if (!G.enclose(lo, hi, gr, dr)) return false;
  constexpr int kMaxBoxes = 20000;
  std::vector<std::pair<double, double>> stack{{lo, hi}};
  int boxes = 0;
  bool decided = true;
  VecC l(1), g(1);
  auto value = [&](double x) {
    l[0] = x;
    G.residual(l, g);
    ++out.evaluations;
    return g[0];
  };
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (++boxes > kMaxBoxes) {
      decided = false;
      break;
    }
    G.enclose(a, b, gr, dr);
    ++out.evaluations;
    if (!gr.contains_zero()) continue;
    if (!dr.contains_zero()) {
      const double ga = value(a), gb = value(b);
      if ((ga > 0.0) != (gb > 0.0)) out.roots.push_back({refine(G, a, ga, b, gb, out.evaluations), 0.0});
      continue;
    }
    // At a kink of G inside the box: G is smooth on each side, where the monotonicity test can
    // decide, so the box is cut into the two sides and a sliver around the kink; the sliver holds
    // a root when G changes sign across it (a root at the kink, whose slope is the smaller of the
    // one-sided ones: a border collision when that one is not positive). Else at the middle.
    const LoopKink kink = find_kink(G, a, b);
    // bisected down to a few hundred ulps: the enclosures are loose near a kink just outside a box
    const double mid = 0.5 * (a + b), width_tol = 1e-13 * (1.0 + std::abs(mid));
    if (kink.found) {
      const double d = 64.0 * std::numeric_limits<double>::epsilon() * (1.0 + std::abs(kink.lambda));
      const double lo = std::max(a, kink.lambda - d), hi = std::min(b, kink.lambda + d);
      if (lo > a) stack.push_back({a, lo});
      if (hi < b) stack.push_back({hi, b});
      const double ga = value(lo), gb = value(hi);
      if ((ga > 0.0) != (gb > 0.0))
        out.roots.push_back({kink.lambda, std::min(kink.slope_below, kink.slope_above), true});
      continue;
    }
    if (b - a <= width_tol) {
      out.roots.push_back({mid, 0.0});  // unresolved: a double root or a cluster
      decided = false;
      continue;
    }
    stack.push_back({mid, b});
    stack.push_back({a, mid});
  }
  out.certified = decided;
  return true;
}

LoopKink ForceLoop::find_kink(LoopFunction& G, double a, double b) const {
  LoopKink out;
  std::vector<double> ea, eb, em;
  VecC l(1), g(1);
  MatC D(1, 1);
  l[0] = a;
  const int nk = G.kinks(l, ea);
  if (nk == 0) return out;
  l[0] = b;
  G.kinks(l, eb);
  for (int k = 0; k < nk; ++k) {
    if ((ea[k] > 0.0) == (eb[k] > 0.0)) continue;
    double lo = a, hi = b;  // the kink of component k, by bisection on the sign of its event
    for (int it = 0; it < 60 && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() *
                                              std::max(std::abs(lo), std::abs(hi));
         ++it) {
      l[0] = 0.5 * (lo + hi);
      G.kinks(l, em);
      if ((em[k] > 0.0) == (ea[k] > 0.0))
        lo = l[0];
      else
        hi = l[0];
    }
    out.found = true;
    out.name = G.kink_name(k);
    out.lambda = 0.5 * (lo + hi);
    const double d = 1e-7 * (1.0 + std::abs(out.lambda));
    l[0] = lo - d;
    G.residual_and_slope(l, g, D);
    out.slope_below = D(0, 0);
    l[0] = hi + d;
    G.residual_and_slope(l, g, D);
    out.slope_above = D(0, 0);
    return out;
  }
  return out;
}

}  // namespace hinfcon
