#pragma once
// The experiment registry of `hinfcon reproduce`: one entry per claim (or group of claims) of the
// paper. Each entry is a function that picks its scenarios (the reference scenario planar2-wall
// or a variant of it), runs them, analyses the runs, draws its figure and decides its verdicts
// from the data with the rules of hinfcon/reports/claims.h. Adding an experiment: write
// `Output run_<name>(const Context&)` in its own exp_<name>.cpp, declare it below and add a row to
// the table in registry.cpp.
#include <string>
#include <vector>

#include "hinfcon/reports/answers.h"
#include "hinfcon/reports/report.h"

namespace hinfcon::cli::reproduce {

struct Context {
  bool quick = false;       // reduced horizons and sweeps (CI)
  int threads = 1;          // runs of a sweep in parallel
  std::string report_dir;   // the (temporary) report directory the experiment may write into
  std::string command;      // the command that regenerates this experiment alone
};

struct Output {
  reports::Section section;  // name, command and elapsed time are filled in by the runner
  reports::AnswerFile answers;
};

using RunFunction = Output (*)(const Context&);

struct Experiment {
  std::string name;
  std::string claims;  // for --list: the paper's equations and theorems it checks
  RunFunction run;
};

// In report order.
const std::vector<Experiment>& registry();

Output run_theorem1(const Context&);
Output run_theorem2(const Context&);
Output run_theorem3(const Context&);
Output run_theorem4(const Context&);
Output run_dissipation(const Context&);
Output run_violation91(const Context&);
Output run_compensation_deadzone(const Context&);
Output run_compensation_backlash(const Context&);
Output run_force_loop(const Context&);
Output run_time_modes(const Context&);
Output run_gain_plots(const Context&);
Output run_worst_case(const Context&);
Output run_conditions_wall(const Context&);
Output run_conditions_circle(const Context&);
Output run_campaign_existence(const Context&);

}  // namespace hinfcon::cli::reproduce
