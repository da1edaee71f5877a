#define BOOST_TEST_MODULE step_extras
// The per-step extras of a run (issue 17, item 3): a recorded sample's loop solve starts from the
// root interpolated in time through the integration's last three roots, so Newton takes one step
// and then evaluates the slope at the root; a stage at a (t, y) already solved reuses that instant.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

Trajectory reference_run(const std::string& controller, double T) {
  Scenario sc = load_scenario("planar2-wall");
  ScenarioSetup st = build_setup(sc);
  st.options.T = T;
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{controller, "deadzone", false}),
                st.options);
  return sim.run(st.q0, st.qd0);
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_recorded_sample_takes_one_newton_step_and_keeps_the_values_at_the_root) {
  const Trajectory tr = reference_run("hinf2", 20.0);
  BOOST_REQUIRE(!tr.stopped_early);
  const int it = tr.column(Signal::kLoopIterations), res = tr.column(Signal::kLoopResidual),
            sl = tr.column(Signal::kLoopSlope), lam = tr.column(Signal::kLambda);
  std::vector<double> iterations;
  long one_step = 0;
  for (size_t k = 1; k < tr.rows.size(); ++k) {  // the sample at t0 is a fresh start
    const std::vector<double>& r = tr.rows[k];
    iterations.push_back(r[it]);
    if (r[it] <= 1.0) ++one_step;
    // the residual column is |λ − λ_plant(τ(λ))| at the root: within loop_tol (1 + |λ|) = 1e-12
    // (1 + |λ|), or G's rounding level (force_loop.h: kRoundingFactor ε times G's terms, a few
    // 1e-14 N at |λ| of tens of N and |Bτ| of the same size: bounded here by 1e-11 (1 + |λ|))
    BOOST_TEST(r[res] <= 1e-11 * (1.0 + std::abs(r[lam])));
    // the slope column is det dG/dλ at the root: positive on the physical branch
    BOOST_TEST(r[sl] > 0.0);
  }
  BOOST_TEST_MESSAGE("stage solves reused: " << tr.stats.stage_reuses << " of "
                     << tr.stats.loop_solves + tr.stats.stage_reuses);
  std::sort(iterations.begin(), iterations.end());
  const double median = iterations[iterations.size() / 2];
  BOOST_TEST_MESSAGE("Newton steps at recorded samples: median " << median << ", "
                     << one_step << " of " << iterations.size() << " with at most one");
  // From the last root (the step's end), as before the predictor, Newton took a median of 2 steps
  // at a sample and at most one at 134 of the 2,000 (measured with the predictor switched off).
  BOOST_TEST(median <= 1.0);
  BOOST_TEST(one_step >= static_cast<long>(0.9 * static_cast<double>(iterations.size())));
}
