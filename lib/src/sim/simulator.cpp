#include "hinfcon/sim/simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "hinfcon/common/error.h"
#include "hinfcon/common/limits.h"
#include "instant_loop.h"

namespace hinfcon {

using sim_detail::InstantLoop;
using sim_detail::kDivergenceFlag;

namespace {

ForceLoopOptions force_loop_options(const SimOptions& o) {
  ForceLoopOptions f;
  f.tol = o.loop_tol;
  f.audit_jumps = o.audit_input_jumps;
  return f;
}

}  // namespace

Simulator::Simulator(Plant plant, const Law& law, SimOptions options,
                     std::shared_ptr<const ExogenousInput> exogenous)
    : loop_(std::move(plant), law, std::move(exogenous)), opt_(std::move(options)),
      force_loop_(force_loop_options(opt_)) {
  check_range("simulator: T - t0", limits::kHorizon, opt_.T - opt_.t0);
  check_range("simulator: rtol", limits::kRtol, opt_.rtol);
  check_range("simulator: atol", limits::kAtol, opt_.atol);
  check_range("simulator: output_rate", limits::kOutputRate, opt_.output_rate);
  const std::string samples = samples_problem(opt_.T - opt_.t0, opt_.output_rate);
  if (!samples.empty()) throw ConfigError("simulator: " + samples);
  if (!(opt_.min_step >= 0.0) || !(opt_.min_step < opt_.T - opt_.t0))
    throw ConfigError("simulator: min_step must be in [0, T - t0)");
}

Simulator::Simulator(const ClosedLoopSpec& spec, SimOptions options)
    : Simulator(spec.plant, *spec.law, std::move(options), spec.exogenous) {
  keep_ = spec.law;
}

Simulator::~Simulator() = default;

void Simulator::set_continuation(const Vec& q) {
  check_size("simulator: continuation theta", plant().dof(), q.size());
  q_guess_ = q;
  force_loop_.restart_segment();
  stage_key_.out = nullptr;
}

namespace {

// Divergence guard on the plant's states θ¹, θ̇¹, the multiplier and θ̈ (not on the law's states:
// its running integrals may grow large on long disturbed runs).
void check_divergence(double t, const double* y, int size, const Simulator::Instant& out,
                      double limit) {
  const Eigen::Map<const Eigen::VectorXd> plant_states(y, size);
  const bool finite = plant_states.allFinite() && out.lambda.allFinite() && out.qdd.allFinite();
  const double big = finite ? std::max({plant_states.lpNorm<Eigen::Infinity>(),
                                        out.lambda.lpNorm<Eigen::Infinity>(),
                                        out.qdd.lpNorm<Eigen::Infinity>()})
                            : std::numeric_limits<double>::infinity();
  if (!(big <= limit))
    throw NumericalError(
        std::string("the closed loop diverged: ") +
            (finite ? "the state, the multiplier or the acceleration reached " +
                          format_number(big) + " (limit " +
                          format_number(limit) + ")"
                    : std::string("the state, the multiplier or the acceleration is not "
                                  "finite")),
        t,
        "theta = " + format_vector(out.m.q) + ", theta_dot = " + format_vector(out.m.qd) +
            ", lambda = " + format_vector(out.lambda),
        kDivergenceFlag);
}

}  // namespace

void Simulator::solve_instant(double t, const double* y, Instant& out, bool count_roots) {
  solve(t, y, out, LoopPurpose::kAtRoot, count_roots);
}

void Simulator::rhs(double t, const double* y, Instant& out, double* ydot) {
  solve(t, y, out, LoopPurpose::kStage, false);
  loop_.derivative(out, ydot);
}

void Simulator::events(double t, const double* y, Instant& out, double* g) {
  solve(t, y, out, LoopPurpose::kStage, false);
  loop_.events(out, g);
}

// A stage at the (t, y) whose instant `out` already holds (the integrator's event function at a
// state its right-hand side solved, or the reverse: the first stage of an explicit method's step
// is the state at which the last step's events were evaluated): the instant is that solve's,
// bit for bit, so it is kept. A repeated solve would do the same arithmetic: from the root it
// accepted, G is within the tolerance at the first evaluation, and the continuation's state is
// the same (the root was accepted at this t). The key has the segment (a jump of the law's
// inputs restarts the continuation and changes the input time), and any other solve into `out`
// clears it.
void Simulator::solve(double t, const double* y, Instant& out, LoopPurpose purpose,
                      bool count_roots) {
  if (q_guess_.size() != plant().dof())
    throw ConfigError("simulator: solve_instant needs set_continuation(theta) or run() first");
  if (!out.law) out = loop_.make_instant();
  const int N = loop_.state_size();
  const bool stage = purpose == LoopPurpose::kStage && !count_roots;
  if (stage && stage_key_.out == &out && stage_key_.t == t &&
      stage_key_.segment_start == segment_start_ &&
      stage_key_.segment == force_loop_.segments() &&
      std::memcmp(stage_key_.y.data(), y, sizeof(double) * static_cast<size_t>(N)) == 0) {
    ++stage_reuses_;
    return;
  }
  if (stage_key_.out == &out) stage_key_.out = nullptr;
  loop_.measure(t, segment_start_, y, opt_.singular_tol, q_guess_, out);
  const auto loop_t0 = std::chrono::steady_clock::now();
  const int n = plant().dof(), r = loop_.independent();
  // At a sample instant of a law whose sample sees its own new input, the loop is that of the
  // law's sample command.
  const bool sampling = purpose == LoopPurpose::kSample;
  const bool depends = sampling || loop_.force_dependent();
  out.loop_iterations = 0;
  LoopSolution root;
  if (!depends) {
    loop_.torque(out, VecC::Zero(plant().num_constraints()), out.tau, nullptr, false);
    out.lambda = out.plant.lambda(out.tau);
    out.loop_slope = out.plant.det_A();
    loop_.torque(out, out.lambda, out.tau, nullptr, false);  // the law's signals at the root
  } else {
    InstantLoop G(loop_, out, sampling);
    root = force_loop_.solve(G, t, purpose);
    out.lambda = root.lambda;
    out.loop_slope = root.slope;
    out.loop_iterations = root.iterations;
    loop_.torque(out, out.lambda, out.tau, nullptr, sampling);
  }
  out.qdd = out.plant.acceleration(out.tau, out.lambda);
  check_divergence(t, y, 2 * r, out, opt_.divergence_limit);
  // continued by the next solve (only past the guard: a diverged trial stage must not become the
  // next start)
  if (depends) force_loop_.accept(root, t, purpose);
  out.loop_residual = (out.lambda - out.plant.lambda(out.tau)).lpNorm<Eigen::Infinity>();
  const auto loop_t1 = std::chrono::steady_clock::now();
  loop_solve_s_ += std::chrono::duration<double>(loop_t1 - loop_t0).count();
  out.loop_roots = 1;
  if (count_roots && plant().num_constraints() == 1 && depends) {
    InstantLoop G(loop_, out, sampling);
    bool fast = false;
    out.loop_roots = force_loop_.count_roots(G, out.lambda[0], false, &fast);
    ++root_counts_;
    if (fast) ++root_counts_fast_;
    root_count_max_ = std::max(root_count_max_, out.loop_roots);
    if (opt_.root_count_audit > 0) {
      if (force_loop_.count_roots(G, out.lambda[0], true) != out.loop_roots)
        ++root_counts_law_differs_;
      if (force_loop_.count_sign_changes(G, out.lambda[0], opt_.root_count_audit) !=
          out.loop_roots)
        ++root_counts_dense_differs_;
    }
    loop_.torque(out, out.lambda, out.tau, nullptr, sampling);  // back at the root
    root_count_s_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_t1).count();
  }
  (void)n;
  if (stage) {
    stage_key_.out = &out;
    stage_key_.t = t;
    stage_key_.segment_start = segment_start_;
    stage_key_.segment = force_loop_.segments();
    stage_key_.y.assign(y, y + N);
  }
  ++loop_solves_;
  loop_iterations_ += out.loop_iterations;
}


}  // namespace hinfcon
