#pragma once
// Builds the closed-loop law a run asks for from a scenario: controller × actuator.
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/control/exogenous.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/sim/closed_loop.h"

namespace hinfcon {

struct ControllerRequest {
  std::string controller = "hinf2";  // computed-torque | adaptive | adaptive-inverse | hinf1 | hinf2
  std::string actuator = "deadzone"; // ideal | deadzone | backlash
  bool allow_violation = false;      // run hinf1 with γ1² ≤ (1+α)/2 (91)
  // Exogenous disturbance channels (exogenous.h); null: none. Adaptive controllers only.
  std::shared_ptr<const ExogenousInput> exogenous = nullptr;
};

// The scenario's [disturbance] (or a --disturbance override) as an input for its robot and
// constraint; null for an empty spec.
std::shared_ptr<const ExogenousInput> make_exogenous(const DisturbanceSpec& spec,
                                                     const ScenarioSetup& setup);

std::vector<std::string> controller_names();
std::vector<std::string> actuator_names();

// The time mode comes from the scenario's numerics.mode, Ts, sensor_bandwidth.
// Throws ConfigError for an unknown name, a scenario without the actuator's parameters, or
// settings a controller cannot use.
std::unique_ptr<ClosedLoopLaw> make_controller(const Scenario& sc, const ScenarioSetup& setup,
                                               const ControllerRequest& req);

}  // namespace hinfcon
