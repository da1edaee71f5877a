#pragma once
// An RAII owner of one CVODES integration (SUNDIALS 6): context, memory, vectors, nonlinear and
// linear solvers, freed in one place; SUNDIALS return flags turned into NumericalError in one
// place. Adams (fixed-point iteration) or BDF (Newton, dense direct solver); the interface and the
// callbacks are sim/integrator.h's.
#include <memory>
#include <string>

#include "hinfcon/sim/integrator.h"

namespace hinfcon {

class Cvodes final : public Integrator {
 public:
  Cvodes(int size, double t0, const double* y0, const Settings& s, Callbacks& cb);
  ~Cvodes() override;

  // One step towards tstop (CV_ONE_STEP with a stop time).
  Outcome step(double tstop, double& t) override;
  void dense_output(double t, double* y) override;
  void flip_root_directions() override;
  void reinit(double t, const double* y) override;
  double* y() override;
  const double* y() const override;
  Stats stats() const override;
  std::string method_name() const override;
  std::string failed_call() const override { return "CVODES CVode"; }
  std::string failure_flag() const override { return flag_name(last_flag_); }
  static std::string flag_name(int flag);

 private:
  struct Impl;  // the SUNDIALS objects (cvodes.cpp)
  std::unique_ptr<Impl> impl_;
  int last_flag_ = 0;
};

}  // namespace hinfcon
