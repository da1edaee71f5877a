#pragma once
// The HJI checker of issue 6: the left-hand side of (85)/(100) from its parts (hji_terms.h)
// evaluated (a) along a simulated closed-loop run, (b) at Halton points of a box of states and
// (c) certified over the box by interval arithmetic with branch-and-bound, plus the side
// conditions (91), q(x) ≻ 0 and R ≻ 0.
//
// A state is a point of the box coordinates (Layout, with the problem's names): t, θ¹, θ̇¹, σ,
// μ, λ̃, Φ̂1. θ² and θ̇² are put on the manifold (Ψ = 0, θ̇² = −J2⁻¹J1θ̇¹). x = [σ; μ] is the
// virtual system's state and is free: (85) is claimed for every x along every admissible motion.
// Φ̂1 enters τ_d (72) but neither V0 nor (85)/(100); it is kept so a state can be handed to
// AdaptiveLaw::evaluate.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hinfcon/analysis/hji/hji_terms.h"
#include "hinfcon/scenario/build.h"

namespace hinfcon::hji {

// Box coordinates, in this order: t, θ¹ (r), θ̇¹ (r), σ (n), μ (n), λ̃ (m), Φ̂1 (p, the law's).
// The directions of the mean-value form are the coordinates θ¹ … λ̃ in the same order, then
// θ̇_r¹ (r) and θ̈_r¹ (r). Names: theta<j> and theta_dot<j> for each independent joint j
// (1-based), sigma1..n, mu1..n, lambda_err1..m, phi1_hat1..p.
struct Layout {
  int n = 2, m = 1, p = kP;
  std::vector<int> independent{0};  // the joints of θ¹ (0-based), for the names

  int r() const { return n - m; }
  int theta1(int k) const { return 1 + k; }
  int theta_dot1(int k) const { return 1 + r() + k; }
  int sigma(int i) const { return 1 + 2 * r() + i; }
  int mu(int i) const { return 1 + 2 * r() + n + i; }
  int lambda_err(int j) const { return 1 + 2 * r() + 2 * n + j; }
  int phi1_hat(int k) const { return 1 + 2 * r() + 2 * n + m + k; }
  int size() const { return phi1_hat(p); }
  int dirs() const { return 4 * r() + 2 * n + m; }
  // The box coordinate of direction d (t for the reference rates θ̇_r¹, θ̈_r¹).
  int coord_of_dir(int d) const { return d < 2 * r() + 2 * n + m ? 1 + d : 0; }
  std::vector<std::string> names() const;
  std::vector<std::string> units() const;  // s, rad, rad/s, …, N, SI
};
Layout layout_of(const HjiModel& md);

// The coordinates of the planar arm's layout (n = 2, m = 1, θ¹ = joint 1; Layout's default).
enum Coord { kT, kTheta1, kThetaDot1, kSigma1, kSigma2, kMu1, kMu2, kLambdaErr, kPhi1Hat, kNumCoords = kPhi1Hat + kP };
std::vector<std::string> coord_names();  // Layout{}.names(): t, theta1, theta_dot1, sigma1,
                                         // sigma2, mu1, mu2, lambda_err1, phi1_hat1..5
std::vector<std::string> coord_units();  // Layout{}.units()

struct Box {
  Eigen::VectorXd lower, upper;  // layout.size()
  Layout layout;
  Eigen::VectorXd centre() const { return 0.5 * (lower + upper); }
};

// Everything the checker needs from a scenario and a controller.
struct HjiProblem {
  HjiModel model;                     // plant, surface, partition and the section (its gains)
  std::shared_ptr<const HjiLaw> law;  // make_law(model.section); tests swap in mutated laws
  ScenarioSetup setup;                // desired motion, constraint, partition, start (θ² branch)
  Layout layout;                      // layout_of(model)
  Eigen::VectorXd phi1_lower, phi1_upper;  // the law's Φ̂1 box (its coordinates)
  // The constraint is not the scenario's (make_problem's `constraint`): the scenario's closed
  // loop does not run on it.
  bool constraint_replaced = false;
  ControllerKind kind() const { return kind_of(model.section); }
};

// The problem of hinf1 (Section VI) or hinf2 (Section VII) with the scenario's gains, on the
// planar two-link arm or a serial chain (built-in, DH, URDF), with the law's Φ1 coordinates
// (full or base, law_robot). The constraint is the scenario's, or `constraint` when given (on the
// scenario's robot; then the partition is the best-conditioned J2 at the scenario's start put on
// it, and the start is that point). A constraint of built-in surfaces (surfaces.h, or several of
// them: SurfaceSetConstraint) has templated Ψ and all three checks; any other (an expression)
// has point values only (check_run, check_samples, the slice), and certify() and enclose() throw
// ConfigError. Throws ConfigError for a robot without templated maths (a BaseParameterModel as
// the plant), a plane or sphere on the planar2 arm, or a controller without an HJI (adaptive,
// adaptive-inverse, computed-torque). γ1² ≤ (1+α)/2 is allowed: the check reports (91) itself.
HjiProblem make_problem(const Scenario& sc, const ScenarioSetup& setup, ControllerKind controller,
                        std::shared_ptr<const Constraint> constraint = nullptr);

// Several built-in surfaces of the robot's tool point as one constraint, m = surfaces.size()
// (for instance two lines through a point: the tool held at the point, m = 2). Ψ, J, J̇ on
// doubles from the robot's kinematics; the HJI check reads the surfaces' templates.
class SurfaceSetConstraint final : public Constraint {
 public:
  SurfaceSetConstraint(std::shared_ptr<const RobotModel> robot, std::vector<Surface> surfaces,
                       std::string description);
  std::string name() const override { return "surfaces"; }
  std::string describe() const override { return description_; }
  const std::vector<Surface>& surfaces() const { return surfaces_; }

 protected:
  void DoEvaluate(const Vec& q, const Vec& qd, ConstraintEval& out, bool with_dot) const override;

 private:
  std::shared_ptr<const RobotModel> robot_;
  std::vector<Surface> surfaces_;
  std::string description_;
};

// The default box: t ∈ [0, T], θ¹ ∈ θ_d¹(0) ± 0.2, θ̇¹ ∈ [−1, 1], σ ∈ [−0.5, 0.5]ⁿ, μ ∈ [−0.2, 0.2]ⁿ,
// λ̃ = 0, Φ̂1 the law's projection box (for base parameters the hull of K times the full box,
// base_parameters.h: Φ̂1 enters neither V0 nor (85)/(100)).
Box default_box(const Scenario& sc, const HjiProblem& pr);
// "name=lo:hi,name=value,…" over base.layout's names on top of `base`; throws ConfigError naming the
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

// Q of q(x) = xᵀQx (x = [σ; μ], 2n × 2n) by polarization of the law at the state's Ω1.
Eigen::MatrixXd q_matrix(const HjiProblem& pr, const Regressor& Omega1);

// (a) every sample of a closed-loop run of the scenario with this controller (horizon T).
struct RunSamples {
  SampleSummary summary;
  std::vector<double> t, hji, closed;  // per sample, for the report
  bool stopped_early = false;
  std::string stop_message;
};
RunSamples check_run(const Scenario& sc, const HjiProblem& pr, double T);

// (b) N Halton points of the box (radical inverse in the first layout.size() primes for the
// first kHaltonCoordinates coordinates, a hash of (index, coordinate) in [0, 1) beyond: see
// hji_check.cpp; the point 0 of the sequence is skipped).
inline constexpr int kHaltonCoordinates = 80;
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

// Enclosure of the HJI terms over a box (natural interval extension, its hji intersected with the
// mean-value form) — for soundness tests.
HjiTerms<Interval> enclose(const HjiProblem& pr, const Box& box, bool& ok);

// (91): γ1² > (1 + α)/2 (Section VI only; Section VII's q (102) has no γ).
struct Condition91 {
  bool applies = false, holds = true;
  double gamma1_sq = 0.0, bound = 0.0;
};
Condition91 condition91(const HjiProblem& pr);

// 2-D slice of `closed` over two coordinates, the others at the box centre.
struct Slice {
  int ix = kSigma1, iy = kMu1;  // box coordinates
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  int nx = 41, ny = 41;
  std::vector<double> value;  // row-major, ny rows of nx
};
// "X=lo:hi,Y=lo:hi[,n=N]"; throws ConfigError naming what to fix.
Slice parse_slice(const std::string& spec, const Box& box);
void evaluate_slice(const HjiProblem& pr, const Box& box, Slice& s);

}  // namespace hinfcon::hji
