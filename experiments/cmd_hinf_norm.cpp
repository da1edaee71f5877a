// hinfcon hinf-norm: the H∞ norm of a linear system file and its peak frequency, by
// Hamiltonian-matrix bisection (analysis/include/hinfcon/analysis/gain/hinf_norm.h).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "common_options.h"
#include "hinfcon/analysis/gain/hinf_norm.h"
#include "hinfcon/analysis/gain/linear_system.h"

namespace hinfcon::cli {

namespace {

struct HinfNormArgs {
  std::string linear;
  double tol = 1e-10;
};

void run_hinf_norm(const HinfNormArgs& a) {
  const gain::LinearSystem sys = gain::read_linear_system(a.linear);
  const gain::HinfNorm r = gain::hinf_norm(sys, {a.tol, 100});
  std::printf("H-infinity norm: %.12g in [%.15g, %.15g] (%d Hamiltonian eigenvalue problems)\n",
              r.norm, r.lower, r.upper, r.iterations);
  if (std::isinf(r.peak_frequency))
    std::printf("peak frequency: infinite (the norm is sigma_max(D))\n");
  else
    std::printf("peak frequency: %.10g rad/s\n", r.peak_frequency);
}

}  // namespace

void register_hinf_norm(CLI::App& app) {
  auto args = std::make_shared<HinfNormArgs>();
  CLI::App* cmd = app.add_subcommand(
      "hinf-norm",
      "Print the H-infinity norm of a linear system file (TOML: A, B, C, optional D) and its peak "
      "frequency.");
  cmd->add_option("--linear", args->linear, "Linear system file")->required();
  cmd->add_option("--tol", args->tol, "Relative accuracy")
      ->capture_default_str()
      ->check(in_range(ValueRange{1e-15, 0.5}));
  cmd->callback([args]() { run_hinf_norm(*args); });
}

}  // namespace hinfcon::cli
