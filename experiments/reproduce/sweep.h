#pragma once
// Residual-region sweeps of Theorems 2–4: one controller on the dead-zone plant, one setting
// swept over a geometric grid, the residual ‖(θ̃ᵀ, μᵀ)‖ measured as its RMS over the last quarter
// of the horizon, and its log–log slope against the swept quantity compared with the claimed
// exponent (scaling_claim).
#include <string>
#include <vector>

#include "registry.h"
#include "runs.h"

namespace hinfcon::cli::reproduce {

struct Sweep {
  std::string id;        // short name for files, answers and variants: "K", "gamma1"
  std::string axis;      // x-axis label of its panel, with units: "λ_min(K) (N m s/rad)"
  std::string x_name;    // in the measured text: "lambda_min(K)"
  double claimed = -1.0; // exponent p of the claim r ~ x^p
  std::string claim, reference;
  std::vector<double> values;  // the swept setting
  // The swept quantity the slope is fitted against, from the setting (e.g. γ ↦ γ²).
  double (*x_of)(double) = nullptr;
  // Sets the setting in the scenario table.
  void (*apply)(toml::table&, double) = nullptr;
};

struct SweepSetup {
  std::string experiment;  // registry name
  std::string controller, actuator = "deadzone";
  std::vector<Sweep> sweeps;
};

// Runs every point of every sweep (T = 10 s in quick mode, the scenario's 20 s otherwise), and
// fills the section's claims (one per sweep), its figure (one log–log panel per sweep), a table of
// the points, the scenario references and the answers.
Output run_sweeps(const Context& ctx, const SweepSetup& setup);

}  // namespace hinfcon::cli::reproduce
