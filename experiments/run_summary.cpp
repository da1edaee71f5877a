#include "run_summary.h"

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
                 {"loop_newton_iterations", traj.stats.loop_iterations}};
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
  met["samples"] = traj.rows.size();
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
