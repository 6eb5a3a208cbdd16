#include "cplace/placement_generator.h"

#include <cmath>
#include <stdexcept>

namespace cplace {

void PlacementParams::validate() const {
  if (!std::isfinite(min_clearance) || min_clearance < 0.0) {
    throw std::invalid_argument("min_clearance: expected a finite distance >= 0 in metres");
  }
}

const std::vector<Eigen::Matrix3d>& axis_aligned_rotations() {
  static const std::vector<Eigen::Matrix3d> rotations = [] {
    std::vector<Eigen::Matrix3d> out;
    // Every signed permutation matrix with determinant +1: the image of the box's z axis (the six
    // directions) times the four turns about it.
    for (int down = 0; down < 6; ++down) {
      for (int turn = 0; turn < 4; ++turn) {
        const int axis = down / 2;
        const double sign = down % 2 == 0 ? 1.0 : -1.0;
        // Columns: where the box's x, y, z go. Box axis `axis` (with `sign`) points down (−z).
        Eigen::Matrix3d r = Eigen::Matrix3d::Zero();
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        r(2, axis) = -sign;
        r(0, a1) = 1.0;
        r(1, a2) = -sign;  // (a1, a2, axis) -> (x, y, z) is cyclic: det = (-sign)(-sign) = +1
        const Eigen::Matrix3d yaw =
            Eigen::AngleAxisd(turn * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        out.push_back((yaw * r).array().round().matrix());
      }
    }
    return out;
  }();
  return rotations;
}

PlacementGenerator::PlacementGenerator(const PlacementParams& params) : params_(params) {
  params_.validate();
}

std::vector<Placement> PlacementGenerator::generate(const ObjectModel& model,
                                                    const Opening& opening,
                                                    bool conservative) const {
  opening.validate();
  const OrientedBox smallest = model.enclosing_box(conservative, Frame::kObject);
  std::vector<Placement> out = generate(smallest, opening);
  // The box upright on the first view's table, after the minimum-volume box's placements, when
  // it is smaller along some side (else it fits nowhere the first does: sides sorted alike).
  const OrientedBox upright = model.upright_box(conservative, Frame::kObject);
  if (((upright.extents - smallest.extents).array() < -0.5e-3).any()) {
    std::vector<Placement> more = generate(upright, opening);
    out.insert(out.end(), more.begin(), more.end());
  }
  return out;
}

std::vector<Placement> PlacementGenerator::generate(const OrientedBox& box,
                                                    const Opening& opening) const {
  opening.validate();
  if (!box.extents.allFinite() || (box.extents.array() <= 0.0).any()) {
    throw std::invalid_argument("box: expected positive finite extents");
  }
  // B_place in the opening frame: x, y within the footprint, z from −depth to the table top.
  const Eigen::Vector3d place_extents(opening.size.x(), opening.size.y(), opening.depth);
  const Eigen::Vector3d place_centre(0.0, 0.0, -0.5 * opening.depth);
  const Eigen::Isometry3d T_box_object = box.pose.inverse();
  std::vector<Placement> out;
  for (const Eigen::Matrix3d& rotation : axis_aligned_rotations()) {
    const Eigen::Vector3d extents = rotation.cwiseAbs() * box.extents;
    const Eigen::Vector3d slack = place_extents - extents;
    if ((slack.array() < 2.0 * params_.min_clearance - 1e-12).any()) continue;
    Eigen::Isometry3d T_opening_box = Eigen::Isometry3d::Identity();
    T_opening_box.linear() = rotation;
    T_opening_box.translation() = place_centre;
    Placement placement;
    placement.T_world_object = opening.T_world_opening * T_opening_box * T_box_object;
    for (int axis = 0; axis < 3; ++axis) {
      if (std::abs(rotation(2, axis)) > 0.5) {
        placement.down_axis = 2 * axis + (rotation(2, axis) < 0.0 ? 0 : 1);
      }
    }
    placement.clearance << 0.5 * slack.x(), 0.5 * slack.y(),
        place_centre.z() * -1.0 - 0.5 * extents.z();
    out.push_back(placement);
  }
  return out;
}

}  // namespace cplace
