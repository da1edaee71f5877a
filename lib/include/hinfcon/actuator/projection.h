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

// out = Pr{rate} at θ̂, for rate = Γ y already multiplied by the (diagonal, positive) gain.
// Allocation-free (it runs inside right-hand-side evaluations); out may alias rate.
void project(const Box& box, const Eigen::Ref<const Eigen::VectorXd>& theta_hat,
             const Eigen::Ref<const Eigen::VectorXd>& rate, Eigen::Ref<Eigen::VectorXd> out,
             const ProjectionOptions& opt = {});

}  // namespace hinfcon
