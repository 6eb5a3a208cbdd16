#pragma once
/// The placement task (Sec. V): where the object must end (an opening in the table above a
/// receptacle, a region of the table top, a slot between two walls on it) and how it must be
/// turned there; and the candidate target poses of the object that meet it.

#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <optional>
#include <string>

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

/// A constraint on the object's orientation at its placement: the object frame's world rotation
/// must be `R_world_object` within `tolerance`, or, with `free_yaw`, any turn of it about the world
/// vertical (then only which way of the object points up is fixed: "upside down").
struct OrientationConstraint {
  Eigen::Matrix3d R_world_object = Eigen::Matrix3d::Identity();
  bool free_yaw = false;
  /// Largest angle to an allowed orientation, radians.
  double tolerance = 0.17453292519943295 /* 10 degrees */;

  /// The constraint relative to the object's initial orientation (as the first view found it):
  /// `R_world_turn` applied in the world frame to `R_world_object_initial`. "Upside down" is a half
  /// turn about a horizontal axis with a free yaw; "turned 90 degrees about the table normal" a
  /// quarter turn about world z without one.
  static OrientationConstraint relative(const Eigen::Matrix3d& R_world_object_initial,
                                        const Eigen::Matrix3d& R_world_turn, bool free_yaw,
                                        double tolerance = 0.17453292519943295 /* 10 degrees */);

  /// Angle from `R_world_object` (the object frame's world rotation) to the nearest allowed
  /// orientation, radians: the geodesic angle, or with a free yaw the angle between the object's
  /// up direction and world up.
  double error(const Eigen::Matrix3d& R_world_object) const;
  bool satisfied(const Eigen::Matrix3d& R_world_object) const;

  /// Throws std::invalid_argument naming the field (a rotation that is not one, a tolerance
  /// outside [0, pi]).
  void validate() const;
};

/// What kind of region the object is placed in.
enum class RegionKind {
  kOpening,  ///< into the receptacle under an opening in the table (the paper's task)
  kTable,    ///< onto a rectangle of the table top
  kSlot,     ///< onto the table top between two walls standing along the region's y sides
};

/// "opening", "table" or "slot".
const char* to_string(RegionKind kind);

/// A placement task: a region with an optional orientation constraint. Every region is entered
/// from above (the planner's insertion is straight down). For kOpening the region is `opening`;
/// for kTable and kSlot it is the box `region_size` (x, y: the footprint; z: the height the object
/// must stay below, infinity for none) standing on the table top at `T_world_region` (origin at
/// the footprint's centre in the table's top surface, z up). A slot's walls stand just outside
/// the footprint's two sides along y (at x = ±size.x / 2), `region_size.z` tall.
struct PlacementTask {
  RegionKind kind = RegionKind::kOpening;
  Opening opening;
  Eigen::Isometry3d T_world_region = Eigen::Isometry3d::Identity();
  Eigen::Vector3d region_size = Eigen::Vector3d(0.0, 0.0, std::numeric_limits<double>::infinity());
  std::optional<OrientationConstraint> orientation;

  /// The opening task (the default and the benchmark's).
  static PlacementTask into_opening(const Opening& opening);
  /// A region of the table top of footprint `size` (x, y), no height limit.
  static PlacementTask on_table(const Eigen::Isometry3d& T_world_region,
                                const Eigen::Vector2d& size);
  /// A slot of footprint `size` (x, y) between walls `height` tall.
  static PlacementTask in_slot(const Eigen::Isometry3d& T_world_region, const Eigen::Vector2d& size,
                               double height);

  /// A copy with `constraint` on the object's orientation.
  PlacementTask with_orientation(const OrientationConstraint& constraint) const;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;

  /// The footprint's four corners on the table top, world frame, counter-clockwise seen from
  /// above (+x+y first): the opening's for kOpening.
  std::array<Eigen::Vector3d, 4> corners_world() const;

  /// The frame of the region: the opening's for kOpening, else T_world_region.
  const Eigen::Isometry3d& T_world_frame() const;

  /// Whether `point_world` lies in the region's volume grown by `tolerance` on every side: the
  /// receptacle for kOpening, the box over the footprint (from the table top up to its height)
  /// otherwise.
  bool contains(const Eigen::Vector3d& point_world, double tolerance = 0.0) const;
};

/// One candidate target pose of the object in the task's region.
struct Placement {
  /// Object frame to world frame at the target (the object at the receptacle's centre, or resting
  /// on the table at the centre of the region's footprint).
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  /// The axis of the object's enclosing box that points down (world −z) at the target, as a signed
  /// unit axis of the box frame: 0 = +x, 1 = −x, 2 = +y, 3 = −y, 4 = +z, 5 = −z.
  int down_axis = 0;
  /// Clearance left between the enclosing box and the region on each side (x, y of the region's
  /// frame) and, for an opening, between the box top and the table top (z; negative when it
  /// sticks out), for a region of the table top below its height (infinity: none), metres.
  Eigen::Vector3d clearance = Eigen::Vector3d::Zero();
  /// How far below T_world_object the object comes to rest, metres: for an opening, the drop from
  /// the receptacle's centre to its floor (the enclosing box's clearance to it; the paper's
  /// insertion lowers the object until the robot is stopped, not to the centre); 0 on the table.
  double floor_clearance = 0.0;
};

}  // namespace cplace
