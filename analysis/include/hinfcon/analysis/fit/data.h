#pragma once
// Identification data for the actuator fits: CSV files with a header row, one sample per row.
//   dead-zone (47):  joint,u,tau  (or u,tau for a single joint; joints are 1-based)
//   backlash (51):   t,u,tau      (one joint, time stamps strictly increasing)
// Column order is free and further columns are ignored; lines starting with '#' are comments.
// Every error is a ConfigError naming the source, the line and the column.
#include <cstdint>
#include <string>
#include <vector>

namespace hinfcon::fit {

struct DeadzoneSamples {
  int joint = 1;
  std::vector<double> u, tau;  // command (N m) and measured torque (N m)
};

struct BacklashSeries {
  std::vector<double> t, u, tau;  // time (s), command (N m), measured torque (N m)
};

// `source` names the data in messages (a path, or "synthetic").
std::vector<DeadzoneSamples> parse_deadzone_csv(const std::string& text, const std::string& source);
BacklashSeries parse_backlash_csv(const std::string& text, const std::string& source);
std::vector<DeadzoneSamples> read_deadzone_csv(const std::string& path);
BacklashSeries read_backlash_csv(const std::string& path);

// The CSV text that the parsers read back exactly (%.17g).
std::string deadzone_csv(const std::vector<DeadzoneSamples>& joints);
std::string backlash_csv(const BacklashSeries& series);

// Synthetic identification data from known parameters (deadzone_fit.h, backlash_fit.h).
struct SynthOptions {
  int samples = 2000;
  double noise = 0.02;    // standard deviation of the Gaussian noise on τ (N m)
  double outliers = 0.0;  // fraction of samples with a gross error (see the synth functions)
  std::uint64_t seed = 1;
  // Throws ConfigError unless samples ≥ 1, noise ≥ 0 and 0 ≤ outliers < 0.5.
  void validate() const;
};

}  // namespace hinfcon::fit
