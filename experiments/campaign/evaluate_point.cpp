#include "campaign/evaluate_point.h"

#include <chrono>
#include <exception>
#include <nlohmann/json.hpp>

#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/common/error.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/scenario_file.h"
#include "run_summary.h"

namespace hinfcon::cli {

namespace {

using campaign::Metric;
using campaign::Outcome;
using campaign::PointResult;

// The metrics of summary.json that the table carries, by their summary.json names.
void take_metrics(const nlohmann::json& met, PointResult& r) {
  for (Metric m : {Metric::kThetaErrorRmsTail, Metric::kThetaErrorMaxTail,
                   Metric::kLambdaErrorRmsTail, Metric::kDissipationResidualMax,
                   Metric::kEnergyBalanceMaxAbs, Metric::kConstraintResidualMax,
                   Metric::kLoopResidualMax}) {
    const auto it = met.find(name_of(m));
    if (it != met.end() && it->is_number()) r.metric(m) = it->get<double>();
  }
}

void run_point(const campaign::Job& job, PointResult& r) {
  const Scenario sc = parse_scenario(job.scenario_text, "campaign run " + job.key, "campaign-point");
  ScenarioSetup setup = build_setup(sc);
  setup.options.root_count_every = 0;
  const ClosedLoopSpec loop = make_closed_loop(
      sc, setup,
      ControllerRequest{job.controller, job.actuator, false, make_exogenous(sc.disturbance, setup)});
  Simulator sim(loop, setup.options);
  Trajectory traj;
  try {
    traj = sim.run(setup.q0, setup.qd0);
  } catch (const NumericalError& e) {
    r.outcome = Outcome::kSolverFailure;
    r.metric(Metric::kStopTime) = e.time();
    r.note = e.what();
    return;
  }
  r.outcome = traj.stopped_early ? campaign::outcome_of(traj.stop.kind) : Outcome::kRan;
  r.certified = traj.stopped_early && traj.stop.certified;
  if (traj.stopped_early) {
    r.metric(Metric::kStopTime) = traj.stop_time;
    r.note = traj.stop_message;
  }
  take_metrics(run_summary(sc, setup, *loop.law, traj)["metrics"], r);
  const ControllerKind kind = parse_kind<ControllerKind>(job.controller, "controller");
  if ((kind == ControllerKind::kHinf1 || kind == ControllerKind::kHinf2) && traj.rows.size() >= 2) {
    const auto design = make_design(sc.controller, kind, false);
    r.metric(Metric::kGainScale) =
        gain::evaluate_gain(traj, *design, sc.disturbance, nullptr, gain::Horizon::kExisting).scale;
  }
}

}  // namespace

PointResult evaluate_point(const campaign::Job& job) {
  const auto start = std::chrono::steady_clock::now();
  PointResult r;
  try {
    run_point(job, r);
  } catch (const ConfigError& e) {
    r = PointResult();
    r.outcome = Outcome::kInvalid;
    r.note = e.what();
  } catch (const NumericalError& e) {
    r = PointResult();
    r.outcome = Outcome::kSolverFailure;
    r.metric(Metric::kStopTime) = e.time();
    r.note = e.what();
  } catch (const std::exception& e) {
    r = PointResult();
    r.outcome = Outcome::kSolverFailure;
    r.note = std::string("unexpected error: ") + e.what();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace hinfcon::cli
