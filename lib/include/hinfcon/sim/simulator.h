#pragma once
// Exact simulation of the constrained manipulator (1)–(5) under a closed-loop law, on CVODES or
// ARKODE's ERKStep (sim/integrator.h; SimOptions::method).
//
// Formulation: coordinate partitioning. The integrated state is y = [θ¹, θ̇¹, z]; at every
// evaluation θ² is solved from Ψ(θ¹, θ²) = 0 by Newton (to 1e-13) and θ̇² = −J2⁻¹J1θ̇¹ (13), so the
// position and velocity constraints hold to round-off by construction (no drift, no Baumgarte
// terms). The accelerations and the multiplier come from the full constrained equations
//   M θ̈ = τ(λ) + Jᵀλ − Cθ̇ − G,   J θ̈ + J̇ θ̇ = 0,
// i.e. the loop equation G(λ) = λ − λ_plant(τ(λ)) = 0 (sim/force_loop.h), solved by continuation
// from the last root. When τ does not depend on λ this is one linear solve. dG/dλ must stay
// nonsingular with positive determinant on the physical root (NOTES: Theorem 1, condition 3); a
// loop with no root (a fold) stops the run with a NumericalError naming the time and the state.
//
// Sampled-data laws (Law::has_samples): the law's breakpoints include its sample instants; at each
// one the integration stops, the instant is solved (with the held input, or with the loop of the
// law's sample command when a sample sees its own new input), the law writes its held values and
// the integrator restarts from them.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hinfcon/common/columns.h"
#include "hinfcon/common/kinds.h"
#include "hinfcon/sim/closed_loop.h"
#include "hinfcon/sim/force_loop.h"
#include "hinfcon/sim/stop.h"

namespace hinfcon {

// What a run is made of: the true plant, the law (with its time mode), the exogenous input.
struct ClosedLoopSpec {
  Plant plant;
  std::shared_ptr<const Law> law;
  std::shared_ptr<const ExogenousInput> exogenous;  // null: none
};

struct SimOptions {
  double t0 = 0.0, T = 20.0;
  double rtol = 1e-8, atol = 1e-10;
  double output_rate = 100.0;  // samples per second (t0 and T always included)
  // CVODES Adams (fixed-point iteration) or BDF (Newton, dense direct solver), or an explicit
  // embedded Runge–Kutta pair of ARKODE ERKStep (dopri5, verner6). The actuator's kinks are
  // located by the integrator's root finding with each of them. A scenario's runs take
  // numerics.method, else default_integrator(mode) (build_setup).
  IntegratorMethod method = IntegratorMethod::kAdams;
  long max_steps = 500000;  // per interval between restarts
  // The integrator's smallest step (s). Approaching a fold of the force loop, every trial stage beyond it
  // fails (recoverably) and the accepted steps shrink towards the fold without reaching it; below
  // this step the run stops with the fold's message, its time and state. 0: 10 ε max(1, |T|),
  // a tenth of the lower bound CVODE puts on its own initial step (100 ε |t|), so it never limits
  // a step CVODE would choose (at rtol 1e-9 restart steps of a few 1e-12 s occur).
  double min_step = 0.0;
  double singular_tol = 1e-6;     // |det J2| below this (relative to max(1, |J|)^m) stops the run
  double loop_tol = 1e-12;        // |G(λ)| at the solved loop, scaled by 1 + |λ|∞
  double on_manifold_tol = 1e-9;  // |Ψ(θ(0))| accepted without projection
  bool project_start = false;     // put θ(0) on Ψ = 0 (θ¹ kept) instead of refusing it
  // Errors that stop the run are returned in the trajectory (stopped_early, message) instead of
  // thrown, so the part that was computed can still be written.
  bool keep_partial_on_failure = true;
  // Every k-th recorded sample (0: never), count the roots of a single-constraint loop
  // (ForceLoop::count_roots).
  int root_count_every = 10;
  // A check of the counts (tests): at every count, the scan is repeated with G evaluated through
  // the law (residual_and_slope) and the sign changes of G are counted on this many cells of the
  // window (ForceLoop::count_sign_changes); disagreements are counted in SolverStats. 0: none.
  int root_count_audit = 0;
  // A plant state (θ¹, θ̇¹), multiplier or acceleration beyond this magnitude (or not finite)
  // stops the run: the closed loop diverged. A recoverable failure at a trial stage, like a fold.
  double divergence_limit = 1e10;
  // At a jump of the exogenous input alone (no λ_d step, no sample instant there) the force
  // loop's first solve of the new segment starts from the root before the jump and keeps it
  // where an enclosure certifies it is the root the global stage would pick
  // (ForceLoop::restart_across_input_jump); false: the fresh start with the global stage, as at a
  // λ_d step.
  bool continue_across_input_jumps = true;
  // A check (tests): at every continued jump the global stage runs too; SolverStats counts the
  // jumps where it picks another root (ForceLoopOptions::audit_jumps).
  bool audit_input_jumps = false;
  // Called with the simulated time after every recorded sample (the command line's progress
  // line); it never changes a result. Empty: nothing is called.
  std::function<void(double t)> on_sample;
};

struct SolverStats {
  std::string method;
  long steps = 0, rhs_evals = 0, error_test_failures = 0, nonlinear_iterations = 0,
       nonlinear_failures = 0;
  long events = 0, restarts = 0;
  long loop_solves = 0, loop_iterations = 0;
  // Stage solves skipped because the instant at the same (t, y) was already solved (the event
  // function at a state the right-hand side solved, or the reverse).
  long stage_reuses = 0;
  // Wall time inside the force-loop solve (Newton, slope check; the closed form when τ does not
  // depend on λ) and inside the root counting scans, both part of wall_time_s.
  double loop_solve_s = 0.0, root_count_s = 0.0;
  double last_step = 0.0;
  // The root counts (loop_roots column) and, with SimOptions::root_count_audit, how many of them
  // the law-evaluated scan or the dense sign-change count gave differently; the largest count.
  // root_counts_fast: those whose scan used the loop function's folded chain (prepare_scan).
  long root_counts = 0, root_counts_fast = 0, root_counts_law_differs = 0,
       root_counts_dense_differs = 0;
  int root_count_max = 0;
  // Fresh starts of the force loop after a jump of the exogenous input alone: the root before
  // the jump kept (certified), and those that fell back to the global stage.
  long input_jumps_continued = 0, input_jumps_fallback = 0;
  // With SimOptions::audit_input_jumps: continued jumps whose global-stage pick is another root,
  // and the largest distance (N) between the continued root and the pick.
  long input_jumps_audit_differs = 0;
  double input_jumps_audit_max = 0.0;
};

struct Trajectory {
  Columns columns;                        // the typed schema of rows (common/columns.h)
  std::vector<std::vector<double>> rows;  // one per sample, in column order
  SolverStats stats;
  double wall_time_s = 0.0;  // in-process wall time of the integration
  std::string start_note;    // e.g. "theta(0) projected onto Psi = 0 (|dtheta2| = …)"
  bool stopped_early = false;
  double stop_time = 0.0;
  std::string stop_message;
  StopInfo stop;  // why it stopped, typed (sim/stop.h); kind kNone for a run that reached T

  const std::vector<std::string>& names() const { return columns.names(); }
  bool has(Signal s) const { return columns.has(s); }
  // The column of component k of s; throws ConfigError for a signal the run does not hold.
  int column(Signal s, int k = 0) const { return columns.index(s, k); }
  // The column of a CSV name ("lambda_d1"); throws ConfigError for an unknown name.
  int column(const std::string& name) const;
  std::vector<double> series(Signal s, int k = 0) const;
  std::vector<double> series(const std::string& name) const;
  double max_abs(Signal s, int k = 0) const;
  double max_abs(const std::string& name) const;
  // The largest value of s over components and samples (−∞ for no samples).
  double max(Signal s) const;
};

class Simulator {
 public:
  Simulator(Plant plant, const Law& law, SimOptions options,
            std::shared_ptr<const ExogenousInput> exogenous = nullptr);
  Simulator(const ClosedLoopSpec& spec, SimOptions options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Runs from θ(0), θ̇(0). θ(0) must satisfy |Ψ| ≤ on_manifold_tol unless project_start is set;
  // θ̇(0) is made consistent through θ̇² = −J2⁻¹J1θ̇¹ and the change reported in start_note.
  Trajectory run(const Vec& q0, const Vec& qd0);

  // The solved instant at (t, y) without integrating (for tests and analyses): θ, θ̇ on the
  // manifold, λ, τ and θ̈. loop_slope: det dG/dλ at the root.
  using Instant = ClosedLoop::Instant;
  Instant make_instant() const { return loop_.make_instant(); }
  // count_roots: also count the loop's roots (the loop_roots column of a recorded sample).
  void solve_instant(double t, const double* y, Instant& out, bool count_roots = false);
  // The integrator's right-hand side and event functions at (t, y), as a run calls them: a stage
  // (the loop continued from the last accepted root) solved into `out`, then ẏ or g. A
  // NumericalError where the loop has no physical root (a run treats it as recoverable). Run's
  // callbacks and the allocation test (tests/sim/test_no_alloc.cpp) call them.
  void rhs(double t, const double* y, Instant& out, double* ydot);
  void events(double t, const double* y, Instant& out, double* g);
  // y(0) = [θ¹, θ̇¹, z(0)] of a run from θ(0), θ̇(0), with the continuation reset as run() does
  // (for driving the integration from outside: tests).
  Eigen::VectorXd initial_state(const Vec& q0, const Vec& qd0);
  // Sets the configuration whose θ² starts the Newton solve of solve_instant (the branch).
  void set_continuation(const Vec& q);
  int state_size() const { return loop_.state_size(); }
  const ClosedLoop& closed_loop() const { return loop_; }
  const Plant& plant() const { return loop_.plant(); }

 private:
  struct Run;
  // solve_instant; purpose: who asks (sim/force_loop.h). count_roots: also count the loop's roots.
  void solve(double t, const double* y, Instant& out, LoopPurpose purpose, bool count_roots);
  std::shared_ptr<const Law> keep_;  // the spec's law, when constructed from one
  ClosedLoop loop_;
  SimOptions opt_;
  ForceLoop force_loop_;
  Vec q_guess_;  // continuation of θ²
  double segment_start_ = 0.0;
  long loop_solves_ = 0, loop_iterations_ = 0;
  double loop_solve_s_ = 0.0, root_count_s_ = 0.0;
  // The (t, y) of the last stage solve and the instant it went into (Simulator::solve: a stage at
  // the same (t, y) reuses it); stage_reuses_: how often.
  struct StageKey {
    const Instant* out = nullptr;
    double t = 0.0, segment_start = 0.0;
    long segment = 0;
    std::vector<double> y;
  } stage_key_;
  long stage_reuses_ = 0;
  long root_counts_ = 0, root_counts_fast_ = 0, root_counts_law_differs_ = 0,
       root_counts_dense_differs_ = 0;
  int root_count_max_ = 0;
};

}  // namespace hinfcon
