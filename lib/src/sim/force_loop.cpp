#include "hinfcon/sim/force_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "hinfcon/common/error.h"
#include "hinfcon/constraint/reduced_model.h"

namespace hinfcon {

void ForceLoop::reset() {
  have_last_ = false;
  pred_count_ = 0;
  have_sample_ = false;
  have_jump_start_ = false;
  history_.clear();
  // at their largest from the start: a solve inside the integration allocates nothing
  history_.reserve(kHistory);
  seen_.reserve(2 * static_cast<size_t>(opt_.newton_steps));
  for (std::vector<double>* v : {&scan_scratch_.ev_prev, &scan_scratch_.ev, &scan_scratch_.ev_mid})
    v->reserve(2 * kMaxDof);
  scan_scratch_.brackets.reserve(2 * kMaxDof);
  rescues_ = 0;
  jumps_continued_ = jumps_fallback_ = jump_audit_differs_ = 0;
  jump_audit_max_ = 0.0;
  ++segments_;
}

double ForceLoop::tolerance(const LoopFunction& G, const VecC& lambda) const {
  return std::max(opt_.tol * (1.0 + lambda.lpNorm<Eigen::Infinity>()),
                  kRoundingFactor * std::numeric_limits<double>::epsilon() * G.term_scale());
}

bool ForceLoop::converged(const LoopFunction& G, const VecC& lambda, double res) const {
  // the size of G's terms is asked for only when loop_tol alone is not met
  return res <= opt_.tol * (1.0 + lambda.lpNorm<Eigen::Infinity>()) || res <= tolerance(G, lambda);
}

LoopSolution ForceLoop::solve(LoopFunction& G, double t, LoopPurpose purpose) {
  LoopSolution out;
  const bool continued = purpose == LoopPurpose::kSample ? have_sample_ : have_last_;
  double res = 0.0;
  if (!continued) {
    if (jump_stage(G, t, purpose, out)) return out;  // after a jump of the input alone
    // A fresh start: the local stage from the law's guess, checked against the global one (the
    // physical root is the positive-slope root nearest the guess, which Newton from the guess
    // can miss: paper/NOTES.md).
    const bool ok = local(G, t, purpose, out, res);
    if (G.size() != 1) {
      if (ok) return out;
      throw_local_failure(G, t, out, res, false);
    }
    const LoopSolution local_root = out;
    global(G, t, purpose, false, out);
    if (ok && std::abs(local_root.lambda[0] - out.lambda[0]) <= 10.0 * tolerance(G, out.lambda))
      return local_root;  // the same root: keep the local stage's digits
    return out;
  }
  if (local(G, t, purpose, out, res)) return out;
  if (G.size() != 1) throw_local_failure(G, t, out, res, true);
  global(G, t, purpose, true, out);
  ++rescues_;
  return out;
}

// The local stage of solve(): true when it ends on a physical root (out).
bool ForceLoop::local(LoopFunction& G, double t, LoopPurpose purpose, LoopSolution& out,
                      double& res) {
  VecC& lam = out.lambda;
  const bool continued = purpose == LoopPurpose::kSample ? have_sample_ : have_last_;
  // At samples the root is continued from the previous sample's root (not from the multiplier
  // under the held input: near t = 0 that one lies closer to the spurious root).
  bool from_continuation = false;
  // The fast path, inside the integration's callbacks: the start is predicted by the secant in
  // time through the last two roots, and D is kept from the start (a chord method). A new step's
  // first stage lies one step ahead of the last root: continued without the predictor, half of
  // all solves needed a second Newton step. From a start within the predictor's error of the root
  // the first chord step gains as much as a Newton step, and later ones skip the law's derivative.
  // If the fast path does not end on a root with positive slope, the solve is redone: full Newton
  // from the last root. The slope is checked at the start, and for a G smooth near the root that
  // holds for the root: chord steps with D converge to r only if the eigenvalues of D⁻¹G'(r) lie
  // in the disc |1 − μ| < 1, so det G'(r) has the sign of det D. (At a kink of G a step could land
  // on a falling root within the tolerance by chance; recorded samples re-solve with Newton and
  // check the slope there.)
  bool fast = false;
  // A recorded sample (or another instant asking for the slope) lies behind the last step's end:
  // its root is interpolated in time through the last three roots the integration solved, which
  // brackets it, so Newton from there takes one step and then evaluates the slope at the root.
  // When that does not end on a positive-slope root the solve is done as before, from the last
  // root: the interpolation only chooses a closer start.
  if (purpose == LoopPurpose::kAtRoot && continued && predict_at(t, lam)) {
    prediction_ = lam;
    seen_.clear();
    have_bracket_ = false;
    if (newton(G, false, lam, out, res) == NewtonEnd::kPhysical) {
      local_end_ = NewtonEnd::kPhysical;
      return true;
    }
  }
  if (purpose == LoopPurpose::kSample && continued) {
    lam = sample_last_;
    from_continuation = true;
  } else if (continued) {
    lam = last_;
    fast = purpose == LoopPurpose::kStage;
    // not extrapolated beyond twice the secant's own span
    if (fast && pred_count_ >= 2 && t != pred_last_t_) {
      const double ratio = (t - pred_last_t_) / (pred_last_t_ - pred_prev_t_);
      if (std::abs(ratio) <= 2.0) lam = pred_last_ + ratio * (pred_last_ - pred_prev_);
    }
  } else {
    G.fresh_start(lam);
  }
  prediction_ = lam;
  seen_.clear();
  if (seen_.capacity() < static_cast<size_t>(2 * opt_.newton_steps))
    seen_.reserve(2 * opt_.newton_steps);
  have_bracket_ = false;
  NewtonEnd end = NewtonEnd::kNotConverged;
  if (fast) {
    end = newton(G, true, lam, out, res);
    if (end != NewtonEnd::kPhysical) {
      lam = last_;
      end = newton(G, false, lam, out, res);
    }
  } else {
    end = newton(G, false, lam, out, res);
    if (end != NewtonEnd::kPhysical && purpose == LoopPurpose::kSample && from_continuation) {
      // A sample at a λ_d step: the root jumps, so a failed continuation is retried from the guess.
      G.fresh_start(lam);
      end = newton(G, false, lam, out, res);
    }
  }
  if (end == NewtonEnd::kNotConverged && have_bracket_ && false_position(G, lam, out, res))
    end = out.slope > 0.0 ? NewtonEnd::kPhysical : NewtonEnd::kNonPositive;
  local_end_ = end;
  return end == NewtonEnd::kPhysical;
}

// Several constraints, no global stage: the local stage's failure as it is.
void ForceLoop::throw_local_failure(LoopFunction& G, double t, const LoopSolution& out, double res,
                                    bool continued) const {
  const std::string at = G.state_text() + ", lambda = " + format_vector(out.lambda);
  const double last = continued && last_.size() ? last_[0] : 0.0;
  if (local_end_ == NewtonEnd::kNonPositive)
    throw LoopError("force loop root has non-positive slope det(dG/dlambda) = " +
                        format_number(out.slope) +
                        " (continuation left the physical branch: a fold of the "
                        "controller-contact loop; no global stage for " +
                        std::to_string(G.size()) + " constraints)",
                    t, at, LoopFailure::kNotConverged, {}, last, continued);
  throw LoopError(
      "force loop has no solution (the controller-contact loop folded or the local solve "
      "failed: |lambda - lambda_plant| = " +
          format_number(res) + " N after " + std::to_string(out.iterations) +
          " iterations" + (have_bracket_ ? ", Newton, then false position in a bracket" : "") +
          "; no global stage for " + std::to_string(G.size()) + " constraints)",
      t, at, LoopFailure::kNotConverged, {}, last, continued);
}

void ForceLoop::global(LoopFunction& G, double t, LoopPurpose purpose, bool continued,
                       LoopSolution& out) {
  const double center = continued ? prediction_[0] : [&] {
    VecC g0;
    G.fresh_start(g0);
    return g0[0];
  }();
  const double radius = std::max(opt_.window, opt_.window_factor * std::abs(center));
  LoopRoots roots = isolate(G, center, radius);
  const LoopRoot* pick = roots.physical_nearest(center);
  const bool sample = purpose == LoopPurpose::kSample;
  const double last = continued ? (sample ? sample_last_[0] : last_[0]) : center;
  const double reach = std::max(opt_.continuation_abs * (1.0 + std::abs(last)),
                                opt_.continuation_factor * std::abs(center - last));
  // A pick within reach continues the branch only if no non-smooth fold lies between it and the
  // last root: a kink of G where a one-sided slope is not positive (G not increasing through it).
  // Beyond the time of a border collision the reach, 4 times the predicted change, grows with a
  // trial step: without the check a long trial stage past the fold took the next positive-slope
  // root across the kink as the continuation, and the step retried before the fold continued from
  // it, so whether a run stopped at the fold or jumped silently depended on the step sequence
  // (on CVODE's initial step, which depends on the first stop, i.e. on T: issue horizon).
  auto across_fold = [&](double l) {
    if (!continued) return false;
    const LoopKink k = find_kink(G, std::min(last, l), std::max(last, l));
    return k.found && (k.slope_below <= 0.0 || k.slope_above <= 0.0);
  };
  if (pick && (!continued || std::abs(pick->lambda - center) <= reach) &&
      !across_fold(pick->lambda)) {
    out.lambda = VecC::Constant(1, pick->lambda);
    out.slope = pick->slope;
    out.iterations += roots.evaluations;
    out.global = true;
    return;
  }
  const std::string state = G.state_text();
  if (!continued)
    throw LoopError("force loop has no solution at the start: no root with positive slope "
                    "(the physical branch) on the window; " + roots.describe(),
                    t, state, LoopFailure::kNoRootAtStart, std::move(roots), center, false);
  LoopKink kink = find_kink(G, std::min(last, center) - reach, std::max(last, center) + reach);
  throw LoopError("force loop has no solution: the continued root (last lambda = " +
                      format_number(last) + " N) is gone, no root with positive slope within " +
                      format_number(reach) + " N of the prediction " + format_number(center) +
                      " N; " + roots.describe() +
                      (kink.found ? "; a kink of G (" + kink.name + ") at lambda = " +
                                        format_number(kink.lambda) + " N, slopes " +
                                        format_number(kink.slope_below) + " below and " +
                                        format_number(kink.slope_above) + " above"
                                  : ""),
                  t, state + ", lambda = " + format_number(center), LoopFailure::kBranchEnded,
                  std::move(roots), last, true, std::move(kink));
}

// Newton (chord: D kept from the start, at most chord_steps) on G from lambda: whether it ends on
// a root, and with det D > 0 (at the root for Newton, at the start for the chord).
ForceLoop::NewtonEnd ForceLoop::newton(LoopFunction& G, bool chord, VecC& lam, LoopSolution& out,
                                       double& res) {
  const int m = G.size();
  VecC g(m);
  MatC D(m, m);
  bool converged = false;
  for (int it = 0; it < (chord ? opt_.chord_steps : opt_.newton_steps); ++it) {
    if (it == 0 || !chord)
      G.residual_and_slope(lam, g, D);
    else
      G.residual(lam, g);
    res = g.lpNorm<Eigen::Infinity>();
    if (this->converged(G, lam, res)) {
      converged = true;
      break;
    }
    if (m == 1 && !chord) note_iterate(lam[0], g[0], it == 0);
    const VecC step = SmallSolver(D).solve(g);
    if (!step.allFinite()) break;
    lam -= step;
    ++out.iterations;
  }
  if (!converged) return NewtonEnd::kNotConverged;
  // slope of the loop function: det(I + A⁻¹ J M⁻¹ ∂τ/∂λ) > 0 on the physical branch; at the root
  // (D of the last iterate) for Newton, at the start of the chord steps for the chord
  out.slope = SmallSolver(D).determinant();
  return out.slope > 0.0 ? NewtonEnd::kPhysical : NewtonEnd::kNonPositive;
}

bool ForceLoop::predict_at(double t, VecC& lambda) const {
  if (pred_count_ < 2 || pred_last_t_ == pred_prev_t_) return false;
  const double t2 = pred_last_t_, t1 = pred_prev_t_;
  // not extrapolated beyond twice the span of the last two roots
  if (!(std::abs(t - t2) <= 2.0 * std::abs(t2 - t1))) return false;
  if (pred_count_ == 3 && pred_prev2_t_ != t1 && pred_prev2_t_ != t2) {
    const double t0 = pred_prev2_t_;  // Lagrange's quadratic through the three roots
    const double w0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2));
    const double w1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2));
    const double w2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1));
    lambda = w0 * pred_prev2_ + w1 * pred_prev_ + w2 * pred_last_;
  } else {
    lambda = pred_last_ + ((t - t2) / (t2 - t1)) * (pred_last_ - pred_prev_);
  }
  return lambda.allFinite();
}

void ForceLoop::note_iterate(double l, double g, bool start) {
  for (const Iterate& k : seen_) {
    if (!start && !k.start) continue;
    const bool up = (g < 0.0 && k.g > 0.0 && l < k.l) || (k.g < 0.0 && g > 0.0 && k.l < l);
    if (!up || (have_bracket_ && std::abs(l - k.l) >= br_b_ - br_a_)) continue;
    br_a_ = std::min(l, k.l);
    br_b_ = std::max(l, k.l);
    br_ga_ = l < k.l ? g : k.g;
    br_gb_ = l < k.l ? k.g : g;
    have_bracket_ = true;
  }
  if (seen_.size() < seen_.capacity()) seen_.push_back({l, g, start});
}

// Newton can cycle where τ(λ) has kinks (the dead-zone's breakpoints): seen at t = 0 under a
// torque disturbance, a 3-cycle around a root that its first step had bracketed. The bracket's
// root is then found by false position with the Illinois modification, which keeps
// G(a) < 0 < G(b) and so ends on an upward crossing. (Without a bracket among the iterates the
// loop is taken to have folded: no root is sought away from the start.)
bool ForceLoop::false_position(LoopFunction& G, VecC& lam, LoopSolution& out, double& res) {
  VecC g(1);
  bool converged = false;
  int side = 0;
  for (int it = 0; it < 200 && !converged; ++it) {
    double c = (br_a_ * br_gb_ - br_b_ * br_ga_) / (br_gb_ - br_ga_);
    if (!(c > br_a_ && c < br_b_)) c = 0.5 * (br_a_ + br_b_);
    lam[0] = c;
    G.residual(lam, g);
    res = std::abs(g[0]);
    ++out.iterations;
    if (this->converged(G, lam, res)) {
      converged = true;
    } else if (g[0] < 0.0) {
      br_a_ = c;
      br_ga_ = g[0];
      if (side == -1) br_gb_ *= 0.5;
      side = -1;
    } else {
      br_b_ = c;
      br_gb_ = g[0];
      if (side == 1) br_ga_ *= 0.5;
      side = 1;
    }
    if (br_b_ - br_a_ <=
        4.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(br_a_), std::abs(br_b_))) {
      // The bracket G(a) < 0 < G(b) is at the rounding of λ: a root lies in it (G is continuous)
      // although |G| stays above the tolerance there (G's noise exceeds it): the root is taken.
      converged = true;
      break;
    }
  }
  if (converged) {
    MatC D(1, 1);
    G.residual_and_slope(lam, g, D);  // the slope at the root
    out.slope = D(0, 0);
  }
  return converged;
}

void ForceLoop::accept(const LoopSolution& root, double t, LoopPurpose purpose) {
  if (purpose == LoopPurpose::kSample) {
    sample_last_ = root.lambda;
    have_sample_ = true;
    return;
  }
  // A root solved outside the integration's callbacks (a recorded sample, behind the last step)
  // continues the branch only where there is none yet (a segment's first instant): the stages'
  // starts then do not depend on where, or how often, samples are recorded.
  if (purpose == LoopPurpose::kStage || !have_last_) {
    last_ = root.lambda;
    last_t_ = t;
    have_last_ = true;
    have_jump_start_ = false;
  }
  if (root.lambda.size() == 1) {  // one entry per time (CVODE retries a stage at one t)
    if (!history_.empty() && history_.back().t == t) history_.pop_back();
    if (history_.size() >= static_cast<size_t>(kHistory)) history_.erase(history_.begin());
    history_.push_back({t, root.lambda[0], root.slope});
  }
  if (purpose != LoopPurpose::kStage) return;
  if (pred_count_ > 0 && t != pred_last_t_) {
    pred_prev2_ = pred_prev_;
    pred_prev2_t_ = pred_prev_t_;
    pred_prev_ = pred_last_;
    pred_prev_t_ = pred_last_t_;
    pred_count_ = std::min(pred_count_ + 1, 3);
  }
  if (pred_count_ == 0) pred_count_ = 1;
  pred_last_ = root.lambda;
  pred_last_t_ = t;
}

}  // namespace hinfcon
