#pragma once
/// Grasps over the object model (Sec. V): the vacuum tool of the left arm and the two-finger hand
/// of the right arm. A grasp fixes where the tool is relative to the object.

#include <Eigen/Geometry>
#include <string>

namespace cplace {

/// Which gripper a grasp is for.
enum class GripperKind {
  kVacuum,   ///< the left arm's suction tool: cup axis along the tool's +z, into the surface
  kFingers,  ///< the right arm's parallel-jaw hand: approach along +z, fingers close along ±y
};

/// Parses "vacuum" or "fingers"; throws std::invalid_argument naming `argument` otherwise.
GripperKind gripper_kind_from_string(const std::string& name,
                                     const std::string& argument = "gripper");
/// "vacuum" or "fingers".
std::string to_string(GripperKind kind);

/// One grasp: the tool frame's pose in the object frame and a quality score (higher is better).
struct Grasp {
  GripperKind gripper = GripperKind::kVacuum;
  /// Tool (TCP) frame to object frame. Tool pose in the world = T_world_object · T_object_tool.
  Eigen::Isometry3d T_object_tool = Eigen::Isometry3d::Identity();
  /// Quality: higher first. Vacuum: closeness of the contact to the centroid of S ∪ U; fingers:
  /// antipodal alignment of the closing direction with the contact normals.
  double score = 0.0;
  /// Finger opening needed at the contacts, metres (0 for vacuum).
  double width = 0.0;
  /// Contact point (vacuum: the cup centre; fingers: midpoint between the contacts), object frame.
  Eigen::Vector3d contact = Eigen::Vector3d::Zero();
};

}  // namespace cplace
