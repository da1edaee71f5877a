#include "hinfcon/sim/cvodes.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cstdlib>
#include <vector>

#include "hinfcon/common/error.h"

namespace hinfcon {

struct Cvodes::Impl {
  Callbacks* cb = nullptr;
  Cvodes* self = nullptr;
  Settings settings;
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, ytmp = nullptr;
  SUNNonlinearSolver nls = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  std::vector<int> root_info, root_direction;

  ~Impl() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (nls) SUNNonlinSolFree(nls);
    if (mem) CVodeFree(&mem);
    if (ytmp) N_VDestroy(ytmp);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* I = static_cast<Impl*>(user);
    try {
      return I->cb->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    } catch (...) {
      I->self->pending = std::current_exception();
      return -1;
    }
  }
  static int roots(sunrealtype t, N_Vector y, sunrealtype* g, void* user) {
    auto* I = static_cast<Impl*>(user);
    try {
      return I->cb->roots(t, N_VGetArrayPointer(y), g);
    } catch (...) {
      I->self->pending = std::current_exception();
      return -1;
    }
  }
  static void message(int, const char* module, const char* function, char* msg, void* user) {
    static_cast<Impl*>(user)->self->last_message_ =
        std::string(module) + " " + function + ": " + msg;
  }
};

std::string Cvodes::flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'ed
  std::string s = name ? name : "unknown";
  std::free(name);
  return s;
}

namespace {
void check_flag(int flag, const char* call, double t) {
  if (flag < 0)
    throw NumericalError(std::string("CVODES ") + call + " failed", t, "",
                         "flag " + Cvodes::flag_name(flag));
}
}  // namespace

Cvodes::Cvodes(int size, double t0, const double* y0, const Settings& s, Callbacks& cb)
    : impl_(new Impl) {
  Impl& I = *impl_;
  I.cb = &cb;
  I.self = this;
  I.settings = s;
  check_flag(SUNContext_Create(nullptr, &I.ctx), "SUNContext_Create", t0);
  I.y = N_VNew_Serial(size, I.ctx);
  I.ytmp = N_VNew_Serial(size, I.ctx);
  std::copy(y0, y0 + size, N_VGetArrayPointer(I.y));
  const bool adams = s.method == IntegratorMethod::kAdams;
  I.mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, I.ctx);
  if (!I.mem) throw NumericalError("CVodeCreate failed", t0, "", "");
  check_flag(CVodeInit(I.mem, &Impl::rhs, t0, I.y), "CVodeInit", t0);
  check_flag(CVodeSetUserData(I.mem, &I), "CVodeSetUserData", t0);
  check_flag(CVodeSetErrHandlerFn(I.mem, &Impl::message, &I), "CVodeSetErrHandlerFn", t0);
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
    check_flag(CVodeRootInit(I.mem, s.num_roots, &Impl::roots), "CVodeRootInit", t0);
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
  const double* src = N_VGetArrayPointer(impl_->ytmp);
  std::copy(src, src + N_VGetLength(impl_->ytmp), y);
}

void Cvodes::flip_root_directions() {
  Impl& I = *impl_;
  check_flag(CVodeGetRootInfo(I.mem, I.root_info.data()), "CVodeGetRootInfo", 0.0);
  for (size_t k = 0; k < I.root_info.size(); ++k)
    if (I.root_info[k] != 0) I.root_direction[k] = -I.root_info[k];
  check_flag(CVodeSetRootDirection(I.mem, I.root_direction.data()), "CVodeSetRootDirection", 0.0);
}

void Cvodes::reinit(double t, const double* y) {
  if (y != N_VGetArrayPointer(impl_->y))
    std::copy(y, y + N_VGetLength(impl_->y), N_VGetArrayPointer(impl_->y));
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
