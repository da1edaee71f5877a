#pragma once
// Empirical L² gains of one closed-loop run against the integrated inequality (96)/(107)
// (issue 7, `hinfcon gain`). From the controller's accounting columns at the horizon T:
//
//   output energy   Y = ∫₀ᵀ (q + vᵀRv) + V3(T) − V3(0)             (left side of (96)/(107))
//   channel i       W_i = ∫₀ᵀ ‖w_i‖², w_i the design's disturbance signals: hinf1 f̃ (γ1), Φ̃1
//                   (γ2), d (γ3) (96); hinf2 Φ̃1 (γ1), d (γ2) (107), with the exogenous channels
//                   counted in them (control/exogenous.h: f̃ as measured, d = d_inv + w_τ − Jᵀw_λ
//                   + d_v), and Π = ∫π_v, the velocity error's adaptation cross-power (0 without).
//   inequality      Y − Π ≤ Σ γ_i² W_i.
//   common scale    c = √(max(0, Y − Π) / Σ γ_i² W_i): the smallest factor on all γ's for which
//                   the inequality still holds on this run (c ≤ 1 ⇔ it holds).
//   empirical gain  g_i = √(max(0, Y − Π − Σ_{j≠i} γ_j² W_j) / W_i): the smallest γ_i for which it
//                   holds with the other γ's as prescribed (g_i ≤ γ_i ⇔ it holds). Because Φ̃1
//                   carries a large budget, g_i is often 0 for the other channels; the ratio
//                   √(max(0, Y − Π)/W_i) (all output charged to channel i) is given beside it.
//   exogenous       per channel ∫‖w‖² (the controller's int_w_* states) and, when a reference
//                   run without the exogenous input is given and one exogenous channel is on, the
//                   incremental gain √(max(0, (Y − Π) − Y_ref) / ∫‖w‖²).
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/control/stabilizer.h"
#include "hinfcon/scenario/scenario.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon::gain {

struct InequalityChannel {
  std::string name;  // "f_err", "phi1_err", "d"
  Signal column;     // its accounting integral, e.g. Signal::kIntD2
  double gamma = 0.0;
  double energy = 0.0;      // W_i
  double gain = 0.0;        // g_i
  double gain_alone = 0.0;  // √(max(0, Y − Π)/W_i)
};

struct ExogenousChannel {
  std::string name;  // "torque", "force", "velocity"
  std::string feeds; // which inequality channels it enters
  double gamma = 0.0;  // the γ of the d channel (torque, velocity) or of f̃ (force, hinf1)
  double energy = 0.0;
  std::optional<double> incremental_gain;
};

struct ClosedLoopGain {
  std::string controller, inequality;
  double T = 0.0;
  double output_integral = 0.0;  // ∫(q + vᵀRv)
  double storage_change = 0.0;   // V3(T) − V3(0)
  double output_energy = 0.0;    // Y
  double cross_power = 0.0;      // Π
  double weighted_energy = 0.0;  // Σ γ_i² W_i
  double scale = 0.0;            // c
  bool holds = false;            // Y − Π ≤ Σ γ_i² W_i (1 + tol) + tol
  double max_residual = 0.0;     // max_t D(t) (the inequality at every t ≤ T)
  std::vector<InequalityChannel> channels;
  std::vector<ExogenousChannel> exogenous;
};

// The inequality channels of a design with its γ's (Design::weights); throws ConfigError for a
// design without a prescribed L² gain (only hinf1 and hinf2 have one).
std::vector<InequalityChannel> inequality_channels(const Design& design);

// Relative tolerance of `holds` (integration error of the accounting states, rtol-level).
inline constexpr double kInequalityTol = 1e-7;

// Which horizon a run is scored on: kWhole needs a run that reached T; kExisting scores a run
// that stopped early (a fold of the force loop) on the solution that exists, [0, t_last] with
// t_last its last recorded sample before the stop — (96), (107) are claimed "for any finite t" on
// an existing solution (issue 16).
enum class Horizon { kWhole, kExisting };

// Evaluates a run; `reference` (the same run without exogenous input) gives the incremental gain.
// Throws ConfigError when the run lacks the accounting columns, has fewer than two samples, or
// (kWhole) stopped early.
ClosedLoopGain evaluate_gain(const Trajectory& traj, const Design& design,
                             const DisturbanceSpec& disturbance, const Trajectory* reference,
                             Horizon horizon = Horizon::kWhole);

}  // namespace hinfcon::gain
