#pragma once
// The closed sets of choices a run is made of, as enums with one name table each: the names a
// user types (scenario files, command-line options) are parsed here, at the boundary, and printed
// from here; inside lib/ and analysis/ a choice is an enum (or a design object), never a string.
#include <array>
#include <string>
#include <utility>
#include <vector>

namespace hinfcon {

// The paper's controllers (Sections III, V, VI, VII) and the model-based baseline.
enum class ControllerKind { kComputedTorque, kAdaptive, kAdaptiveInverse, kHinf1, kHinf2 };
// The plant's input nonlinearity: τ = u, the dead-zone (47) or the backlash (51).
enum class ActuatorKind { kIdeal, kDeadzone, kBacklash };
// How the controller meets the plant in time (modes/: continuous, sampled, sensor).
enum class TimeModeKind { kContinuous, kSampled, kSensor };
// Sampled mode: the force a sample measures (modes/sampled.h).
enum class SampleForce { kSolved, kHeld };
// The integrator of a run (sim/integrator.h): CVODES Adams or BDF, or an explicit embedded
// Runge–Kutta pair of ARKODE's ERKStep (Dormand–Prince 5(4), Verner 6(5)).
enum class IntegratorMethod { kAdams, kBdf, kDormandPrince, kVerner };

// The name table of an enum E: Kinds<E>::table lists every value with its name, Kinds<E>::what
// says what the values are ("controller", …) for messages.
template <class E>
struct Kinds;

// HINFCON_DEFINE_KINDS(E, "what", count, {E::kA, "a"}, …) defines the table (also used by the
// headers that own other choices: control/exogenous.h).
#define HINFCON_DEFINE_KINDS(E, WHAT, N, ...)                                \
  template <>                                                                \
  struct Kinds<E> {                                                          \
    static constexpr const char* what = WHAT;                                \
    static constexpr std::array<std::pair<E, const char*>, N> table{{__VA_ARGS__}}; \
  }

HINFCON_DEFINE_KINDS(ControllerKind, "controller", 5, {ControllerKind::kComputedTorque, "computed-torque"},
              {ControllerKind::kAdaptive, "adaptive"},
              {ControllerKind::kAdaptiveInverse, "adaptive-inverse"},
              {ControllerKind::kHinf1, "hinf1"}, {ControllerKind::kHinf2, "hinf2"});
HINFCON_DEFINE_KINDS(ActuatorKind, "actuator", 3, {ActuatorKind::kIdeal, "ideal"},
              {ActuatorKind::kDeadzone, "deadzone"}, {ActuatorKind::kBacklash, "backlash"});
HINFCON_DEFINE_KINDS(TimeModeKind, "time mode", 3, {TimeModeKind::kContinuous, "continuous"},
              {TimeModeKind::kSampled, "sampled"}, {TimeModeKind::kSensor, "sensor"});
HINFCON_DEFINE_KINDS(SampleForce, "sample force", 2, {SampleForce::kSolved, "solved"},
              {SampleForce::kHeld, "held"});
HINFCON_DEFINE_KINDS(IntegratorMethod, "integrator method", 4, {IntegratorMethod::kAdams, "adams"},
              {IntegratorMethod::kBdf, "bdf"}, {IntegratorMethod::kDormandPrince, "dopri5"},
              {IntegratorMethod::kVerner, "verner6"});
#undef HINFCON_KINDS

// The name of a value ("hinf2").
template <class E>
const char* name_of(E value) {
  for (const auto& [v, name] : Kinds<E>::table)
    if (v == value) return name;
  return "?";
}

// Every name, in table order.
template <class E>
std::vector<std::string> names_of() {
  std::vector<std::string> out;
  for (const auto& entry : Kinds<E>::table) out.push_back(entry.second);
  return out;
}

// "a, b, c".
std::string join_names(const std::vector<std::string>& names);

// Throws ConfigError("<where>: unknown <what> '<name>' (known: a, b, c)").
[[noreturn]] void throw_unknown_kind(const std::string& where, const char* what,
                                     const std::string& name,
                                     const std::vector<std::string>& known);

// The value named `name` into `out`; false for an unknown name.
template <class E>
bool lookup_kind(const std::string& name, E& out) {
  for (const auto& [v, n] : Kinds<E>::table)
    if (name == n) {
      out = v;
      return true;
    }
  return false;
}

// The value named `name`; an unknown name is a ConfigError naming `where`.
template <class E>
E parse_kind(const std::string& name, const std::string& where) {
  E out{};
  if (!lookup_kind(name, out)) throw_unknown_kind(where, Kinds<E>::what, name, names_of<E>());
  return out;
}

}  // namespace hinfcon
