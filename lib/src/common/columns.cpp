#include "hinfcon/common/columns.h"

#include <array>
#include <cassert>

#include "hinfcon/common/error.h"

namespace hinfcon {

namespace {

constexpr std::array<SignalInfo, 49> kCatalogue{{
    {Signal::kTime, "t", false, "s"},
    {Signal::kTheta, "theta", true, "rad"},
    {Signal::kThetaDot, "theta_dot", true, "rad/s"},
    {Signal::kThetaDdot, "theta_ddot", true, "rad/s^2"},
    {Signal::kLambda, "lambda", true, "N"},
    {Signal::kForce, "f", true, "N m"},
    {Signal::kTau, "tau", true, "N m"},
    {Signal::kPsi, "psi", true, "m"},
    {Signal::kPsiDot, "psi_dot", true, "m/s"},
    {Signal::kLoopResidual, "loop_residual", false, "N"},
    {Signal::kLoopIterations, "loop_iterations", false, "1"},
    {Signal::kLoopSlope, "loop_slope", false, "1"},
    {Signal::kLoopRoots, "loop_roots", false, "1"},
    {Signal::kThetaDesired, "theta_d", true, "rad"},
    {Signal::kThetaError, "theta_err", true, "rad"},
    {Signal::kS, "s", true, "rad/s"},
    {Signal::kSigma, "sigma", true, "rad/s"},
    {Signal::kMu, "mu", true, "rad/s"},
    {Signal::kLambdaDesired, "lambda_d", true, "N"},
    {Signal::kForceError, "f_err", true, "N m"},
    {Signal::kU, "u", true, "N m"},
    {Signal::kTauDesired, "tau_d", true, "N m"},
    {Signal::kV, "v", true, "N m"},
    {Signal::kPhi1Hat, "phi1_hat", true, "SI"},
    {Signal::kPhi2Hat, "phi2_hat", true, "SI"},
    {Signal::kHoldError, "hold_err", true, "N m"},
    {Signal::kSensorForce, "f_m", true, "N m"},
    {Signal::kSensorError, "sensor_err", true, "N m"},
    {Signal::kQ, "q", false, "W"},
    {Signal::kVRv, "vRv", false, "W"},
    {Signal::kCondition3, "condition3", false, "SI"},
    {Signal::kD, "d", true, "N m"},
    {Signal::kPhi1Error, "phi1_err", true, "SI"},
    {Signal::kPhi2Error, "phi2_err", true, "SI"},
    {Signal::kV0, "V0", false, "J"},
    {Signal::kStorage, "storage", false, "J"},
    {Signal::kIntForceError2, "int_f_err2", false, "N^2 m^2 s"},
    {Signal::kIntPhi1Error2, "int_phi1_err2", false, "SI"},
    {Signal::kIntD2, "int_d2", false, "N^2 m^2 s"},
    {Signal::kIntZ2, "int_z2", false, "J"},
    {Signal::kEnergyBalance, "energy_balance", false, "J"},
    {Signal::kDissipationResidual, "dissipation_residual", false, "J"},
    {Signal::kWTau, "w_tau", true, "N m"},
    {Signal::kWForce, "w_force", true, "N"},
    {Signal::kWVel, "w_vel", true, "rad/s"},
    {Signal::kIntWTau2, "int_w_tau2", false, "N^2 m^2 s"},
    {Signal::kIntWForce2, "int_w_force2", false, "N^2 s"},
    {Signal::kIntWVel2, "int_w_vel2", false, "rad^2/s"},
    {Signal::kIntPiVel, "int_pi_vel", false, "J"},
}};
static_assert(kCatalogue.size() == static_cast<size_t>(Signal::kIntPiVel) + 1,
              "one catalogue entry per Signal, in enum order");

}  // namespace

const SignalInfo& signal_info(Signal s) {
  const SignalInfo& info = kCatalogue[static_cast<size_t>(s)];
  assert(info.signal == s);  // the catalogue is in enum order
  return info;
}

void Columns::add(Signal s, int count) {
  assert(!has(s));
  const SignalInfo& info = signal_info(s);
  assert(info.vector || count == 1);
  entries_.push_back({s, static_cast<int>(names_.size()), count});
  for (int k = 0; k < count; ++k)
    names_.push_back(info.vector ? info.name + std::to_string(k + 1) : std::string(info.name));
}

bool Columns::has(Signal s) const { return size(s) > 0; }

int Columns::size(Signal s) const {
  for (const Entry& e : entries_)
    if (e.signal == s) return e.size;
  return 0;
}

int Columns::index(Signal s, int k) const {
  for (const Entry& e : entries_)
    if (e.signal == s && k >= 0 && k < e.size) return e.first + k;
  const SignalInfo& info = signal_info(s);
  throw ConfigError("trajectory has no column '" +
                    (info.vector ? info.name + std::to_string(k + 1) : std::string(info.name)) +
                    "'");
}

bool Columns::find(const std::string& name, Signal& s, int& k) const {
  for (const Entry& e : entries_)
    for (int j = 0; j < e.size; ++j)
      if (names_[e.first + j] == name) {
        s = e.signal;
        k = j;
        return true;
      }
  return false;
}

}  // namespace hinfcon
