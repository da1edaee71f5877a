#pragma once
// An RAII owner of one CVODES integration (SUNDIALS 6): context, memory, vectors, nonlinear and
// linear solvers, freed in one place; SUNDIALS return flags turned into NumericalError in one
// place. Callbacks reach the caller through Callbacks, and an exception thrown inside them is
// parked and rethrown by the caller: it must not cross the C library.
#include <exception>
#include <memory>
#include <string>

#include "hinfcon/common/kinds.h"

namespace hinfcon {

class Cvodes {
 public:
  // What the integration calls. Return 0 on success, > 0 for a recoverable failure at a trial
  // stage (CVODES retries with a smaller step), < 0 to stop.
  struct Callbacks {
    virtual ~Callbacks() = default;
    virtual int rhs(double t, const double* y, double* ydot) = 0;
    virtual int roots(double t, const double* y, double* g) = 0;
  };

  struct Settings {
    IntegratorMethod method = IntegratorMethod::kAdams;
    double rtol = 1e-8, atol = 1e-10;
    long max_steps = 500000;
    double min_step = 0.0;
    int num_roots = 0;
  };

  Cvodes(int size, double t0, const double* y0, const Settings& s, Callbacks& cb);
  ~Cvodes();
  Cvodes(const Cvodes&) = delete;
  Cvodes& operator=(const Cvodes&) = delete;

  // One step towards tstop (CV_ONE_STEP with a stop time): returns the CVODES flag (CV_SUCCESS,
  // CV_TSTOP_RETURN, CV_ROOT_RETURN or a failure < 0) and the time reached.
  int step(double tstop, double& t);
  static bool reached_stop(int flag);
  static bool found_root(int flag);
  // The dense output at t inside the last step.
  void dense_output(double t, double* y);
  // After a root: only the opposite crossing of each function that just crossed is watched, so
  // a restart at the crossing (where g is zero to round-off) does not report it again.
  void flip_root_directions();
  void reinit(double t, const double* y);
  // The solution vector at the time the last step() reached.
  double* y();
  const double* y() const;

  struct Stats {
    long steps = 0, rhs_evals = 0, error_test_failures = 0, nonlinear_iterations = 0,
         nonlinear_failures = 0;
    double last_step = 0.0;
  };
  // The counters since the last reinit.
  Stats stats() const;
  std::string method_name() const;
  // The last message CVODES reported (kept, not printed).
  const std::string& last_message() const { return last_message_; }
  static std::string flag_name(int flag);

  std::exception_ptr pending;  // an exception parked by a callback

 private:
  struct Impl;  // the SUNDIALS objects (cvodes.cpp)
  std::unique_ptr<Impl> impl_;
  std::string last_message_;
};

}  // namespace hinfcon
