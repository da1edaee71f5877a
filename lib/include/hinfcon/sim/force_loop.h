#pragma once
// The controller–contact loop at one instant (paper/NOTES.md: the algebraic loop):
//   G(λ) = λ − λ_plant(τ(λ)) = 0,   D = dG/dλ = I + B ∂τ/∂λ   (plant/plant.h for B),
// where τ(λ) is the plant's torque under the law's command for the measured force λ. On the
// physical root det D > 0 (it continues the affine case of Theorem 1, condition 3); a spurious root
// has det D < 0, and where the two merge the continuous-time loop has no solution (a fold).
//
// ForceLoop solves G = 0 by Newton started from the last root (continuation); inside the
// integration's callbacks first by chord steps (D kept from the start) from the root
// extrapolated in time by the secant through the last two roots, with full Newton from the last
// root as the fallback. Where Newton cycles at the kinks of G (the dead-zone's breakpoints), one
// constraint's root is found by false position inside the closest upward bracket among Newton's
// own iterates. It also counts the roots of a single-constraint loop on a window around the root.
#include <string>
#include <vector>

#include "hinfcon/common/types.h"

namespace hinfcon {

// The solver flag of a NumericalError from the loop solve (no physical root: a fold), which the
// integrator treats as recoverable at a trial stage.
inline constexpr const char* kLoopSolveFlag = "loop solve";

// G of one instant, as the loop solve evaluates it.
class LoopFunction {
 public:
  virtual ~LoopFunction() = default;
  virtual int size() const = 0;
  // g = G(λ).
  virtual void residual(const VecC& lambda, VecC& g) = 0;
  // g = G(λ) and D = dG/dλ.
  virtual void residual_and_slope(const VecC& lambda, VecC& g, MatC& D) = 0;
  // Where a solve starts with no root to continue from (the law's guess, else λ_plant(0)).
  virtual void fresh_start(VecC& lambda) = 0;
  // "theta = …, theta_dot = …" of the instant, for messages.
  virtual std::string state_text() const = 0;
};

struct ForceLoopOptions {
  double tol = 1e-12;  // |G(λ)| at the root, scaled by 1 + |λ|∞
  int newton_steps = 60, chord_steps = 8;
  int root_grid = 100, bisections = 16;  // the root count's scan (count_roots)
};

// Who asks for the root: a step's stage inside the integration (the fast chord path), a recorded
// sample or another instant that needs the slope at the root (Newton), or a sample instant of a
// sampled-data law (continued from the previous sample's root).
enum class LoopPurpose { kStage, kAtRoot, kSample };

struct LoopSolution {
  VecC lambda;
  double slope = 0.0;  // det D: at the root (Newton), at the chord's start (kStage)
  int iterations = 0;  // the steps and evaluations of every attempt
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
  // The root at time t, or a NumericalError (flag kLoopSolveFlag) when none is found.
  LoopSolution solve(LoopFunction& G, double t, LoopPurpose purpose);
  // Makes the root the start of the next solve (call after the caller's checks on the instant:
  // a diverged trial stage must not become the next start).
  void accept(const LoopSolution& root, double t, LoopPurpose purpose);
  // Roots of a single-constraint loop on [λ* − W, λ* + W], W = 20 N + 2|λ*|: sign changes of G
  // on root_grid intervals, plus the pairs a grid cannot see: where G keeps its sign over an
  // interval but its slope changes sign, G has an extremum (or a dead-zone kink) inside, located
  // by bisection on the sign of G'; if G changes sign there, the interval holds two roots. Exact
  // for every interval with at most one extremum of G (three roots in one interval need two).
  int count_roots(LoopFunction& G, double root) const;

 private:
  enum class NewtonEnd { kNotConverged, kPhysical, kNonPositive };
  NewtonEnd newton(LoopFunction& G, bool chord, VecC& lambda, LoopSolution& out, double& res);
  bool false_position(LoopFunction& G, VecC& lambda, LoopSolution& out, double& res);
  void note_iterate(double l, double g, bool start);

  ForceLoopOptions opt_;
  // continuation: the last root solved outside sample instants
  VecC last_;
  bool have_last_ = false;
  // the secant predictor's history: the last two roots at distinct times solved inside the
  // integration's callbacks since the last restart (recorded samples lie behind the last step,
  // sample instants change the held inputs: neither enters it)
  VecC pred_last_, pred_prev_;
  double pred_last_t_ = 0.0, pred_prev_t_ = 0.0;
  int pred_count_ = 0;
  VecC sample_last_;  // the last root solved at a sample instant (sampled-data laws)
  bool have_sample_ = false;
  // One constraint: Newton's iterates of the current solve and the closest pair a < b with
  // G(a) < 0 < G(b) among them, an interval in which G crosses zero upwards, as it does on the
  // physical branch. Only pairs with the start of a Newton attempt count: the bracket's root is
  // then one that the start's own first steps enclosed, not one Newton reached after wandering.
  struct Iterate {
    double l, g;
    bool start;
  };
  std::vector<Iterate> seen_;
  double br_a_ = 0.0, br_ga_ = 0.0, br_b_ = 0.0, br_gb_ = 0.0;
  bool have_bracket_ = false;
};

}  // namespace hinfcon
