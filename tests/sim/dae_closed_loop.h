#pragma once
// A second, independent formulation of the constrained closed loop, for cross-checking the
// Simulator (coordinate partitioning on CVODES): the same plant and law written as a DAE in the
// full joint coordinates and integrated by IDAS.
//
//   y  = [θ (n), θ̇ (n), z (nz), λ (m)],   λ algebraic (IDASetId 0), everything else differential;
//   F1 = θ' − θ̇                                        (n)
//   F2 = M(θ) θ̇' + C(θ, θ̇) θ̇ + G(θ) − τ(λ) − J(θ)ᵀλ     (n)   (1), (4), τ of the closed loop
//   F3 = z' − ż(θ, θ̇, z, λ)                             (nz)  ClosedLoop::rates
//   F4 = J(θ) θ̇' + J̇(θ, θ̇) θ̇                           (m)   Ψ̈ = 0, acceleration level
//
// Index: with the acceleration-level constraint F4 the iteration matrix ∂F/∂y + c_j ∂F/∂y' is
// nonsingular for large c_j iff J M⁻¹ (I + ∂τ/∂f) Jᵀ is (the loop condition, NOTES: Theorem 1
// condition 3), so this is an index-1 DAE that IDAS integrates with all components, λ included,
// in its error test. The force loop is not solved separately: λ is one of IDAS's unknowns and
// the corrector's Newton iteration solves it together with θ̈ at every step.
//
// Stabilisation: none (no Baumgarte terms, no GGL multiplier). Ψ = 0 and Jθ̇ = 0 hold only
// through the consistent start and the exactness of Ψ̈ = 0, so they drift with the integration
// error; the drift is measured at every output and reported (the caller asserts it). This keeps
// the exact solution of the DAE identical to the constrained one with no tuning constants, and
// makes the drift an honest, visible error measure instead of something damped away. Over the
// 20 s reference run at rtol 1e-10 the drift stays below 1e-7 (measured |Ψ| ≤ 6e-8 m, |Jθ̇| ≤
// 5e-9 m/s), an order below the comparison tolerance; it is the dominant error of this side (at
// rtol 1e-8 it reaches 1.8e-6 m). Baumgarte would change nothing on the exact solution either but
// adds two gains whose choice interacts with the step size; GGL makes the DAE index 2 (algebraic
// variables must then be excluded from the error test, and λ is one of the compared outputs).
//
// Consistent initial values: IDACalcIC(IDA_YA_YDP_INIT) computes λ and y' from θ, θ̇, z at the
// start and after every restart; the residual at the result is returned (ic_residual_max).
//
// Non-smooth points: the law's events (dead-zone kinks) are located with IDARootInit and the
// integrator is restarted there (IDAReInit + IDACalcIC); the law's breakpoints (λ_d steps) are
// stop times, after which the measurement's input_time moves to the breakpoint. Both follow the
// ClosedLoopLaw contract; nothing of the Simulator's implementation is used: only the robot
// model, the constraint, lagrangian_basis (the measurement's L, L̇ (15)) and the law.
#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinfcon/constraint/constraint.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/robot/robot_model.h"
#include "hinfcon/sim/closed_loop.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon::test {

struct DaeOptions {
  double t0 = 0.0;
  std::vector<double> out_times;  // increasing, in (t0, T]; samples are taken there and at t0
  double rtol = 1e-10, atol = 1e-12;
  long max_steps = 1000000;       // per segment between restarts
  bool locate_events = true;      // IDARootInit on law.events() (false: step over the kinks)
  // IDACalcIC stops when its Newton correction is below this coefficient in the error-weight
  // norm (≈ rtol·|y|). IDAS's default 0.0033 leaves |F| up to ~5e-9 at the restarts of
  // hinf2/dead-zone (y' there is weighted by the tiny first step); a fixed 1e-6 asks for
  // corrections below round-off at rtol ≤ 1e-11 and IDACalcIC's line search then fails. 0 means:
  // a correction of 1e-14 relative (two decades above round-off), i.e. 1e-4 at rtol 1e-10,
  // clamped to [1e-6, 0.0033].
  double ic_conv_coef = 0.0;
};

struct DaeSample {
  double t = 0.0;
  Vec q, qd;
  VecC lambda;
  VecC psi, psi_dot;  // Ψ(θ) and Jθ̇ (drift of the unstabilised DAE)
};

struct DaeResult {
  std::vector<DaeSample> samples;
  long steps = 0, res_evals = 0, jac_evals = 0, error_test_failures = 0, events = 0,
       restarts = 0;
  double ic_residual_max = 0.0;  // max |F| at the consistent values of every (re)start
  std::vector<double> event_times;
  double psi_max = 0.0, psi_dot_max = 0.0;
};

namespace dae_detail {

struct Context {
  const ClosedLoop& cl;
  const RobotModel& robot;
  const Constraint& con;
  const Partition& P;
  const Law& law;
  int n, m, nz, N;
  explicit Context(const ClosedLoop& loop)
      : cl(loop), robot(*loop.plant().robot), con(*loop.plant().constraint),
        P(loop.plant().partition), law(loop.law()), n(robot.dof()), m(con.num_constraints()),
        nz(loop.num_states()), N(2 * n + nz + m), in(loop.make_instant()) {}
  double input_time = 0.0;
  std::exception_ptr pending;
  std::string last_message;
  // scratch: the instant (its measurement in full coordinates) and τ
  ClosedLoop::Instant in;
  Measurement& ms = in.m;
  Vec tau;

  void measurement(double t, const double* y) {
    ms.t = t;
    ms.input_time = input_time;
    ms.q = Eigen::Map<const Eigen::VectorXd>(y, n);
    ms.qd = Eigen::Map<const Eigen::VectorXd>(y + n, n);
    con.evaluate(ms.q, ms.qd, ms.c);
    lagrangian_basis(P, ms.c, ms.L, ms.L_dot);
    cl.prepare(in, y + 2 * n);
  }
  VecC lambda_of(const double* y) const {
    return Eigen::Map<const Eigen::VectorXd>(y + 2 * n + nz, m);
  }

  void residual(double t, const double* y, const double* yp, double* r) {
    measurement(t, y);
    const VecC lam = lambda_of(y);
    cl.torque(in, lam, tau, nullptr, false);
    Mat M, C;
    Vec G;
    robot.mass_matrix(ms.q, M);
    robot.coriolis(ms.q, ms.qd, C);
    robot.gravity(ms.q, G);
    const Vec qdd = Eigen::Map<const Eigen::VectorXd>(yp + n, n);
    const Vec F2 = M * qdd + C * ms.qd + G - tau - ms.c.J.transpose() * lam;
    const VecC F4 = ms.c.J * qdd + ms.c.J_dot * ms.qd;
    for (int i = 0; i < n; ++i) {
      r[i] = yp[i] - ms.qd[i];
      r[n + i] = F2[i];
    }
    if (nz > 0) {
      cl.rates(in, r + 2 * n);  // ż into r, then r = z' − ż
      for (int k = 0; k < nz; ++k) r[2 * n + k] = yp[2 * n + k] - r[2 * n + k];
    }
    for (int i = 0; i < m; ++i) r[2 * n + nz + i] = F4[i];
  }

  static int res(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* user) {
    auto* c = static_cast<Context*>(user);
    try {
      c->residual(t, N_VGetArrayPointer(yy), N_VGetArrayPointer(yp), N_VGetArrayPointer(rr));
      return 0;
    } catch (...) {
      c->pending = std::current_exception();
      return -1;
    }
  }
  static int roots(sunrealtype t, N_Vector yy, N_Vector /*yp*/, sunrealtype* g, void* user) {
    auto* c = static_cast<Context*>(user);
    try {
      const double* y = N_VGetArrayPointer(yy);
      c->measurement(t, y);
      const VecC lam = c->lambda_of(y);
      c->cl.torque(c->in, lam, c->tau, nullptr, false);
      c->cl.events(c->in, g);
      return 0;
    } catch (...) {
      c->pending = std::current_exception();
      return -1;
    }
  }
  static void message(int, const char* module, const char* function, char* msg, void* user) {
    static_cast<Context*>(user)->last_message =
        std::string(module) + " " + function + ": " + msg;
  }
};

// RAII owner of the IDAS objects.
struct Solver {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector yy = nullptr, yp = nullptr, id = nullptr, rr = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  ~Solver() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (mem) IDAFree(&mem);
    for (N_Vector v : {yy, yp, id, rr})
      if (v) N_VDestroy(v);
    if (ctx) SUNContext_Free(&ctx);
  }
};

}  // namespace dae_detail

// Integrates the closed loop from θ(0) = q0, θ̇(0) = qd0 (which must satisfy Ψ = 0, Jθ̇ = 0: the
// caller makes them consistent; they are not projected here) to the last output time.
inline DaeResult run_dae(const ClosedLoop& cl, const Vec& q0, const Vec& qd0,
                         const DaeOptions& opt) {
  using dae_detail::Context;
  const RobotModel& robot = *cl.plant().robot;
  const Constraint& con = *cl.plant().constraint;
  const Law& law = cl.law();
  const int n = robot.dof(), m = con.num_constraints(), nz = cl.num_states();
  const int N = 2 * n + nz + m;
  if (opt.out_times.empty()) throw std::invalid_argument("run_dae: no output times");
  const double T = opt.out_times.back();
  Context c(cl);
  c.input_time = opt.t0;
  dae_detail::Solver S;
  DaeResult res;

  auto check = [&](int flag, const char* call, double t) {
    if (flag < 0) {
      if (c.pending) std::rethrow_exception(c.pending);
      throw std::runtime_error(std::string("IDAS ") + call + " failed at t = " +
                               std::to_string(t) + ": " + IDAGetReturnFlagName(flag) + " (" +
                               c.last_message + ")");
    }
  };
  check(SUNContext_Create(nullptr, &S.ctx), "SUNContext_Create", opt.t0);
  S.yy = N_VNew_Serial(N, S.ctx);
  S.yp = N_VNew_Serial(N, S.ctx);
  S.id = N_VNew_Serial(N, S.ctx);
  S.rr = N_VNew_Serial(N, S.ctx);
  Eigen::Map<Eigen::VectorXd> y(N_VGetArrayPointer(S.yy), N), yp(N_VGetArrayPointer(S.yp), N),
      id(N_VGetArrayPointer(S.id), N), rr(N_VGetArrayPointer(S.rr), N);

  // Initial guess; IDACalcIC makes λ and y' consistent.
  y.setZero();
  yp.setZero();
  y.head(n) = q0;
  y.segment(n, n) = qd0;
  {
    c.measurement(opt.t0, y.data());
    if (nz > 0) cl.initial_states(c.ms, y.data() + 2 * n);
  }
  // λ guess at a (re)start: the law's (its affine root), else 0.
  auto guess_lambda = [&](double t) {
    c.measurement(t, y.data());
    VecC lam(m);
    if (!law.multiplier_guess(c.ms, lam)) lam.setZero(m);
    y.segment(2 * n + nz, m) = lam;
  };
  guess_lambda(opt.t0);
  yp.head(n) = qd0;
  id.setOnes();
  id.tail(m).setZero();  // λ algebraic

  S.mem = IDACreate(S.ctx);
  if (!S.mem) throw std::runtime_error("IDACreate failed");
  check(IDAInit(S.mem, &Context::res, opt.t0, S.yy, S.yp), "IDAInit", opt.t0);
  check(IDASetUserData(S.mem, &c), "IDASetUserData", opt.t0);
  check(IDASetErrHandlerFn(S.mem, &Context::message, &c), "IDASetErrHandlerFn", opt.t0);
  check(IDASStolerances(S.mem, opt.rtol, opt.atol), "IDASStolerances", opt.t0);
  check(IDASetId(S.mem, S.id), "IDASetId", opt.t0);
  check(IDASetMaxNumSteps(S.mem, opt.max_steps), "IDASetMaxNumSteps", opt.t0);
  const double epiccon =
      opt.ic_conv_coef > 0.0 ? opt.ic_conv_coef : std::clamp(1e-14 / opt.rtol, 1e-6, 0.0033);
  check(IDASetNonlinConvCoefIC(S.mem, epiccon), "IDASetNonlinConvCoefIC", opt.t0);
  S.A = SUNDenseMatrix(N, N, S.ctx);
  S.LS = SUNLinSol_Dense(S.yy, S.A, S.ctx);
  check(IDASetLinearSolver(S.mem, S.LS, S.A), "IDASetLinearSolver", opt.t0);  // DQ Jacobian
  const int nev = opt.locate_events ? cl.num_events() : 0;
  if (nev > 0) check(IDARootInit(S.mem, nev, &Context::roots), "IDARootInit", opt.t0);
  std::vector<int> found(std::max(nev, 1), 0), direction(std::max(nev, 1), 0);

  std::vector<double> stops = cl.breakpoints(T);
  stops.push_back(T);
  std::sort(stops.begin(), stops.end());
  size_t istop = 0;
  size_t iout = 0;

  auto accumulate = [&]() {
    long v = 0;
    IDAGetNumSteps(S.mem, &v);
    res.steps += v;
    IDAGetNumResEvals(S.mem, &v);
    res.res_evals += v;
    IDAGetNumLinResEvals(S.mem, &v);  // residual calls of the difference-quotient Jacobian
    res.res_evals += v;
    IDAGetNumJacEvals(S.mem, &v);
    res.jac_evals += v;
    IDAGetNumErrTestFails(S.mem, &v);
    res.error_test_failures += v;
  };
  // Consistent values at a (re)start at t, and the residual there.
  auto consistent = [&](double t) {
    // tout1, which sets IDACalcIC's trial step: the next output after t.
    size_t k = iout;
    while (k < opt.out_times.size() && opt.out_times[k] <= t + 1e-13) ++k;
    const double tnext = k < opt.out_times.size() ? opt.out_times[k] : T;
    check(IDACalcIC(S.mem, IDA_YA_YDP_INIT, std::max(tnext, t + 1e-6)), "IDACalcIC", t);
    check(IDAGetConsistentIC(S.mem, S.yy, S.yp), "IDAGetConsistentIC", t);
    c.residual(t, y.data(), yp.data(), rr.data());
    res.ic_residual_max = std::max(res.ic_residual_max, rr.lpNorm<Eigen::Infinity>());
  };
  auto record = [&](double t) {
    DaeSample s;
    s.t = t;
    s.q = y.head(n);
    s.qd = y.segment(n, n);
    s.lambda = y.tail(m);
    ConstraintEval e;
    con.evaluate(s.q, s.qd, e);
    s.psi = e.psi;
    s.psi_dot = e.J * s.qd;
    res.psi_max = std::max(res.psi_max, s.psi.lpNorm<Eigen::Infinity>());
    res.psi_dot_max = std::max(res.psi_dot_max, s.psi_dot.lpNorm<Eigen::Infinity>());
    res.samples.push_back(std::move(s));
  };

  while (iout < opt.out_times.size() && opt.out_times[iout] <= opt.t0) ++iout;
  consistent(opt.t0);
  record(opt.t0);
  double t = opt.t0;
  while (iout < opt.out_times.size()) {
    while (istop < stops.size() && stops[istop] <= t + 1e-14) ++istop;
    const double tstop = stops[std::min(istop, stops.size() - 1)];
    check(IDASetStopTime(S.mem, tstop), "IDASetStopTime", t);
    const double tout = std::min(opt.out_times[iout], tstop);
    const int flag = IDASolve(S.mem, tout, &t, S.yy, S.yp, IDA_NORMAL);
    check(flag, "IDASolve", t);
    // IDAS returns IDA_SUCCESS rather than IDA_TSTOP_RETURN when tout is the stop time, so a
    // breakpoint is recognised by the time reached.
    const bool at_breakpoint = tstop < T && std::abs(t - tstop) <= 1e-13 * std::max(1.0, tstop);
    if (flag == IDA_ROOT_RETURN) {
      // Crossings of a continuous g_k alternate in direction, so after g_k crossed one way only
      // a crossing the other way is a new kink. Watching for that direction alone keeps the
      // restart below from reporting the same kink again: IDACalcIC moves λ within its
      // tolerance, which can put g_k back on its old side by ~1e-12 (without this: 15 events
      // for the 8 kinks of hinf2/dead-zone in its first 4 s).
      check(IDAGetRootInfo(S.mem, found.data()), "IDAGetRootInfo", t);
      for (int k = 0; k < nev; ++k)
        if (found[k] != 0) direction[k] = -found[k];
      check(IDASetRootDirection(S.mem, direction.data()), "IDASetRootDirection", t);
      ++res.events;
      res.event_times.push_back(t);
    }
    if (at_breakpoint || (flag == IDA_ROOT_RETURN && t < T - 1e-13)) {
      accumulate();
      if (at_breakpoint) {
        // A jump of the law's inputs (λ_d): τ, λ and θ̈ jump; the loop starts afresh from the
        // law's guess, as at t0.
        c.input_time = t;
        guess_lambda(t);
      }
      // At a kink λ and θ̈ are continuous, but the values IDAS interpolates at the root are
      // consistent only to its local error, and an algebraic component that is off by that much
      // makes every first step of the restarted BDF fail its error test (seen: h → 1e-17). So
      // λ and y' are re-solved by IDACalcIC at every restart.
      check(IDAReInit(S.mem, t, S.yy, S.yp), "IDAReInit", t);
      consistent(t);
      ++res.restarts;
    }
    // After the restart: at a breakpoint the sample is the right limit (the new segment's λ),
    // as the Simulator records it.
    if (std::abs(t - opt.out_times[iout]) <= 1e-13 * std::max(1.0, t)) {
      record(opt.out_times[iout]);
      ++iout;
    }
  }
  accumulate();
  return res;
}

}  // namespace hinfcon::test
