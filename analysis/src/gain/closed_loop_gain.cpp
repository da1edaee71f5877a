#include "hinfcon/analysis/gain/closed_loop_gain.h"

#include <algorithm>
#include <cmath>

#include "hinfcon/common/error.h"

namespace hinfcon::gain {

std::vector<InequalityChannel> inequality_channels(const std::string& controller,
                                                   const ControllerSpec& spec) {
  if (controller == "hinf1") {
    check_size("controller.gamma_hinf1", 3, spec.gamma_hinf1.size());
    return {{"f_err", "int_f_err2", spec.gamma_hinf1[0]},      // (96): γ1 f̃
            {"phi1_err", "int_phi1_err2", spec.gamma_hinf1[1]},  // γ2 Φ̃1
            {"d", "int_d2", spec.gamma_hinf1[2]}};               // γ3 d
  }
  if (controller == "hinf2") {
    check_size("controller.gamma_hinf2", 2, spec.gamma_hinf2.size());
    return {{"phi1_err", "int_phi1_err2", spec.gamma_hinf2[0]},  // (107): γ1 Φ̃1
            {"d", "int_d2", spec.gamma_hinf2[1]}};               // γ2 d
  }
  throw ConfigError("--controller: " + controller +
                    " prescribes no L2 gain; the gain analysis needs hinf1 (96) or hinf2 (107)");
}

namespace {

double output_minus_cross(const Trajectory& t, double* Z, double* dV, double* Pi) {
  const auto& first = t.rows.front();
  const auto& last = t.rows.back();
  const int cs = t.column("storage");
  *Z = last[t.column("int_z2")];
  *dV = last[cs] - first[cs];
  *Pi = 0.0;
  for (size_t i = 0; i < t.names.size(); ++i)
    if (t.names[i] == "int_pi_vel") *Pi = last[i];
  return *Z + *dV - *Pi;
}

void check_run(const Trajectory& t, const char* what) {
  if (t.rows.empty()) throw ConfigError(std::string(what) + ": the run has no samples");
  if (t.stopped_early)
    throw ConfigError(std::string(what) + ": the run stopped early at t = " +
                      std::to_string(t.stop_time) + " s (" + t.stop_message +
                      "); no gain over the horizon");
}

}  // namespace

ClosedLoopGain evaluate_gain(const Trajectory& traj, const std::string& controller,
                             const ControllerSpec& spec, const DisturbanceSpec& disturbance,
                             const Trajectory* reference) {
  check_run(traj, "gain");
  ClosedLoopGain g;
  g.controller = controller;
  g.inequality = controller == "hinf1" ? "(96)" : "(107)";
  g.channels = inequality_channels(controller, spec);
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
  g.max_residual = -1e300;
  for (double v : traj.series("dissipation_residual")) g.max_residual = std::max(g.max_residual, v);

  // Exogenous channels: which inequality channel each feeds (control/exogenous.h).
  const double gamma_d = g.channels.back().gamma;
  const double gamma_f = controller == "hinf1" ? g.channels.front().gamma : gamma_d;
  bool on[kNumExoChannels] = {false, false, false};
  for (const auto& t : disturbance.terms) on[static_cast<int>(t.channel)] = true;
  const char* cols[kNumExoChannels] = {"int_w_tau2", "int_w_force2", "int_w_vel2"};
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
      e.feeds = controller == "hinf1" ? "f_err (measured) and d (-J^T w)" : "d (-J^T w)";
      e.gamma = gamma_f;
    } else {
      e.feeds = "d (equivalent torque) and the cross-power Pi";
      e.gamma = gamma_d;
    }
    if (reference && n_on == 1 && e.energy > 0.0) {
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
