#pragma once
/// Rigid transforms at the library boundary. Poses are named world_T_x: `T_world_camera` maps
/// camera coordinates to world coordinates.

#include <Eigen/Geometry>
#include <string>

#include "cplace/types.h"

namespace cplace {

/// Converts a 4×4 matrix into a rigid transform, or throws std::invalid_argument naming `name`
/// when an entry is not finite, the last row is not (0, 0, 0, 1), or the rotation block is not a
/// proper rotation within `tolerance` (RᵀR = I, det R = 1).
Eigen::Isometry3d rigid_transform_from_matrix(const Eigen::Matrix4d& matrix,
                                              const std::string& name, double tolerance = 1e-6);

/// Whether `rotation` is a proper rotation within `tolerance` (finite, RᵀR = I, det R = 1).
bool is_rotation(const Eigen::Matrix3d& rotation, double tolerance = 1e-6);

/// Throws std::invalid_argument naming `name` when `transform` is not a rigid transform (see
/// rigid_transform_from_matrix).
void check_rigid_transform(const Eigen::Isometry3d& transform, const std::string& name,
                           double tolerance = 1e-6);

/// Applies `transform` to every row of `points`: returns T·p for each point p.
Points transform_points(const Eigen::Isometry3d& transform, const Eigen::Ref<const Points>& points);

}  // namespace cplace
