#pragma once
// An RAII owner of one ARKODE ERKStep integration (SUNDIALS 6): an explicit embedded Runge–Kutta
// pair (Dormand–Prince 5(4) or Verner 6(5)) with ARKODE's root finding and Hermite dense output,
// behind sim/integrator.h's interface.
//
// One difference from CVODES is bridged here: ERKStep (6.4) treats a positive return of the
// right-hand side at a trial stage as unrecoverable, where CVODES retries the step with h/4 (up to
// 10 times per step). A loop solve without a root at a trial stage is such a recoverable failure
// (sim/simulator.h: approaching a fold), so step() retries it the way CVODES does: from the last
// accepted state with a quarter of the failed step, at most 10 times, never below min_step.
#include <memory>
#include <string>

#include "hinfcon/sim/integrator.h"

namespace hinfcon {

class ErkStep final : public Integrator {
 public:
  ErkStep(int size, double t0, const double* y0, const Settings& s, Callbacks& cb);
  ~ErkStep() override;

  Outcome step(double tstop, double& t) override;
  void dense_output(double t, double* y) override;
  void flip_root_directions() override;
  void reinit(double t, const double* y) override;
  double* y() override;
  const double* y() const override;
  Stats stats() const override;
  std::string method_name() const override;
  std::string failed_call() const override { return "ARKODE ERKStepEvolve"; }
  std::string failure_flag() const override { return flag_name(last_flag_); }
  static std::string flag_name(int flag);

 private:
  struct Impl;  // the SUNDIALS objects (erkstep.cpp)
  std::unique_ptr<Impl> impl_;
  int last_flag_ = 0;
};

}  // namespace hinfcon
