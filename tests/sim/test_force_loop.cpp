#define BOOST_TEST_MODULE force_loop
// The force loop's global stage and its typed stops (issue 15, sim/force_loop.h, sim/stop.h):
// the physical root where Newton from λ_d lands on the spurious one, a saddle-node of known time
// (constructed, and the closed loop of hinf2 from y(0) = 0.30 m, certified by interval
// enclosures), a stall above the tolerance near a healthy root, and a border collision at a kink
// (constructed, and the closed loop of hinf1 with K_R = 320 I).
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <functional>
#include <memory>

#include "hinfcon/constraint/surfaces.h"
#include "hinfcon/control/factory.h"
#include "hinfcon/robot/planar2.h"
#include "hinfcon/scenario/scenario_file.h"
#include "hinfcon/sim/simulator.h"

using namespace hinfcon;

namespace {

// The reference arm at rest on the wall x = 1.2 in the horizontal plane (no gravity), under a law
// whose command is u = −Jᵀ q(λ, t): a joint force in the range of Jᵀ has no component along the
// wall (Lᵀ Jᵀ = 0 (16)), so the arm stays at rest, λ_free = 0, and λ_plant = q(λ, t) exactly:
// G(λ, t) = λ − q(λ, t) by construction.
class PrescribedForce final : public StatelessLaw {
 public:
  PrescribedForce(std::function<double(double, double)> q, double guess)
      : q_(std::move(q)), guess_(guess) {}
  std::string name() const override { return "prescribed-force"; }
  bool command_depends_on_force() const override { return true; }
  bool multiplier_guess(const Measurement&, VecC& l) const override {
    l = VecC::Constant(1, guess_);
    return true;
  }

 protected:
  void command_of(const Measurement& m, const VecC& lambda, Vec& u) const override {
    u = -(m.c.J.transpose() * q_(lambda[0], m.t));
  }

 private:
  std::function<double(double, double)> q_;
  double guess_;
};

struct Wall {
  std::shared_ptr<const Planar2Arm> robot = std::make_shared<const Planar2Arm>(Planar2Params{});
  std::shared_ptr<const Constraint> wall = make_line_constraint(robot, {1.2, 0.0}, {1.0, 0.0});
  Plant plant() const { return Plant{robot, wall, Partition{{0}, {1}}, Actuator()}; }
  Vec start() const { return robot->inverse_kinematics({1.2, 0.1}, 1); }
};

Trajectory run(const PrescribedForce& law, double T) {
  const Wall w;
  SimOptions opt;
  opt.T = T;
  Simulator sim(w.plant(), law, opt);
  return sim.run(w.start(), Vec(Vec::Zero(2)));
}

// A single-constraint G given as a function of λ and t, with kinks (piecewise-linear tests).
class FunctionLoop final : public LoopFunction {
 public:
  using F = std::function<double(double, double)>;
  FunctionLoop(F g, F dg, std::vector<double> kinks, double guess)
      : g_(std::move(g)), dg_(std::move(dg)), kinks_(std::move(kinks)), guess_(guess) {}
  double t = 0.0;
  int size() const override { return 1; }
  void residual(const VecC& l, VecC& g) override { g = VecC::Constant(1, g_(l[0], t)); }
  void residual_and_slope(const VecC& l, VecC& g, MatC& D) override {
    residual(l, g);
    D = MatC::Constant(1, 1, dg_(l[0], t));
  }
  void fresh_start(VecC& l) override { l = VecC::Constant(1, guess_); }
  int kinks(const VecC& l, std::vector<double>& e) override {
    e.clear();
    for (double k : kinks_) e.push_back(l[0] - k);
    return static_cast<int>(kinks_.size());
  }
  std::string kink_name(int k) const override { return "kink " + std::to_string(k + 1); }
  std::string state_text() const override { return "t = " + std::to_string(t); }

 private:
  F g_, dg_;
  std::vector<double> kinks_;
  double guess_;
};

}  // namespace

BOOST_AUTO_TEST_CASE(the_physical_root_is_taken_where_newton_from_the_guess_finds_the_spurious_one) {
  // G = λ − (λ² − 2): roots −1 (slope 3, physical) and 2 (slope −3, spurious). From the guess
  // 1.0 Newton steps to 3 and converges to the spurious root 2 (the old solver stopped there:
  // "non-positive slope" at t = 0); the global stage takes the positive-slope root nearest the
  // guess, −1.
  const PrescribedForce law([](double l, double) { return l * l - 2.0; }, 1.0);
  const Trajectory tr = run(law, 0.1);
  BOOST_TEST(!tr.stopped_early, tr.stop_message);
  BOOST_TEST(std::abs(tr.rows.front()[tr.column(Signal::kLambda)] + 1.0) < 1e-10);
  BOOST_TEST(std::abs(tr.rows.front()[tr.column(Signal::kLoopSlope)] - 3.0) < 1e-6);
  BOOST_TEST(tr.max(Signal::kLoopSlope) > 0.0);
}

BOOST_AUTO_TEST_CASE(a_saddle_node_of_known_time_is_a_smooth_fold_with_square_root_slopes) {
  // G = λ − (λ² + c(t)), c = −2 + k t: roots (1 ± √(1 − 4c))/2 while c ≤ 1/4, the physical one
  // with slope √(1 − 4c) = √(4k (t* − t)); they merge at t* = (1/4 + 2)/k = 0.1 s.
  const double k = 22.5, t_star = 0.1;
  const PrescribedForce law([k](double l, double t) { return l * l - 2.0 + k * t; }, -1.0);
  const Trajectory tr = run(law, 0.2);
  BOOST_REQUIRE(tr.stopped_early);
  const StopInfo& s = tr.stop;
  BOOST_TEST(name_of(s.kind) == name_of(StopKind::kSmoothFold), s.reason << " / " << s.evidence);
  BOOST_TEST(is_fold(s.kind));
  // located to 1e-6 s, by the stop and by the extrapolated t* of the square-root fit
  BOOST_TEST(std::abs(tr.stop_time - t_star) <= 1e-6, "stop at " << tr.stop_time);
  BOOST_TEST(std::abs(s.t_star - t_star) <= 1e-6, "t* = " << s.t_star);
  // The recorded roots (every 10 ms, each solved to the root by Newton) sit at
  // (1 − √(1 − 4c))/2 with the slope √(4k (t* − t)). Tolerances: λ to the loop tolerance over
  // the slope; the slope is a forward difference of τ with step h = 1e-7 (1 + |λ|) (the law has no
  // derivative of its own), truncation |G''| h/2 = 2e-7: 1e-6.
  const int ct = tr.column(Signal::kTime), cs = tr.column(Signal::kLoopSlope),
            cl = tr.column(Signal::kLambda);
  for (const auto& row : tr.rows) {
    if (row[ct] > t_star - 1e-3) continue;  // the last sample, at the fold itself
    const double want = std::sqrt(4.0 * k * (t_star - row[ct]));
    BOOST_TEST(std::abs(row[cs] - want) <= 1e-6, "t = " << row[ct] << ": " << row[cs]);
    BOOST_TEST(std::abs(row[cl] - (1.0 - want) / 2.0) <= 1e-9 * (1.0 + 1.0 / want));
  }
  BOOST_TEST(tr.rows.size() >= 10u);  // 0, 0.01, …, 0.09 s (and the fold's instant)
  // the branch's last roots, approaching t*, fall in slope towards 0
  BOOST_REQUIRE(s.history.size() >= 4u);
  BOOST_TEST(s.history.back().slope < 0.01 * s.history.front().slope);
}

BOOST_AUTO_TEST_CASE(a_stall_above_the_tolerance_near_a_healthy_root_does_not_stop_the_run) {
  // The physical root −1 (slope 3) with G made noisy at 1e-10, a hundred times the loop
  // tolerance (1e-12 (1 + |λ|)), by a deterministic ripple of period 1e-9 N: Newton can no longer
  // reach |G| ≤ tol. The old solver stopped there as a "fold"; a bracket G(a) < 0 < G(b) shrunk to
  // the rounding of λ now counts as the root, and the run goes on.
  const PrescribedForce law(
      [](double l, double) { return l * l - 2.0 + 1e-10 * std::sin(2.0 * M_PI * l * 1e9); }, -0.9);
  const Trajectory tr = run(law, 0.2);
  BOOST_TEST(!tr.stopped_early, tr.stop_message);
  BOOST_TEST(std::abs(tr.rows.back()[tr.column(Signal::kLambda)] + 1.0) < 1e-9);
  BOOST_TEST(tr.max_abs(Signal::kLoopResidual) <= 1e-9);
}

BOOST_AUTO_TEST_CASE(a_root_running_into_a_kink_is_a_non_smooth_fold_with_the_root_that_remains) {
  // Piecewise-linear G(λ, t) = 2λ + a (λ < 0), −λ + a (0 ≤ λ < 5), 3(λ − 5) − 5 + a (λ ≥ 5) with
  // a = 1 − 10 t: the physical root −a/2 (slope 2) reaches the kink λ = 0 at t* = 0.1 s, where
  // the slope beyond is −1 and the falling root a collides with it; what remains is the root
  // 5 + (5 − a)/3 of the last piece (slope 3), about 6.67 N away.
  auto a_of = [](double t) { return 1.0 - 10.0 * t; };
  FunctionLoop G(
      [&](double l, double t) {
        const double a = a_of(t);
        return l < 0.0 ? 2.0 * l + a : l < 5.0 ? -l + a : 3.0 * (l - 5.0) - 5.0 + a;
      },
      [](double l, double) { return l < 0.0 ? 2.0 : l < 5.0 ? -1.0 : 3.0; }, {0.0, 5.0}, -0.4);
  ForceLoop loop;
  double t = 0.0, last_ok = -1.0;
  constexpr double kDt = 1e-4;
  StopInfo stop;
  for (int k = 0; k < 2000; ++k, t += kDt) {
    G.t = t;
    try {
      const LoopSolution r = loop.solve(G, t, LoopPurpose::kStage);
      BOOST_REQUIRE(r.slope > 0.0);
      BOOST_REQUIRE(std::abs(r.lambda[0] + a_of(t) / 2.0) <= 1e-9);
      loop.accept(r, t, LoopPurpose::kStage);
      last_ok = t;
    } catch (const LoopError& e) {
      stop = classify_stop(e, t, loop);
      break;
    }
  }
  BOOST_TEST(name_of(stop.kind) == name_of(StopKind::kNonSmoothFold), stop.evidence);
  BOOST_TEST(last_ok < 0.1 + 1e-12);  // at the right time: the last root before t*, none after
  BOOST_TEST(stop.time > 0.1 - 1e-12);
  BOOST_TEST(stop.time <= 0.1 + kDt + 1e-12);
  BOOST_TEST(stop.kink.found);
  BOOST_TEST(stop.kink.name == "kink 1");
  BOOST_TEST(std::abs(stop.kink.lambda) < 1e-9);
  BOOST_TEST(stop.kink.slope_below == 2.0);
  BOOST_TEST(stop.kink.slope_above == -1.0);
  const LoopRoot* remaining = stop.remaining.physical_nearest(0.0);
  BOOST_REQUIRE(remaining);
  const double a = a_of(stop.time);
  BOOST_TEST(std::abs(remaining->lambda - (5.0 + (5.0 - a) / 3.0)) < 1e-9);
  BOOST_TEST(std::abs(remaining->slope - 3.0) < 1e-9);
  BOOST_TEST(std::abs(stop.jump - std::abs(remaining->lambda - loop.history().back().lambda)) <
             1e-9);
}

namespace {

Trajectory paper_run(const std::string& controller, double T, double y0, double K_R) {
  Scenario sc = load_scenario("planar2-wall");
  sc.start.path_parameter = y0;
  if (K_R > 0.0) sc.controller.K_R = K_R * Eigen::MatrixXd::Identity(2, 2);
  ScenarioSetup st = build_setup(sc);
  st.options.T = T;
  Simulator sim(make_closed_loop(sc, st, ControllerRequest{controller, "deadzone", false}),
                st.options);
  return sim.run(st.q0, st.qd0);
}

}  // namespace

BOOST_AUTO_TEST_CASE(hinf2_from_y0_030_starts_on_its_physical_root_and_folds_smoothly) {
  // From y(0) = 0.30 m, G at t = 0 has a spurious root and the physical one (slope about 8 here);
  // the old solver reported "no root at t = 0". Now the run starts and the two roots merge at
  // t ≈ 0.049 s, certified by the interval enclosures (no root on the window after it).
  const Trajectory tr = paper_run("hinf2", 0.2, 0.30, 0.0);
  BOOST_REQUIRE(tr.stopped_early);
  BOOST_REQUIRE(!tr.rows.empty());
  BOOST_TEST(tr.rows.front()[tr.column(Signal::kLoopSlope)] > 1.0);
  BOOST_TEST(name_of(tr.stop.kind) == name_of(StopKind::kSmoothFold), tr.stop.evidence);
  BOOST_TEST(tr.stop.certified);
  BOOST_TEST(tr.stop_time > 0.04);
  BOOST_TEST(tr.stop_time < 0.06);
  BOOST_TEST(std::abs(tr.stop.t_star - tr.stop_time) < 1e-6);
}

BOOST_AUTO_TEST_CASE(hinf1_with_kr_320_folds_at_a_dead_zone_breakpoint) {
  // The K_R = 320 point of the Theorem 3 sweep: the physical root (slope about 15) runs into the
  // kink of joint 2's breakpoint b_r, beyond which the slope is negative; a positive-slope root is
  // left about 0.19 N away (what an independent fine scan of G found, issue 15).
  const Trajectory tr = paper_run("hinf1", 0.01, 0.10, 320.0);
  BOOST_REQUIRE(tr.stopped_early);
  BOOST_TEST(name_of(tr.stop.kind) == name_of(StopKind::kNonSmoothFold), tr.stop.evidence);
  BOOST_TEST(tr.stop.certified);
  BOOST_TEST(tr.stop.kink.name == "joint 2, dead-zone breakpoint b_r");
  BOOST_TEST(tr.stop.kink.slope_below > 10.0);
  BOOST_TEST(tr.stop.kink.slope_above <= 0.0);
  BOOST_TEST(tr.stop.jump > 0.1);
  BOOST_TEST(tr.stop.jump < 0.3);
}
