#pragma once
// The integrator of one run behind one interface (RAII): CVODES (Adams, BDF; sim/cvodes.h) or an
// explicit embedded Runge–Kutta pair of ARKODE's ERKStep (sim/erkstep.h). The same callbacks
// (right-hand side, event functions), one step at a time towards a stop time, dense output inside
// the last step, restart at a breakpoint or an event, and the counters. SUNDIALS return flags
// stay inside the implementation: step() reports what happened as an Outcome, a failure with the
// backend's flag name and last message. An exception thrown inside a callback is parked in
// `pending` and rethrown by the caller: it must not cross the C library.
#include <exception>
#include <memory>
#include <string>

#include "hinfcon/common/kinds.h"

namespace hinfcon {

class Integrator {
 public:
  // What the integration calls. Return 0 on success, > 0 for a recoverable failure at a trial
  // stage (the integrator retries with a smaller step), < 0 to stop.
  struct Callbacks {
    virtual ~Callbacks() = default;
    virtual int rhs(double t, const double* y, double* ydot) = 0;
    virtual int roots(double t, const double* y, double* g) = 0;
  };

  struct Settings {
    IntegratorMethod method = IntegratorMethod::kAdams;
    double rtol = 1e-8, atol = 1e-10;
    long max_steps = 500000;  // per step() call
    double min_step = 0.0;
    int num_roots = 0;
  };

  struct Stats {
    long steps = 0, rhs_evals = 0, error_test_failures = 0, nonlinear_iterations = 0,
         nonlinear_failures = 0;
    double last_step = 0.0;
  };

  // What one step() did: an internal step (kStep), reached the stop time (kStop), stopped at a
  // root of an event function (kRoot), or failed (kFailed: see failure()).
  enum class Outcome { kStep, kStop, kRoot, kFailed };

  virtual ~Integrator() = default;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  // One step towards tstop, never past it; t: the time reached (at a root, the root).
  virtual Outcome step(double tstop, double& t) = 0;
  // The dense output at t inside the last step.
  virtual void dense_output(double t, double* y) = 0;
  // After a root: only the opposite crossing of each function that just crossed is watched, so
  // a restart at the crossing (where g is zero to round-off) does not report it again.
  virtual void flip_root_directions() = 0;
  // Restart at (t, y): the step history is dropped and the counters start again.
  virtual void reinit(double t, const double* y) = 0;
  // The solution vector at the time the last step() reached.
  virtual double* y() = 0;
  virtual const double* y() const = 0;
  // The counters since the last reinit.
  virtual Stats stats() const = 0;
  // "CVODES Adams-Moulton, fixed-point iteration", "ARKODE ERKStep Dormand-Prince 5(4)", …
  virtual std::string method_name() const = 0;
  // The failing call ("CVODES CVode"), the flag's name and the library's last message, for the
  // last step() that returned kFailed.
  virtual std::string failed_call() const = 0;
  virtual std::string failure_flag() const = 0;
  const std::string& last_message() const { return last_message_; }

  std::exception_ptr pending;  // an exception parked by a callback

 protected:
  Integrator() = default;
  std::string last_message_;
};

// The integrator a run of a time mode uses when neither the scenario (numerics.method) nor the
// command line names one: chosen from measurements (integrator.cpp).
IntegratorMethod default_integrator(TimeModeKind mode);
// The defaults in words, for --help: "dopri5 (continuous, sampled modes), bdf (sensor mode)".
std::string default_integrator_text();

// The integrator of settings.method, started at (t0, y0).
std::unique_ptr<Integrator> make_integrator(int size, double t0, const double* y0,
                                            const Integrator::Settings& settings,
                                            Integrator::Callbacks& callbacks);

}  // namespace hinfcon
