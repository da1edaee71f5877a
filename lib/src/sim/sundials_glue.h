#pragma once
// What the two SUNDIALS wrappers (sim/cvodes.cpp, sim/erkstep.cpp) share, internal to the library:
// a library's return flags turned into names and into NumericalError in one place, the context and
// the two serial vectors of one integration, and the C trampolines that call the Integrator's
// callbacks. An exception thrown by a callback is parked in Integrator::pending and the library
// is told to stop (-1): it must not cross the C code (sim/integrator.h).
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <string>

#include "hinfcon/common/error.h"
#include "hinfcon/sim/integrator.h"

namespace hinfcon::sundials_glue {

// A SUNDIALS solver library as the messages name it, with its flag-name function
// (CVodeGetReturnFlagName, ERKStepGetReturnFlagName: a malloc'ed string).
struct Library {
  const char* name;  // "CVODES", "ARKODE"
  char* (*flag_name_of)(long int flag);

  std::string flag_name(int flag) const {
    char* n = flag_name_of(flag);
    std::string s = n ? n : "unknown";
    std::free(n);
    return s;
  }
  // A negative flag of `call` at time t: "CVODES CVodeInit failed" with the flag's name.
  void check(int flag, const char* call, double t) const {
    if (flag < 0)
      throw NumericalError(std::string(name) + " " + call + " failed", t, "",
                           "flag " + flag_name(flag));
  }
};

// The user data of every callback: the run's callbacks and where their failures go.
struct Hooks {
  Integrator::Callbacks* cb = nullptr;
  std::exception_ptr* pending = nullptr;  // the integrator's Integrator::pending
  std::string* last_message = nullptr;    // the integrator's last library message
  bool recoverable = false;               // the last right-hand side returned > 0

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* H = static_cast<Hooks*>(user);
    try {
      const int r = H->cb->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
      if (r > 0) H->recoverable = true;
      return r;
    } catch (...) {
      *H->pending = std::current_exception();
      return -1;
    }
  }
  static int roots(sunrealtype t, N_Vector y, sunrealtype* g, void* user) {
    auto* H = static_cast<Hooks*>(user);
    try {
      return H->cb->roots(t, N_VGetArrayPointer(y), g);
    } catch (...) {
      *H->pending = std::current_exception();
      return -1;
    }
  }
  // The library's error handler (CVodeSetErrHandlerFn, ERKStepSetErrHandlerFn): the last message.
  static void message(int, const char* module, const char* function, char* msg, void* user) {
    *static_cast<Hooks*>(user)->last_message = std::string(module) + " " + function + ": " + msg;
  }
};

// The context and the state vector y (holding y0) with a scratch vector of the same size, freed
// in reverse order. A wrapper's own SUNDIALS objects, which use them, are freed before (the
// wrapper's destructor runs before this base's).
struct Vectors {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, ytmp = nullptr;

  void create(const Library& lib, int size, double t0, const double* y0) {
    lib.check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create", t0);
    y = N_VNew_Serial(size, ctx);
    ytmp = N_VNew_Serial(size, ctx);
    std::copy(y0, y0 + size, N_VGetArrayPointer(y));
  }
  ~Vectors() {
    if (ytmp) N_VDestroy(ytmp);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
  // y = values, unless values is y's own storage (a restart from Integrator::y()).
  void set_y(const double* values) {
    if (values != N_VGetArrayPointer(y))
      std::copy(values, values + N_VGetLength(y), N_VGetArrayPointer(y));
  }
  // out = ytmp (where the dense output was written).
  void copy_ytmp(double* out) const {
    const double* src = N_VGetArrayPointer(ytmp);
    std::copy(src, src + N_VGetLength(ytmp), out);
  }
};

}  // namespace hinfcon::sundials_glue
