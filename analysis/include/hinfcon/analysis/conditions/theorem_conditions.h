#pragma once
// The three conditions of Theorem 1, checked on a traced constraint manifold (manifold_trace.h)
// and along a scenario's desired path:
//   1) (LᵀL)⁻¹Lᵀ ∈ L∞. Always true for L = [I; X] (15), X = −J2⁻¹J1: LᵀL = I + XᵀX ⪰ I, so
//      ‖(LᵀL)⁻¹Lᵀ‖₂ = 1/σ_min(L) ≤ 1 wherever J2 is invertible (paper/NOTES.md). The norm is also
//      evaluated along the trace, as a check of the argument.
//   2) θ¹ ∈ L∞ implies L ∈ L∞: J2 = ∂Ψ/∂θ² (10) invertible, with ‖J2⁻¹J1‖ bounded, on the part
//      of the manifold the motion visits. Margin: σ_min(J2), which is |det J2| for m = 1. The
//      singular set det J2 = 0 splits the trace into branches θ² = θ²(θ¹).
//   3) (1+α)I + κM̂ non-singular, M̂ = M(θ; Φ̂1) for every estimate the projection (76) allows.
//      M̂ is linear in Φ̂1 (8), so λ_min((1+α)I + κM̂) is concave in Φ̂1 and its minimum over
//      the box lies at a vertex (paper/NOTES.md). At the true Φ1 the matrix is positive definite;
//      a negative minimum at a vertex therefore means, by continuity along the segment between
//      them, a singular matrix for an estimate inside the box when the box holds Φ1.
//      A scenario whose law keeps Φ̂1 physically consistent (controller.phi1_projection =
//      "consistent") allows every Φ̂1 of that set, not the box: condition 3 is then checked over
//      it (consistent_condition3.h), and the reports say which set they used.
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/analysis/conditions/consistent_condition3.h"
#include "hinfcon/analysis/conditions/manifold_trace.h"
#include "hinfcon/constraint/reduced_model.h"
#include "hinfcon/robot/robot_model.h"
#include "hinfcon/scenario/build.h"
#include "hinfcon/scenario/desired.h"
#include "hinfcon/scenario/scenario.h"

namespace hinfcon::conditions {

// The set of estimates condition 3 is checked over: the set the law keeps Φ̂1 in.
enum class Condition3Set {
  kBox,         // the projection box of (76), lower ≤ Φ̂1 ≤ upper
  kConsistent,  // every link's pseudo-inertia ⪰ 0 (consistent_condition3.h)
};
// "box" or "consistent".
std::string name_of(Condition3Set s);

struct ConditionsOptions {
  Partition partition;               // θ¹/θ² of condition 2 (the controller's)
  double alpha = 1.0, kappa = 20.0;  // (35), (29)
  Condition3Set set = Condition3Set::kBox;
  ParamVec box_lower, box_upper;     // the Φ̂1 projection box (kBox; given, unused, otherwise)
  ParamVec phi_true;                 // reference values of condition 3 (size 0: not given)
  ParamVec phi_hat0;
  double singular_tol = 1e-9;  // σ_min(J2) at or below this is singular
  // Throws ConfigError naming the first invalid field.
  void validate(const RobotModel& robot, const Constraint& c) const;
};

// The options of a scenario: its controller's partition, α, κ, the set of its Φ̂1 projection
// (box or consistent) with the box, Φ̂1(0), and its robot's true Φ1 as the reference values.
ConditionsOptions conditions_options(const Scenario& sc, const ScenarioSetup& setup);

// Every partition of n joints into n − m independent and m dependent ones.
std::vector<Partition> all_partitions(int n, int m);
// "theta1 = [q1], theta2 = [q2]" (1-based joints).
std::string partition_text(const Partition& P);

// Condition 2 at one configuration: σ_min(J2), det J2 and ‖J2⁻¹J1‖₂ (+inf when σ_min ≤ tol).
struct Condition2Point {
  double margin = 0.0, det_J2 = 0.0, norm_X = 0.0;
};
Condition2Point condition2_at(const MatCN& J, const Partition& P, double singular_tol);
// Condition 1 at one configuration: ‖(LᵀL)⁻¹Lᵀ‖₂ computed from L itself (NaN when J2 is
// singular).
double condition1_at(const MatCN& J, const Partition& P, double singular_tol);
// Condition 3 at one configuration and one estimate: λ_min((1+α)I + κM(θ; Φ̂1)).
double condition3_at(const RobotModel& robot, const Vec& q, const ParamVec& phi, double alpha,
                     double kappa);

// A vertex of the Φ̂1 box: upper[k] tells which end component k takes.
struct BoxVertex {
  std::vector<bool> upper;
  ParamVec phi;
};
// The 2^f vertices over the f components with lower < upper (at most 2^16).
std::vector<BoxVertex> box_vertices(const ParamVec& lower, const ParamVec& upper);
// "[lo, lo, hi, lo, lo]".
std::string vertex_text(const BoxVertex& v);

// Everything evaluated at one trace point.
struct PointConditions {
  Condition2Point c2;
  double c1 = 0.0;           // ‖(LᵀL)⁻¹Lᵀ‖₂
  int best = -1;             // index into Condition2Result::partitions
  double best_margin = 0.0;  // σ_min(J2) of that partition
  double lambda = 0.0;       // min over vertices of λ_min((1+α)I + κM̂)
  int vertex = -1;           // the vertex attaining it
};

struct Condition1Result {
  bool holds = true;
  std::string reason;
  double max_norm = 0.0;  // over the trace points where J2 is invertible
  int evaluated = 0;
};

// A branch θ² = θ²(θ¹): a piece of a component between singular points of J2 (or its ends).
struct Branch {
  int component = -1;
  double s_begin = 0.0, s_end = 0.0;
  double theta1_lower = 0.0, theta1_upper = 0.0;  // range of θ¹ over the branch (unwrapped)
  std::string begin_kind, end_kind;  // "singular", "boundary", "closed", "stalled", "truncated"
};

struct PartitionSwitch {
  CurvePoint at;
  int from = -1, to = -1;  // indices into Condition2Result::partitions
};

struct Condition2Result {
  Partition partition;
  bool holds = false;
  double min_abs_det_J2 = 0.0, min_margin = 0.0;
  CurvePoint at_min;
  double max_norm_X = 0.0;  // over the trace points (unbounded near singular points)
  bool unbounded = false;
  CurvePoint at_max;
  double singular_length = 0.0;  // trace length along which σ_min(J2) ≤ tol at both ends
  std::vector<CurvePoint> singular_points;  // det J2 = 0, located to |Δs| ≤ 1e-14
  std::vector<Branch> branches;
  // Best partition (largest σ_min(J2)) along the trace.
  std::vector<Partition> partitions;
  std::vector<double> best_length;  // trace length on which partitions[k] is best
  std::vector<PartitionSwitch> switches;
  double min_best_margin = 0.0;  // min over the trace of the best partition's margin
  CurvePoint at_min_best;
};

struct VertexResult {
  BoxVertex vertex;
  double min_lambda = 0.0;  // over the trace points
  CurvePoint at;
};

struct Condition3Result {
  bool holds = false;
  double min_lambda = 0.0;  // refined along the trace at the worst vertex
  int vertex = -1;          // index into vertices
  CurvePoint at;
  std::vector<VertexResult> vertices;
  int failing_vertices = 0;                // vertices with λ_min ≤ 0 somewhere on the trace
  double failing_length = 0.0;             // trace length where some vertex has λ_min ≤ 0
  std::optional<double> at_true, at_hat0;  // min over the trace at Φ1 and at Φ̂1(0)
  std::optional<bool> box_holds_true;      // lower ≤ Φ1 ≤ upper (the argument above needs it)
  // Condition3Set::kConsistent: the check over that set at every trace point (then `vertices` is
  // empty, vertex −1, and min_lambda, at and holds are this one's).
  std::optional<ConsistentCondition3> consistent;
};

// The desired path θ_d(t), t ∈ [0, T], against conditions 2 and 3.
struct PathResult {
  int samples = 0;
  double T = 0.0;
  bool on_constraint = false;
  double max_abs_psi = 0.0;
  double min_margin = 0.0, t_min_margin = 0.0;  // condition 2, refined in t
  Vec q_min_margin;
  double max_norm_X = 0.0, t_max_norm_X = 0.0;
  double min_lambda = 0.0, t_min_lambda = 0.0;  // condition 3 over the vertices, refined in t
  int vertex = -1;                              // index into Condition3Result::vertices
  std::optional<ConsistentCondition3> consistent;  // kConsistent: over that set, at the samples
  bool good = false;       // on the constraint, margin > tol and λ_min > 0 for all t
  std::vector<Vec> theta;  // θ_d at the samples (for figures)
};

struct ConditionsReport {
  ManifoldTrace trace;
  ConditionsOptions options;
  std::vector<std::vector<PointConditions>> points;  // [component][point]
  Condition1Result c1;
  Condition2Result c2;
  Condition3Result c3;
  std::optional<PathResult> path;
};

ConditionsReport check_conditions(const RobotModel& robot, const Constraint& c, ManifoldTrace trace,
                                  const ConditionsOptions& o);

// Samples θ_d(t) at max(2001, 200 T + 1) times and refines the minima in t.
PathResult check_desired_path(const RobotModel& robot, const Constraint& c,
                              const DesiredTrajectory& desired, double T,
                              const ConditionsOptions& o);

}  // namespace hinfcon::conditions
