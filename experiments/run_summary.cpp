#include "run_summary.h"

#include <cmath>
#include <cstdio>

namespace hinfcon::cli {

nlohmann::json stop_json(const StopInfo& s) {
  nlohmann::json j;
  j["kind"] = name_of(s.kind);
  j["time"] = s.time;
  j["certified"] = s.certified;
  j["evidence"] = s.evidence;
  if (!std::isnan(s.jump)) j["jump"] = s.jump;
  if (!std::isnan(s.t_star)) j["t_star"] = s.t_star;
  if (s.kink.found)
    j["kink"] = {{"name", s.kink.name}, {"lambda", s.kink.lambda},
                 {"slope_below", s.kink.slope_below}, {"slope_above", s.kink.slope_above}};
  nlohmann::json roots = nlohmann::json::array();
  for (const LoopRoot& r : s.remaining.roots)
    roots.push_back({{"lambda", r.lambda}, {"slope", r.slope}});
  j["roots"] = {{"window", {s.remaining.lo, s.remaining.hi}},
                {"certified", s.remaining.certified},
                {"found", roots}};
  nlohmann::json h = nlohmann::json::array();
  const size_t first = s.history.size() > 12 ? s.history.size() - 12 : 0;
  for (size_t k = first; k < s.history.size(); ++k)
    h.push_back({{"t", s.history[k].t}, {"lambda", s.history[k].lambda},
                 {"slope", s.history[k].slope}});
  j["slope_history"] = h;
  return j;
}

nlohmann::json run_summary(const Scenario& sc, const ScenarioSetup& setup, const Law& law,
                           const Trajectory& traj) {
  nlohmann::json j;
  j["hinfcon_version"] = HINFCON_VERSION;
  j["scenario"] = {{"name", sc.name}, {"source", sc.source}, {"hash", sc.hash()}};
  j["controller"] = law.name();
  const SimOptions& o = setup.options;
  j["solver"] = {{"method", traj.stats.method},
                 {"rtol", o.rtol},
                 {"atol", o.atol},
                 {"T", o.T},
                 {"output_rate", o.output_rate},
                 {"constraint_handling",
                  "coordinate partitioning: theta2 solved from psi = 0 by Newton (1e-13) and "
                  "theta_dot2 = -J2^-1 J1 theta_dot1 at every evaluation"},
                 {"steps", traj.stats.steps},
                 {"rhs_evals", traj.stats.rhs_evals},
                 {"error_test_failures", traj.stats.error_test_failures},
                 {"nonlinear_iterations", traj.stats.nonlinear_iterations},
                 {"nonlinear_failures", traj.stats.nonlinear_failures},
                 {"events", traj.stats.events},
                 {"restarts", traj.stats.restarts},
                 {"loop_solves", traj.stats.loop_solves},
                 {"loop_newton_iterations", traj.stats.loop_iterations},
                 {"loop_solve_s", traj.stats.loop_solve_s},
                 {"root_count_s", traj.stats.root_count_s}};
  // The time mode (modes/) and its parameters.
  nlohmann::json mode = {{"name", name_of(sc.numerics.mode)}};
  if (sc.numerics.mode == TimeModeKind::kSampled) {
    mode["Ts"] = sc.numerics.Ts;
    mode["sample_force"] = name_of(sc.numerics.sample_force);
    mode["hold"] = "zero-order hold on u; samples at k Ts are integrator restarts";
  }
  if (sc.numerics.mode == TimeModeKind::kSensor) {
    mode["sensor_bandwidth"] = sc.numerics.sensor_bandwidth;
    mode["sensor"] = "first-order: f_m' = omega_s (J^T lambda - f_m), f_m(0) = J^T lambda_d(0)";
  }
  j["mode"] = mode;
  j["wall_time_s"] = traj.wall_time_s;
  j["start_note"] = traj.start_note;
  j["stopped_early"] = traj.stopped_early;
  if (traj.stopped_early) {
    j["stop_time"] = traj.stop_time;
    j["stop_message"] = traj.stop_message;
    j["stop"] = stop_json(traj.stop);
  }
  nlohmann::json met;
  const int m = setup.constraint->num_constraints();
  double psi = 0.0, psid = 0.0;
  for (int i = 0; i < m; ++i) {
    psi = std::max(psi, traj.max_abs(Signal::kPsi, i));
    psid = std::max(psid, traj.max_abs(Signal::kPsiDot, i));
  }
  met["constraint_residual_max"] = psi;
  met["velocity_constraint_residual_max"] = psid;
  met["loop_residual_max"] = traj.max_abs(Signal::kLoopResidual);
  met["loop_roots_max"] = traj.rows.empty() ? 0.0 : traj.max_abs(Signal::kLoopRoots);
  met["samples"] = traj.rows.size();
  if (traj.has(Signal::kCondition3) && !traj.rows.empty()) {
    // Theorem 1's condition 3 along the run: λ_min((1+α)I + κM(θ; Φ̂1(t))) at the recorded samples.
    std::size_t at = 0;
    const int col = traj.column(Signal::kCondition3);
    for (std::size_t i = 1; i < traj.rows.size(); ++i)
      if (traj.rows[i][col] < traj.rows[at][col]) at = i;
    met["condition3_min"] = traj.rows[at][col];
    met["condition3_min_t"] = traj.rows[at][traj.column(Signal::kTime)];
  }
  // Tail: the last quarter of the horizon.
  const double t_tail = o.t0 + 0.75 * (o.T - o.t0);
  const int n = setup.robot->dof();
  if (traj.has(Signal::kThetaError) && traj.has(Signal::kLambdaDesired)) {
    double se = 0.0, me = 0.0, sl = 0.0, ml = 0.0;
    long cnt = 0;
    for (const auto& r : traj.rows) {
      if (r[traj.column(Signal::kTime)] < t_tail) continue;
      double e2 = 0.0;
      for (int i = 0; i < n; ++i) e2 += std::pow(r[traj.column(Signal::kThetaError, i)], 2);
      double l2 = 0.0;
      for (int i = 0; i < m; ++i)
        l2 += std::pow(r[traj.column(Signal::kLambda, i)] - r[traj.column(Signal::kLambdaDesired, i)], 2);
      se += e2;
      sl += l2;
      me = std::max(me, std::sqrt(e2));
      ml = std::max(ml, std::sqrt(l2));
      ++cnt;
    }
    if (cnt > 0) {
      met["theta_error_rms_tail"] = std::sqrt(se / cnt);
      met["theta_error_max_tail"] = me;
      met["lambda_error_rms_tail"] = std::sqrt(sl / cnt);
      met["lambda_error_max_tail"] = ml;
    }
  }
  if (traj.has(Signal::kDissipationResidual) && !traj.rows.empty()) {
    met["dissipation_residual_max"] = traj.max(Signal::kDissipationResidual);
    met["energy_balance_max_abs"] = traj.max_abs(Signal::kEnergyBalance);
    auto final_of = [&](Signal s) {
      std::vector<double> v;
      for (int i = 0; i < traj.columns.size(s); ++i) v.push_back(traj.rows.back()[traj.column(s, i)]);
      return v;
    };
    met["phi1_hat_final"] = final_of(Signal::kPhi1Hat);
    met["phi2_hat_final"] = final_of(Signal::kPhi2Hat);
    const auto& last = traj.rows.back();
    met["int_f_err2"] = last[traj.column(Signal::kIntForceError2)];
    met["int_phi1_err2"] = last[traj.column(Signal::kIntPhi1Error2)];
    met["int_d2"] = last[traj.column(Signal::kIntD2)];
    met["int_z2"] = last[traj.column(Signal::kIntZ2)];
  }
  met["fold"] = is_fold(traj.stop.kind) ? nlohmann::json(traj.stop_time) : nlohmann::json(nullptr);
  met["stop_kind"] = name_of(traj.stop.kind);
  j["metrics"] = met;
  return j;
}

std::string summary_text(const nlohmann::json& s) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "scenario %s (%s), controller %s\n"
                "  %ld steps, %ld RHS evaluations, wall time %.3f ms\n"
                "  max |psi| = %.3g m, max |J theta_dot| = %.3g m/s, max loop residual = %.3g N\n",
                s["scenario"]["name"].get<std::string>().c_str(),
                s["scenario"]["hash"].get<std::string>().c_str(),
                s["controller"].get<std::string>().c_str(), s["solver"]["steps"].get<long>(),
                s["solver"]["rhs_evals"].get<long>(), 1e3 * s["wall_time_s"].get<double>(),
                s["metrics"]["constraint_residual_max"].get<double>(),
                s["metrics"]["velocity_constraint_residual_max"].get<double>(),
                s["metrics"]["loop_residual_max"].get<double>());
  return buf;
}

}  // namespace hinfcon::cli
