#include "cplace/placement_generator.h"

#include <algorithm>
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
  return generate(model, PlacementTask::into_opening(opening), conservative);
}

std::vector<Placement> PlacementGenerator::generate(const OrientedBox& box,
                                                    const Opening& opening) const {
  return generate(box, PlacementTask::into_opening(opening));
}

std::vector<Placement> PlacementGenerator::generate(const ObjectModel& model,
                                                    const PlacementTask& task,
                                                    bool conservative) const {
  task.validate();
  const OrientedBox smallest = model.enclosing_box(conservative, Frame::kObject);
  std::vector<Placement> out = generate(smallest, task);
  // The box upright on the first view's table, after the minimum-volume box's placements, when
  // it is smaller along some side (else it fits nowhere the first does: sides sorted alike), or
  // when the task fixes the orientation: the upright box's faces are the ones the object rested
  // on, so its half and quarter turns are the ones that stand it on a face again.
  const OrientedBox upright = model.upright_box(conservative, Frame::kObject);
  if (task.orientation || ((upright.extents - smallest.extents).array() < -0.5e-3).any()) {
    std::vector<Placement> more = generate(upright, task);
    out.insert(out.end(), more.begin(), more.end());
  }
  return out;
}

namespace {

/// Whether some axis of the box (columns of `R_region_box`) is vertical: the box stands on a face.
bool stands_on_a_face(const Eigen::Matrix3d& R_region_box) {
  constexpr double kCosOneDegree = 0.99984769515639127;
  return R_region_box.row(2).cwiseAbs().maxCoeff() >= kCosOneDegree;
}

/// The box's rotations in the region frame that the task's orientation constraint asks for, where
/// they stand it on a face: the constraint's rotation, and with a free yaw its four turns about
/// the vertical that align the box's sides with the region's.
std::vector<Eigen::Matrix3d> constrained_rotations(const OrientationConstraint& constraint,
                                                   const Eigen::Matrix3d& R_world_region,
                                                   const Eigen::Matrix3d& R_object_box) {
  const Eigen::Matrix3d M = R_world_region.transpose() * constraint.R_world_object * R_object_box;
  std::vector<Eigen::Matrix3d> out;
  if (!stands_on_a_face(M)) return out;
  if (!constraint.free_yaw) {
    out.push_back(M);
    return out;
  }
  Eigen::Index vertical = 0;
  M.row(2).cwiseAbs().maxCoeff(&vertical);
  const Eigen::Index side = (vertical + 1) % 3;
  const double yaw = std::atan2(M(1, side), M(0, side));
  for (int turn = 0; turn < 4; ++turn) {
    const Eigen::Matrix3d Rz =
        Eigen::AngleAxisd(turn * M_PI / 2 - yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    out.push_back(Rz * M);
  }
  return out;
}

}  // namespace

std::vector<Placement> PlacementGenerator::generate(const OrientedBox& box,
                                                    const PlacementTask& task) const {
  task.validate();
  if (!box.extents.allFinite() || (box.extents.array() <= 0.0).any()) {
    throw std::invalid_argument("box: expected positive finite extents");
  }
  const bool opening = task.kind == RegionKind::kOpening;
  const Eigen::Isometry3d& T_world_frame = task.T_world_frame();
  // B_place in the region's frame: for an opening x, y within its footprint and z from −depth to
  // the table top; otherwise the footprint, from the table top up to the region's height.
  const Eigen::Vector3d place_extents =
      opening ? Eigen::Vector3d(task.opening.size.x(), task.opening.size.y(), task.opening.depth)
              : task.region_size;
  const Eigen::Isometry3d T_box_object = box.pose.inverse();
  std::vector<Eigen::Matrix3d> rotations = axis_aligned_rotations();
  if (task.orientation) {
    for (const Eigen::Matrix3d& r :
         constrained_rotations(*task.orientation, T_world_frame.linear(), box.pose.linear())) {
      const bool known = std::any_of(rotations.begin(), rotations.end(), [&](const auto& q) {
        return (q - r).cwiseAbs().maxCoeff() < 1e-9;
      });
      if (!known) rotations.push_back(r);
    }
  }
  std::vector<Placement> out;
  for (const Eigen::Matrix3d& rotation : rotations) {
    Eigen::Isometry3d T_frame_box = Eigen::Isometry3d::Identity();
    T_frame_box.linear() = rotation;
    const Eigen::Matrix3d R_world_object =
        T_world_frame.linear() * rotation * T_box_object.linear();
    if (task.orientation && !task.orientation->satisfied(R_world_object)) continue;
    // The box's extent along the region's axes (its sides, when it is axis-aligned).
    const Eigen::Vector3d extents = rotation.cwiseAbs() * box.extents;
    const Eigen::Vector3d slack = place_extents - extents;
    const double needed = 2.0 * params_.min_clearance - 1e-12;
    if (slack.x() < needed || slack.y() < needed) continue;
    if (opening ? slack.z() < needed : slack.z() < params_.min_clearance - 1e-12) continue;
    // At the receptacle's centre; on the table, resting on it at the footprint's centre.
    T_frame_box.translation() = opening ? Eigen::Vector3d(0.0, 0.0, -0.5 * task.opening.depth)
                                        : Eigen::Vector3d(0.0, 0.0, 0.5 * extents.z());
    Placement placement;
    placement.T_world_object = T_world_frame * T_frame_box * T_box_object;
    Eigen::Index down = 0;
    rotation.row(2).cwiseAbs().maxCoeff(&down);
    placement.down_axis = 2 * static_cast<int>(down) + (rotation(2, down) < 0.0 ? 0 : 1);
    placement.clearance << 0.5 * slack.x(), 0.5 * slack.y(),
        opening ? 0.5 * task.opening.depth - 0.5 * extents.z() : slack.z();
    placement.floor_clearance = opening ? 0.5 * slack.z() : 0.0;
    out.push_back(placement);
  }
  return out;
}

}  // namespace cplace
