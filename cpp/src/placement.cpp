#include "cplace/placement.h"

#include <cmath>
#include <stdexcept>

#include "cplace/pose.h"

namespace cplace {

void Opening::validate() const {
  check_rigid_transform(T_world_opening, "T_world_opening");
  if (!size.allFinite() || (size.array() <= 0.0).any()) {
    throw std::invalid_argument("size: expected two positive finite side lengths in metres");
  }
  if (!std::isfinite(depth) || depth <= 0.0) {
    throw std::invalid_argument("depth: expected a positive finite receptacle depth in metres");
  }
}

std::array<Eigen::Vector3d, 4> Opening::corners_world() const {
  const double hx = 0.5 * size.x(), hy = 0.5 * size.y();
  return {T_world_opening * Eigen::Vector3d(hx, hy, 0),
          T_world_opening * Eigen::Vector3d(-hx, hy, 0),
          T_world_opening * Eigen::Vector3d(-hx, -hy, 0),
          T_world_opening * Eigen::Vector3d(hx, -hy, 0)};
}

bool Opening::contains(const Eigen::Vector3d& point_world, double tolerance) const {
  const Eigen::Vector3d p = T_world_opening.inverse() * point_world;
  return std::abs(p.x()) <= 0.5 * size.x() + tolerance &&
         std::abs(p.y()) <= 0.5 * size.y() + tolerance && p.z() <= tolerance &&
         p.z() >= -depth - tolerance;
}

}  // namespace cplace
