#pragma once
/// The placement task (Sec. V): an opening in the table above a receptacle, and the candidate
/// target poses of the object that fit it.

#include <Eigen/Geometry>
#include <array>

namespace cplace {

/// The placement region R_place as the pipeline knows it: a rectangular opening in the table top
/// above a receptacle. The opening frame has its origin at the centre of the opening in the table's
/// top surface, z up (world z), x and y along the opening's sides.
struct Opening {
  Eigen::Isometry3d T_world_opening = Eigen::Isometry3d::Identity();
  /// Side lengths of the opening along the opening frame's x and y, metres.
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
  /// Depth of the receptacle below the table top, metres.
  double depth = 0.0;

  /// Throws std::invalid_argument naming the bad field (non-positive sizes, non-rigid pose).
  void validate() const;

  /// The opening's four corners on the table top, world frame, counter-clockwise seen from above
  /// (+x+y first).
  std::array<Eigen::Vector3d, 4> corners_world() const;

  /// Whether `point_world` lies in the receptacle's volume (the opening's footprint, from the table
  /// top down to the receptacle's floor), that volume grown by `tolerance` metres on every side.
  bool contains(const Eigen::Vector3d& point_world, double tolerance = 0.0) const;
};

/// One candidate target pose of the object inside the receptacle.
struct Placement {
  /// Object frame to world frame at the target (the object resting at the receptacle's centre).
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  /// The axis of the object's enclosing box that points down (world −z) at the target, as a signed
  /// unit axis of the box frame: 0 = +x, 1 = −x, 2 = +y, 3 = −y, 4 = +z, 5 = −z.
  int down_axis = 0;
  /// Clearance left between the enclosing box and the opening on each side (x, y of the opening
  /// frame) and between the box top and the table top (z; negative when it sticks out), metres.
  Eigen::Vector3d clearance = Eigen::Vector3d::Zero();
};

}  // namespace cplace
