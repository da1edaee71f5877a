#include "hinfcon/constraint/surfaces.h"

#include <cstdio>

namespace hinfcon {

std::shared_ptr<Constraint> make_line_constraint(std::shared_ptr<const RobotModel> robot,
                                                 const Eigen::Vector2d& point,
                                                 const Eigen::Vector2d& normal) {
  const double len = normal.norm();
  if (!(len > 1e-12)) throw ConfigError("line constraint: normal must be non-zero");
  const Eigen::Vector2d n = normal / len;
  char buf[160];
  std::snprintf(buf, sizeof buf, "line through (%.17g, %.17g) with unit normal (%.17g, %.17g)",
                point.x(), point.y(), n.x(), n.y());
  return std::make_shared<TaskSpaceConstraint<LineSurface, 2, 1>>(
      std::move(robot), LineSurface{point.x(), point.y(), n.x(), n.y()}, "line", buf);
}

std::shared_ptr<Constraint> make_circle_constraint(std::shared_ptr<const RobotModel> robot,
                                                   const Eigen::Vector2d& centre, double radius) {
  if (!(radius > 0.0)) throw ConfigError("circle constraint: radius must be positive");
  char buf[160];
  std::snprintf(buf, sizeof buf, "circle with centre (%.17g, %.17g) and radius %.17g", centre.x(),
                centre.y(), radius);
  return std::make_shared<TaskSpaceConstraint<CircleSurface, 2, 1>>(
      std::move(robot), CircleSurface{centre.x(), centre.y(), radius}, "circle", buf);
}

std::shared_ptr<Constraint> make_plane_constraint(std::shared_ptr<const RobotModel> robot,
                                                  const Eigen::Vector3d& point,
                                                  const Eigen::Vector3d& normal) {
  const double len = normal.norm();
  if (!(len > 1e-12)) throw ConfigError("plane constraint: normal must be non-zero");
  const Eigen::Vector3d n = normal / len;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "plane through (%.17g, %.17g, %.17g) with unit normal (%.17g, %.17g, %.17g)",
                point.x(), point.y(), point.z(), n.x(), n.y(), n.z());
  return std::make_shared<TaskSpaceConstraint<PlaneSurface, 3, 1>>(
      std::move(robot), PlaneSurface{point.x(), point.y(), point.z(), n.x(), n.y(), n.z()},
      "plane", buf);
}

std::shared_ptr<Constraint> make_sphere_constraint(std::shared_ptr<const RobotModel> robot,
                                                   const Eigen::Vector3d& centre, double radius) {
  if (!(radius > 0.0)) throw ConfigError("sphere constraint: radius must be positive");
  char buf[200];
  std::snprintf(buf, sizeof buf, "sphere with centre (%.17g, %.17g, %.17g) and radius %.17g",
                centre.x(), centre.y(), centre.z(), radius);
  return std::make_shared<TaskSpaceConstraint<SphereSurface, 3, 1>>(
      std::move(robot), SphereSurface{centre.x(), centre.y(), centre.z(), radius}, "sphere", buf);
}

}  // namespace hinfcon
