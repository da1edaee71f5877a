#pragma once
// Theorem 1's condition 3, (1+α)I + κM̂ non-singular, over the set the law keeps Φ̂1 in when the
// scenario sets controller.phi1_projection = "consistent" (actuator/projection.h):
//   C = {Φ : J_i(Φ_i) ⪰ 0 for every link i},
// J_i the pseudo-inertia of link i's ten parameters (Wensing, Kim & Slotine, RA-L 2018). That
// projection has no other bound (the box of (76) is not used with it), so C is the whole set.
// C is a convex cone holding Φ = 0, where (1+α)I + κM̂ = (1+α)I. Hence, at one θ,
//   min over C of λ_min((1+α)I + κM(θ; Φ̂)) = 1+α  when M(θ; Φ) ⪰ 0 for every Φ ∈ C,
//                                           = −∞   otherwise (a Φ ∈ C with vᵀM v < 0, scaled up).
// Two checks, each of which can fail:
//  - certified (serial chains): M(θ; Φ)_jk = Σ_i tr(E_ij J_i E_ikᵀ), E_ij = [[ω_ij]×, v_ij] the
//    3×4 velocity field of link i for unit θ̇_j (a point x of the link moves with E_ij [x; 1]), is
//    twice the links' kinetic energy ½ tr(V J Vᵀ); so vᵀMv = Σ_i tr(V_i J_i V_iᵀ) ≥ 0 for every
//    J_i ⪰ 0 (V_i = Σ_j v_j E_ij) and the minimum 1+α is a bound. It is granted only where this
//    form reproduces the robot's own M, i.e. its regressor's parameter basis (8), to
//    kCertificateTol: a model whose M is not the links' kinetic energy is not certified.
//  - sampled: the extreme rays of C are rank-one pseudo-inertias J_i = uuᵀ on one link (a point
//    mass at x = u₁:₃/u₄, or its limit u₄ → 0), so M ⪰ 0 on C iff vᵀM(θ; Φ(uuᵀ))v ≥ 0 for every
//    link and unit u, v. That minimum is searched by alternating the two eigenvectors from
//    several starts (never increasing); a value below −kRankOneFloor (relative to the link's M
//    scale) gives a consistent witness Φ̂ = s Φ(uuᵀ) with λ_min((1+α)I + κM̂) = −(1+α).
#include <optional>
#include <string>
#include <vector>

#include "hinfcon/robot/robot_model.h"

namespace hinfcon::conditions {

// The parameter basis of M: M(θ; Φ) = Σ_k Φ_k M_k(θ), from n + 1 regressor calls (8).
std::vector<Mat> mass_parameter_basis(const RobotModel& robot, const Vec& q);
// The same basis from the kinetic-energy form above (serial chains only): M_k = Σ_i tr(E_ij
// J_i(e_k) E_ilᵀ), with the chain's own joint poses and link velocities (chain_dynamics.h).
// Throws ConfigError for a robot that is not a serial chain.
std::vector<Mat> kinetic_mass_basis(const RobotModel& robot, const Vec& q);

// Agreement of the two bases that certifies the bound: max_k ‖M_k − M_kᴷ‖ ≤ this × max_k ‖M_k‖
// (entries; both are sums of at most 7 × 10 products rounded once each: a few 1e-16).
inline constexpr double kCertificateTol = 1e-10;
// A rank-one value counts as negative below −kRankOneFloor × max_k ‖M_k‖ of its link: a point
// mass on the first joint's axis gives exactly 0, computed to a few roundings of the basis.
inline constexpr double kRankOneFloor = 1e-12;

struct ConsistentMinimum {
  double value = 0.0;  // smallest λ_min((1+α)I + κM̂) found on C: 1+α (Φ̂ = 0), −(1+α) (witness)
  double lower_bound = 0.0;   // 1+α when certified, else −∞
  bool certified = false;     // the kinetic-energy form reproduces M (serial chains)
  double certificate_residual = 0.0;  // relative; NaN for a robot that is not a serial chain
  double rank_one_min = 0.0;  // min over links, unit u, v of vᵀM(θ; Φ(uuᵀ))v / the link's scale
  int link = -1;              // the link (0-based) attaining it
  std::optional<ParamVec> witness;  // a Φ̂ ∈ C with λ_min((1+α)I + κM̂) ≤ 0
};

// Condition 3 over C at one θ; the robot must hold ten parameters per joint (ConfigError).
ConsistentMinimum condition3_over_consistent(const RobotModel& robot, const Vec& q, double alpha,
                                             double kappa, int starts = 12);

// The ten parameters [m, h, Ī] of a pseudo-inertia J (the inverse of pseudo_inertia: m = J₄₄,
// h = J₁:₃,₄, Ī = tr(Σ)𝟙 − Σ with Σ = J₁:₃,₁:₃).
Eigen::Matrix<double, 10, 1> parameters_of_pseudo_inertia(const Eigen::Matrix4d& J);

// Condition 3 over C along several configurations (a manifold's samples or trace points, a
// path), with where the extremes lie.
struct ConsistentCondition3 {
  bool holds = false;   // no witness at any configuration
  bool proven = false;  // certified at every configuration
  double min_value, min_lower_bound, min_rank_one;  // +∞ before the first add
  double max_certificate_residual = 0.0;             // NaN when not a serial chain
  int points = 0, failing = 0, certified = 0;
  Vec at;                           // the configuration of min_value (ties: of min_rank_one)
  std::optional<ParamVec> witness;  // at `at`
  ConsistentCondition3();
  void add(const Vec& q, const ConsistentMinimum& c);
};
ConsistentCondition3 consistent_condition3_over(const RobotModel& robot, const std::vector<Vec>& qs,
                                                double alpha, double kappa);

// What the check is, for reports.
std::string consistent_set_text();
std::string consistent_check_text(const ConsistentCondition3& r);

}  // namespace hinfcon::conditions
