#pragma once
// The HJI checker of issue 6: the left-hand side of (85)/(100) from its parts (hji_terms.h)
// evaluated (a) along a simulated closed-loop run, (b) at Halton points of a box of states and
// (c) certified over the box by interval arithmetic with branch-and-bound, plus the side
// conditions (91), q(x) ≻ 0 and R ≻ 0.
//
// A state is a point of the box coordinates (coord_names()): t, θ¹, θ̇¹, σ, μ, λ̃, Φ̂1. θ² and θ̇² are
// put on the manifold (Ψ = 0, θ̇² = −J2⁻¹J1θ̇¹). x = [σ; μ] is the virtual system's state and
// is free: (85) is claimed for every x along every admissible motion. Φ̂1 enters τ_d (72) but
// neither V0 nor (85)/(100); it is kept so a state can be handed to AdaptiveLaw::evaluate.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hinfcon/analysis/hji/hji_terms.h"
#include "hinfcon/scenario/build.h"

namespace hinfcon::hji {

// Box coordinates, in this order.
enum Coord { kT, kTheta1, kThetaDot1, kSigma1, kSigma2, kMu1, kMu2, kLambdaErr, kPhi1Hat, kNumCoords = kPhi1Hat + kP };
std::vector<std::string> coord_names();  // t, theta1, theta_dot1, sigma1, sigma2, mu1, mu2,
                                         // lambda_err1, phi1_hat1..5
std::vector<std::string> coord_units();  // s, rad, rad/s, rad/s, …, N, SI

struct Box {
  Eigen::VectorXd lower, upper;  // kNumCoords
  Eigen::VectorXd centre() const { return 0.5 * (lower + upper); }
};

// Everything the checker needs from a scenario and a controller.
struct HjiProblem {
  HjiModel model;                     // plant, surface, partition and the section (its gains)
  std::shared_ptr<const HjiLaw> law;  // make_law(model.section); tests swap in mutated laws
  ScenarioSetup setup;                // desired motion, constraint, partition, start (θ² branch)
  ControllerKind kind() const { return kind_of(model.section); }
};

// The problem of hinf1 (Section VI) or hinf2 (Section VII) with the scenario's gains. Throws
// ConfigError for a robot other than the planar two-link arm, a constraint that is not one
// built-in line or circle, or a controller without an HJI (adaptive, adaptive-inverse,
// computed-torque). γ1² ≤ (1+α)/2 is allowed: the check reports (91) itself.
HjiProblem make_problem(const Scenario& sc, const ScenarioSetup& setup, ControllerKind controller);

// The default box: t ∈ [0, T], θ¹ ∈ θ_d¹(0) ± 0.2, θ̇¹ ∈ [−1, 1], σ ∈ [−0.5, 0.5]², μ ∈ [−0.2, 0.2]²,
// λ̃ = 0, Φ̂1 the projection box.
Box default_box(const Scenario& sc, const HjiProblem& pr);
// "name=lo:hi,name=value,…" over coord_names() on top of `base`; throws ConfigError naming the
// offending item ("expected NAME=LO:HI", unknown name, lo > hi).
Box parse_box(const std::string& spec, const Box& base);

// Terms at one state (θ² by Newton from the branch of the scenario's start, or from q_guess).
HjiTerms<double> evaluate(const HjiProblem& pr, const Eigen::VectorXd& state,
                          const Vec* q_guess = nullptr);
// The same state with θ² and θ̇² solved: q and θ̇ in joint order.
void state_on_manifold(const HjiProblem& pr, const Eigen::VectorXd& state, Vec& q, Vec& qd,
                       const Vec* q_guess = nullptr);

// The worst value of a check and where it is attained.
struct Worst {
  double value = -std::numeric_limits<double>::infinity();
  Eigen::VectorXd state;
  void offer(double v, const Eigen::VectorXd& s) {
    if (v > value) {
      value = v;
      state = s;
    }
  }
};

struct SampleSummary {
  long count = 0;
  Worst hji, closed;     // max of (85)/(100) and of the closed form
  Worst optimality;      // max ‖v + ½R⁻¹(L_{g2}V)ᵀ‖ (the law is the minimiser (92)/(105))
  Worst q_neg, R_neg;    // max of −λmin(Q), −λmin(R⁻¹): > 0 is a violation
  Eigen::VectorXd q_direction;  // x = [σ; μ] with q(x) < 0 at q_neg.state, when violated
  double v_mismatch = 0.0;      // run only: max |v − v recorded by the controller|
  // States whose residuals or eigenvalues are not finite (counted in `count`, not in the maxima):
  // evidence of nothing, so any of them makes the verdict "invalid".
  long non_finite = 0;
  Eigen::VectorXd first_non_finite;
};

// Q of q(x) = xᵀQx (x = [σ; μ]) by polarization of the law at the state's Ω1.
Eigen::Matrix4d q_matrix(const HjiProblem& pr, const double* Omega1);

// (a) every sample of a closed-loop run of the scenario with this controller (horizon T).
struct RunSamples {
  SampleSummary summary;
  std::vector<double> t, hji, closed;  // per sample, for the report
  bool stopped_early = false;
  std::string stop_message;
};
RunSamples check_run(const Scenario& sc, const HjiProblem& pr, double T);

// (b) N Halton points of the box (radical inverse in the first kNumCoords primes; the point 0 of
// the sequence is skipped).
double halton(long index, int prime_position);
SampleSummary check_samples(const HjiProblem& pr, const Box& box, long N);

// (c) certified branch-and-bound: the box corners are tried first as counterexamples, then boxes
// are taken largest first, enclosed (mean-value form ∩ natural extension), proved, tested at their
// centre, or split along the coordinate that contributes most to the enclosure width.
struct CertifyOptions {
  long max_boxes = 20000;
  double max_seconds = 30.0;
  // A box is proved when the enclosure's upper bound is ≤ tol + rel_tol·S, S the upper bound of
  // the sum of the terms' magnitudes over the box (W). (100) for hinf2 holds with equality, and
  // an interval enclosure of an expression that is 0 identically always straddles 0: a proof of
  // ≤ 0 needs this margin. A point is a counterexample when it exceeds the same margin.
  double tol = 1e-9;
  double rel_tol = 1e-3;
};
// Σ|term| at a point: ∂V/∂t, L_fV, the disturbance term, both control terms and q.
double point_scale(const HjiTerms<double>& h);
struct CertifySummary {
  long boxes = 0, proved_boxes = 0, unresolved_boxes = 0;
  double proved_fraction = 0.0;
  double max_upper = -std::numeric_limits<double>::infinity();  // over proved boxes
  bool counterexample = false;
  Eigen::VectorXd cex_state;
  double cex_hji = 0.0, cex_closed = 0.0;
  std::string termination;  // "proved", "counterexample", "box budget", "time budget"
  long R_pd_failed = 0, q_pd_failed = 0;  // proved boxes on which R ≻ 0 / q ≻ 0 was not proved
  double seconds = 0.0;
};
CertifySummary certify(const HjiProblem& pr, const Box& box, const CertifyOptions& o);

// Enclosure of the HJI terms over a box (natural interval extension) — for soundness tests.
HjiTerms<Interval> enclose(const HjiProblem& pr, const Box& box, bool& ok);

// (91): γ1² > (1 + α)/2 (Section VI only; Section VII's q (102) has no γ).
struct Condition91 {
  bool applies = false, holds = true;
  double gamma1_sq = 0.0, bound = 0.0;
};
Condition91 condition91(const HjiProblem& pr);

// 2-D slice of `closed` over two coordinates, the others at the box centre.
struct Slice {
  int ix = kSigma1, iy = kMu1;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  int nx = 41, ny = 41;
  std::vector<double> value;  // row-major, ny rows of nx
};
// "X=lo:hi,Y=lo:hi[,n=N]"; throws ConfigError naming what to fix.
Slice parse_slice(const std::string& spec, const Box& box);
void evaluate_slice(const HjiProblem& pr, const Box& box, Slice& s);

}  // namespace hinfcon::hji
