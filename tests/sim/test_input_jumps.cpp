#define BOOST_TEST_MODULE input_jumps
// The force loop across a jump of the exogenous input alone (issue 17, item 4; sim/force_loop.h:
// the jump stage): the new segment's first solve starts from the root before the jump and keeps
// it only where one interval enclosure certifies that it is the root the global stage would pick
// (the positive-slope root nearest the law's guess). Checked: on worst-case-type piecewise-
// constant torque disturbances of the reference scenario (40 pieces per joint on 20 s, as
// `hinfcon worst-case --scenario planar2-wall` searches) the continued runs take the same root at
// every jump as the runs with the global stage at every jump, and their trajectories agree to a
// stated tolerance; a constructed loop where Newton from the root before the jump lands on a
// positive-slope root that is not the one nearest the guess falls back to the global stage, and
// so does a loop without enclosures.
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "hinfcon/control/factory.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

// The search's disturbance: pwc on [0, T) with K pieces per joint, coefficients of a normal
// sample scaled to the energy ∫‖w‖² = E (the basis φ_k = 1/√Δ is orthonormal, so the piece
// values are c_k/√Δ with ‖c‖² = E: closed_loop_response.cpp).
DisturbanceSpec worst_case_like(unsigned seed, double T, int K, double E) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> c(2 * static_cast<size_t>(K));
  for (double& x : c) x = normal(rng);
  double norm = 0.0;
  for (double x : c) norm += x * x;
  const double scale = std::sqrt(E / norm), dt = T / K;
  DisturbanceSpec d;
  for (int j = 0; j < 2; ++j) {
    DisturbanceTerm t;
    t.channel = ExoChannel::kTorque;
    t.component = j;
    t.kind = SignalKind::kPwc;
    t.args = {0.0, T};
    for (int k = 0; k < K; ++k) t.args.push_back(scale * c[j * K + k] / std::sqrt(dt));
    d.terms.push_back(t);
  }
  return d;
}

Trajectory run(const std::string& controller, const DisturbanceSpec& d, double T, bool cont,
               bool audit = false) {
  const Scenario sc = load_scenario("planar2-wall");
  ScenarioSetup st = build_setup(sc);
  st.options.T = T;
  st.options.output_rate = 10.0;  // the worst-case search's settings (closed_loop_response.cpp)
  st.options.root_count_every = 0;
  st.options.continue_across_input_jumps = cont;
  st.options.audit_input_jumps = audit;
  const ClosedLoopSpec loop = make_closed_loop(
      sc, st, ControllerRequest{controller, "deadzone", false, make_exogenous(d, st)});
  Simulator sim(loop, st.options);
  return sim.run(st.q0, st.qd0);
}

}  // namespace

BOOST_AUTO_TEST_CASE(continued_runs_take_the_global_stages_root_at_every_input_jump) {
  // T = 20 s, K = 40: jumps every 0.5 s, the one at 10 s also a λ_d step (a full restart), so 38
  // input jumps, and the sample at T (where the pieces end) starts a segment too: 39 fresh
  // starts of the jump stage; energies 1 (the command's default) and 10 (N m)² s.
  // Tolerances. Same root: the roots of G on these runs lie at least 0.013 N apart (the closest
  // pair seen on the reference run, force_loop.cpp), a different root at a jump would move λ there
  // by at least that; kRootTol = 1e-6 N. Trajectories: the two runs take roots that differ by at
  // most tol / slope at each jump (1e-12 relative), after which CVODES's step sequences may
  // differ, so the states agree to the integration error: rtol 1e-8 on states of order 1 over
  // 20 s; kStateTol = 1e-6 (rad, rad/s, N).
  constexpr double kRootTol = 1e-6, kStateTol = 1e-6;
  constexpr double T = 20.0;
  constexpr int K = 40;
  for (const char* law : {"hinf2", "hinf1"})
    for (double E : {1.0, 10.0})
      for (unsigned seed : {1u, 2u}) {
        BOOST_TEST_CONTEXT(law << ", E = " << E << ", seed " << seed) {
          const DisturbanceSpec d = worst_case_like(seed, T, K, E);
          const Trajectory global = run(law, d, T, false), cont = run(law, d, T, true),
                           audited = run(law, d, T, true, true);
          BOOST_REQUIRE(!global.stopped_early);
          BOOST_REQUIRE(!cont.stopped_early);
          BOOST_TEST(global.stats.input_jumps_continued == 0);
          BOOST_TEST(global.stats.input_jumps_fallback == 0);
          BOOST_TEST(cont.stats.input_jumps_continued + cont.stats.input_jumps_fallback == 39);
          BOOST_TEST(cont.stats.input_jumps_continued >= 30);
          // the same root as the global stage's at every continued jump, at the same instant
          BOOST_TEST(audited.stats.input_jumps_continued == cont.stats.input_jumps_continued);
          BOOST_TEST(audited.stats.input_jumps_audit_differs == 0);
          BOOST_TEST(audited.stats.input_jumps_audit_max <= kRootTol);
          BOOST_TEST_MESSAGE(law << " E = " << E << " seed " << seed << ": "
                                 << cont.stats.input_jumps_continued << " continued, "
                                 << cont.stats.input_jumps_fallback << " fell back; RHS "
                                 << cont.stats.rhs_evals << " (global: "
                                 << global.stats.rhs_evals << "); audit: largest distance to "
                                 << "the global pick " << audited.stats.input_jumps_audit_max
                                 << " N");
          BOOST_REQUIRE(cont.rows.size() == global.rows.size());
          const int ct = cont.column(Signal::kTime), cl = cont.column(Signal::kLambda);
          double root_diff = 0.0, state_diff = 0.0;
          for (size_t i = 0; i < cont.rows.size(); ++i) {
            const std::vector<double>& a = cont.rows[i];
            const std::vector<double>& b = global.rows[i];
            BOOST_REQUIRE(a[ct] == b[ct]);
            const double jump = std::fmod(a[ct] + 1e-9, T / K);
            if (a[ct] > 0.0 && a[ct] < T && jump < 1e-6)  // a sample at a jump: the new root
              root_diff = std::max(root_diff, std::abs(a[cl] - b[cl]));
            for (Signal s : {Signal::kTheta, Signal::kThetaDot, Signal::kLambda})
              for (int k = 0; k < (s == Signal::kLambda ? 1 : 2); ++k) {
                const int c = cont.column(s, k);
                state_diff = std::max(state_diff, std::abs(a[c] - b[c]));
              }
          }
          BOOST_TEST_MESSAGE("  max |lambda| difference at the jumps " << root_diff
                                                                     << " N, states " << state_diff);
          BOOST_TEST(root_diff <= kRootTol);
          BOOST_TEST(state_diff <= kStateTol);
        }
      }
}

namespace {

// G(λ) = u³ − u + w with u = λ − 2: the exogenous input w shifts the cubic. Its roots in closed
// form (the trigonometric solution of the depressed cubic, three real roots for |w| < 2/√27):
// u_k = (2/√3) cos(arccos(−(3√3/2) w)/3 − 2πk/3), slopes 3u² − 1: the outer two positive, the
// middle one negative. Enclosures exact on boxes (u³ increasing, −u decreasing; u² by its
// monotone pieces), or none (`enclosures` false).
class CubicLoop final : public LoopFunction {
 public:
  double w = 0.0, guess = 0.0;
  bool enclosures = true;
  int size() const override { return 1; }
  void residual(const VecC& l, VecC& g) override {
    const double u = l[0] - 2.0;
    g = VecC::Constant(1, u * u * u - u + w);
  }
  void residual_and_slope(const VecC& l, VecC& g, MatC& D) override {
    residual(l, g);
    const double u = l[0] - 2.0;
    D = MatC::Constant(1, 1, 3.0 * u * u - 1.0);
  }
  void fresh_start(VecC& l) override { l = VecC::Constant(1, guess); }
  bool enclose(double a, double b, Range& g, Range& dg) override {
    if (!enclosures) return false;
    const double ua = a - 2.0, ub = b - 2.0;
    g = {ua * ua * ua - ub + w, ub * ub * ub - ua + w};
    const double sq_lo = ua <= 0.0 && ub >= 0.0 ? 0.0 : std::min(ua * ua, ub * ub);
    const double sq_hi = std::max(ua * ua, ub * ub);
    dg = {3.0 * sq_lo - 1.0, 3.0 * sq_hi - 1.0};
    return true;
  }
  std::string state_text() const override { return "w = " + std::to_string(w); }
  // The roots λ of the closed form, increasing.
  std::vector<double> roots() const {
    const double phi = std::acos(-1.5 * std::sqrt(3.0) * w);
    std::vector<double> r;
    for (int k = 0; k < 3; ++k)
      r.push_back(2.0 + 2.0 / std::sqrt(3.0) * std::cos(phi / 3.0 - 2.0 * M_PI * k / 3.0));
    std::sort(r.begin(), r.end());
    return r;
  }
  // The global stage's rule from the closed form: the positive-slope (outer) root nearest the
  // guess.
  double pick() const {
    const std::vector<double> r = roots();
    return std::abs(r[0] - guess) <= std::abs(r[2] - guess) ? r[0] : r[2];
  }
};

// Before the jump: w = −0.3 and the guess at λ = 3, whose nearest positive-slope root is the
// upper one, λ ≈ 3.1254; that root is solved and accepted, then w jumps to `w1` and the guess
// moves to `guess1`, and the first solve of the new segment is returned.
LoopSolution across_jump(CubicLoop& G, ForceLoop& loop, double w1, double guess1) {
  G.w = -0.3;
  G.guess = 3.0;
  const LoopSolution before = loop.solve(G, 0.0, LoopPurpose::kStage);
  BOOST_TEST(std::abs(before.lambda[0] - G.roots()[2]) <= 1e-12);
  loop.accept(before, 0.0, LoopPurpose::kStage);
  loop.restart_across_input_jump();
  G.w = w1;
  G.guess = guess1;
  return loop.solve(G, 0.1, LoopPurpose::kStage);
}

// Newton from λ on G: where plain continuation from the root before the jump would end.
double newton_from(CubicLoop& G, double l) {
  VecC x(1), g(1);
  MatC D(1, 1);
  x[0] = l;
  for (int it = 0; it < 60; ++it) {
    G.residual_and_slope(x, g, D);
    x[0] -= g[0] / D(0, 0);
  }
  return x[0];
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_continued_root_that_is_not_the_nearest_to_the_guess_falls_back) {
  // After the jump (w = 0.25) the roots are λ ≈ 0.8928 (slope 2.68), 2.2696 (slope −0.78) and
  // 2.8376 (slope 1.10). With the guess at λ = 1.7, the global stage takes 0.8928 (0.81 from the
  // guess, against 1.14 for 2.8376), while Newton from the root before the jump, 3.1254, ends on
  // 2.8376, a positive-slope root too: kept, it would be the wrong root. The window from the
  // guess to it holds the falling root 2.2696, so no cut of it into boxes decides: the check
  // fails and the global stage picks 0.8928.
  CubicLoop G;
  ForceLoop loop;
  const LoopSolution r = across_jump(G, loop, 0.25, 1.7);
  const std::vector<double> roots = G.roots();
  BOOST_TEST(std::abs(newton_from(G, 3.1254) - roots[2]) <= 1e-12);  // continuation's root
  BOOST_TEST(std::abs(G.pick() - roots[0]) <= 1e-15);                // the rule's root
  BOOST_TEST(std::abs(r.lambda[0] - roots[0]) <= 1e-9);
  BOOST_TEST(r.slope > 0.0);
  BOOST_TEST(loop.jumps_fallback() == 1);
  BOOST_TEST(loop.jumps_continued() == 0);
}

BOOST_AUTO_TEST_CASE(a_continued_root_nearest_to_the_guess_is_kept_and_equals_the_global_pick) {
  // The same jump with the guess at λ = 2.75: the nearest positive-slope root is 2.8376, where
  // Newton from the root before the jump ends; on I = [2.66, 2.84] the slope 3u² − 1 ≥ 0.31, so
  // the first enclosure decides. The kept root is the closed form's and the one a fresh start
  // with the global stage (restart_segment) takes, to the loop tolerance over the slope
  // (1e-12 (1 + 3) / 1.1 < 1e-11).
  CubicLoop G;
  ForceLoop loop;
  const LoopSolution r = across_jump(G, loop, 0.25, 2.75);
  BOOST_TEST(loop.jumps_continued() == 1);
  BOOST_TEST(loop.jumps_fallback() == 0);
  BOOST_TEST(!r.global);
  BOOST_TEST(std::abs(r.lambda[0] - G.pick()) <= 1e-11);
  BOOST_TEST(std::abs(r.slope - 1.10455) <= 1e-4);  // 3u² − 1 at u = 0.8376
  ForceLoop fresh;
  fresh.solve(G, 0.0, LoopPurpose::kStage);
  fresh.restart_segment();
  const LoopSolution g = fresh.solve(G, 0.1, LoopPurpose::kStage);
  BOOST_TEST(std::abs(g.lambda[0] - r.lambda[0]) <= 1e-11);
  BOOST_TEST(fresh.jumps_continued() + fresh.jumps_fallback() == 0);
}

BOOST_AUTO_TEST_CASE(a_loop_without_enclosures_falls_back_to_the_global_stage) {
  // The same jump and guess as above, but G has no enclosures: nothing certifies the continued
  // root, so the fresh start's scan takes it (the same root, 2.8376).
  CubicLoop G;
  G.enclosures = false;
  ForceLoop loop;
  const LoopSolution r = across_jump(G, loop, 0.25, 2.75);
  BOOST_TEST(loop.jumps_fallback() == 1);
  BOOST_TEST(loop.jumps_continued() == 0);
  BOOST_TEST(std::abs(r.lambda[0] - G.pick()) <= 1e-9);
}

BOOST_AUTO_TEST_CASE(a_jump_of_the_laws_inputs_restarts_without_the_jump_stage) {
  // restart_segment (a λ_d step) after an accepted root: no jump stage, whatever follows.
  CubicLoop G;
  ForceLoop loop;
  G.w = -0.3;
  G.guess = 3.0;
  loop.accept(loop.solve(G, 0.0, LoopPurpose::kStage), 0.0, LoopPurpose::kStage);
  loop.restart_across_input_jump();
  loop.restart_segment();  // the same instant is also a λ_d step
  G.w = 0.25;
  G.guess = 2.75;
  loop.solve(G, 0.1, LoopPurpose::kStage);
  BOOST_TEST(loop.jumps_continued() + loop.jumps_fallback() == 0);
}
