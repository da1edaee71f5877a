#include "hinfcon/analysis/gain/closed_loop_gain.h"

#include <algorithm>
#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon::gain {

std::vector<InequalityChannel> inequality_channels(const Design& design) {
  const Weights w = design.weights();
  std::vector<InequalityChannel> out;
  if (w.f_err) out.push_back({"f_err", Signal::kIntForceError2, *w.f_err});   // (96): γ1 f̃
  if (w.phi1) out.push_back({"phi1_err", Signal::kIntPhi1Error2, *w.phi1});  // γ2 (96), γ1 (107)
  if (w.d) out.push_back({"d", Signal::kIntD2, *w.d});                       // γ3 (96), γ2 (107)
  if (out.empty())
    throw ConfigError("--controller: " + design.name() +
                      " prescribes no L2 gain; the gain analysis needs hinf1 (96) or hinf2 (107)");
  return out;
}

namespace {

double output_minus_cross(const Trajectory& t, double* Z, double* dV, double* Pi) {
  const auto& first = t.rows.front();
  const auto& last = t.rows.back();
  const int cs = t.column(Signal::kStorage);
  *Z = last[t.column(Signal::kIntZ2)];
  *dV = last[cs] - first[cs];
  *Pi = t.has(Signal::kIntPiVel) ? last[t.column(Signal::kIntPiVel)] : 0.0;
  return *Z + *dV - *Pi;
}

void check_run(const Trajectory& t, const char* what, Horizon horizon = Horizon::kWhole) {
  if (t.rows.empty()) throw ConfigError(std::string(what) + ": the run has no samples");
  if (horizon == Horizon::kExisting && t.rows.size() < 2)
    throw ConfigError(std::string(what) + ": the run stopped at t = " +
                      std::to_string(t.stop_time) + " s before its second sample; no horizon");
  if (t.stopped_early && horizon == Horizon::kWhole)
    throw ConfigError(std::string(what) + ": the run stopped early at t = " +
                      std::to_string(t.stop_time) + " s (" + t.stop_message +
                      "); no gain over the horizon");
}

}  // namespace

ClosedLoopGain evaluate_gain(const Trajectory& traj, const Design& design,
                             const DisturbanceSpec& disturbance, const Trajectory* reference,
                             Horizon horizon) {
  check_run(traj, "gain", horizon);
  ClosedLoopGain g;
  g.controller = design.name();
  g.inequality = design.inequality();
  g.channels = inequality_channels(design);
  g.T = traj.rows.back()[0] - traj.rows.front()[0];
  const double net = output_minus_cross(traj, &g.output_integral, &g.storage_change, &g.cross_power);
  g.output_energy = g.output_integral + g.storage_change;
  const auto& last = traj.rows.back();
  for (auto& c : g.channels) {
    c.energy = last[traj.column(c.column)];
    g.weighted_energy += c.gamma * c.gamma * c.energy;
  }
  g.scale = g.weighted_energy > 0.0 ? std::sqrt(std::max(0.0, net) / g.weighted_energy) : 0.0;
  g.holds = net <= g.weighted_energy * (1.0 + kInequalityTol) + kInequalityTol;
  for (auto& c : g.channels) {
    const double others = g.weighted_energy - c.gamma * c.gamma * c.energy;
    c.gain = c.energy > 0.0 ? std::sqrt(std::max(0.0, net - others) / c.energy) : 0.0;
    c.gain_alone = c.energy > 0.0 ? std::sqrt(std::max(0.0, net) / c.energy) : 0.0;
  }
  g.max_residual = std::max(-1e300, traj.max(Signal::kDissipationResidual));

  // Exogenous channels: which inequality channel each feeds (control/exogenous.h).
  const Weights weights = design.weights();
  const double gamma_d = g.channels.back().gamma;
  const double gamma_f = weights.f_err.value_or(gamma_d);
  bool on[kNumExoChannels] = {false, false, false};
  for (const auto& t : disturbance.terms) on[static_cast<int>(t.channel)] = true;
  const Signal cols[kNumExoChannels] = {Signal::kIntWTau2, Signal::kIntWForce2,
                                        Signal::kIntWVel2};
  int n_on = 0;
  for (int c = 0; c < kNumExoChannels; ++c) n_on += on[c] ? 1 : 0;
  for (int c = 0; c < kNumExoChannels; ++c) {
    if (!on[c]) continue;
    ExogenousChannel e;
    e.name = exo_channel_name(static_cast<ExoChannel>(c));
    e.energy = last[traj.column(cols[c])];
    if (c == 0) {
      e.feeds = "d (tau = N(u) + w)";
      e.gamma = gamma_d;
    } else if (c == 1) {
      e.feeds = weights.f_err ? "f_err (measured) and d (-J^T w)" : "d (-J^T w)";
      e.gamma = gamma_f;
    } else {
      e.feeds = "d (equivalent torque) and the cross-power Pi";
      e.gamma = gamma_d;
    }
    // (a truncated run has no reference over the same horizon: no incremental gain)
    if (reference && !traj.stopped_early && n_on == 1 && e.energy > 0.0) {
      check_run(*reference, "gain (reference run)");
      double z, dv, pi;
      const double ref = output_minus_cross(*reference, &z, &dv, &pi);
      e.incremental_gain = std::sqrt(std::max(0.0, net - ref) / e.energy);
    }
    g.exogenous.push_back(e);
  }
  return g;
}

}  // namespace hinfcon::gain
