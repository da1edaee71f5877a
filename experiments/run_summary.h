#pragma once
// summary.json of a run: provenance (version, scenario name and hash, solver settings), solver
// statistics, wall time and metrics.
#include <nlohmann/json.hpp>
#include <string>

#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario.h"
#include "hinfcon/sim/simulator.h"

namespace hinfcon::cli {

nlohmann::json run_summary(const Scenario& sc, const ScenarioSetup& setup, const Law& law,
                           const Trajectory& traj);
// The typed stop of a run (sim/stop.h) as JSON: kind, time, evidence, the roots left, the kink,
// the slope history of the last roots.
nlohmann::json stop_json(const StopInfo& s);
// A few human-readable lines for the terminal.
std::string summary_text(const nlohmann::json& summary);

}  // namespace hinfcon::cli
