#pragma once
// The range of every numeric setting, stated once. The scenario reader (with file:line), the
// command line (naming the option) and the API boundaries (SimOptions, the worst-case search)
// check against the same table, so a value is accepted or refused alike wherever it is given.
#include <string>

namespace hinfcon {

struct ValueRange {
  double lo, hi;
  bool lo_open = false;  // (lo, hi] instead of [lo, hi]
  const char* unit = "";
  bool integer = false;  // a whole number
};

// "" when x lies in r; otherwise what is wrong, e.g. "must be in (0, 1e+06] s, got -5" or
// "must be a finite number, got nan".
std::string range_problem(const ValueRange& r, double x);
// Throws ConfigError("<name>: <problem>") when x is not in r.
void check_range(const std::string& name, const ValueRange& r, double x);

namespace limits {

// A horizon beyond 1e6 s is a typo, not an experiment (the reference runs take 20-200 s).
inline constexpr ValueRange kHorizon{0.0, 1e6, true, "s"};
// CVODES in double precision: below ~1e-14 it cannot meet the tolerance (CV_TOO_MUCH_ACC), above
// 0.1 its error test controls nothing.
inline constexpr ValueRange kRtol{1e-14, 1e-1};
inline constexpr ValueRange kAtol{1e-20, 1.0};
inline constexpr ValueRange kOutputRate{0.0, 1e5, true, "samples/s"};
// Every recorded sample is a row of ~100 doubles held in memory: 2e6 rows are about 1.6 GB.
inline constexpr double kMaxSamples = 2e6;
// The sampled mode's controller period: every sample restarts the integrator (about 20 us each):
// at most 2e7 of them (some 7 minutes). The instants are found as the run goes, not listed.
inline constexpr ValueRange kControllerPeriod{1e-6, 10.0, false, "s"};
inline constexpr double kMaxControllerSamples = 2e7;
inline constexpr ValueRange kSensorBandwidth{0.0, 1e7, true, "rad/s"};
// Worker threads: beyond this no machine gains, and the system may refuse to create them.
inline constexpr ValueRange kThreads{1.0, 1024.0, false, "", true};
inline constexpr ValueRange kSeed{0.0, 9007199254740992.0, false, "", true};  // 0 .. 2^53
inline constexpr ValueRange kStarts{1.0, 1e5, false, "", true};
inline constexpr ValueRange kEvaluations{1.0, 1e9, false, "", true};
inline constexpr ValueRange kSweepPoints{2.0, 1e6, false, "", true};
// A manipulator's links: beyond these the dynamic parameters Phi1 and the boxes that scale them
// overflow or lose every digit of the small terms; no arm is near them.
inline constexpr ValueRange kLinkMass{0.0, 1e6, true, "kg"};
inline constexpr ValueRange kLinkLength{0.0, 1e3, true, "m"};
inline constexpr ValueRange kLinkInertia{0.0, 1e6, true, "kg m^2"};

}  // namespace limits

// The samples a run records, T x output_rate, within limits::kMaxSamples: "" or the problem.
std::string samples_problem(double T, double output_rate);
// The controller samples of the sampled mode, T / Ts, within limits::kMaxControllerSamples.
std::string controller_samples_problem(double T, double Ts);

}  // namespace hinfcon
