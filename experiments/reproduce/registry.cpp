#include "registry.h"

namespace hinfcon::cli::reproduce {

const std::vector<Experiment>& registry() {
  static const std::vector<Experiment> table = {
      {"theorem1", "Theorem 1, (45): theta~, sigma, mu -> 0 and lambda -> lambda_d (adaptive, ideal)",
       run_theorem1},
      {"theorem2", "Theorem 2, (79): residual ~ lambda_min(K)^-1 (adaptive-inverse, dead-zone)",
       run_theorem2},
      {"theorem3", "Theorem 3, (96): residual ~ gamma1^2, gamma2^2, lambda_min(K_R)^-1 (hinf1)",
       run_theorem3},
      {"theorem4", "Theorem 4, (107): residual ~ gamma2^2, lambda_min(K_R)^-1 (hinf2)",
       run_theorem4},
      {"dissipation", "(42), (79), (96), (107): D(t) <= 0 on every run; the energy balance",
       run_dissipation},
      {"worst-case", "(96), (107) under the worst-case torque disturbance (closed-loop search)",
       run_worst_case},
      {"gain-plots", "Remarks after (96), (107): incremental L2 gain per channel <= gamma",
       run_gain_plots},
      {"violation91", "(88), (91): q(x) > 0 needs gamma1^2 > (1 + alpha)/2 (hinf1)",
       run_violation91},
      {"compensation-deadzone", "Section V, (53): the adaptive dead-zone inverse improves tracking",
       run_compensation_deadzone},
      {"compensation-backlash", "Section V, (59): the adaptive backlash inverse improves tracking",
       run_compensation_backlash},
      {"force-loop", "Theorems 1, 3, 4: the controller-contact loop has a solution (fold)",
       run_force_loop},
      {"time-modes", "(107), force loop: sampled and sensor modes; Ts for (107) within 1 %; "
       "the held-force sampled loop", run_time_modes},
      {"conditions-wall", "Theorem 1, 1)-3) on the reference wall", run_conditions_wall},
      {"conditions-circle", "Theorem 1, 1)-3) on a circular constraint", run_conditions_circle},
      {"campaign-existence", "Theorems 3, 4: where the closed loop exists over y(0) x a torque "
       "disturbance (a campaign, descriptive)", run_campaign_existence},
  };
  return table;
}

}  // namespace hinfcon::cli::reproduce
