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

#include <cmath>
#include <string>
#include <vector>

#include "hinfcon/control/exogenous.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/force_loop.h"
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

void check(const Run& r, int every, int expect_max_at_least) {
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
  BOOST_TEST(s.root_counts_dense_differs == 0);  // at every audited sample
  BOOST_TEST(s.root_count_max >= expect_max_at_least);
}

}  // namespace

// At one sample of each of these runs (t = 2.6 s of hinf2, λ = −5.011 N; t = 10.0 s of hinf1,
// λ = −8.154 N) the scan once counted 2 roots where the sign changes of G count 4 on 4,000, 40,000
// and 400,000 cells: three roots in one cell, two of them a close pair straddling a dead-zone kink
// (ForceLoop::count_roots). The scan cuts its cells at the kinks now and must agree everywhere.
BOOST_AUTO_TEST_CASE(hinf2_deadzone_reference_run) { check({"hinf2", "deadzone"}, 10, 4); }

BOOST_AUTO_TEST_CASE(hinf1_deadzone_reference_run) { check({"hinf1", "deadzone"}, 10, 4); }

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

namespace {

// A loop function with the shape of those samples, in closed form: piecewise linear, kinks at
// λ = 2, 4.10 and 4.30 N (its event functions λ − k), roots at 0 (rising), 4.05 (falling), 4.12
// (rising, the close pair with 4.05 straddles the kink at 4.10) and 4.36 N (falling). With the
// count's window about λ* = 0 (W = 20 N, cells of 0.4 N) the last three lie in the cell
// [4.0, 4.4], across which G changes sign with a negative slope at both ends.
class KinkedLoop final : public LoopFunction {
 public:
  int size() const override { return 1; }
  void residual(const VecC& l, VecC& g) override {
    double s = 0.0;
    g = VecC::Constant(1, value(l[0], s));
  }
  void residual_and_slope(const VecC& l, VecC& g, MatC& D) override {
    double s = 0.0;
    g = VecC::Constant(1, value(l[0], s));
    D = MatC::Constant(1, 1, s);
  }
  int kinks(const VecC& l, std::vector<double>& g) override {
    g = {l[0] - 2.0, l[0] - 4.10, l[0] - 4.30};
    return 3;
  }
  void fresh_start(VecC& l) override { l = VecC::Zero(1); }
  std::string state_text() const override { return "closed-form test loop"; }

 private:
  static double value(double l, double& slope) {
    if (l <= 2.0) {
      slope = 2.05 / 2.0;  // through 0 and (2, 2.05)
      return slope * l;
    }
    if (l <= 4.10) {
      slope = -1.0;  // through 4.05
      return -(l - 4.05);
    }
    if (l <= 4.30) {
      slope = 0.05 / 0.02;  // from G(4.10) = −0.05 through 4.12
      return slope * (l - 4.12);
    }
    slope = -0.45 / 0.06;  // from G(4.30) = 0.45 through 4.36
    return slope * (l - 4.36);
  }
};

}  // namespace

BOOST_AUTO_TEST_CASE(close_pair_straddling_a_kink_closed_form) {
  // the general path (no scan evaluation): G and G' from residual_and_slope, kinks from kinks()
  KinkedLoop G;
  ForceLoop loop;
  bool used_scan = true;
  BOOST_TEST(loop.count_roots(G, 0.0, false, &used_scan) == 4);
  BOOST_TEST(!used_scan);
  BOOST_TEST(loop.count_roots(G, 0.0, true) == 4);
  // the dense count sees the same four (cells of 0.01 N, the pair is 0.07 N apart)
  BOOST_TEST(loop.count_sign_changes(G, 0.0, kDenseCells) == 4);
}
