#include "cplace/placement.h"

#include <algorithm>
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

namespace cplace {

OrientationConstraint OrientationConstraint::relative(const Eigen::Matrix3d& R_world_object_initial,
                                                      const Eigen::Matrix3d& R_world_turn,
                                                      bool free_yaw, double tolerance) {
  if (!is_rotation(R_world_object_initial)) {
    throw std::invalid_argument("R_world_object_initial: expected a rotation matrix");
  }
  if (!is_rotation(R_world_turn)) {
    throw std::invalid_argument("R_world_turn: expected a rotation matrix");
  }
  OrientationConstraint c;
  c.R_world_object = R_world_turn * R_world_object_initial;
  c.free_yaw = free_yaw;
  c.tolerance = tolerance;
  c.validate();
  return c;
}

double OrientationConstraint::error(const Eigen::Matrix3d& R) const {
  if (free_yaw) {
    // The object-frame direction that must point up, where R takes it.
    const Eigen::Vector3d up = R * (R_world_object.transpose() * Eigen::Vector3d::UnitZ());
    return std::acos(std::clamp(up.z(), -1.0, 1.0));
  }
  const double c = 0.5 * ((R_world_object.transpose() * R).trace() - 1.0);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

bool OrientationConstraint::satisfied(const Eigen::Matrix3d& R) const {
  return error(R) <= tolerance + 1e-9;
}

void OrientationConstraint::validate() const {
  if (!is_rotation(R_world_object)) {
    throw std::invalid_argument("R_world_object: expected a rotation matrix");
  }
  if (!std::isfinite(tolerance) || tolerance < 0.0 || tolerance > M_PI) {
    throw std::invalid_argument("tolerance: expected an angle in [0, pi] radians");
  }
}

const char* to_string(RegionKind kind) {
  switch (kind) {
    case RegionKind::kOpening:
      return "opening";
    case RegionKind::kTable:
      return "table";
    case RegionKind::kSlot:
      return "slot";
  }
  return "?";
}

PlacementTask PlacementTask::into_opening(const Opening& opening) {
  PlacementTask task;
  task.kind = RegionKind::kOpening;
  task.opening = opening;
  task.validate();
  return task;
}

PlacementTask PlacementTask::on_table(const Eigen::Isometry3d& T_world_region,
                                      const Eigen::Vector2d& size) {
  PlacementTask task;
  task.kind = RegionKind::kTable;
  task.T_world_region = T_world_region;
  task.region_size << size, std::numeric_limits<double>::infinity();
  task.validate();
  return task;
}

PlacementTask PlacementTask::in_slot(const Eigen::Isometry3d& T_world_region,
                                     const Eigen::Vector2d& size, double height) {
  PlacementTask task;
  task.kind = RegionKind::kSlot;
  task.T_world_region = T_world_region;
  task.region_size << size, height;
  task.validate();
  return task;
}

PlacementTask PlacementTask::with_orientation(const OrientationConstraint& constraint) const {
  constraint.validate();
  PlacementTask out = *this;
  out.orientation = constraint;
  return out;
}

void PlacementTask::validate() const {
  if (kind == RegionKind::kOpening) {
    opening.validate();
  } else {
    check_rigid_transform(T_world_region, "T_world_region");
    if (std::abs(T_world_region.linear()(2, 2) - 1.0) > 1e-6) {
      throw std::invalid_argument("T_world_region: expected z along world z (the table's normal)");
    }
    if (!region_size.head<2>().allFinite() || (region_size.head<2>().array() <= 0.0).any()) {
      throw std::invalid_argument(
          "region_size: expected a positive finite footprint (x, y) in metres");
    }
    if (std::isnan(region_size.z()) || region_size.z() <= 0.0 ||
        (kind == RegionKind::kSlot && !std::isfinite(region_size.z()))) {
      throw std::invalid_argument(
          kind == RegionKind::kSlot
              ? "region_size: expected a positive finite wall height (z) in metres for a slot"
              : "region_size: expected a positive height (z) in metres, or infinity");
    }
  }
  if (orientation) orientation->validate();
}

std::array<Eigen::Vector3d, 4> PlacementTask::corners_world() const {
  if (kind == RegionKind::kOpening) return opening.corners_world();
  const double hx = 0.5 * region_size.x(), hy = 0.5 * region_size.y();
  return {T_world_region * Eigen::Vector3d(hx, hy, 0), T_world_region * Eigen::Vector3d(-hx, hy, 0),
          T_world_region * Eigen::Vector3d(-hx, -hy, 0),
          T_world_region * Eigen::Vector3d(hx, -hy, 0)};
}

const Eigen::Isometry3d& PlacementTask::T_world_frame() const {
  return kind == RegionKind::kOpening ? opening.T_world_opening : T_world_region;
}

bool PlacementTask::contains(const Eigen::Vector3d& point_world, double tolerance) const {
  if (kind == RegionKind::kOpening) return opening.contains(point_world, tolerance);
  const Eigen::Vector3d p = T_world_region.inverse() * point_world;
  return std::abs(p.x()) <= 0.5 * region_size.x() + tolerance &&
         std::abs(p.y()) <= 0.5 * region_size.y() + tolerance && p.z() >= -tolerance &&
         p.z() <= region_size.z() + tolerance;
}

}  // namespace cplace
