#include "hinfcon/sim/force_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hinfcon/common/error.h"
#include "hinfcon/constraint/reduced_model.h"

namespace hinfcon {

void ForceLoop::reset() {
  have_last_ = false;
  pred_count_ = 0;
  have_sample_ = false;
}

void ForceLoop::restart_segment() {
  have_last_ = false;
  pred_count_ = 0;
}

LoopSolution ForceLoop::solve(LoopFunction& G, double t, LoopPurpose purpose) {
  LoopSolution out;
  VecC& lam = out.lambda;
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
  if (purpose == LoopPurpose::kSample && have_sample_) {
    lam = sample_last_;
    from_continuation = true;
  } else if (purpose != LoopPurpose::kSample && have_last_) {
    lam = last_;
    fast = purpose == LoopPurpose::kStage;
    // not extrapolated beyond twice the secant's own span
    if (fast && pred_count_ == 2 && t != pred_last_t_) {
      const double ratio = (t - pred_last_t_) / (pred_last_t_ - pred_prev_t_);
      if (std::abs(ratio) <= 2.0) lam = pred_last_ + ratio * (pred_last_ - pred_prev_);
    }
  } else {
    G.fresh_start(lam);
  }
  seen_.clear();
  if (seen_.capacity() < static_cast<size_t>(2 * opt_.newton_steps))
    seen_.reserve(2 * opt_.newton_steps);
  have_bracket_ = false;
  double res = 0.0;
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
  bool converged = end != NewtonEnd::kNotConverged;
  if (!converged && have_bracket_) converged = false_position(G, lam, out, res);
  auto at = [&] { return G.state_text() + ", lambda = " + format_vector(lam); };
  if (!converged)
    throw NumericalError(
        "force loop has no solution (the controller-contact loop folded: the physical root "
        "merged with a spurious one or vanished); |lambda - lambda_plant| = " +
            format_number(res) + " N after " + std::to_string(out.iterations) + " iterations" +
            (have_bracket_ ? " (Newton, then false position in a bracket)" : ""),
        t, at(), kLoopSolveFlag);
  if (!(out.slope > 0.0))
    throw NumericalError(
        "force loop root has non-positive slope det(dG/dlambda) = " + format_number(out.slope) +
            " (continuation left the physical branch: a fold of the controller-contact loop)",
        t, at(), kLoopSolveFlag);
  return out;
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
    if (res <= opt_.tol * (1.0 + lam.lpNorm<Eigen::Infinity>())) {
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
    if (res <= opt_.tol * (1.0 + lam.lpNorm<Eigen::Infinity>())) {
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
        4.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(br_a_), std::abs(br_b_)))
      break;  // the bracket is at round-off: G's noise exceeds the loop tolerance here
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
  last_ = root.lambda;
  have_last_ = true;
  if (purpose != LoopPurpose::kStage) return;
  if (pred_count_ > 0 && t != pred_last_t_) {
    pred_prev_ = pred_last_;
    pred_prev_t_ = pred_last_t_;
    pred_count_ = 2;
  }
  if (pred_count_ == 0) pred_count_ = 1;
  pred_last_ = root.lambda;
  pred_last_t_ = t;
}

int ForceLoop::count_roots(LoopFunction& G, double root) const {
  VecC ls(1), g(1);
  MatC D(1, 1);
  auto g_and_slope = [&](double l, double& gl, double& dg) {
    ls[0] = l;
    G.residual_and_slope(ls, g, D);
    dg = D(0, 0);
    gl = g[0];
  };
  const double W = 20.0 + 2.0 * std::abs(root);
  double l_prev = 0.0, g_prev = 0.0, dg_prev = 0.0;
  int roots = 0;
  for (int k = 0; k <= opt_.root_grid; ++k) {
    const double l = root - W + 2.0 * W * k / opt_.root_grid;
    double gl = 0.0, dg = 0.0;
    g_and_slope(l, gl, dg);
    if (k > 0) {
      if ((gl > 0.0) != (g_prev > 0.0)) {
        ++roots;
      } else if ((dg > 0.0) != (dg_prev > 0.0)) {
        double lo = l_prev, hi = l, g_mid = g_prev, dg_mid = 0.0;
        for (int it = 0; it < opt_.bisections; ++it) {
          const double mid = 0.5 * (lo + hi);
          g_and_slope(mid, g_mid, dg_mid);
          if ((dg_mid > 0.0) == (dg_prev > 0.0))
            lo = mid;
          else
            hi = mid;
        }
        if ((g_mid > 0.0) != (gl > 0.0)) roots += 2;
      }
    }
    l_prev = l;
    g_prev = gl;
    dg_prev = dg;
  }
  return roots;
}

}  // namespace hinfcon
