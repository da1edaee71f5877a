#include "hinfcon/sim/simulator.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

// The solver flag of a NumericalError from the force-loop solve (a fold), which the RHS treats as
// recoverable at a trial stage.
constexpr const char* kLoopSolveFlag = "loop solve";
// The flag of a NumericalError for a diverged closed loop (SimOptions::divergence_limit), also
// recoverable at a trial stage.
constexpr const char* kDivergenceFlag = "divergence";

// Turns a SUNDIALS return flag into a NumericalError in one place.
// CVodeGetReturnFlagName returns a malloc'ed string.
std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string s = name ? name : "unknown";
  std::free(name);
  return s;
}

void check_flag(int flag, const char* call, double t, const std::string& state) {
  if (flag < 0)
    throw NumericalError(std::string("CVODES ") + call + " failed", t, state,
                         "flag " + flag_name(flag));
}

}  // namespace

int Trajectory::column(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  throw ConfigError("trajectory has no column '" + name + "'");
}

std::vector<double> Trajectory::series(const std::string& name) const {
  const int c = column(name);
  std::vector<double> s;
  s.reserve(rows.size());
  for (const auto& r : rows) s.push_back(r[c]);
  return s;
}

double Trajectory::max_abs(const std::string& name) const {
  const int c = column(name);
  double m = 0.0;
  for (const auto& r : rows) m = std::max(m, std::abs(r[c]));
  return m;
}

// RAII owner of the CVODES objects; callbacks catch every exception and park it here, because
// an exception must not cross the C library.
struct Simulator::Impl {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  N_Vector ytmp = nullptr;
  SUNNonlinearSolver nls = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  std::exception_ptr pending;

  // continuation: the last solved θ² and λ
  Vec q_guess;
  VecC lambda_guess;
  bool have_lambda = false;
  // the secant predictor's history: the last two roots at distinct times solved inside the
  // integration's callbacks since the last restart (recorded samples, at times behind the last
  // step, and sample instants do not enter it)
  VecC pred_last, pred_prev;
  double pred_last_t = 0.0, pred_prev_t = 0.0;
  int pred_count = 0;
  VecC sample_lambda;  // the last root solved at a sample instant (sampled-data laws)
  bool have_sample_lambda = false;
  double segment_start = 0.0;
  Instant scratch;
  long loop_solves = 0, loop_iterations = 0;
  double loop_solve_s = 0.0, root_count_s = 0.0;
  Simulator* self = nullptr;

  static int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* user);
  static int roots(sunrealtype t, N_Vector yv, sunrealtype* g, void* user);
  // CVODES messages are kept (the last one goes into the error we throw), not printed.
  std::string last_message;
  static void message(int, const char* module, const char* function, char* msg, void* user) {
    static_cast<Impl*>(user)->last_message = std::string(module) + " " + function + ": " + msg;
  }

  ~Impl() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (nls) SUNNonlinSolFree(nls);
    if (mem) CVodeFree(&mem);
    if (ytmp) N_VDestroy(ytmp);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

Simulator::Simulator(Plant plant, const ClosedLoopLaw& law, SimOptions options)
    : plant_(std::move(plant)), law_(law), opt_(std::move(options)), impl_(new Impl) {
  if (!plant_.robot || !plant_.constraint) throw ConfigError("simulator: plant is incomplete");
  check_size("simulator: constraint joints vs robot joints", plant_.robot->dof(),
             plant_.constraint->dof());
  plant_.partition.validate(plant_.robot->dof(), plant_.constraint->num_constraints());
  if (!(opt_.T > opt_.t0)) throw ConfigError("simulator: horizon T must exceed t0");
  if (!(opt_.rtol > 0.0) || !(opt_.atol > 0.0))
    throw ConfigError("simulator: rtol and atol must be positive");
  if (!(opt_.output_rate > 0.0)) throw ConfigError("simulator: output rate must be positive");
  if (!(opt_.min_step >= 0.0) || !(opt_.min_step < opt_.T - opt_.t0))
    throw ConfigError("simulator: min_step must be in [0, T - t0)");
}

Simulator::~Simulator() = default;

int Simulator::state_size() const {
  const int r = plant_.robot->dof() - plant_.constraint->num_constraints();
  return 2 * r + law_.num_states();
}

void Simulator::set_continuation(const Vec& q) {
  check_size("simulator: continuation theta", plant_.robot->dof(), q.size());
  impl_->q_guess = q;
  impl_->have_lambda = false;
  impl_->pred_count = 0;
}

void Simulator::solve_instant(double t, const double* y, Instant& out) {
  solve(t, y, out, false, true);
}

std::uint64_t next_instant_number() {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

void Simulator::solve(double t, const double* y, Instant& out, bool at_sample,
                      bool slope_at_root) {
  if (impl_->q_guess.size() != plant_.robot->dof())
    throw ConfigError("simulator: solve_instant needs set_continuation(theta) or run() first");
  const RobotModel& robot = *plant_.robot;
  const Constraint& con = *plant_.constraint;
  const Partition& P = plant_.partition;
  const int n = robot.dof(), m = con.num_constraints(), r = n - m;
  Measurement& ms = out.m;
  ms.instant = 0;  // unnumbered until its fields are complete (Measurement::instant)
  ms.t = t;
  ms.input_time = impl_->segment_start;
  ms.q = impl_->q_guess;
  ms.qd.setZero(n);
  for (int j = 0; j < r; ++j) {
    ms.q[P.independent[j]] = y[j];
    ms.qd[P.independent[j]] = y[r + j];
  }
  {
    MatCN J;
    solve_dependent(con, P, ms.q, J);
    impl_->q_guess = ms.q;
    dependent_velocity(P, J, ms.qd);
  }
  con.evaluate(ms.q, ms.qd, ms.c);
  {
    // Theorem 1, condition 2: J2 must stay invertible along the motion.
    MatCN J1;
    MatC J2;
    split_jacobian(P, ms.c.J, J1, J2);
    const double scale = std::max(1.0, ms.c.J.cwiseAbs().maxCoeff());
    const double detJ2 = SmallSolver(J2).determinant();
    if (!(std::abs(detJ2) > opt_.singular_tol * std::pow(scale, m)))
      throw NumericalError(
          "J2 = dpsi/dtheta2 became singular (|det J2| = " +
              std::to_string(std::abs(detJ2)) +
              "): the partition theta1/theta2 is invalid here (Theorem 1, condition 2)",
          t, "theta = " + format_vector(ms.q) + ", theta_dot = " + format_vector(ms.qd),
          "constraint partition");
  }
  lagrangian_basis(P, ms.c, ms.L, ms.L_dot);
  ms.z = y + 2 * r;
  ms.instant = next_instant_number();

  Mat M, C;
  Vec G;
  robot.mass_matrix(ms.q, M);
  robot.coriolis(ms.q, ms.qd, C);
  robot.gravity(ms.q, G);
  const Vec h = C * ms.qd + G;
  const Eigen::LLT<Mat> chol(M);
  if (chol.info() != Eigen::Success)
    throw NumericalError("mass matrix is not positive definite", t, format_vector(ms.q), "");
  const MatNC JT = ms.c.J.transpose();
  const MatNC MinvJT = chol.solve(JT);
  const MatC A = ms.c.J * MinvJT;  // J M⁻¹ Jᵀ
  const SmallSolver Alu(A);
  const VecC Jdqd = ms.c.J_dot * ms.qd;
  // λ produced by the plant for torque τ: A λ = −J̇θ̇ − J M⁻¹(τ − h), i.e. λ = λ_free − B τ with
  // B = A⁻¹ J M⁻¹ (m×n) and λ_free = A⁻¹(J M⁻¹ h − J̇θ̇), factored once per instant (the loop
  // solve evaluates it at every trial λ).
  const MatCN B = Alu.solve(MatCN(MinvJT.transpose()));
  const VecC lambda_free = Alu.solve(VecC(MinvJT.transpose() * h - Jdqd));
  auto plant_lambda = [&](const Vec& tau) -> VecC { return lambda_free - B * tau; };

  auto state_text = [&]() {
    return "theta = " + format_vector(ms.q) + ", theta_dot = " + format_vector(ms.qd) +
           ", lambda = " + format_vector(out.lambda);
  };
  const auto loop_t0 = std::chrono::steady_clock::now();
  VecC& lam = out.lambda;
  out.tau.resize(n);
  out.loop_iterations = 0;  // the steps and evaluations of every attempt below
  // At a sample instant of a law whose sample sees its own new input, the loop is that of the
  // law's sample_torque().
  const bool sampling = at_sample && law_.sample_solves_loop();
  auto torque = [&](const VecC& l, Vec& tau) {
    if (sampling)
      law_.sample_torque(ms, l, tau);
    else
      law_.torque(ms, l, tau);
  };
  const bool depends = sampling || law_.torque_depends_on_force();
  bool solved_loop = false;  // the Newton branch found the root (to be continued)
  // τ(l) and D = dG/dλ = I + A⁻¹ J M⁻¹ ∂τ/∂λ at l (∂λ_plant/∂λ_j = −A⁻¹ J M⁻¹ ∂τ/∂λ_j), for the
  // Newton solve and the root scan: with the law's own ∂τ/∂λ where it has one (not at a sample,
  // whose loop is that of sample_torque()), else by forward differences of τ.
  MatNC dtau(n, m);
  Vec tau_h(n);
  auto torque_and_slope = [&](const VecC& l, Vec& tau, MatC& Dl) {
    Dl.resize(m, m);
    if (!sampling && law_.torque_jacobian(ms, l, tau, dtau)) {
      Dl = MatC::Identity(m, m) + B * dtau;
      return;
    }
    torque(l, tau);
    for (int j = 0; j < m; ++j) {
      VecC lp = l;
      const double dl = 1e-7 * (1.0 + std::abs(l[j]));
      lp[j] += dl;
      torque(lp, tau_h);
      Dl.col(j) = VecC::Unit(m, j) + B * ((tau_h - tau) / dl);
    }
  };
  if (!depends) {
    lam = VecC::Zero(m);
    torque(lam, out.tau);
    lam = plant_lambda(out.tau);
    out.loop_slope = Alu.determinant();
  } else {
    // Newton on G(λ) = λ − λ_plant(τ(λ)) (= A⁻¹F), with D = dG/dλ from torque_and_slope.
    auto start_guess = [&](VecC& l) {
      if (!law_.multiplier_guess(ms, l)) l = plant_lambda(Vec::Zero(n));
    };
    // At samples the root is continued from the previous sample's root (not from the multiplier
    // under the held input: near t = 0 that one lies closer to the spurious root).
    bool from_continuation = false;
    // The fast path, inside the integration's callbacks: the start is predicted by the secant in
    // time through the last two roots, and the loop Jacobian D is kept from the start (a chord
    // method). A new step's first stage lies one step ahead of the last root: continued without
    // the predictor, half of all solves needed a second Newton step. From a start within the
    // predictor's error of the root the first chord step gains as much as a Newton step, and
    // later ones skip the law's derivative. If the fast path does not end on a root with positive
    // slope, the solve is redone as before: full Newton from the last root. The slope is checked
    // at the start, and for a G smooth near the root that holds for the root: chord steps with D
    // converge to r only if the eigenvalues of D⁻¹G'(r) lie in the disc |1 − μ| < 1, so det G'(r)
    // has the sign of det D. (At a kink of G a step could land on a falling root within the
    // tolerance by chance; recorded samples re-solve with Newton and check the slope there.)
    bool fast = false;
    if (sampling && impl_->have_sample_lambda) {
      lam = impl_->sample_lambda;
      from_continuation = true;
    } else if (!sampling && impl_->have_lambda) {
      lam = impl_->lambda_guess;
      fast = !slope_at_root;
      // not extrapolated beyond twice the secant's own span
      if (fast && impl_->pred_count == 2 && t != impl_->pred_last_t) {
        const double ratio =
            (t - impl_->pred_last_t) / (impl_->pred_last_t - impl_->pred_prev_t);
        if (std::abs(ratio) <= 2.0)
          lam = impl_->pred_last + ratio * (impl_->pred_last - impl_->pred_prev);
      }
    } else {
      start_guess(lam);
    }
    MatC D(m, m);
    bool converged = false;
    double res = 0.0;
    constexpr int kNewtonSteps = 60, kChordSteps = 8;
    // One constraint: the closest pair of Newton iterates a < b with G(a) < 0 < G(b), an
    // interval in which G crosses zero upwards, as it does on the physical branch (dG/dλ > 0).
    double br_a = 0.0, br_ga = 0.0, br_b = 0.0, br_gb = 0.0;
    bool have_bracket = false;
    // Only pairs with the start of a Newton attempt count: the bracket's root is then one that
    // the start's own first steps enclosed, not one Newton reached after wandering.
    struct Iterate {
      double l, g;
      bool start;
    };
    std::array<Iterate, 2 * kNewtonSteps> seen;  // Newton's iterates (at most two attempts)
    int n_seen = 0;
    auto note_iterate = [&](double l, double g, bool start) {
      for (int k = 0; k < n_seen; ++k) {
        const double l2 = seen[k].l, g2 = seen[k].g;
        if (!start && !seen[k].start) continue;
        const bool up = (g < 0.0 && g2 > 0.0 && l < l2) || (g2 < 0.0 && g > 0.0 && l2 < l);
        if (!up || (have_bracket && std::abs(l - l2) >= br_b - br_a)) continue;
        br_a = std::min(l, l2);
        br_b = std::max(l, l2);
        br_ga = l < l2 ? g : g2;
        br_gb = l < l2 ? g2 : g;
        have_bracket = true;
      }
      if (n_seen < static_cast<int>(seen.size())) seen[n_seen++] = {l, g, start};
    };
    auto loop_converged = [&](const VecC& l) {
      return res <= opt_.loop_tol * (1.0 + l.lpNorm<Eigen::Infinity>());
    };
    auto newton = [&](bool chord) {
      converged = false;
      for (int it = 0; it < (chord ? kChordSteps : kNewtonSteps); ++it) {
        if (it == 0 || !chord)
          torque_and_slope(lam, out.tau, D);
        else
          torque(lam, out.tau);
        const VecC g = lam - plant_lambda(out.tau);
        res = g.lpNorm<Eigen::Infinity>();
        if (loop_converged(lam)) {
          converged = true;
          break;
        }
        if (m == 1 && !chord) note_iterate(lam[0], g[0], it == 0);
        const VecC step = SmallSolver(D).solve(g);
        if (!step.allFinite()) break;
        lam -= step;
        ++out.loop_iterations;
      }
      if (!converged) return false;
      // slope of the loop function: det(I + A⁻¹ J M⁻¹ ∂τ/∂λ) > 0 on the physical branch; at the
      // root (D of the last iterate) for Newton, at the start of the chord steps for the chord
      out.loop_slope = SmallSolver(D).determinant();
      return out.loop_slope > 0.0;
    };
    if (fast) {
      if (!newton(true)) {
        lam = impl_->lambda_guess;
        newton(false);
      }
    } else if (!newton(false) && sampling && from_continuation) {
      // A sample at a λ_d step: the root jumps, so a failed continuation is retried from the guess.
      start_guess(lam);
      newton(false);
    }
    if (!converged && have_bracket) {
      // Newton can cycle where τ(λ) has kinks (the dead-zone's breakpoints): seen at t = 0 under
      // a torque disturbance, a 3-cycle around a root that its first step had bracketed. The
      // bracket's root is then found by false position with the Illinois modification, which
      // keeps G(a) < 0 < G(b) and so ends on an upward crossing. (Without a bracket among the
      // iterates the loop is taken to have folded: no root is sought away from the start.)
      int side = 0;
      for (int it = 0; it < 200 && !converged; ++it) {
        double c = (br_a * br_gb - br_b * br_ga) / (br_gb - br_ga);
        if (!(c > br_a && c < br_b)) c = 0.5 * (br_a + br_b);
        lam[0] = c;
        torque(lam, out.tau);
        const double g = lam[0] - plant_lambda(out.tau)[0];
        res = std::abs(g);
        ++out.loop_iterations;
        if (loop_converged(lam)) {
          converged = true;
        } else if (g < 0.0) {
          br_a = c;
          br_ga = g;
          if (side == -1) br_gb *= 0.5;
          side = -1;
        } else {
          br_b = c;
          br_gb = g;
          if (side == 1) br_ga *= 0.5;
          side = 1;
        }
        if (br_b - br_a <= 4.0 * std::numeric_limits<double>::epsilon() *
                               std::max(std::abs(br_a), std::abs(br_b)))
          break;  // the bracket is at round-off: G's noise exceeds the loop tolerance here
      }
      if (converged) {
        torque_and_slope(lam, out.tau, D);  // the slope at the root
        out.loop_slope = SmallSolver(D).determinant();
      }
    }
    if (!converged)
      throw NumericalError(
          "force loop has no solution (the controller-contact loop folded: the physical root "
          "merged with a spurious one or vanished); |lambda - lambda_plant| = " +
              format_number(res) + " N after " + std::to_string(out.loop_iterations) +
              " iterations" + (have_bracket ? " (Newton, then false position in a bracket)" : ""),
          t, state_text(),
          kLoopSolveFlag);
    if (!(out.loop_slope > 0.0))
      throw NumericalError(
          "force loop root has non-positive slope det(dG/dlambda) = " +
              format_number(out.loop_slope) +
              " (continuation left the physical branch: a fold of the controller-contact loop)",
          t, state_text(),
          kLoopSolveFlag);
    torque(lam, out.tau);
    solved_loop = true;
  }
  out.qdd = chol.solve(out.tau + JT * lam - h);
  {
    // Divergence guard on the plant's states θ¹, θ̇¹, the multiplier and θ̈ (not on the law's
    // states: its running integrals may grow large on long disturbed runs).
    const Eigen::Map<const Eigen::VectorXd> plant_states(y, 2 * r);
    const bool finite = plant_states.allFinite() && lam.allFinite() && out.qdd.allFinite();
    const double big = finite ? std::max({plant_states.lpNorm<Eigen::Infinity>(),
                                          lam.lpNorm<Eigen::Infinity>(),
                                          out.qdd.lpNorm<Eigen::Infinity>()})
                              : std::numeric_limits<double>::infinity();
    if (!(big <= opt_.divergence_limit))
      throw NumericalError(
          std::string("the closed loop diverged: ") +
              (finite ? "the state, the multiplier or the acceleration reached " +
                            format_number(big) + " (limit " +
                            format_number(opt_.divergence_limit) + ")"
                      : std::string("the state, the multiplier or the acceleration is not "
                                    "finite")),
          t, state_text(),
          kDivergenceFlag);
  }
  if (solved_loop) {  // continued by the next solve (only past the guard: a diverged trial
                      // stage must not become the next start)
    if (sampling) {
      impl_->sample_lambda = lam;
      impl_->have_sample_lambda = true;
    } else {
      impl_->lambda_guess = lam;
      impl_->have_lambda = true;
      if (!slope_at_root) {  // a callback's solve
        Impl& I = *impl_;
        if (I.pred_count > 0 && t != I.pred_last_t) {
          I.pred_prev = I.pred_last;
          I.pred_prev_t = I.pred_last_t;
          I.pred_count = 2;
        }
        if (I.pred_count == 0) I.pred_count = 1;
        I.pred_last = lam;
        I.pred_last_t = t;
      }
    }
  }
  out.loop_residual = (lam - plant_lambda(out.tau)).lpNorm<Eigen::Infinity>();
  const auto loop_t1 = std::chrono::steady_clock::now();
  impl_->loop_solve_s += std::chrono::duration<double>(loop_t1 - loop_t0).count();
  out.loop_roots = 1;
  if (count_roots_ && m == 1 && depends) {
    // Roots of g(λ) = λ − λ_plant(τ(λ)) on [λ* − W, λ* + W], W = 20 N + 2|λ*|: sign changes of g
    // on kRootGrid intervals, plus the pairs a grid cannot see. Where g keeps its sign over an
    // interval but its slope g' changes sign, g has an extremum (or a dead-zone kink) inside: it
    // is located by bisection on the sign of g' and, if g changes sign there, the interval holds
    // two roots. Exact for every interval with at most one extremum of g (three roots in one
    // interval need two). g' = dG/dλ is the loop Jacobian D of the Newton solve.
    constexpr int kRootGrid = 100;
    constexpr int kBisections = 16;  // the extremum to 2W/100/2^16, about 1e-5 W
    Vec tau_s(n);
    MatC D_s(1, 1);
    VecC ls(1);
    auto g_and_slope = [&](double l, double& g, double& dg) {
      ls[0] = l;
      torque_and_slope(ls, tau_s, D_s);
      dg = D_s(0, 0);
      g = l - plant_lambda(tau_s)[0];
    };
    const double W = 20.0 + 2.0 * std::abs(lam[0]);
    double l_prev = 0.0, g_prev = 0.0, dg_prev = 0.0;
    int roots = 0;
    for (int k = 0; k <= kRootGrid; ++k) {
      const double l = lam[0] - W + 2.0 * W * k / kRootGrid;
      double g = 0.0, dg = 0.0;
      g_and_slope(l, g, dg);
      if (k > 0) {
        if ((g > 0.0) != (g_prev > 0.0)) {
          ++roots;
        } else if ((dg > 0.0) != (dg_prev > 0.0)) {
          double lo = l_prev, hi = l, g_mid = g_prev, dg_mid = 0.0;
          for (int it = 0; it < kBisections; ++it) {
            const double mid = 0.5 * (lo + hi);
            g_and_slope(mid, g_mid, dg_mid);
            if ((dg_mid > 0.0) == (dg_prev > 0.0))
              lo = mid;
            else
              hi = mid;
          }
          if ((g_mid > 0.0) != (g > 0.0)) roots += 2;
        }
      }
      l_prev = l;
      g_prev = g;
      dg_prev = dg;
    }
    out.loop_roots = roots;
    impl_->root_count_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_t1).count();
  }
  ++impl_->loop_solves;
  impl_->loop_iterations += out.loop_iterations;
}


int Simulator::Impl::rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* user) {
  auto* impl = static_cast<Impl*>(user);
  try {
    Simulator& s = *impl->self;
    Instant& in = impl->scratch;
    const double* y = N_VGetArrayPointer(yv);
    double* yd = N_VGetArrayPointer(ydot);
    s.solve(t, y, in, false, false);
    const Partition& P = s.plant_.partition;
    const int r = static_cast<int>(P.independent.size());
    for (int j = 0; j < r; ++j) {
      yd[j] = in.m.qd[P.independent[j]];
      yd[r + j] = in.qdd[P.independent[j]];
    }
    s.law_.state_derivative(in.m, in.lambda, in.tau, in.qdd, yd + 2 * r);
    return 0;
  } catch (const NumericalError& e) {
    impl->pending = std::current_exception();
    // A loop without a physical root (or a diverged state) at a trial stage of a step need not
    // lie on the solution: recoverable, so CVODE retries with a smaller step. Only when the retries fail (the fold is
    // on the trajectory) does CVode return an error, and the loop's exception is rethrown.
    return e.flag() == kLoopSolveFlag || e.flag() == kDivergenceFlag ? 1 : -1;
  } catch (...) {
    impl->pending = std::current_exception();
    return -1;  // unrecoverable: CVode returns CV_RHSFUNC_FAIL and the exception is rethrown
  }
}

int Simulator::Impl::roots(sunrealtype t, N_Vector yv, sunrealtype* g, void* user) {
  auto* impl = static_cast<Impl*>(user);
  try {
    Simulator& s = *impl->self;
    Instant& in = impl->scratch;
    s.solve(t, N_VGetArrayPointer(yv), in, false, false);
    s.law_.events(in.m, in.lambda, in.tau, g);
    return 0;
  } catch (...) {
    impl->pending = std::current_exception();
    return -1;
  }
}

Trajectory Simulator::run(const Vec& q0_in, const Vec& qd0_in) {
  const RobotModel& robot = *plant_.robot;
  const Constraint& con = *plant_.constraint;
  const Partition& P = plant_.partition;
  const int n = robot.dof(), m = con.num_constraints(), r = n - m;
  check_size("simulate: theta(0)", n, q0_in.size());
  check_size("simulate: theta_dot(0)", n, qd0_in.size());
  Trajectory traj;
  impl_.reset(new Impl);

  // Start on the manifold.
  Vec q0 = q0_in, qd0 = qd0_in;
  {
    VecC psi;
    MatCN J;
    con.value_and_jacobian(q0, psi, J);
    const double off = psi.lpNorm<Eigen::Infinity>();
    if (off > opt_.on_manifold_tol) {
      if (!opt_.project_start)
        throw ConfigError("start: theta(0) = " + format_vector(q0) +
                          " is off the constraint (|psi| = " + std::to_string(off) +
                          " > " + std::to_string(opt_.on_manifold_tol) +
                          "); fix theta(0) or set start.project = true");
      const Vec before = q0;
      solve_dependent(con, P, q0);
      traj.start_note = "theta(0) projected onto psi = 0 with theta1 kept: |delta theta2| = " +
                        std::to_string((q0 - before).lpNorm<Eigen::Infinity>()) + " rad";
    }
    solve_dependent(con, P, q0);
    con.value_and_jacobian(q0, psi, J);
    const Vec before = qd0;
    dependent_velocity(P, J, qd0);
    const double dv = (qd0 - before).lpNorm<Eigen::Infinity>();
    if (dv > opt_.on_manifold_tol) {
      if (!traj.start_note.empty()) traj.start_note += "; ";
      traj.start_note += "theta_dot(0) made tangent (J theta_dot = 0) with theta_dot1 kept: "
                         "|delta theta_dot2| = " + std::to_string(dv) + " rad/s";
    }
  }
  impl_->q_guess = q0;
  impl_->have_lambda = false;
  impl_->segment_start = opt_.t0;
  impl_->self = this;

  const int N = state_size();
  const int nz = law_.num_states();
  Eigen::VectorXd y0(N);
  for (int j = 0; j < r; ++j) {
    y0[j] = q0[P.independent[j]];
    y0[r + j] = qd0[P.independent[j]];
  }
  {
    Measurement m0;
    m0.t = opt_.t0;
    m0.input_time = opt_.t0;
    m0.q = q0;
    m0.qd = qd0;
    con.evaluate(q0, qd0, m0.c);
    lagrangian_basis(P, m0.c, m0.L, m0.L_dot);
    if (nz > 0) law_.initial_states(m0, y0.data() + 2 * r);
  }
  std::vector<double> z_sample(static_cast<size_t>(nz));
  if (law_.has_samples() && law_.sample_solves_loop()) {
    // The first sample, at t0, sees the force of its own input as every later one does.
    solve(opt_.t0, y0.data(), impl_->scratch, true, true);
    std::copy(y0.data() + 2 * r, y0.data() + N, z_sample.begin());
    law_.sample(impl_->scratch.m, impl_->scratch.lambda, z_sample.data());
    std::copy(z_sample.begin(), z_sample.end(), y0.data() + 2 * r);
    impl_->scratch.m.instant = 0;  // its z has changed (Measurement::instant)
  }

  // Columns.
  auto add = [&](const std::string& base, int count) {
    for (int i = 0; i < count; ++i) traj.names.push_back(base + std::to_string(i + 1));
  };
  traj.names.push_back("t");
  add("theta", n);
  add("theta_dot", n);
  add("theta_ddot", n);
  add("lambda", m);
  add("f", n);
  add("tau", n);
  add("psi", m);
  add("psi_dot", m);
  traj.names.push_back("loop_residual");
  traj.names.push_back("loop_iterations");
  traj.names.push_back("loop_slope");
  traj.names.push_back("loop_roots");
  const auto law_names = law_.signal_names();
  traj.names.insert(traj.names.end(), law_names.begin(), law_names.end());

  Instant rec;
  long n_recorded = 0;
  auto record = [&](double t, const double* y) {
    count_roots_ = opt_.root_count_every > 0 && n_recorded % opt_.root_count_every == 0;
    ++n_recorded;
    solve_instant(t, y, rec);
    count_roots_ = false;
    std::vector<double> row;
    row.reserve(traj.names.size());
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
    row.resize(base + law_names.size(), std::nan(""));
    law_.signals(rec.m, rec.lambda, rec.tau, rec.qdd, row.data() + base);
    traj.rows.push_back(std::move(row));
  };

  // CVODES set-up.
  Impl& I = *impl_;
  auto state_str = [&](const double* y) {
    return "y = " + format_vector(Eigen::Map<const Eigen::VectorXd>(y, N));
  };
  check_flag(SUNContext_Create(nullptr, &I.ctx), "SUNContext_Create", opt_.t0, "");
  I.y = N_VNew_Serial(N, I.ctx);
  I.ytmp = N_VNew_Serial(N, I.ctx);
  std::copy(y0.data(), y0.data() + N, N_VGetArrayPointer(I.y));
  const bool adams = opt_.method == IntegratorMethod::kAdams;
  I.mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, I.ctx);
  if (!I.mem) throw NumericalError("CVodeCreate failed", opt_.t0, "", "");
  check_flag(CVodeInit(I.mem, &Impl::rhs, opt_.t0, I.y), "CVodeInit", opt_.t0, "");
  check_flag(CVodeSetUserData(I.mem, &I), "CVodeSetUserData", opt_.t0, "");
  check_flag(CVodeSetErrHandlerFn(I.mem, &Impl::message, &I), "CVodeSetErrHandlerFn", opt_.t0, "");
  check_flag(CVodeSStolerances(I.mem, opt_.rtol, opt_.atol), "CVodeSStolerances", opt_.t0, "");
  check_flag(CVodeSetMaxNumSteps(I.mem, opt_.max_steps), "CVodeSetMaxNumSteps", opt_.t0, "");
  const double min_step =
      opt_.min_step > 0.0 ? opt_.min_step
                          : 10.0 * std::numeric_limits<double>::epsilon() *
                                std::max(1.0, std::abs(opt_.T));
  check_flag(CVodeSetMinStep(I.mem, min_step), "CVodeSetMinStep", opt_.t0, "");
  check_flag(CVodeSetMaxHnilWarns(I.mem, -1), "CVodeSetMaxHnilWarns", opt_.t0, "");
  if (adams) {
    I.nls = SUNNonlinSol_FixedPoint(I.y, 0, I.ctx);
    check_flag(CVodeSetNonlinearSolver(I.mem, I.nls), "CVodeSetNonlinearSolver", opt_.t0, "");
  } else {
    I.A = SUNDenseMatrix(N, N, I.ctx);
    I.LS = SUNLinSol_Dense(I.y, I.A, I.ctx);
    check_flag(CVodeSetLinearSolver(I.mem, I.LS, I.A), "CVodeSetLinearSolver", opt_.t0, "");
  }
  const int nev = law_.num_events();
  if (nev > 0) check_flag(CVodeRootInit(I.mem, nev, &Impl::roots), "CVodeRootInit", opt_.t0, "");
  std::vector<int> root_info(static_cast<size_t>(nev), 0), root_direction(static_cast<size_t>(nev), 0);
  traj.stats.method = adams ? "CVODES Adams-Moulton, fixed-point iteration"
                            : "CVODES BDF, Newton with dense direct solver";

  auto accumulate_stats = [&]() {
    long v = 0;
    CVodeGetNumSteps(I.mem, &v);
    traj.stats.steps += v;
    CVodeGetNumRhsEvals(I.mem, &v);
    traj.stats.rhs_evals += v;
    CVodeGetNumErrTestFails(I.mem, &v);
    traj.stats.error_test_failures += v;
    CVodeGetNumNonlinSolvIters(I.mem, &v);
    traj.stats.nonlinear_iterations += v;
    CVodeGetNumNonlinSolvConvFails(I.mem, &v);
    traj.stats.nonlinear_failures += v;
    CVodeGetLastStep(I.mem, &traj.stats.last_step);
  };

  // Stops: λ_d jumps and the horizon; outputs on a uniform grid.
  std::vector<double> stops = law_.breakpoints(opt_.T);
  stops.push_back(opt_.T);
  std::sort(stops.begin(), stops.end());
  const double dt_out = 1.0 / opt_.output_rate;
  // At least one output interval: a horizon shorter than 1/output_rate is still integrated (to T).
  const long n_out =
      std::max(1L, static_cast<long>(std::floor((opt_.T - opt_.t0) / dt_out + 1e-9)));
  auto out_time = [&](long k) { return k >= n_out ? opt_.T : opt_.t0 + k * dt_out; };
  const long last_out = (out_time(n_out) < opt_.T - 1e-12) ? n_out + 1 : n_out;
  auto out_time2 = [&](long k) { return k > n_out ? opt_.T : out_time(k); };

  const auto wall0 = std::chrono::steady_clock::now();
  long next = 0;
  double t = opt_.t0;
  try {
    record(t, y0.data());
    next = 1;
    size_t istop = 0;
    while (next <= last_out) {
      while (istop < stops.size() && stops[istop] <= t + 1e-14) ++istop;
      const double tstop = stops[std::min(istop, stops.size() - 1)];
      check_flag(CVodeSetStopTime(I.mem, tstop), "CVodeSetStopTime", t, "");
      const int flag = CVode(I.mem, tstop, I.y, &t, CV_ONE_STEP);
      if (flag < 0) {
        if (I.pending) std::rethrow_exception(I.pending);
        // The loop slope falling towards 0 (a fold ahead) makes λ̇ grow without bound, so the
        // error test can fail before any loop solve does: the message gives the slope.
        std::string slope_note;
        if (law_.torque_depends_on_force() && !traj.rows.empty() && I.scratch.loop_slope != 0.0)
          slope_note = "; the force loop's slope det(dG/dlambda) was " +
                       format_number(I.scratch.loop_slope) + " at the last loop solve (t = " +
                       format_number(I.scratch.m.t) + " s) and " +
                       format_number(traj.rows.front()[traj.column("loop_slope")]) + " at t = " +
                       format_number(opt_.t0) +
                       " s: a slope falling to 0 is a fold of the loop (Theorem 1, condition 3)";
        throw NumericalError("CVODES CVode failed (" + I.last_message + ")" + slope_note, t,
                             state_str(N_VGetArrayPointer(I.y)), "flag " + flag_name(flag));
      }
      I.pending = nullptr;  // a failed trial stage that the step-size control recovered from
      // At a jump of the law's inputs (λ_d) the loop equation itself jumps: its root is not
      // continued in time across it but started afresh from the law's guess, as at t = 0. The
      // inputs are right-continuous: samples of the step that ends at the jump and lie before it
      // see the old inputs (they used to see the new ones: λ_d = −8 N at t = 9.99 s on
      // the hinf2 reference run), a sample at the jump sees the new ones.
      bool switched = flag != CV_TSTOP_RETURN;
      auto switch_segment = [&]() {
        impl_->have_lambda = false;
        impl_->pred_count = 0;
        impl_->segment_start = t;
        switched = true;
      };
      while (next <= last_out && out_time2(next) <= t + 1e-13) {
        const double to = std::min(out_time2(next), t);
        if (!switched && to >= t) switch_segment();
        check_flag(CVodeGetDky(I.mem, to, 0, I.ytmp), "CVodeGetDky", to, "");
        record(to, N_VGetArrayPointer(I.ytmp));
        ++next;
      }
      if (!switched) switch_segment();
      if (flag == CV_ROOT_RETURN || flag == CV_TSTOP_RETURN) {
        if (flag == CV_ROOT_RETURN) {
          ++traj.stats.events;
          // An event function changes sign at each crossing, so after a crossing only the
          // opposite direction is watched for that function. Otherwise the restart, where g is
          // zero to round-off and may land back on its old side, reports the same crossing again.
          check_flag(CVodeGetRootInfo(I.mem, root_info.data()), "CVodeGetRootInfo", t, "");
          for (int k = 0; k < nev; ++k)
            if (root_info[k] != 0) root_direction[k] = -root_info[k];
          check_flag(CVodeSetRootDirection(I.mem, root_direction.data()), "CVodeSetRootDirection",
                     t, "");
        }
        if (t >= opt_.T - 1e-13) break;

        if (flag == CV_TSTOP_RETURN && law_.has_samples()) {
          // A sample instant of a sampled-data law: the measurement at t_k is the instant solved
          // with the input held over the interval that ends here; the law writes its new held
          // values, and the integration restarts from them.
          double* yv = N_VGetArrayPointer(I.y);
          solve(t, yv, I.scratch, true, true);
          std::copy(yv + 2 * r, yv + N, z_sample.begin());
          law_.sample(I.scratch.m, I.scratch.lambda, z_sample.data());
          std::copy(z_sample.begin(), z_sample.end(), yv + 2 * r);
          I.scratch.m.instant = 0;  // its z has changed (Measurement::instant)
        }
        accumulate_stats();
        check_flag(CVodeReInit(I.mem, t, I.y), "CVodeReInit", t, "");
        ++traj.stats.restarts;
      }
    }
  } catch (const NumericalError& e) {
    if (!opt_.keep_partial_on_failure) throw;
    traj.stopped_early = true;
    traj.stop_time = e.time();
    traj.stop_message = e.what();
  } catch (const ConfigError& e) {
    if (!opt_.keep_partial_on_failure) throw;
    traj.stopped_early = true;
    traj.stop_time = t;
    traj.stop_message = std::string("numerical failure: ") + e.what();
  }
  traj.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  accumulate_stats();
  traj.stats.loop_solves = I.loop_solves;
  traj.stats.loop_iterations = I.loop_iterations;
  traj.stats.loop_solve_s = I.loop_solve_s;
  traj.stats.root_count_s = I.root_count_s;
  return traj;
}

}  // namespace hinfcon
