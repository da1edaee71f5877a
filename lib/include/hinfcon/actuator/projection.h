#pragma once
// Projection Pr{·} for the adaptive laws (76), (77) on a box {lower ≤ θ̂ ≤ upper}, with a diagonal
// adaptation gain Γ. Any such projection must satisfy, for every θ inside the box,
//   (θ̂ − θ)ᵀ Γ⁻¹ Pr{Γ y} ≤ (θ̂ − θ)ᵀ y      (paper/NOTES.md)
// and keep θ̂ in the box.
#include <Eigen/Core>

namespace hinfcon {

struct Box {
  Eigen::VectorXd lower, upper;
  bool contains(const Eigen::VectorXd& x) const;
  // Throws ConfigError (naming `where`) unless sizes match and lower < upper component-wise.
  void validate(const char* where) const;
};

enum class ProjectionKind {
  kSwitching,  // zero every component of Γy that points outward at (or beyond) its face
  kSmooth,     // scale an outward component by a factor that goes 1 → 0 over a layer of relative
               // width `layer` inside the face (continuous in θ̂; the box is still invariant)
};

struct ProjectionOptions {
  ProjectionKind kind = ProjectionKind::kSmooth;
  double layer = 1e-2;  // kSmooth: width of the boundary layer as a fraction of (upper − lower)
};
// kSmooth is the default: the switching projection makes the adaptive law discontinuous on every
// face, where a variable-step integrator either chatters (the estimate steps across the face and
// back) or, with a difference-quotient Jacobian, freezes the component (../shared/TOOLCHAIN.md).
// The smooth factor is s(x) = x²(3 − 2x) of x = (distance to the face)/(layer width) ∈ [0, 1],
// so Pr{·} is C¹ in θ̂ and needs no event location; it is exactly zero on the face, so the box
// stays invariant (an estimate approaching a face slows down like 1/t and never reaches it). Its
// price: the projection property holds only for true values at least one layer inside the box
// (property_box); a true value inside the layer can make (θ̂ − θ)ᵀΓ⁻¹Pr{Γy} exceed (θ̂ − θ)ᵀy.

// out = Pr{rate} at θ̂, for rate = Γ y already multiplied by the (diagonal, positive) gain.
// Allocation-free (it runs inside right-hand-side evaluations); out may alias rate.
void project(const Box& box, const Eigen::Ref<const Eigen::VectorXd>& theta_hat,
             const Eigen::Ref<const Eigen::VectorXd>& rate, Eigen::Ref<Eigen::VectorXd> out,
             const ProjectionOptions& opt = {});

// The set of true values θ for which the projection property above holds: the box itself for
// kSwitching, the box shrunk by layer · (upper − lower) on every side for kSmooth. A controller
// should check that the true parameters (in simulation) or their plausible range lie in it.
Box property_box(const Box& box, const ProjectionOptions& opt = {});
// Throws ConfigError (naming `where`) unless 0 < layer < 1/2 (the two layers of a component must
// not overlap); the switching kind ignores the layer.
void validate(const ProjectionOptions& opt, const char* where);

}  // namespace hinfcon

namespace hinfcon {

// Physical consistency of a serial chain's parameter estimate (robot/serial_chain.h: ten
// parameters per link, [m, m c, I about the link frame origin]). Link i is physically consistent
// when its pseudo-inertia (Wensing, Kim & Slotine, "Linear Matrix Inequalities for Physically
// Consistent Inertial Parameter Identification: A Statistical Perspective on the Mass
// Distribution", IEEE RA-L 3(1), 2018, (6)–(10))
//   J_i = [½tr(Ī)𝟙 − Ī   h]      h = m c,  Ī the inertia tensor about the frame origin,
//         [hᵀ            m] ⪰ 0,
// the second moment ∫[x; 1][x; 1]ᵀ dm of a non-negative mass density. J_i is linear in Φ1_i, so
// the consistent set C = {Φ : J_i(Φ) ⪰ 0 for every link} is convex, and g_i(Φ) = λ_min(J_i(Φ)) is
// concave: for any Φ, λ_min(J_i(Φ)) ≤ g_i(Φ̂) + n_iᵀ(Φ − Φ̂) with n_i = ∇g_i(Φ̂) = vᵀ(∂J_i/∂Φ)v
// (v the unit eigenvector of λ_min; a supergradient where λ_min is repeated).
struct ConsistencyProjection {
  int links = 0;             // the estimate holds 10 parameters per link, link by link
  Eigen::VectorXd layer;     // δ_i > 0 per link, in the units of J (kg m²)
};

// The pseudo-inertia J of one link's ten parameters (serial_chain.h's order).
Eigen::Matrix4d pseudo_inertia(const Eigen::Ref<const Eigen::VectorXd>& phi_link);
// λ_min of every link's pseudo-inertia.
Eigen::VectorXd pseudo_inertia_min_eigenvalues(const Eigen::Ref<const Eigen::VectorXd>& phi,
                                               int links);

// out = Pr{rate} for rate = Γ y (Γ diagonal, positive, its diagonal `gamma`): for every link with
// g_i = λ_min(J_i(Φ̂)) < δ_i whose rate decreases g_i (n_iᵀ rate < 0),
//   Pr{Γy}_i = Γy_i − c_i (n_iᵀΓy_i / n_iᵀΓn_i) Γ n_i,
//   c_i = 1 − s(g_i/δ_i) with s(x) = x²(3 − 2x) on [0, 1] (c_i = 1 for g_i ≤ 0, 0 for g_i ≥ δ_i),
// the Γ-metric removal of the outward normal component, smoothed over the layer 0 ≤ g_i ≤ δ_i as
// the box's kSmooth is. Links own disjoint blocks of Φ and Γ is diagonal, so the normals are
// Γ-orthogonal and the links are projected independently. What the proofs need, kept:
//  - Φ̃ᵀΓ⁻¹Pr{Γy} ≤ Φ̃ᵀy for every true Φ with λ_min(J_i(Φ)) ≥ δ_i (Φ̃ = Φ̂ − Φ): the removed
//    term is −c_i (n_iᵀΓy)(n_iᵀΦ̃)/(n_iᵀΓn_i), with n_iᵀΓy < 0 and, by concavity,
//    n_iᵀΦ̃ ≤ g_i(Φ̂) − λ_min(J_i(Φ)) ≤ δ_i − δ_i = 0; so V̇ with the projection is at most V̇
//    without it in (41), (73), and the dissipation inequalities (96), (107) keep their slack sign;
//  - the consistent set is invariant: at g_i = 0, ġ_i = n_iᵀPr{Γy}_i = 0 when the rate points out.
// Allocation-free apart from Eigen's fixed 4×4 eigen-solver; out may alias rate.
void project_consistent(const ConsistencyProjection& c,
                        const Eigen::Ref<const Eigen::VectorXd>& theta_hat,
                        const Eigen::Ref<const Eigen::VectorXd>& gamma,
                        const Eigen::Ref<const Eigen::VectorXd>& rate,
                        Eigen::Ref<Eigen::VectorXd> out);
// Throws ConfigError (naming `where`) unless links ≥ 1 and every δ_i is finite and positive.
void validate(const ConsistencyProjection& c, const char* where);

// The nearest point of {J_i ⪰ floor·𝟙 for every link} to Φ in the Frobenius norm of the
// pseudo-inertias: each J_i's eigenvalues below `floor` are raised to it (the projection onto
// the shifted cone, J ↦ Φ_i being linear and one-to-one: m = J₄₄, h = J₁:₃,₄, Σ = J₁:₃,₁:₃,
// Ī = tr(Σ)𝟙 − Σ). For a published table or an identified estimate that is not consistent; a
// consistent Φ is returned unchanged. floor ≥ 0.
Eigen::VectorXd consistent_point(const Eigen::Ref<const Eigen::VectorXd>& phi, int links,
                                 double floor = 0.0);

}  // namespace hinfcon
