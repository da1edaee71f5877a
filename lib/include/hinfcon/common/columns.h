#pragma once
// The typed schema of a run's recorded signals: every signal the paper names has one entry in
// the catalogue below (its column name and unit); a trajectory's Columns says which signals a run
// holds, with how many components, in which columns. Analyses ask for Signal::kEnergyBalance, not
// for the text "energy_balance"; the names exist for the CSV header and for readers of it.
// A vector signal has columns name1 … nameK (1-based); a scalar signal has the column name.
#include <string>
#include <vector>

namespace hinfcon {

enum class Signal {
  // the plant (sim/simulator.h)
  kTime, kTheta, kThetaDot, kThetaDdot, kLambda, kForce, kTau, kPsi, kPsiDot,
  kLoopResidual, kLoopIterations, kLoopSlope, kLoopRoots,
  // the laws (control/)
  kThetaDesired, kThetaError, kS, kSigma, kMu, kLambdaDesired, kForceError, kU, kTauDesired, kV,
  kPhi1Hat, kPhi2Hat, kHoldError, kSensorForce, kSensorError, kQ, kVRv,
  kCondition3,  // λ_min((1+α)I + κM(θ; Φ̂1)), Theorem 1's condition 3 at the estimate
  // the accounting of the paper's laws along the true closed loop (sim/accounting.h)
  kD, kPhi1Error, kPhi2Error, kV0, kStorage, kIntForceError2, kIntPhi1Error2, kIntD2, kIntZ2,
  kEnergyBalance, kDissipationResidual,
  // the exogenous channels (control/exogenous.h)
  kWTau, kWForce, kWVel, kIntWTau2, kIntWForce2, kIntWVel2, kIntPiVel,
};

struct SignalInfo {
  Signal signal;
  const char* name;  // column name (scalar) or its stem (vector)
  bool vector;
  const char* unit;
};

// The catalogue entry of a signal.
const SignalInfo& signal_info(Signal s);

class Columns {
 public:
  // Appends `count` columns for s (a scalar signal: count 1). Adding a signal twice is a bug.
  void add(Signal s, int count = 1);
  bool has(Signal s) const;
  // Components of s (0 when absent).
  int size(Signal s) const;
  // The column of component k (0-based) of s; throws ConfigError when s is absent or k out of
  // range, naming the column.
  int index(Signal s, int k = 0) const;
  // The signal and component of a column name ("lambda_d1"); false when no column has that name.
  bool find(const std::string& name, Signal& s, int& k) const;
  int count() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }

 private:
  struct Entry {
    Signal signal;
    int first, size;
  };
  std::vector<Entry> entries_;
  std::vector<std::string> names_;
};

}  // namespace hinfcon
