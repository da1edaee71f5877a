#pragma once
// Built-in task-space surfaces, written as templated functors for TaskSpaceConstraint.
// Constants enter as lift<T>(c): the functors also run on nested Jets (constraint.h).
// Each Ψ is a signed distance (m), so λ is the surface's force on the end effector along the
// surface normal, in N.
#include <cmath>
#include <memory>

#include <Eigen/Core>

#include "hinfcon/constraint/constraint.h"

namespace hinfcon {

// A straight line in the task plane: Ψ = n·(p − p0), |n| = 1.
// The reference wall x = 1.2 is p0 = (1.2, 0), n = (1, 0): Ψ = x − 1.2.
struct LineSurface {
  double px, py, nx, ny;  // point on the line and unit normal
  template <class T>
  void operator()(const T* p, T* psi) const {
    psi[0] = lift<T>(nx) * (p[0] - lift<T>(px)) + lift<T>(ny) * (p[1] - lift<T>(py));
  }
};

// A circle in the task plane: Ψ = |p − c| − r (outward normal).
struct CircleSurface {
  double cx, cy, r;
  template <class T>
  void operator()(const T* p, T* psi) const {
    using std::sqrt;
    const T dx = p[0] - lift<T>(cx), dy = p[1] - lift<T>(cy);
    psi[0] = sqrt(dx * dx + dy * dy) - lift<T>(r);
  }
};

// Factories. `normal` is normalised; a zero normal or a non-positive radius is a ConfigError.
std::shared_ptr<Constraint> make_line_constraint(std::shared_ptr<const RobotModel> robot,
                                                 const Eigen::Vector2d& point,
                                                 const Eigen::Vector2d& normal);
std::shared_ptr<Constraint> make_circle_constraint(std::shared_ptr<const RobotModel> robot,
                                                   const Eigen::Vector2d& centre, double radius);

// Surfaces for spatial arms (task_dim 3), on the robot's end-effector point (for a SerialChain,
// the tool point in the last link frame).
// A plane: Ψ = n·(p − p0), |n| = 1.
struct PlaneSurface {
  double px, py, pz, nx, ny, nz;  // point on the plane and unit normal
  template <class T>
  void operator()(const T* p, T* psi) const {
    psi[0] = lift<T>(nx) * (p[0] - lift<T>(px)) + lift<T>(ny) * (p[1] - lift<T>(py)) +
             lift<T>(nz) * (p[2] - lift<T>(pz));
  }
};

// A sphere: Ψ = |p − c| − r (outward normal).
struct SphereSurface {
  double cx, cy, cz, r;
  template <class T>
  void operator()(const T* p, T* psi) const {
    using std::sqrt;
    const T dx = p[0] - lift<T>(cx), dy = p[1] - lift<T>(cy), dz = p[2] - lift<T>(cz);
    psi[0] = sqrt(dx * dx + dy * dy + dz * dz) - lift<T>(r);
  }
};

// Factories as above; the robot must have a 3-D task space.
std::shared_ptr<Constraint> make_plane_constraint(std::shared_ptr<const RobotModel> robot,
                                                  const Eigen::Vector3d& point,
                                                  const Eigen::Vector3d& normal);
std::shared_ptr<Constraint> make_sphere_constraint(std::shared_ptr<const RobotModel> robot,
                                                   const Eigen::Vector3d& centre, double radius);

}  // namespace hinfcon
