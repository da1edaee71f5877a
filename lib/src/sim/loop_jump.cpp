// The force loop's segments (sim/force_loop.h): the restarts at the jumps of the law's inputs and
// the jump stage, the first solve after a jump of the exogenous input alone, continued from the
// root before the jump where interval enclosures certify it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "hinfcon/sim/force_loop.h"

namespace hinfcon {

void ForceLoop::restart_segment() {
  have_last_ = false;
  pred_count_ = 0;
  have_jump_start_ = false;
  ++segments_;
}

void ForceLoop::restart_across_input_jump() {
  // the root before the jump (kept if the new segment's first solve is not yet accepted: a jump
  // right after another one)
  if (have_last_) {
    jump_start_ = last_;
    have_jump_start_ = true;
  }
  have_last_ = false;
  pred_count_ = 0;
  ++segments_;
}

bool ForceLoop::jump_stage(LoopFunction& G, double t, LoopPurpose purpose, LoopSolution& out) {
  if (!have_jump_start_ || purpose == LoopPurpose::kSample || G.size() != 1) return false;
  if (!continue_across_jump(G, out)) {
    ++jumps_fallback_;
    return false;
  }
  ++jumps_continued_;
  if (opt_.audit_jumps) audit_jump(G, t, purpose, out);
  return true;
}

// The first solve after a jump of the exogenous input alone (force_loop.h, the jump stage):
// Newton from the root r before the jump, kept when interval enclosures certify that its root is
// the one the global stage would pick (the positive-slope root nearest the law's guess c on
// [c − R, c + R]). I = [c − d, c + d], d = |r − c| + δ, is cut (bisection, at most kJumpBoxes
// enclosures) into boxes on each of which the enclosure of G excludes 0 (no root) or that of
// dG/dλ, the generalised derivative (at a kink the hull of the one-sided slopes), is positive (G
// strictly increasing). Then G has at most one root in I: left of an upward crossing G stays
// negative and right of it positive, through root-free boxes (G keeps its sign) and increasing
// ones alike. G(r − δ) < 0 < G(r + δ) puts that root r* within δ of r, so |r* − c| ≤ d, its slope
// is positive (it lies in an increasing box), and every other root lies outside I, farther than d
// from c: with d ≤ R, r* is the global stage's pick. r and the global stage's digits of r*
// differ by at most the loop tolerance over the slope (both are roots to the tolerance).
bool ForceLoop::continue_across_jump(LoopFunction& G, LoopSolution& out) {
  VecC& lam = out.lambda;
  lam = jump_start_;
  prediction_ = lam;
  seen_.clear();
  have_bracket_ = false;
  double res = 0.0;
  if (newton(G, false, lam, out, res) != NewtonEnd::kPhysical) return false;
  const double slope = out.slope;
  VecC guess;
  G.fresh_start(guess);
  const double c = guess[0], r = lam[0];
  const double delta = kJumpMargin * (1.0 + std::abs(r)), d = std::abs(r - c) + delta;
  if (d > std::max(opt_.window, opt_.window_factor * std::abs(c))) return false;
  VecC l(1), g(1);
  for (const double side : {-1.0, 1.0}) {  // the upward crossing within δ of r
    l[0] = r + side * delta;
    G.residual(l, g);
    ++out.iterations;
    if (!(side * g[0] > 0.0)) return false;
  }
  Range gr, dr;
  boxes_.assign(1, {c - d, c + d});
  for (int used = 0; !boxes_.empty(); ++used) {
    const auto [a, b] = boxes_.back();
    boxes_.pop_back();
    if (used == kJumpBoxes || !G.enclose(a, b, gr, dr)) return false;
    ++out.iterations;
    if (!gr.contains_zero() || dr.lo > 0.0) continue;
    const double mid = 0.5 * (a + b);
    boxes_.push_back({mid, b});
    boxes_.push_back({a, mid});
  }
  out.slope = slope;  // lam holds r (the caller evaluates the instant's command there again)
  out.global = false;
  return true;
}

// ForceLoopOptions::audit_jumps: the global stage's fresh-start pick at the instant of a
// continued jump, against the continued root. A root more than δ (kJumpMargin) away is another
// root: the check certified what it should not have.
void ForceLoop::audit_jump(LoopFunction& G, double t, LoopPurpose purpose,
                           const LoopSolution& root) {
  LoopSolution pick;
  double diff = std::numeric_limits<double>::infinity();
  try {
    global(G, t, purpose, false, pick);
    diff = std::abs(pick.lambda[0] - root.lambda[0]);
  } catch (const LoopError&) {
    // no physical root in the window: the continued root is not the global stage's
  }
  jump_audit_max_ = std::max(jump_audit_max_, diff);
  if (!(diff <= kJumpMargin * (1.0 + std::abs(root.lambda[0])))) ++jump_audit_differs_;
}

}  // namespace hinfcon
