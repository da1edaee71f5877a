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
