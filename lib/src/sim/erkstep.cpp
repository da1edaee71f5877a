#include "hinfcon/sim/erkstep.h"

#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>

#include <cmath>
#include <vector>

#include "sundials_glue.h"

namespace hinfcon {

namespace {
using sundials_glue::Hooks;

// CVODES's answer to a recoverable failure of the right-hand side (cvodes.c: ETACF = 0.25,
// MXNCF = 10 per step), reproduced for ERKStep, which has none (erkstep.h).
constexpr double kRetryFactor = 0.25;
constexpr int kMaxRetries = 10;

ARKODE_ERKTableID table_of(IntegratorMethod m) {
  switch (m) {
    case IntegratorMethod::kVerner:
      return ARKODE_VERNER_8_5_6;  // 8 stages, order 6, embedded 5
    default:
      return ARKODE_DORMAND_PRINCE_7_4_5;  // 7 stages, order 5, embedded 4
  }
}

const sundials_glue::Library kArkode{"ARKODE", &ERKStepGetReturnFlagName};

void check_flag(int flag, const char* call, double t) { kArkode.check(flag, call, t); }
}  // namespace

// The context and the vectors y, ytmp come from sundials_glue::Vectors, freed after the rest.
struct ErkStep::Impl : sundials_glue::Vectors {
  Hooks hooks;  // the callbacks' user data; hooks.recoverable: the last failed
                // right-hand side asked for a smaller step
  Settings settings;
  void* mem = nullptr;
  std::vector<int> root_info, root_direction;
  double t_last = 0.0;         // the time of the last accepted state (the retries start there)
  bool init_step_set = false;  // a retry set ERKStep's initial step; cleared at the next reinit

  ~Impl() {
    if (mem) ERKStepFree(&mem);
  }
};

std::string ErkStep::flag_name(int flag) { return kArkode.flag_name(flag); }

ErkStep::ErkStep(int size, double t0, const double* y0, const Settings& s, Callbacks& cb)
    : impl_(new Impl) {
  Impl& I = *impl_;
  I.hooks = {&cb, &pending, &last_message_};
  I.settings = s;
  I.t_last = t0;
  I.create(kArkode, size, t0, y0);
  I.mem = ERKStepCreate(&Hooks::rhs, t0, I.y, I.ctx);
  if (!I.mem) throw NumericalError("ERKStepCreate failed", t0, "", "");
  check_flag(ERKStepSetUserData(I.mem, &I.hooks), "ERKStepSetUserData", t0);
  check_flag(ERKStepSetErrHandlerFn(I.mem, &Hooks::message, &I.hooks), "ERKStepSetErrHandlerFn",
             t0);
  check_flag(ERKStepSetTableNum(I.mem, table_of(s.method)), "ERKStepSetTableNum", t0);
  check_flag(ERKStepSStolerances(I.mem, s.rtol, s.atol), "ERKStepSStolerances", t0);
  check_flag(ERKStepSetMaxNumSteps(I.mem, s.max_steps), "ERKStepSetMaxNumSteps", t0);
  check_flag(ERKStepSetMinStep(I.mem, s.min_step), "ERKStepSetMinStep", t0);
  check_flag(ERKStepSetMaxHnilWarns(I.mem, -1), "ERKStepSetMaxHnilWarns", t0);
  if (s.num_roots > 0) {
    check_flag(ERKStepRootInit(I.mem, s.num_roots, &Hooks::roots), "ERKStepRootInit", t0);
    check_flag(ERKStepSetNoInactiveRootWarn(I.mem), "ERKStepSetNoInactiveRootWarn", t0);
  }
  I.root_info.assign(static_cast<size_t>(s.num_roots), 0);
  I.root_direction.assign(static_cast<size_t>(s.num_roots), 0);
}

ErkStep::~ErkStep() = default;

Integrator::Outcome ErkStep::step(double tstop, double& t) {
  Impl& I = *impl_;
  check_flag(ERKStepSetStopTime(I.mem, tstop), "ERKStepSetStopTime", t);
  for (int retry = 0;; ++retry) {
    I.hooks.recoverable = false;
    last_flag_ = ERKStepEvolve(I.mem, tstop, I.y, &t, ARK_ONE_STEP);
    if (last_flag_ != ARK_UNREC_RHSFUNC_ERR || !I.hooks.recoverable || retry == kMaxRetries) break;
    // A trial stage failed recoverably: ERKStepEvolve left the last accepted state in y.
    double h = 0.0;
    check_flag(ERKStepGetCurrentStep(I.mem, &h), "ERKStepGetCurrentStep", I.t_last);
    const double h_retry = kRetryFactor * h;
    if (std::abs(h_retry) < I.settings.min_step) break;
    t = I.t_last;
    check_flag(ERKStepReset(I.mem, I.t_last, I.y), "ERKStepReset", I.t_last);
    check_flag(ERKStepSetInitStep(I.mem, h_retry), "ERKStepSetInitStep", I.t_last);
    check_flag(ERKStepSetStopTime(I.mem, tstop), "ERKStepSetStopTime", I.t_last);
    I.init_step_set = true;
  }
  if (last_flag_ < 0) {
    t = I.t_last;  // as CVODES: the time of the last accepted state (ARKODE gives the stage's)
    return Outcome::kFailed;
  }
  I.t_last = t;
  if (last_flag_ == ARK_TSTOP_RETURN) return Outcome::kStop;
  if (last_flag_ == ARK_ROOT_RETURN) return Outcome::kRoot;
  return Outcome::kStep;
}

void ErkStep::dense_output(double t, double* y) {
  check_flag(ERKStepGetDky(impl_->mem, t, 0, impl_->ytmp), "ERKStepGetDky", t);
  impl_->copy_ytmp(y);
}

void ErkStep::flip_root_directions() {
  Impl& I = *impl_;
  check_flag(ERKStepGetRootInfo(I.mem, I.root_info.data()), "ERKStepGetRootInfo", I.t_last);
  for (size_t k = 0; k < I.root_info.size(); ++k)
    if (I.root_info[k] != 0) I.root_direction[k] = -I.root_info[k];
  check_flag(ERKStepSetRootDirection(I.mem, I.root_direction.data()), "ERKStepSetRootDirection",
             I.t_last);
}

void ErkStep::reinit(double t, const double* y) {
  Impl& I = *impl_;
  I.set_y(y);
  if (I.init_step_set) {
    check_flag(ERKStepSetInitStep(I.mem, 0.0), "ERKStepSetInitStep", t);  // estimated again
    I.init_step_set = false;
  }
  check_flag(ERKStepReInit(I.mem, &Hooks::rhs, t, I.y), "ERKStepReInit", t);
  I.t_last = t;
}

double* ErkStep::y() { return N_VGetArrayPointer(impl_->y); }
const double* ErkStep::y() const { return N_VGetArrayPointer(impl_->y); }

Integrator::Stats ErkStep::stats() const {
  Stats s;
  void* mem = impl_->mem;
  ERKStepGetNumSteps(mem, &s.steps);
  ERKStepGetNumRhsEvals(mem, &s.rhs_evals);
  ERKStepGetNumErrTestFails(mem, &s.error_test_failures);
  ERKStepGetLastStep(mem, &s.last_step);
  return s;
}

std::string ErkStep::method_name() const {
  return impl_->settings.method == IntegratorMethod::kVerner
             ? "ARKODE ERKStep, Verner 6(5) (8 stages)"
             : "ARKODE ERKStep, Dormand-Prince 5(4) (7 stages)";
}

}  // namespace hinfcon
