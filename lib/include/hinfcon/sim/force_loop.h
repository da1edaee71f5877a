#pragma once
// The controller–contact loop at one instant (paper/NOTES.md: the algebraic loop):
//   G(λ) = λ − λ_plant(τ(λ)) = 0,   D = dG/dλ = I + B ∂τ/∂λ   (plant/plant.h for B),
// where τ(λ) is the plant's torque under the law's command for the measured force λ. On the
// physical root det D > 0 (it continues the affine case of Theorem 1, condition 3); a spurious root
// has det D < 0. In Sections VI and VII G is quadratic in λ̃ besides the physical root, and with a
// dead-zone or backlash plant it has kinks (the actuator's breakpoints): roots are born and die in
// pairs, smoothly (a saddle-node: the slope falls to 0 like √(t* − t)) or at a kink (a border
// collision: the root runs into a kink beyond which the slope is not positive).
//
// ForceLoop, a local stage and a global one:
//   local   Newton from the last root (continuation); inside the integration's callbacks first
//           chord steps (D kept from the start) from the root extrapolated in time by the secant
//           through the last two roots, full Newton from the last root as the fallback; at a
//           recorded sample (kAtRoot) Newton from the root interpolated in time through the
//           last three (one step, then the slope at the root), from the last root if that
//           does not end on a positive-slope root; where
//           Newton cycles at the kinks of G, false position inside the closest upward bracket
//           among Newton's own iterates (one constraint). Converged when |G| ≤ tol, with tol the
//           larger of loop_tol (1 + |λ|) and G's rounding level (kRoundingFactor ε times the size
//           of G's terms: λ_plant = λ_free − Bτ cancels), or when a bracket G(a) < 0 < G(b) has
//           shrunk to the rounding of λ.
//   global  every root of a single-constraint loop on [c − R, c + R] (isolate): at a fresh start
//           (no root to continue from: t0, a jump of the law's inputs) and whenever the local
//           stage fails. At a fresh start the physical root is the positive-slope root nearest
//           the law's guess λ_d (NOTES: it continues the affine case); afterwards the positive-slope
//           root nearest the prediction, when it lies within the continuation radius. Otherwise
//           the branch has ended (LoopError with the roots that remain and the jump continuing
//           would need) or there is no physical root at the start.
//   jump    a fresh start after a jump of the exogenous input alone (restart_across_input_jump:
//           the state and the law's states continuous, the law's inputs unchanged) first takes
//           Newton from the last root before the jump, and keeps that root r only when interval
//           enclosures certify that it is the root the global stage would pick: on
//           I = [c − d, c + d], c the law's guess, d = |r − c| + δ, cut into at most kJumpBoxes
//           boxes, each box's enclosure of G excludes 0 or that of dG/dλ is positive (then G has
//           at most one root in I, and every other root lies farther from c), G changes sign
//           upwards within δ of r, and d lies within the global window (continue_across_jump
//           says why that suffices). Otherwise (no enclosures, Newton not on a positive-slope
//           root, a box undecided) the fresh start as above: the local stage from the guess and
//           the global stage.
//
// How certain the global stage is: every root it returns is bracketed by a sign change of G
// (continuous), so it exists. That there is no other root in the window is proved only where the
// loop function can enclose G and dG/dλ over intervals (LoopFunction::enclose: interval
// arithmetic); without enclosures the window is scanned on a graded grid with the slope-flip test
// of count_roots, and the result says that it is not certified.
#include <string>
#include <utility>
#include <vector>

#include "hinfcon/common/error.h"
#include "hinfcon/common/types.h"

namespace hinfcon {

// The solver flag of a NumericalError from the loop solve (no physical root: a fold), which the
// integrator treats as recoverable at a trial stage.
inline constexpr const char* kLoopSolveFlag = "loop solve";

// G's rounding level: measured on the reference run (hinf2, dead-zone), the scatter of G about
// its secant near the root is at most 2.6 ε times the size of its terms; 16 leaves a margin of 6.
inline constexpr double kRoundingFactor = 16.0;

// An interval [lo, hi] of reals (an enclosure).
struct Range {
  double lo = 0.0, hi = 0.0;
  bool contains_zero() const { return lo <= 0.0 && hi >= 0.0; }
};

// G of one instant, as the loop solve evaluates it.
class LoopFunction {
 public:
  virtual ~LoopFunction() = default;
  virtual int size() const = 0;
  // g = G(λ).
  virtual void residual(const VecC& lambda, VecC& g) = 0;
  // g = G(λ) and D = dG/dλ.
  virtual void residual_and_slope(const VecC& lambda, VecC& g, MatC& D) = 0;
  // The size of G's terms at the last residual, |λ| + |λ_plant| + |B||τ| (max over components):
  // G's rounding level is about ε times it.
  virtual double term_scale() const { return 0.0; }
  // Where a solve starts with no root to continue from (the law's guess, else λ_plant(0)).
  virtual void fresh_start(VecC& lambda) = 0;
  // Single constraint: enclosures of G and of its generalised derivative over [a, b]. False when
  // the loop has none (the global stage then scans, uncertified).
  virtual bool enclose(double /*a*/, double /*b*/, Range& /*g*/, Range& /*dg*/) { return false; }
  // Single constraint: a cheaper evaluation of the same G and dG/dλ for λ in [lo, hi] (the root
  // count's scan), prepared once for the instant: scan_point is valid after prepare_scan returned
  // true, and writes into `kinks` the same event functions as kinks() (resized to their number).
  // False: none (the scan calls residual_and_slope and kinks).
  virtual bool prepare_scan(double /*lo*/, double /*hi*/) { return false; }
  virtual void scan_point(double /*lambda*/, double& /*g*/, double& /*dg*/,
                          std::vector<double>& /*kinks*/) {}
  // The kinks of G: event functions of the plant's non-smooth points at λ (a kink where one
  // changes sign), written into g; returns how many (0: G is smooth). `names` of each.
  virtual int kinks(const VecC& /*lambda*/, std::vector<double>& /*g*/) { return 0; }
  virtual std::string kink_name(int /*k*/) const { return ""; }
  // "theta = …, theta_dot = …" of the instant, for messages.
  virtual std::string state_text() const = 0;
};

struct ForceLoopOptions {
  double tol = 1e-12;  // |G(λ)| at the root, scaled by 1 + |λ|∞ (and at least G's rounding level)
  int newton_steps = 60, chord_steps = 8;
  int root_grid = 100, bisections = 16;  // the root count's scan (count_roots)
  // The global stage's window: λ_c ± max(window, window_factor |λ_c|), with λ_c the law's guess or
  // the prediction.
  double window = 5000.0, window_factor = 10.0;
  // A root continues the branch when it lies within max(continuation_abs (1 + |λ|),
  // continuation_factor |λ_pred − λ_last|) of the prediction.
  double continuation_abs = 1e-3, continuation_factor = 4.0;
  // A check (tests): at every jump the jump stage continued, the global stage runs as well and
  // ForceLoop::jump_audit_differs counts the jumps where its pick is another root.
  bool audit_jumps = false;
};

// Who asks for the root: a step's stage inside the integration (the fast chord path), a recorded
// sample or another instant that needs the slope at the root (Newton), or a sample instant of a
// sampled-data law (continued from the previous sample's root).
enum class LoopPurpose { kStage, kAtRoot, kSample };

struct LoopSolution {
  VecC lambda;
  double slope = 0.0;   // det D: at the root (Newton), at the chord's start (kStage)
  int iterations = 0;   // the steps and evaluations of every attempt
  bool global = false;  // found by the global stage
};

// One root of a single-constraint loop and its slope dG/dλ there.
struct LoopRoot {
  double lambda = 0.0, slope = 0.0;
  bool at_kink = false;  // at a kink of G: slope is the smaller one-sided slope
};

// Every root the global stage found on [lo, hi].
struct LoopRoots {
  std::vector<LoopRoot> roots;  // increasing λ
  double lo = 0.0, hi = 0.0;
  bool certified = false;  // no other root on [lo, hi] (interval enclosures), else scanned
  int evaluations = 0;
  // The positive-slope root nearest x (null: none).
  const LoopRoot* physical_nearest(double x) const;
  std::string describe() const;  // "roots on [lo, hi] (certified): -5.2 (slope 12), …"
};

// Why a loop solve found no physical root.
enum class LoopFailure {
  kBranchEnded,  // the continued root is gone: no positive-slope root within continuation reach
  kNoRootAtStart,  // a fresh start with no positive-slope root in the window
  kNotConverged,   // the local stage failed and the loop has no global stage (m > 1)
};

// A kink of G between the last root of an ended branch and its prediction: where the plant's
// non-smooth point (a dead-zone breakpoint) lies in λ, and G's one-sided slopes there.
struct LoopKink {
  bool found = false;
  std::string name;  // "joint 1, breakpoint b_r"
  double lambda = 0.0, slope_below = 0.0, slope_above = 0.0;
};

// A loop solve that found no physical root: a NumericalError with flag kLoopSolveFlag (recoverable
// at a trial stage) and what the global stage saw.
class LoopError : public NumericalError {
 public:
  LoopError(const std::string& what, double t, const std::string& state, LoopFailure failure,
            LoopRoots roots, double lambda_last, bool have_last, LoopKink kink = {})
      : NumericalError(what, t, state, kLoopSolveFlag), failure_(failure),
        roots_(std::move(roots)), lambda_last_(lambda_last), have_last_(have_last),
        kink_(std::move(kink)) {}
  LoopFailure failure() const { return failure_; }
  const LoopRoots& roots() const { return roots_; }
  // The root of the branch before it ended (have_last false at a fresh start).
  double lambda_last() const { return lambda_last_; }
  bool have_last() const { return have_last_; }
  const LoopKink& kink() const { return kink_; }

 private:
  LoopFailure failure_;
  LoopRoots roots_;
  double lambda_last_;
  bool have_last_;
  LoopKink kink_;
};

// An accepted root of the tracked branch (the history the fold classification reads).
struct BranchPoint {
  double t = 0.0, lambda = 0.0, slope = 0.0;
};

class ForceLoop {
 public:
  explicit ForceLoop(ForceLoopOptions options = {}) : opt_(options) {}
  const ForceLoopOptions& options() const { return opt_; }

  // Forgets every root (a new run).
  void reset();
  // A jump of the law's inputs: the loop equation itself jumps, so its root is not continued in
  // time across it but started afresh, as at t = 0.
  void restart_segment();
  // A jump of the exogenous input alone (the state, the law's states and inputs continuous): a
  // new segment as restart_segment, whose first solve starts from the last root before the jump
  // and keeps it where the enclosure certifies it is the global stage's pick (file comment: jump).
  void restart_across_input_jump();
  // The root at time t, or a LoopError (flag kLoopSolveFlag) when there is no physical root.
  LoopSolution solve(LoopFunction& G, double t, LoopPurpose purpose);
  // Makes the root the start of the next solve (call after the caller's checks on the instant:
  // a diverged trial stage must not become the next start).
  void accept(const LoopSolution& root, double t, LoopPurpose purpose);
  // Roots of a single-constraint loop on [λ* − W, λ* + W], W = 20 N + 2|λ*|: sign changes of G
  // on root_grid intervals, plus the pairs a grid cannot see: where G keeps its sign over an
  // interval but its slope changes sign, G has an extremum (or a dead-zone kink) inside, located
  // by bisection on the sign of G'; if G changes sign there, the interval holds two roots. An
  // interval across which one of G's kinks (kinks(): an event function changes sign) lies is cut
  // at each kink's bracket (bisection on the event's sign) and the test applied to each smooth
  // piece, the bracket counted by the sign change of G across it (force_loop.cpp: a close pair
  // straddling a kink). Exact for every smooth piece with at most one extremum of G.
  // G and G' come from the loop function's scan evaluation where it has one (prepare_scan) unless
  // `through_law`, else from residual_and_slope; used_scan says which.
  int count_roots(LoopFunction& G, double root, bool through_law = false,
                  bool* used_scan = nullptr) const;
  // An independent count for checks (SimOptions::root_count_audit): the sign changes of G
  // (residual, through the law) on `points` equal cells of count_roots's window. It misses pairs
  // of roots closer than a cell and double roots; it shares nothing with the scan but G itself.
  int count_sign_changes(LoopFunction& G, double root, int points) const;
  // Every root of a single-constraint loop on [center − radius, center + radius] (file comment).
  LoopRoots isolate(LoopFunction& G, double center, double radius) const;
  // The last accepted roots of the branch (at most kHistory, oldest first).
  static constexpr int kHistory = 32;
  const std::vector<BranchPoint>& history() const { return history_; }
  // How often the global stage found the root the local one missed.
  long rescues() const { return rescues_; }
  // How many times the continuation was restarted (reset, restart_segment): a solved instant is
  // reusable only within one segment.
  long segments() const { return segments_; }
  // Fresh starts after an input jump: kept from the root before the jump (certified), and those
  // that fell back to the global stage (not certified); reset() zeroes both.
  long jumps_continued() const { return jumps_continued_; }
  long jumps_fallback() const { return jumps_fallback_; }
  // With ForceLoopOptions::audit_jumps: the continued jumps whose global-stage pick is another
  // root (more than δ away), and the largest distance between the two.
  long jump_audit_differs() const { return jump_audit_differs_; }
  double jump_audit_max() const { return jump_audit_max_; }
  // The jump check (file comment: jump). δ, relative to 1 + |r|: G(r ± δ) must have the signs of
  // an upward crossing, about ±δ dG/dλ, far above G's rounding level (≈ 1e-13 N on the
  // reference runs) and the loop tolerance; a larger δ only widens I, so the check is more often
  // not certified, never wrong. The boxes: on the worst-case-type runs of
  // tests/sim/test_input_jumps.cpp the first enclosure of I decided 596 of 624 jumps, one
  // bisection (3 enclosures) the other 28; an enclosure costs about 45 k instructions, and the
  // global stage made about 90 of them at each fresh start (callgrind, hinf2 worst case).
  static constexpr double kJumpMargin = 1e-7;
  static constexpr int kJumpBoxes = 24;

 private:
  enum class NewtonEnd { kNotConverged, kPhysical, kNonPositive };
  NewtonEnd newton(LoopFunction& G, bool chord, VecC& lambda, LoopSolution& out, double& res);
  bool false_position(LoopFunction& G, VecC& lambda, LoopSolution& out, double& res);
  void note_iterate(double l, double g, bool start);
  // The root at t interpolated through the predictor's history (a recorded sample), false when
  // there is none close enough.
  bool predict_at(double t, VecC& lambda) const;
  // |G| ≤ this at λ is a root (loop_tol or G's rounding level, the file comment).
  double tolerance(const LoopFunction& G, const VecC& lambda) const;
  bool converged(const LoopFunction& G, const VecC& lambda, double res) const;
  bool local(LoopFunction& G, double t, LoopPurpose purpose, LoopSolution& out, double& res);
  [[noreturn]] void throw_local_failure(LoopFunction& G, double t, const LoopSolution& out,
                                        double res, bool continued) const;
  // The first solve after an input jump (a fresh start): the jump stage where it applies, true
  // with its certified root in out (counted); false: the fresh start's stages follow.
  bool jump_stage(LoopFunction& G, double t, LoopPurpose purpose, LoopSolution& out);
  // Newton from the root before the jump, true when certified.
  bool continue_across_jump(LoopFunction& G, LoopSolution& out);
  void audit_jump(LoopFunction& G, double t, LoopPurpose purpose, const LoopSolution& root);
  // The global stage: the physical root at a fresh start or on the continued branch, else throws.
  void global(LoopFunction& G, double t, LoopPurpose purpose, bool continued, LoopSolution& out);
  // Scans (no enclosure) and bracket refinement for isolate().
  void scan(LoopFunction& G, double lo, double hi, LoopRoots& out) const;
  bool enclose_all(LoopFunction& G, double lo, double hi, LoopRoots& out) const;
  // The first kink of G on [a, b] and its one-sided slopes (LoopKink).
  LoopKink find_kink(LoopFunction& G, double a, double b) const;
  double refine(LoopFunction& G, double a, double ga, double b, double gb, int& evals) const;

  ForceLoopOptions opt_;
  // continuation: the last root solved outside sample instants
  VecC last_, prediction_;  // prediction_: where the current solve's local stage started
  double last_t_ = 0.0;
  bool have_last_ = false;
  // the secant predictor's history: the last three roots at distinct times solved inside the
  // integration's callbacks since the last restart (recorded samples lie behind the last step,
  // sample instants change the held inputs: neither enters it)
  VecC pred_last_, pred_prev_, pred_prev2_;
  double pred_last_t_ = 0.0, pred_prev_t_ = 0.0, pred_prev2_t_ = 0.0;
  int pred_count_ = 0;
  VecC sample_last_;  // the last root solved at a sample instant (sampled-data laws)
  bool have_sample_ = false;
  std::vector<BranchPoint> history_;
  long rescues_ = 0;
  long segments_ = 0;
  // the last root before an input jump, the start of the next segment's first solve
  VecC jump_start_;
  bool have_jump_start_ = false;
  std::vector<std::pair<double, double>> boxes_;  // the jump check's boxes to decide
  long jumps_continued_ = 0, jumps_fallback_ = 0, jump_audit_differs_ = 0;
  double jump_audit_max_ = 0.0;
  // One constraint: Newton's iterates of the current solve and the closest pair a < b with
  // G(a) < 0 < G(b) among them, an interval in which G crosses zero upwards, as it does on the
  // physical branch. Only pairs with the start of a Newton attempt count: the bracket's root is
  // then one that the start's own first steps enclosed, not one Newton reached after wandering.
  struct Iterate {
    double l, g;
    bool start;
  };
  std::vector<Iterate> seen_;
  // count_roots's event values and kink brackets, reserved for 2 kMaxDof events (a dead-zone's
  // two breakpoints per joint) by reset(): a count at a recorded sample allocates nothing.
  struct ScanScratch {
    std::vector<double> ev_prev, ev, ev_mid;
    std::vector<std::pair<double, double>> brackets;
  };
  mutable ScanScratch scan_scratch_;
  double br_a_ = 0.0, br_ga_ = 0.0, br_b_ = 0.0, br_gb_ = 0.0;
  bool have_bracket_ = false;
  NewtonEnd local_end_ = NewtonEnd::kNotConverged;
};

}  // namespace hinfcon
