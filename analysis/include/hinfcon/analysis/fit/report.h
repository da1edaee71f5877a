#pragma once
// What `hinfcon fit` writes: the fit as JSON, the estimate as a scenario fragment (the initial
// estimate Φ̂2(0) of the adaptive laws) and a figure of data, fit and residuals (gnuplot).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/analysis/fit/backlash_fit.h"
#include "hinfcon/analysis/fit/deadzone_fit.h"

namespace hinfcon::fit {

struct Provenance {
  std::string command;  // e.g. "hinfcon fit deadzone --data runs/dz.csv --loss huber"
  std::string data;     // the data's path, or "synthetic"
  // Synthetic data: the true parameters (per joint, in the fit's order) and how they were used.
  std::optional<std::vector<Eigen::VectorXd>> truth;
  std::optional<SynthOptions> synth;
};

// JSON: per joint every parameter's estimate, standard error, initial value, bounds and
// at-bound flag (and, for synthetic data, the true value and the error in standard errors), the
// covariance, φ2 in regressor coordinates, residual statistics and the solver's report.
std::string deadzone_fit_json(const std::vector<DeadzoneFit>& fits, const Provenance& from);
std::string backlash_fit_json(const BacklashFit& fit, const Provenance& from);

// TOML: `[controller] phi2_hat0 = [...]`, the estimate in the coordinates of (56) or (61),
// per joint in order, with the physical values and standard errors as comments. The dead-zone
// fragment needs joints 1..n without gaps (throws ConfigError otherwise).
std::string deadzone_toml_fragment(const std::vector<DeadzoneFit>& fits, const Provenance& from);
std::string backlash_toml_fragment(const BacklashFit& fit, const Provenance& from);

// The figure, its format from the extension (.svg or .png): data and fit on top, residuals
// below, axes labelled with units; at most 4000 samples drawn per panel (evenly strided). The
// file appears complete or not at all (written beside the target, then renamed).
void write_deadzone_figure(const std::vector<DeadzoneSamples>& data,
                           const std::vector<DeadzoneFit>& fits, const std::string& path);
void write_backlash_figure(const BacklashSeries& data, const BacklashFit& fit,
                           const std::string& path);

}  // namespace hinfcon::fit
