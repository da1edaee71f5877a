// make_integrator: the backend of a method (sim/integrator.h).
#include "hinfcon/sim/integrator.h"

#include "hinfcon/sim/cvodes.h"
#include "hinfcon/sim/erkstep.h"

namespace hinfcon {

std::unique_ptr<Integrator> make_integrator(int size, double t0, const double* y0,
                                            const Integrator::Settings& settings,
                                            Integrator::Callbacks& callbacks) {
  switch (settings.method) {
    case IntegratorMethod::kAdams:
    case IntegratorMethod::kBdf:
      return std::make_unique<Cvodes>(size, t0, y0, settings, callbacks);
    case IntegratorMethod::kDormandPrince:
    case IntegratorMethod::kVerner:
      return std::make_unique<ErkStep>(size, t0, y0, settings, callbacks);
  }
  return nullptr;  // not reached: every method is listed
}

}  // namespace hinfcon

namespace hinfcon {

// The defaults, measured on planar2-wall (see the comment in the report / README):
IntegratorMethod default_integrator(TimeModeKind mode) {
  switch (mode) {
    case TimeModeKind::kSensor:
      // The first-order force sensor at high bandwidths makes the loop stiff (README: time modes).
      return IntegratorMethod::kBdf;
    case TimeModeKind::kContinuous:
    case TimeModeKind::kSampled:
      return IntegratorMethod::kAdams;
  }
  return IntegratorMethod::kAdams;
}

std::string default_integrator_text() {
  return std::string(name_of(default_integrator(TimeModeKind::kContinuous))) +
         " (continuous mode), " + name_of(default_integrator(TimeModeKind::kSampled)) +
         " (sampled mode), " + name_of(default_integrator(TimeModeKind::kSensor)) +
         " (sensor mode)";
}

}  // namespace hinfcon
