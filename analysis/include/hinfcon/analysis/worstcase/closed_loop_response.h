#pragma once
// The closed loop as a DisturbedSystem (issue 7, `hinfcon worst-case --scenario S --controller C`):
// the basis coefficients c become exogenous inputs (control/exogenous.h) on the chosen channels —
// one basis channel per component, in the order torque 1..n, force 1..m, velocity 1..n of the
// channels selected — and one evaluation is one simulation of the scenario over [0, T].
//
// What is maximised: the run's common scale squared on the γ's of the integrated inequality
// (analysis/gain/closed_loop_gain.h), ρ(c) = (Y − Π) / Σ γ_i² W_i, with Y = ∫(q + vᵀRv) + V3(T) −
// V3(0) the output energy and Σ γ_i² W_i the weighted disturbance energy of (96)/(107) — the
// exogenous energy counted in its channel. The search divides the response by E = ‖c‖², so the
// response is reported scaled: output_energy = ‖c‖² ρ(c), terminal_storage = 0; the search's
// ratio is then ρ, its gain √ρ = c, and the bound is 1: ratio > 1 means a disturbance breaks
// (96)/(107).
//
// Gradient (for MMA and SLSQP): central finite differences of ‖c‖² ρ(c), two simulations per
// coefficient, spread over the evaluator's threads when the search has more threads than starts
// (each simulation is a pure function of its c, so the gradient does not depend on the spread),
// step h = fd_step · √‖c‖² (relative to the sphere's radius; default 1e-4). Its
// error is O(h²) from the truncation plus O(rtol · Y / h) from the integrator's noise (rtol 1e-8:
// ~1e-4 relative to the derivative's scale at the default step). CVODES sensitivities are not
// used: the force loop is solved inside every right-hand side, which forward sensitivities
// would have to differentiate through.
//
// A run that stops early is scored on the solution that exists (issue 16: (96)/(107) hold "for
// any finite t" on an existing solution): ρ over [0, t_last], t_last its last sample before the
// stop (gain::Horizon::kExisting; the search records at 10 Hz, so up to 0.1 s before the stop). A run with fewer than two samples (no solution at the start,
// or a stop within the first output period) has no horizon and counts as ρ = 0. Every stop is
// tallied by kind (stops()); a certified fold or no solution at the start is an *existence*
// finding — under that disturbance the continuous-time closed loop has no solution beyond the
// stop — and the one with the earliest stop (ties: the smaller spec text; deterministic whatever
// the evaluation order) is kept with its disturbance.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hinfcon/analysis/worstcase/disturbed_system.h"
#include "hinfcon/control/exogenous.h"
#include "hinfcon/control/stabilizer.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario.h"
#include "hinfcon/sim/simulator.h"
#include "hinfcon/sim/stop.h"

namespace hinfcon::worstcase {

// What a search maximises (issue 16).
//   kCommonScale       ρ = (Y − Π)/Σγ_i²W_i, the common γ scale² of (96)/(107); bound 1.
//   kIncrementalGain   one exogenous channel's incremental gain over its γ, squared:
//                      ρ = max(0, (Y − Π) − Y_ref)/(γ_w² ∫‖w‖²), Y_ref the output energy of the
//                      run without the input over the same horizon (the measure of the gain
//                      plots, searched instead of one sine); bound 1 ⇔ gain ≤ γ_w. Needs one
//                      channel with one component or more (torque: γ of the d channel).
enum class Objective { kCommonScale, kIncrementalGain };

struct ClosedLoopSubject {
  Scenario scenario;
  Objective objective = Objective::kCommonScale;
  ControllerKind controller = ControllerKind::kHinf2;  // one with a prescribed L² gain
  ActuatorKind actuator = ActuatorKind::kDeadzone;
  std::vector<ExoChannel> channels{ExoChannel::kTorque};
  double fd_step = 1e-4;
};

// The stops of a search's simulations, by kind.
struct StopTally {
  long folds = 0;        // certified folds (smooth, non-smooth, unclassified) after t = 0
  long no_solution = 0;  // certified: no physical root at t = 0
  long other = 0;        // uncertified folds, solver failures, divergences, singular partitions
  long scored_truncated = 0;  // stopped runs scored on their existing horizon
  // The existence finding kept (earliest certified stop): its kind, time and disturbance.
  bool found = false;
  StopKind kind = StopKind::kNone;
  double time = 0.0;
  std::string disturbance;
  long total() const { return folds + no_solution + other; }
};

class ClosedLoopResponse final : public DisturbedSystem {
 public:
  // `basis` without its channel count (set here) and with horizon = the simulated T. Throws
  // ConfigError for a controller without a γ, a repeated channel or a non-positive fd step.
  ClosedLoopResponse(ClosedLoopSubject subject, const DisturbanceBasis& basis);

  // The exogenous input of coefficients c (what a reproduction run passes as --disturbance).
  DisturbanceSpec disturbance(const Eigen::VectorXd& c) const;
  // ρ(c) and the run's details, for reports: one simulation, on a set-up built for it.
  double ratio(const Eigen::VectorXd& c) const;

  // One thread's simulation set-up, built once and reset by every run (the search's evaluators
  // hold one each): the closed loop (plant, law, accounting) and the Simulator are constructed
  // once, with an exogenous input whose disturbance is replaced before each run; Simulator::run
  // restarts the force loop's continuation, the law's states and the output grid from scratch,
  // so a run on a workspace gives the same ρ, bit for bit, as one on a fresh set-up whatever ran
  // on it before (tests/worstcase/test_closed_loop_search.cpp), and the search's result stays
  // independent of how its runs are spread over threads.
  //
  // What a run records: the objective reads only accounting integrals at the run's last sample
  // (Y, W_i, Π, V3 at t_last; V3(0) at the first), so the search's runs record at 10 Hz (the
  // existing horizon of a stopped run ends at most 0.1 s before its stop) and count no loop roots
  // (SimOptions::root_count_every = 0); neither changes the integrated solution, only what is
  // sampled from it (the test compares ρ with a fully recorded run at the scenario's settings).
  class Workspace;
  std::shared_ptr<Workspace> make_workspace() const;  // (shared: Workspace is opaque)
  double ratio(const Eigen::VectorXd& c, Workspace& ws) const;
  // The options of the search's runs (T = the basis' horizon, 10 Hz, no root counts).
  const SimOptions& run_options() const { return setup_.options; }
  long failed_runs() const { return failed_.load(); }
  StopTally stops() const;
  long runs() const { return runs_.load(); }
  // The stop message of the first run that stopped early ("" if none).
  std::string first_failure() const;
  const ClosedLoopSubject& subject() const { return subject_; }
  const ScenarioSetup& setup() const { return setup_; }
  // The design whose inequality the ratio measures.
  const Design& design() const;

  struct Evaluator;

 private:
  bool DoHasGradient() const override { return true; }
  std::string DoDescribe() const override;
  std::unique_ptr<ResponseEvaluator> DoMakeEvaluator() const override;
  std::unique_ptr<ResponseEvaluator> DoMakeParallelEvaluator(int threads) const override;
  static DisturbanceBasis with_channels(const ClosedLoopSubject& s, DisturbanceBasis b);

  ClosedLoopSubject subject_;
  ScenarioSetup setup_;
  std::shared_ptr<const Law> law_;  // the undisturbed closed loop's law (its design)
  std::vector<std::pair<ExoChannel, int>> components_;  // basis channel → (channel, component)
  mutable std::atomic<long> failed_{0}, runs_{0};
  mutable std::mutex failure_mutex_;
  mutable std::string first_failure_;
  mutable StopTally tally_;  // guarded by failure_mutex_
  Trajectory reference_;     // kIncrementalGain: the undisturbed run (its output energy Y_ref)
  double incremental_ratio(const Trajectory& traj, const DisturbanceSpec& spec) const;
  double score(const Trajectory& traj, const DisturbanceSpec& spec) const;
  void record_stop(const Trajectory& traj, const DisturbanceSpec& spec) const;
};

}  // namespace hinfcon::worstcase
