#pragma once
// Residual-region sweeps of Theorems 2–4 (issue 16): one controller on the dead-zone plant, one
// setting swept over a grid. At every point the residual-region inequality ((79), (94) or its
// Section VII analogue, reports/residual.h) is integrated over the last quarter of the run and
// decided by residual_region_claim: it must hold, and the tail must be stationary (the storage it
// releases small against the d term) for the run to show the region; a transient tail is run
// again over a longer horizon before the point is called still transient. Beside the verdict the
// measured exponents of the tail RMS of ‖σ‖, ‖μ‖ and ‖d‖ against the swept quantity are reported,
// as a description, with those the inequality implies and the one the paper states.
#include <string>
#include <vector>

#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

struct Sweep {
  std::string id;        // short name for files, answers and variants: "K", "gamma1"
  std::string axis;      // x-axis label of its panel, with units: "λ_min(K) (N m s/rad)"
  std::string x_name;    // in the measured text: "lambda_min(K)"
  std::string claim, reference;
  std::vector<double> values;  // the swept setting (x is the setting itself: k of K = k I, or γ)
  // Exponents of the residual against x: those the inequality implies for the bound on ‖σ‖ and
  // on ‖μ‖ at a fixed ‖d‖ (NaN: the setting does not enter the d term's bound as a power), and
  // the one the paper states for ‖(θ̃, μ)‖ (NaN: not stated).
  double implied_sigma = NAN, implied_mu = NAN, stated = NAN;
  std::string implied_note;  // one sentence: where the implied exponents come from
  // Sets the setting in the scenario table.
  void (*apply)(toml::table&, double) = nullptr;
};

struct SweepSetup {
  std::string experiment;  // registry name
  std::string controller, actuator = "deadzone";
  std::vector<Sweep> sweeps;
};

// Runs every point of every sweep (T = 10 s in quick mode, the scenario's 20 s otherwise; a
// transient tail again at 4 T), and fills the section's claims (one per sweep, and condition 3
// along every run), its figure (one log–log panel per sweep), a table of the points, the
// scenario references and the answers.
Output run_sweeps(const Context& ctx, const SweepSetup& setup);

}  // namespace hinfcon::cli::reproduce
