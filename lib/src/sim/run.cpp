// Simulator::run: the integration of one closed-loop run (simulator.h) on the integrator of
// SimOptions::method (sim/integrator.h: CVODES or ARKODE ERKStep).
#include "hinfcon/sim/simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "hinfcon/common/error.h"
#include "hinfcon/common/interrupt.h"
#include "hinfcon/modes/sampled.h"
#include "hinfcon/sim/integrator.h"
#include "instant_loop.h"

namespace hinfcon {

using sim_detail::InstantLoop;
using sim_detail::kDivergenceFlag;

namespace {

// The recorded samples: t0 + k/output_rate and T. At least one output interval: a horizon shorter
// than 1/output_rate is still integrated (to T).
struct OutputGrid {
  double t0, T, dt;
  long n, last;
  OutputGrid(double t0_, double T_, double rate) : t0(t0_), T(T_), dt(1.0 / rate) {
    n = std::max(1L, static_cast<long>(std::floor((T - t0) / dt + 1e-9)));
    last = (at(n) < T - 1e-12) ? n + 1 : n;
  }
  double at(long k) const { return k >= n ? T : t0 + k * dt; }
  double time(long k) const { return k > n ? T : at(k); }
};

void declare_plant_columns(int n, int m, Columns& c) {
  c.add(Signal::kTime);
  c.add(Signal::kTheta, n);
  c.add(Signal::kThetaDot, n);
  c.add(Signal::kThetaDdot, n);
  c.add(Signal::kLambda, m);
  c.add(Signal::kForce, n);
  c.add(Signal::kTau, n);
  c.add(Signal::kPsi, m);
  c.add(Signal::kPsiDot, m);
  c.add(Signal::kLoopResidual);
  c.add(Signal::kLoopIterations);
  c.add(Signal::kLoopSlope);
  c.add(Signal::kLoopRoots);
}

void add_stats(const Integrator& cv, SolverStats& s) {
  const Integrator::Stats c = cv.stats();
  s.steps += c.steps;
  s.rhs_evals += c.rhs_evals;
  s.error_test_failures += c.error_test_failures;
  s.nonlinear_iterations += c.nonlinear_iterations;
  s.nonlinear_failures += c.nonlinear_failures;
  s.last_step = c.last_step;
}

// θ(0) on the manifold (θ¹ kept), θ̇(0) tangent; what was changed goes into the start note.
void start_on_manifold(const Plant& plant, const SimOptions& opt, Vec& q0, Vec& qd0,
                       std::string& note) {
  const Constraint& con = *plant.constraint;
  VecC psi;
  MatCN J;
  con.value_and_jacobian(q0, psi, J);
  const double off = psi.lpNorm<Eigen::Infinity>();
  if (off > opt.on_manifold_tol) {
    if (!opt.project_start)
      throw ConfigError("start: theta(0) = " + format_vector(q0) +
                        " is off the constraint (|psi| = " + std::to_string(off) + " > " +
                        std::to_string(opt.on_manifold_tol) +
                        "); fix theta(0) or set start.project = true");
    const Vec before = q0;
    solve_dependent(con, plant.partition, q0);
    note = "theta(0) projected onto psi = 0 with theta1 kept: |delta theta2| = " +
           std::to_string((q0 - before).lpNorm<Eigen::Infinity>()) + " rad";
  }
  solve_dependent(con, plant.partition, q0);
  con.value_and_jacobian(q0, psi, J);
  const Vec before = qd0;
  dependent_velocity(plant.partition, J, qd0);
  const double dv = (qd0 - before).lpNorm<Eigen::Infinity>();
  if (dv > opt.on_manifold_tol) {
    if (!note.empty()) note += "; ";
    note += "theta_dot(0) made tangent (J theta_dot = 0) with theta_dot1 kept: "
            "|delta theta_dot2| = " + std::to_string(dv) + " rad/s";
  }
}

}  // namespace

// One run: the integrator's callbacks, the recorder, and the stepping between the stops (the law's
// input jumps and T) with the outputs on their grid.
struct Simulator::Run final : Integrator::Callbacks {
  Simulator& sim;
  Trajectory& traj;
  Instant scratch, rec;
  long n_recorded = 0;
  std::exception_ptr pending;  // a recoverable failure, rethrown if the integrator gives up
  std::vector<double> law_jumps;  // the law's breakpoints (new_segment), read once
  bool law_jumps_read = false;

  Run(Simulator& s, Trajectory& t)
      : sim(s), traj(t), scratch(s.make_instant()), rec(s.make_instant()) {}

  int rhs(double t, const double* y, double* yd) override {
    try {
      sim.rhs(t, y, scratch, yd);
    } catch (const NumericalError& e) {
      // A loop without a physical root (or a diverged state) at a trial stage of a step need not
      // lie on the solution: recoverable, so the integrator retries with a smaller step. Only when the
      // retries fail (the fold is on the trajectory) does CVode return an error, and the loop's
      // exception is rethrown.
      if (e.flag() == kLoopSolveFlag || e.flag() == kDivergenceFlag) {
        pending = std::current_exception();
        return 1;
      }
      throw;
    }
    return 0;
  }
  int roots(double t, const double* y, double* g) override {
    sim.events(t, y, scratch, g);
    return 0;
  }

  void record(double t, const double* y);
  // A new integration segment from the stop t: the force loop restarted, across a jump of the
  // exogenous input alone with the jump stage (sim/force_loop.h).
  void new_segment(double t);
  // The initial state y0 = [θ¹, θ̇¹, z(0)] (and the first sample of a sampled law solving its loop).
  Eigen::VectorXd initial_state(const Vec& q0, const Vec& qd0);
  void integrate(const Eigen::VectorXd& y0);
  [[noreturn]] void step_failed(const Integrator& cv, double t);
  // After a step that reached a stop (or a root): events, a sample instant, the restart.
  void restart(Integrator& cv, bool root, bool stopped, double t);
};

void Simulator::Run::record(double t, const double* y) {
  const SimOptions& o = sim.opt_;
  const bool count = o.root_count_every > 0 && n_recorded % o.root_count_every == 0;
  ++n_recorded;
  sim.solve(t, y, rec, LoopPurpose::kAtRoot, count);
  const int n = sim.plant().dof(), m = sim.plant().num_constraints();
  std::vector<double> row;
  row.reserve(traj.columns.count());
  row.push_back(t);
  for (int i = 0; i < n; ++i) row.push_back(rec.m.q[i]);
  for (int i = 0; i < n; ++i) row.push_back(rec.m.qd[i]);
  for (int i = 0; i < n; ++i) row.push_back(rec.qdd[i]);
  for (int i = 0; i < m; ++i) row.push_back(rec.lambda[i]);
  const Vec f = rec.m.c.J.transpose() * rec.lambda;  // (4)
  for (int i = 0; i < n; ++i) row.push_back(f[i]);
  for (int i = 0; i < n; ++i) row.push_back(rec.tau[i]);
  for (int i = 0; i < m; ++i) row.push_back(rec.m.c.psi[i]);
  const VecC pd = rec.m.c.J * rec.m.qd;
  for (int i = 0; i < m; ++i) row.push_back(pd[i]);
  row.push_back(rec.loop_residual);
  row.push_back(rec.loop_iterations);
  row.push_back(rec.loop_slope);
  row.push_back(rec.loop_roots);
  const size_t base = row.size();
  row.resize(static_cast<size_t>(traj.columns.count()), std::nan(""));
  sim.loop_.signals(rec, row.data() + base);
  traj.rows.push_back(std::move(row));
}

void Simulator::Run::new_segment(double t) {
  // The law's own jumps (λ_d steps): a stop at none of them (and not a sample instant) is a jump
  // of the exogenous input alone, or T (whose sample reads the pieces that start at T), across
  // which the state and the law's states and inputs are continuous.
  const Law& law = sim.loop_.law();
  bool law_jump = law.has_samples() || !sim.opt_.continue_across_input_jumps;
  if (!law_jump) {
    if (!law_jumps_read) law_jumps = law.breakpoints(sim.opt_.T);
    law_jumps_read = true;
    for (double b : law_jumps)
      if (std::abs(b - t) <= 1e-12 * std::max(1.0, std::abs(t))) law_jump = true;
  }
  if (law_jump)
    sim.force_loop_.restart_segment();
  else
    sim.force_loop_.restart_across_input_jump();
  sim.segment_start_ = t;
}

Eigen::VectorXd Simulator::Run::initial_state(const Vec& q0, const Vec& qd0) {
  const Plant& P = sim.plant();
  const int r = sim.loop_.independent();
  Eigen::VectorXd y0(sim.state_size());
  for (int j = 0; j < r; ++j) {
    y0[j] = q0[P.partition.independent[j]];
    y0[r + j] = qd0[P.partition.independent[j]];
  }
  Measurement m0;
  m0.t = sim.opt_.t0;
  m0.input_time = sim.opt_.t0;
  m0.q = q0;
  m0.qd = qd0;
  P.constraint->evaluate(q0, qd0, m0.c);
  lagrangian_basis(P.partition, m0.c, m0.L, m0.L_dot);
  sim.loop_.initial_states(m0, y0.data() + 2 * r);
  if (sim.loop_.sample_loop()) {
    // The first sample, at t0, sees the force of its own input as every later one does.
    sim.solve(sim.opt_.t0, y0.data(), scratch, LoopPurpose::kSample, false);
    sim.loop_.sample(scratch, y0.data() + 2 * r);
  }
  return y0;
}

void Simulator::Run::step_failed(const Integrator& cv, double t) {
  if (pending) std::rethrow_exception(pending);
  if (cv.pending) std::rethrow_exception(cv.pending);
  // The loop slope falling towards 0 (a fold ahead) makes λ̇ grow without bound, so the error
  // test can fail before any loop solve does: the message gives the slope.
  std::string slope_note;
  if (sim.loop_.force_dependent() && !traj.rows.empty() && scratch.loop_slope != 0.0)
    slope_note = "; the force loop's slope det(dG/dlambda) was " +
                 format_number(scratch.loop_slope) + " at the last loop solve (t = " +
                 format_number(scratch.m.t) + " s) and " +
                 format_number(traj.rows.front()[traj.column(Signal::kLoopSlope)]) + " at t = " +
                 format_number(sim.opt_.t0) +
                 " s: a slope falling to 0 is a fold of the loop (Theorem 1, condition 3)";
  const int N = sim.state_size();
  throw NumericalError(cv.failed_call() + " failed (" + cv.last_message() + ")" + slope_note, t,
                       "y = " + format_vector(Eigen::Map<const Eigen::VectorXd>(cv.y(), N)),
                       "flag " + cv.failure_flag());
}

void Simulator::Run::restart(Integrator& cv, bool root, bool stopped, double t) {
  if (root) {
    ++traj.stats.events;
    cv.flip_root_directions();
  }
  if (stopped && sim.loop_.law().has_samples()) {
    // A sample instant of a sampled-data law: the measurement at t_k is the instant solved with
    // the input held over the interval that ends here; the law writes its new held values, and
    // the integration restarts from them.
    double* yv = cv.y();
    sim.solve(t, yv, scratch,
              sim.loop_.sample_loop() ? LoopPurpose::kSample : LoopPurpose::kAtRoot, false);
    sim.loop_.sample(scratch, yv + 2 * sim.loop_.independent());
  }
  add_stats(cv, traj.stats);
  cv.reinit(t, cv.y());
  ++traj.stats.restarts;
}

namespace {

// The integrator's settings from the run's options (SimOptions::min_step says why its default).
Integrator::Settings integrator_settings(const SimOptions& o, int num_roots) {
  Integrator::Settings cs;
  cs.method = o.method;
  cs.rtol = o.rtol;
  cs.atol = o.atol;
  cs.max_steps = o.max_steps;
  cs.min_step = o.min_step > 0.0
                    ? o.min_step
                    : 10.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(o.T));
  cs.num_roots = num_roots;
  return cs;
}

}  // namespace

void Simulator::Run::integrate(const Eigen::VectorXd& y0) {
  const SimOptions& o = sim.opt_;
  const std::unique_ptr<Integrator> integrator =
      make_integrator(static_cast<int>(y0.size()), o.t0, y0.data(),
                      integrator_settings(o, sim.loop_.num_events()), *this);
  Integrator& cv = *integrator;
  traj.stats.method = cv.method_name();
  std::vector<double> stops = sim.loop_.breakpoints(o.T);
  const auto* sampled = dynamic_cast<const SampledLaw*>(&sim.loop_.law());
  stops.push_back(o.T);
  std::sort(stops.begin(), stops.end());
  const OutputGrid out(o.t0, o.T, o.output_rate);
  Eigen::VectorXd y_out(y0.size());
  double t = o.t0;
  try {
    record(t, y0.data());
    long next = 1;
    size_t istop = 0;
    while (next <= out.last) {
      while (istop < stops.size() && stops[istop] <= t + 1e-14) ++istop;
      throw_if_interrupted();
      double stop = stops[std::min(istop, stops.size() - 1)];
      // A sampled-data law's sample instants are not among the breakpoints but found one at a
      // time (SampledLaw::next_sample); one within 1e-9 relative before a listed stop (a λ_d step,
      // T) is that stop, where the law samples too (its grid tolerance).
      if (sampled) {
        const double sample = sampled->next_sample(t);
        if (sample < stop - 1e-9 * std::max(1.0, std::abs(stop))) stop = sample;
      }
      const Integrator::Outcome outcome = cv.step(stop, t);
      if (outcome == Integrator::Outcome::kFailed) step_failed(cv, t);
      pending = nullptr;  // a failed trial stage that the step-size control recovered from
      // At a jump of the law's inputs (λ_d) the loop equation itself jumps: its root is not
      // continued in time across it but started afresh from the law's guess, as at t = 0. The
      // inputs are right-continuous: samples of the step that ends at the jump and lie before it
      // see the old inputs, a sample at the jump sees the new ones. At a jump of the exogenous
      // input alone the new segment's first solve starts from the root before the jump and keeps
      // it where the force loop certifies it is the fresh start's root (sim/force_loop.h: jump).
      const bool stopped = outcome == Integrator::Outcome::kStop,
                 root = outcome == Integrator::Outcome::kRoot;
      bool switched = !stopped;
      auto switch_segment = [&]() {
        new_segment(t);
        switched = true;
      };
      for (; next <= out.last && out.time(next) <= t + 1e-13; ++next) {
        const double to = std::min(out.time(next), t);
        if (!switched && to >= t) switch_segment();
        cv.dense_output(to, y_out.data());
        record(to, y_out.data());
        if (o.on_sample) o.on_sample(to);
      }
      if (!switched) switch_segment();
      if (!root && !stopped) continue;
      if (t >= o.T - 1e-13) {
        if (root) ++traj.stats.events;
        break;
      }
      restart(cv, root, stopped, t);
    }
  } catch (const NumericalError& e) {
    if (!o.keep_partial_on_failure) throw;
    traj.stopped_early = true;
    traj.stop_time = e.time();
    traj.stop_message = e.what();
    traj.stop = classify_stop(e, t, sim.force_loop_);
  } catch (const ConfigError& e) {
    if (!o.keep_partial_on_failure) throw;
    traj.stopped_early = true;
    traj.stop_time = t;
    traj.stop_message = std::string("numerical failure: ") + e.what();
    traj.stop = classify_stop(e, t, sim.force_loop_);
  }
  add_stats(cv, traj.stats);
}

Eigen::VectorXd Simulator::initial_state(const Vec& q0_in, const Vec& qd0_in) {
  const Plant& P = plant();
  check_size("simulate: theta(0)", P.dof(), q0_in.size());
  check_size("simulate: theta_dot(0)", P.dof(), qd0_in.size());
  Trajectory traj;
  force_loop_.reset();
  stage_key_.out = nullptr;
  Vec q0 = q0_in, qd0 = qd0_in;
  start_on_manifold(P, opt_, q0, qd0, traj.start_note);
  q_guess_ = q0;
  segment_start_ = opt_.t0;
  Run run(*this, traj);
  return run.initial_state(q0, qd0);
}

Trajectory Simulator::run(const Vec& q0_in, const Vec& qd0_in) {
  const Plant& P = plant();
  check_size("simulate: theta(0)", P.dof(), q0_in.size());
  check_size("simulate: theta_dot(0)", P.dof(), qd0_in.size());
  Trajectory traj;
  force_loop_.reset();
  loop_solves_ = loop_iterations_ = stage_reuses_ = 0;
  stage_key_.out = nullptr;
  loop_solve_s_ = root_count_s_ = 0.0;
  root_counts_ = root_counts_fast_ = root_counts_law_differs_ = root_counts_dense_differs_ = 0;
  root_count_max_ = 0;
  Vec q0 = q0_in, qd0 = qd0_in;
  start_on_manifold(P, opt_, q0, qd0, traj.start_note);
  q_guess_ = q0;
  segment_start_ = opt_.t0;
  Run run(*this, traj);
  const Eigen::VectorXd y0 = run.initial_state(q0, qd0);
  declare_plant_columns(P.dof(), P.num_constraints(), traj.columns);
  loop_.declare_signals(traj.columns);
  const auto wall0 = std::chrono::steady_clock::now();
  run.integrate(y0);
  traj.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  traj.stats.loop_solves = loop_solves_;
  traj.stats.loop_iterations = loop_iterations_;
  traj.stats.stage_reuses = stage_reuses_;
  traj.stats.loop_solve_s = loop_solve_s_;
  traj.stats.root_count_s = root_count_s_;
  traj.stats.root_counts = root_counts_;
  traj.stats.root_counts_fast = root_counts_fast_;
  traj.stats.root_counts_law_differs = root_counts_law_differs_;
  traj.stats.root_counts_dense_differs = root_counts_dense_differs_;
  traj.stats.root_count_max = root_count_max_;
  traj.stats.input_jumps_continued = force_loop_.jumps_continued();
  traj.stats.input_jumps_fallback = force_loop_.jumps_fallback();
  traj.stats.input_jumps_audit_differs = force_loop_.jump_audit_differs();
  traj.stats.input_jumps_audit_max = force_loop_.jump_audit_max();
  return traj;
}

}  // namespace hinfcon
