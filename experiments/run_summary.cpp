#include "run_summary.h"

#include <cmath>
#include <cstdio>

namespace hinfcon::cli {

nlohmann::json run_summary(const Scenario& sc, const ScenarioSetup& setup,
                           const ClosedLoopLaw& law, const Trajectory& traj) {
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
  // The time mode (control/controller.h) and its parameters.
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
  }
  nlohmann::json met;
  const int m = setup.constraint->num_constraints();
  double psi = 0.0, psid = 0.0;
  for (int i = 0; i < m; ++i) {
    psi = std::max(psi, traj.max_abs("psi" + std::to_string(i + 1)));
    psid = std::max(psid, traj.max_abs("psi_dot" + std::to_string(i + 1)));
  }
  met["constraint_residual_max"] = psi;
  met["velocity_constraint_residual_max"] = psid;
  met["loop_residual_max"] = traj.max_abs("loop_residual");
  met["loop_roots_max"] = traj.rows.empty() ? 0.0 : traj.max_abs("loop_roots");
  met["samples"] = traj.rows.size();
  // Tail: the last quarter of the horizon.
  const double t_tail = o.t0 + 0.75 * (o.T - o.t0);
  const int n = setup.robot->dof();
  auto has = [&](const std::string& c) {
    for (const auto& x : traj.names)
      if (x == c) return true;
    return false;
  };
  if (has("theta_err1") && has("lambda_d1")) {
    double se = 0.0, me = 0.0, sl = 0.0, ml = 0.0;
    long cnt = 0;
    for (const auto& r : traj.rows) {
      if (r[0] < t_tail) continue;
      double e2 = 0.0;
      for (int i = 0; i < n; ++i) e2 += std::pow(r[traj.column("theta_err" + std::to_string(i + 1))], 2);
      double l2 = 0.0;
      for (int i = 0; i < m; ++i) {
        const std::string k = std::to_string(i + 1);
        l2 += std::pow(r[traj.column("lambda" + k)] - r[traj.column("lambda_d" + k)], 2);
      }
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
  if (has("dissipation_residual") && !traj.rows.empty()) {
    double dmax = -INFINITY;
    for (double v : traj.series("dissipation_residual")) dmax = std::max(dmax, v);
    met["dissipation_residual_max"] = dmax;
    met["energy_balance_max_abs"] = traj.max_abs("energy_balance");
    auto final_of = [&](const std::string& base) {
      std::vector<double> v;
      for (int i = 1; has(base + std::to_string(i)); ++i)
        v.push_back(traj.rows.back()[traj.column(base + std::to_string(i))]);
      return v;
    };
    met["phi1_hat_final"] = final_of("phi1_hat");
    met["phi2_hat_final"] = final_of("phi2_hat");
    const auto& last = traj.rows.back();
    met["int_f_err2"] = last[traj.column("int_f_err2")];
    met["int_phi1_err2"] = last[traj.column("int_phi1_err2")];
    met["int_d2"] = last[traj.column("int_d2")];
    met["int_z2"] = last[traj.column("int_z2")];
  }
  met["fold"] = traj.stopped_early && traj.stop_message.find("force loop") != std::string::npos
                    ? nlohmann::json(traj.stop_time)
                    : nlohmann::json(nullptr);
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
