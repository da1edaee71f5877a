#define BOOST_TEST_MODULE closed_loop_worst_case
// Issue 7 on the reference scenario planar2-wall: a budgeted worst-case search over the actuator
// torque channel (pwc, K = 3 per joint, T = 2 s, 12 evaluations in 2 starts) finds no disturbance
// that breaks the integrated inequality (96) (hinf1) or (107) (hinf2), and its best ratio is the
// same for 1 and 2 threads.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "hinfcon/analysis/gain/closed_loop_gain.h"
#include "hinfcon/analysis/worstcase/closed_loop_response.h"
#include "hinfcon/analysis/worstcase/search.h"
#include "hinfcon/common/error.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;
using namespace hinfcon::worstcase;

namespace {

ClosedLoopSubject subject(const std::string& controller) {
  ClosedLoopSubject s;
  s.scenario = load_scenario("planar2-wall");
  s.controller = parse_kind<ControllerKind>(controller, "controller");
  return s;
}

DisturbanceBasis basis() {
  DisturbanceBasis b;
  b.kind = BasisKind::kPiecewiseConstant;
  b.terms = 3;
  b.horizon = 2.0;
  return b;
}

SearchSummary search(const ClosedLoopResponse& sys, int threads) {
  SearchOptions o;
  o.algorithm = Algorithm::kBobyqa;
  o.starts = 2;
  o.budget_evaluations = 12;
  o.threads = threads;
  o.seed = 7;
  o.energy = 10.0;  // (N m)² s, about the size of a 2 N m torque for 2 s
  o.validate(sys);
  return search_worst_case(sys, o);
}

}  // namespace

BOOST_AUTO_TEST_CASE(budgeted_search_does_not_break_the_inequality_and_is_reproducible) {
  for (const char* c : {"hinf1", "hinf2"}) {
    BOOST_TEST_CONTEXT(c) {
      const ClosedLoopResponse sys(subject(c), basis());
      BOOST_TEST(sys.basis().channels == 2);  // torque 1, 2
      const SearchSummary one = search(sys, 1);
      const SearchSummary two = search(sys, 2);
      BOOST_TEST(one.evaluations == 12);
      // fixed seed: bit-identical whatever the thread count (search.h)
      BOOST_TEST(one.ratio == two.ratio);
      BOOST_TEST((one.coefficients.array() == two.coefficients.array()).all());
      // the bound of the closed loop is ratio = c² ≤ 1
      BOOST_TEST(one.ratio > 0.0);
      BOOST_TEST(one.ratio <= 1.0);
      // the integrated inequality at the found worst case, from an independent run of it
      const Scenario sc = load_scenario("planar2-wall");
      ScenarioSetup st = build_setup(sc);
      st.options.T = 2.0;
      const DisturbanceSpec d = sys.disturbance(one.coefficients);
      const ClosedLoopSpec loop =
          make_closed_loop(sc, st, ControllerRequest{c, "deadzone", false, make_exogenous(d, st)});
      Simulator sim(loop, st.options);
      const Trajectory tr = sim.run(st.q0, st.qd0);
      BOOST_REQUIRE(!tr.stopped_early);
      const gain::ClosedLoopGain g =
          gain::evaluate_gain(tr, loop.law->adaptive()->design(), d, nullptr);
      BOOST_TEST(g.holds);
      // the torque energy of the worst case is the search's E (pwc basis orthonormal); the
      // accounting integral carries rtol-level integration error
      BOOST_TEST(std::abs(g.exogenous.at(0).energy - 10.0) <= 1e-6 * 10.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(closed_loop_subject_errors) {
  BOOST_CHECK_THROW(ClosedLoopResponse(subject("adaptive"), basis()), ConfigError);
  ClosedLoopSubject s = subject("hinf2");
  s.channels = {ExoChannel::kTorque, ExoChannel::kTorque};
  BOOST_CHECK_THROW(ClosedLoopResponse(s, basis()), ConfigError);
  DisturbanceBasis b = basis();
  b.terms = 0;
  BOOST_CHECK_THROW(ClosedLoopResponse(subject("hinf2"), b), ConfigError);
}
