#define BOOST_TEST_MODULE root_count
// The root count of the force loop (issue 17, item 3): the scan of ForceLoop::count_roots on the
// paper laws evaluates G and G' by the folded chain of loop_scan.cpp instead of the law's command.
// Checked at every counted sample of reference runs (SimOptions::root_count_audit) against
//   - the same scan with G and G' through the law (residual_and_slope): a second formulation of the
//     same function, so any difference in the count is a fault of the folded chain;
//   - an independent count: the sign changes of G (through the law) on a grid 40 times finer than
//     the scan's, which shares nothing with the scan's slope test.
// The runs include one with two roots on the window (hinf2 from y(0) = 0.30 m, physical and
// spurious, before they merge at t ≈ 0.049 s: test_force_loop.cpp) and a disturbed one (w_λ and
// w_τ enter the chain).
#include <boost/test/unit_test.hpp>

#include <string>

#include "hinfcon/control/exogenous.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

// Cells of the dense sign-change count: 40 × the scan's 100 (ForceLoopOptions::root_grid).
constexpr int kDenseCells = 4000;

struct Run {
  std::string controller, actuator;
  double T = 20.0, y0 = -1.0;
  std::string disturbance = {};
};

Trajectory audited_run(const Run& r, int every) {
  Scenario sc = load_scenario("planar2-wall");
  if (r.y0 >= 0.0) sc.start.path_parameter = r.y0;
  ScenarioSetup st = build_setup(sc);
  st.options.T = r.T;
  st.options.root_count_every = every;
  st.options.root_count_audit = kDenseCells;
  std::shared_ptr<const ExogenousInput> exo;
  if (!r.disturbance.empty()) exo = make_exogenous(parse_disturbance_spec(r.disturbance), st);
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{r.controller, r.actuator, false, exo}),
                st.options);
  return sim.run(st.q0, st.qd0);
}

// dense_differs: at how many counts the dense sign-change count is known to differ from the scan
// (the scan's own limitation, below).
void check(const Run& r, int every, int expect_max_at_least, long dense_differs = 0) {
  const Trajectory tr = audited_run(r, every);
  const SolverStats& s = tr.stats;
  BOOST_TEST_MESSAGE(r.controller << "/" << r.actuator << ": " << s.root_counts << " counts ("
                                  << s.root_counts_fast << " by the folded chain), max "
                                  << s.root_count_max << ", law scan differs "
                                  << s.root_counts_law_differs << ", dense differs "
                                  << s.root_counts_dense_differs);
  BOOST_TEST(!tr.stopped_early, tr.stop_message);
  BOOST_TEST(s.root_counts > 0);
  // the folded chain was used at every count (else the comparison below is of the scan with itself)
  BOOST_TEST(s.root_counts_fast == s.root_counts);
  BOOST_TEST(s.root_counts_law_differs == 0);
  BOOST_TEST(s.root_counts_dense_differs == dense_differs);
  BOOST_TEST(s.root_count_max >= expect_max_at_least);
}

}  // namespace

// The scan undercounts at one sample of each of these runs, the folded chain and the law alike: at
// t = 2.6 s of hinf2 (λ = −5.011 N) and t = 10.0 s of hinf1 (λ = −8.154 N) it counts 2 roots where
// the sign changes of G count 4 on 4,000, 40,000 and 400,000 cells of the same window (measured
// when this test was written). A sign change of the continuous G is a root, so 4 is right there:
// the scan's test (one extremum per cell) misses a pair. Pinned so that a change of the scan's
// results shows; the scan itself is left as it was (issue 17: the same roots as before).
BOOST_AUTO_TEST_CASE(hinf2_deadzone_reference_run) { check({"hinf2", "deadzone"}, 10, 4, 1); }

BOOST_AUTO_TEST_CASE(hinf1_deadzone_reference_run) { check({"hinf1", "deadzone"}, 10, 4, 1); }

BOOST_AUTO_TEST_CASE(adaptive_inverse_deadzone_reference_run) {
  check({"adaptive-inverse", "deadzone"}, 10, 1);
}

BOOST_AUTO_TEST_CASE(adaptive_ideal_reference_run) { check({"adaptive", "ideal"}, 10, 1); }

BOOST_AUTO_TEST_CASE(hinf2_disturbed_run) {
  check({"hinf2", "deadzone", 5.0, -1.0,
         "torque1:sine(0.5,1);force1:step(2,1);velocity2:sine(0.05,2)"},
        10, 1);
}

BOOST_AUTO_TEST_CASE(two_roots_on_the_window_before_the_fold) {
  // every sample counted up to just before the merge of the two roots
  check({"hinf2", "deadzone", 0.04, 0.30}, 1, 2);
}
