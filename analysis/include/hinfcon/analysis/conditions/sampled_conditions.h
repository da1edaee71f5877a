#pragma once
// Theorem 1's conditions (theorem_conditions.h) on a constraint manifold {θ : Ψ(θ) = 0} of any
// dimension r = n − m. For n = 2, m = 1 the manifold is a curve in the plane and the tracer of
// manifold_trace.h covers it exactly (`hinfcon check conditions` uses it there); for any other
// (n, m) the manifold is covered by samples:
//   - θ¹ (the partition's n − m independent joints) takes Halton points in a box (one interval
//     per joint of θ¹: a full turn [−π, π] unless given; the scenario files hold no joint
//     limits), visited in order of their distance from a seed on the manifold;
//   - θ² solves Ψ(θ¹, θ²) = 0 by Newton, continued from the nearest solved sample along the
//     straight segment in θ¹ (steps ≤ SampleOptions::max_step, predictor θ̇² = −J2⁻¹J1 θ̇¹ (13)),
//     so that every sample lies on the seed's branch θ² = θ²(θ¹). A step that meets a singular
//     J2 (σ_min ≤ singular_tol), whose Newton fails, or whose corrector moves θ² by more than the
//     predictor's error allows (a jump to another branch) ends the continuation; the next nearest
//     solved samples are tried, and a point reached from none is listed as unreached (its θ¹ has
//     no solution on the branch near there: outside the surface's reach, or behind the singular
//     set that bounds the branch).
// Condition 2's singular set, where J2 loses rank, is located by minimising σ_min(J2) over the
// manifold (NLopt Nelder–Mead on θ¹ in the box, θ² by the continued solve) from the samples with
// the smallest σ_min, and each minimum is polished onto the singular set by minimum-norm Newton on
// [Ψ(θ); J2(θ) w; (wᵀw − 1)/2] = 0 (w: the right singular vector of σ_min).
// Condition 3 at one configuration is minimised over the whole Φ̂1 box (condition3_over_box), or
// over the consistent set when the law keeps Φ̂1 there (condition3_over_consistent).
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/analysis/conditions/manifold_trace.h"
#include "hinfcon/analysis/conditions/theorem_conditions.h"

namespace hinfcon::conditions {

// Condition 3 over the box lower ≤ Φ̂1 ≤ upper at one θ: min over the box of
// λ_min((1+α)I + κM(θ; Φ̂1)). M is linear in Φ (8), M = Σ_k Φ_k M_k(θ), so with w_k = vᵀM_k v
//   min_box λ_min = min_{‖v‖=1} [(1+α) + κ Σ_k min(lower_k w_k, upper_k w_k)],
// an exact identity (the two minima commute); the inner minimum picks a vertex. With at most
// `enumerate_up_to` free components every vertex is evaluated (the exact minimum); otherwise the
// vertex and v are alternated (v: the eigenvector of λ_min at the vertex; the vertex: the signs of
// w_k(v)), which never increases the value, from `starts` directions of v. The value found is
// attained at a vertex, so a negative value proves a singular matrix in the box; Weyl's inequality
// gives a lower bound, (1+α) + κ Σ_k min over Φ_k ∈ [lower_k, upper_k] of λ_min(Φ_k M_k).
struct BoxMinimum {
  double value = 0.0;        // λ_min at `vertex`
  double lower_bound = 0.0;  // Weyl; equals value when enumerated
  BoxVertex vertex;
  bool enumerated = false;
};
BoxMinimum condition3_over_box(const RobotModel& robot, const Vec& q, const ParamVec& lower,
                               const ParamVec& upper, double alpha, double kappa,
                               int enumerate_up_to = 8, int starts = 24);

struct SampleOptions {
  Partition partition;
  std::vector<JointRange> box;  // one per joint of θ¹, any order; missing joints get [−π, π]
  int samples = 2000;           // Halton points in the θ¹ box
  double max_step = 0.1;        // continuation step in θ¹, rad (∞-norm)
  int neighbours = 6;           // solved samples tried before a point is unreached
  int minimisations = 8;        // local minimisations of σ_min(J2) (and of condition 3)
  double singular_tol = 1e-9;   // σ_min(J2) at or below this is singular
  // Throws ConfigError naming the first invalid field.
  void validate(int n, int m) const;
};

struct ManifoldSample {
  Vec q;           // on Ψ = 0 to Newton's tolerance
  int parent = -1;  // the sample it was continued from (−1: the seed)
};

struct SampledManifold {
  Partition partition;
  std::vector<JointRange> box;  // in the order of partition.independent
  Vec seed;
  int requested = 0;
  std::vector<ManifoldSample> samples;  // samples[0] is the seed
  std::vector<Vec> unreached;           // θ¹ of the Halton points no continuation reached
};

// `seed` must lie on Ψ = 0 (|Ψ| ≤ 1e-9) with J2 regular there, else ConfigError.
SampledManifold sample_manifold(const Constraint& c, const Vec& seed, const SampleOptions& o);

// A configuration on Ψ = 0 near `q`, by minimum-norm Newton θ ← θ − J⁺Ψ on all joints; throws
// ConfigError naming the constraint when it does not converge.
Vec project_onto(const Constraint& c, const Vec& q);

// θ on Ψ = 0 with θ¹ = theta1, continued from `from` (on the manifold) as in the file comment;
// nullopt where the continuation ends first.
std::optional<Vec> continue_to(const Constraint& c, const Partition& P, const Vec& from,
                               const Vec& theta1, double max_step, double singular_tol);

struct SingularPoint {
  Vec q;
  double margin = 0.0;    // σ_min(J2) there
  bool polished = false;  // reached by the Newton polish (else the minimiser's point)
  int start = -1;         // the sample the minimisation started from
};

struct SampledPointConditions {
  Condition2Point c2;
  double c1 = 0.0, best_margin = 0.0;
  BoxMinimum c3;
};

struct SampledConditionsReport {
  SampledManifold manifold;
  ConditionsOptions options;
  std::vector<SampledPointConditions> points;  // one per sample
  // Condition 1.
  bool c1_holds = true;
  double c1_max = 0.0;
  int c1_evaluated = 0;
  // Condition 2.
  bool c2_holds = false;
  double min_margin = 0.0;  // over the samples and the minimisations
  Vec at_min_margin;
  double max_norm_X = 0.0;  // over the samples
  double min_best_margin = 0.0;
  std::vector<SingularPoint> singular;  // distinct minima with σ_min ≤ singular_tol
  std::vector<SingularPoint> minima;    // every minimisation's result
  // Condition 3.
  bool c3_holds = false, c3_proven = false;  // value > 0 everywhere; lower bound > 0 too
  double min_lambda = 0.0, min_lower_bound = 0.0;
  Vec at_min_lambda;
  BoxVertex worst_vertex;
  int failing_samples = 0;
  int distinct_vertices = 0;  // vertices found as minimisers over the samples
  std::optional<double> at_true, at_hat0;
  std::optional<bool> box_holds_true;
  // Condition3Set::kConsistent: the check over that set at every sample (points[i].c3 then holds
  // its value and certified bound, with no vertex; worst_vertex is empty).
  std::optional<ConsistentCondition3> consistent;
};

SampledConditionsReport check_sampled_conditions(const RobotModel& robot, const Constraint& c,
                                                 SampledManifold manifold,
                                                 const ConditionsOptions& o,
                                                 int minimisations = 8);

// Conditions 2 and 3 along θ_d(t), t ∈ [0, T], sampled at max(2001, 200 T + 1) times and refined
// in t (condition 3 over the whole box, as condition3_over_box, or over the consistent set).
struct SampledPath {
  int samples = 0;
  double T = 0.0;
  bool on_constraint = false;
  double max_abs_psi = 0.0;
  double min_margin = 0.0, t_min_margin = 0.0;
  double max_norm_X = 0.0;
  double min_lambda = 0.0, t_min_lambda = 0.0, min_lower_bound = 0.0;
  BoxVertex vertex;
  std::optional<ConsistentCondition3> consistent;  // kConsistent: over that set, at the samples
  bool good = false;
  std::vector<Vec> theta;
};
SampledPath check_sampled_path(const RobotModel& robot, const Constraint& c,
                               const DesiredTrajectory& desired, double T,
                               const ConditionsOptions& o);

struct ConditionsProvenance;  // report.h
std::string sampled_conditions_json(const SampledConditionsReport& r,
                                    const std::optional<SampledPath>& path,
                                    const ConditionsProvenance& from);
std::string sampled_conditions_summary(const SampledConditionsReport& r,
                                       const std::optional<SampledPath>& path,
                                       const ConditionsProvenance& from);
// The figure: the samples in the plane of the first two joints of θ¹ (r ≥ 2) or over θ¹ and
// σ_min(J2) (r = 1), coloured by the condition-2 margin, with the singular points and θ_d¹(t).
std::string sampled_conditions_figure_script(const SampledConditionsReport& r,
                                             const std::optional<SampledPath>& path,
                                             const ConditionsProvenance& from);

}  // namespace hinfcon::conditions
