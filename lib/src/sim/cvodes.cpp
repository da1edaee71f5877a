#include "hinfcon/sim/cvodes.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <vector>

#include "sundials_glue.h"

namespace hinfcon {

namespace {
using sundials_glue::Hooks;

const sundials_glue::Library kCvodes{"CVODES", &CVodeGetReturnFlagName};

void check_flag(int flag, const char* call, double t) { kCvodes.check(flag, call, t); }
}  // namespace

// The context and the vectors y, ytmp come from sundials_glue::Vectors, freed after the rest.
struct Cvodes::Impl : sundials_glue::Vectors {
  Hooks hooks;  // the callbacks' user data
  Settings settings;
  void* mem = nullptr;
  SUNNonlinearSolver nls = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  std::vector<int> root_info, root_direction;

  ~Impl() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (nls) SUNNonlinSolFree(nls);
    if (mem) CVodeFree(&mem);
  }
};

std::string Cvodes::flag_name(int flag) { return kCvodes.flag_name(flag); }

Cvodes::Cvodes(int size, double t0, const double* y0, const Settings& s, Callbacks& cb)
    : impl_(new Impl) {
  Impl& I = *impl_;
  I.hooks = {&cb, &pending, &last_message_};
  I.settings = s;
  I.create(kCvodes, size, t0, y0);
  const bool adams = s.method == IntegratorMethod::kAdams;
  I.mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, I.ctx);
  if (!I.mem) throw NumericalError("CVodeCreate failed", t0, "", "");
  check_flag(CVodeInit(I.mem, &Hooks::rhs, t0, I.y), "CVodeInit", t0);
  check_flag(CVodeSetUserData(I.mem, &I.hooks), "CVodeSetUserData", t0);
  check_flag(CVodeSetErrHandlerFn(I.mem, &Hooks::message, &I.hooks), "CVodeSetErrHandlerFn", t0);
  check_flag(CVodeSStolerances(I.mem, s.rtol, s.atol), "CVodeSStolerances", t0);
  check_flag(CVodeSetMaxNumSteps(I.mem, s.max_steps), "CVodeSetMaxNumSteps", t0);
  check_flag(CVodeSetMinStep(I.mem, s.min_step), "CVodeSetMinStep", t0);
  check_flag(CVodeSetMaxHnilWarns(I.mem, -1), "CVodeSetMaxHnilWarns", t0);
  if (adams) {
    I.nls = SUNNonlinSol_FixedPoint(I.y, 0, I.ctx);
    check_flag(CVodeSetNonlinearSolver(I.mem, I.nls), "CVodeSetNonlinearSolver", t0);
  } else {
    I.A = SUNDenseMatrix(size, size, I.ctx);
    I.LS = SUNLinSol_Dense(I.y, I.A, I.ctx);
    check_flag(CVodeSetLinearSolver(I.mem, I.LS, I.A), "CVodeSetLinearSolver", t0);
  }
  if (s.num_roots > 0)
    check_flag(CVodeRootInit(I.mem, s.num_roots, &Hooks::roots), "CVodeRootInit", t0);
  I.root_info.assign(static_cast<size_t>(s.num_roots), 0);
  I.root_direction.assign(static_cast<size_t>(s.num_roots), 0);
}

Cvodes::~Cvodes() = default;

Integrator::Outcome Cvodes::step(double tstop, double& t) {
  check_flag(CVodeSetStopTime(impl_->mem, tstop), "CVodeSetStopTime", t);
  last_flag_ = CVode(impl_->mem, tstop, impl_->y, &t, CV_ONE_STEP);
  if (last_flag_ < 0) return Outcome::kFailed;
  if (last_flag_ == CV_TSTOP_RETURN) return Outcome::kStop;
  if (last_flag_ == CV_ROOT_RETURN) return Outcome::kRoot;
  return Outcome::kStep;
}

void Cvodes::dense_output(double t, double* y) {
  check_flag(CVodeGetDky(impl_->mem, t, 0, impl_->ytmp), "CVodeGetDky", t);
  impl_->copy_ytmp(y);
}

void Cvodes::flip_root_directions() {
  Impl& I = *impl_;
  check_flag(CVodeGetRootInfo(I.mem, I.root_info.data()), "CVodeGetRootInfo", 0.0);
  for (size_t k = 0; k < I.root_info.size(); ++k)
    if (I.root_info[k] != 0) I.root_direction[k] = -I.root_info[k];
  check_flag(CVodeSetRootDirection(I.mem, I.root_direction.data()), "CVodeSetRootDirection", 0.0);
}

void Cvodes::reinit(double t, const double* y) {
  impl_->set_y(y);
  check_flag(CVodeReInit(impl_->mem, t, impl_->y), "CVodeReInit", t);
}

double* Cvodes::y() { return N_VGetArrayPointer(impl_->y); }
const double* Cvodes::y() const { return N_VGetArrayPointer(impl_->y); }

Cvodes::Stats Cvodes::stats() const {
  Stats s;
  void* mem = impl_->mem;
  CVodeGetNumSteps(mem, &s.steps);
  CVodeGetNumRhsEvals(mem, &s.rhs_evals);
  CVodeGetNumErrTestFails(mem, &s.error_test_failures);
  CVodeGetNumNonlinSolvIters(mem, &s.nonlinear_iterations);
  CVodeGetNumNonlinSolvConvFails(mem, &s.nonlinear_failures);
  CVodeGetLastStep(mem, &s.last_step);
  return s;
}

std::string Cvodes::method_name() const {
  return impl_->settings.method == IntegratorMethod::kAdams
             ? "CVODES Adams-Moulton, fixed-point iteration"
             : "CVODES BDF, Newton with dense direct solver";
}

}  // namespace hinfcon
