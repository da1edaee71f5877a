#pragma once
// Builds the closed loop a run asks for from a scenario: the true plant with the requested
// actuator, the controller (with the scenario's time mode) and the exogenous input.
#include <memory>
#include <string>
#include <vector>

#include "hinfcon/common/kinds.h"
#include "hinfcon/control/exogenous.h"
#include "hinfcon/control/stabilizer.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon {

struct ControllerRequest {
  ControllerKind controller = ControllerKind::kHinf2;
  ActuatorKind actuator = ActuatorKind::kDeadzone;
  bool allow_violation = false;  // run hinf1 with γ1² ≤ (1+α)/2 (91)
  // Exogenous disturbance channels (exogenous.h); null: none. Adaptive controllers only.
  std::shared_ptr<const ExogenousInput> exogenous = nullptr;

  ControllerRequest() = default;
  ControllerRequest(ControllerKind c, ActuatorKind a, bool allow = false,
                    std::shared_ptr<const ExogenousInput> exo = nullptr)
      : controller(c), actuator(a), allow_violation(allow), exogenous(std::move(exo)) {}
  // By the names a user types (--controller, --actuator); an unknown name is a ConfigError.
  ControllerRequest(const std::string& c, const std::string& a, bool allow = false,
                    std::shared_ptr<const ExogenousInput> exo = nullptr)
      : ControllerRequest(parse_kind<ControllerKind>(c, "--controller"),
                          parse_kind<ActuatorKind>(a, "--actuator"), allow, std::move(exo)) {}
};

// The scenario's [disturbance] (or a --disturbance override) as an input for its robot and
// constraint; null for an empty spec.
std::shared_ptr<const ExogenousInput> make_exogenous(const DisturbanceSpec& spec,
                                                     const ScenarioSetup& setup);

inline std::vector<std::string> controller_names() { return names_of<ControllerKind>(); }
inline std::vector<std::string> actuator_names() { return names_of<ActuatorKind>(); }

// The section design of a paper controller with the scenario's gains; ConfigError for
// computed-torque (no section) or gains that do not fit.
std::unique_ptr<Design> make_design(const ControllerSpec& spec, ControllerKind kind,
                                    bool allow_violation = false);

// The scenario's true actuator of the requested kind. ConfigError when the scenario has no such
// section.
Actuator make_actuator(const Scenario& sc, ActuatorKind kind, int joints);

// The robot model a paper law's regressor Ω1 and estimate Φ̂1 are written in: the scenario's robot
// for controller.parameters = "full", its BaseParameterModel (robot/base_parameters.h) for
// "base"; unset, full for planar2 (the closed-form five-parameter regressor is minimal) and base
// for a serial chain (whose ten parameters per link have unidentifiable directions).
std::shared_ptr<const RobotModel> law_robot(const Scenario& sc, const ScenarioSetup& setup);

// The closed loop of a request. The time mode comes from the scenario's numerics.mode, Ts,
// sensor_bandwidth, sample_force. Throws ConfigError for a scenario without the actuator's
// parameters, or settings a controller cannot use.
ClosedLoopSpec make_closed_loop(const Scenario& sc, const ScenarioSetup& setup,
                                const ControllerRequest& req);

}  // namespace hinfcon
