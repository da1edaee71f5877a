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


// The defaults, from measurements on the reference scenario planar2-wall (T = 20 s, rtol 1e-8,
// atol 1e-10, -O3 SUNDIALS; RHS evaluations from summary.json, instructions with
// `valgrind --tool=callgrind --toggle-collect='hinfcon::Simulator::run(*'` on `hinfcon simulate`):
//
//   continuous, hinf2/deadzone: Simulator::run 529 M instructions with adams (10,080 RHS),
//     1,305 M with dopri5 (41,105 RHS), 2,951 M with verner6 (109,132 RHS; on the backlash
//     2.9 M RHS against dopri5's 0.56 M: ARKODE's Verner 6(5) is offered, not favoured).
//   continuous, RHS evaluations adams / dopri5: computed-torque/ideal 2,199 / 16,840; the four
//     laws on ideal 3,696–4,886 / 22,456–30,400, on the dead-zone 8,233–11,378 / 40,723–53,737,
//     on the backlash (no events; 0.2–0.33 M CVODES steps) 344,078–609,057 / 440,464–561,850.
//   sampled (Ts = 1 ms, 19,999 restarts), the four laws on ideal and dead-zone: 377,892–379,522
//     RHS with adams, 429,418–453,316 with dopri5.
//   sensor, hinf2/deadzone: 13,639 RHS with bdf, 189,927 with adams, 270,096 with dopri5.
//   Simulator::run over T = 2 s (callgrind as above, hinf2): backlash 874 M adams / 905 M dopri5;
//     sampled dead-zone 823 M adams / 889 M dopri5; sensor dead-zone 87 M bdf / 833 M adams /
//     839 M dopri5. Continuous hinf2/deadzone with bdf, T = 20 s: 672 M (9,183 RHS).
//
// Every right-hand side solves the force loop (about 21 k instructions at this code's state), so
// the evaluation count decides: CVODES Adams, with 4–7 times fewer evaluations than the explicit
// pairs on the smooth and dead-zone runs and at most 1.25 times more on the backlash, stays the
// default of the continuous and sampled modes; BDF for the stiff sensor mode. The explicit pairs
// are chosen with --method or numerics.method (a cheaper right-hand side shifts the balance: the
// explicit pair's per-step work is smaller).
IntegratorMethod default_integrator(TimeModeKind mode) {
  switch (mode) {
    case TimeModeKind::kSensor:
      return IntegratorMethod::kBdf;
    case TimeModeKind::kContinuous:
    case TimeModeKind::kSampled:
      return IntegratorMethod::kAdams;
  }
  return IntegratorMethod::kAdams;  // not reached: every mode is listed
}

std::string default_integrator_text() {
  return std::string(name_of(default_integrator(TimeModeKind::kContinuous))) +
         " (continuous mode), " + name_of(default_integrator(TimeModeKind::kSampled)) +
         " (sampled mode), " + name_of(default_integrator(TimeModeKind::kSensor)) +
         " (sensor mode)";
}

}  // namespace hinfcon
