#include "cplace/pose.h"

#include <cmath>
#include <stdexcept>

namespace cplace {

bool is_rotation(const Eigen::Matrix3d& rotation, double tolerance) {
  if (!rotation.allFinite()) return false;
  const double orthogonality =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthogonality <= tolerance && std::abs(rotation.determinant() - 1.0) <= tolerance;
}

Eigen::Isometry3d rigid_transform_from_matrix(const Eigen::Matrix4d& matrix,
                                              const std::string& name, double tolerance) {
  if (!matrix.allFinite()) {
    throw std::invalid_argument(name +
                                ": expected a finite 4x4 rigid transform, got non-finite entries");
  }
  const Eigen::RowVector4d last_row(0.0, 0.0, 0.0, 1.0);
  if ((matrix.row(3) - last_row).cwiseAbs().maxCoeff() > tolerance) {
    throw std::invalid_argument(
        name + ": expected the last row of a 4x4 rigid transform to be (0, 0, 0, 1)");
  }
  const Eigen::Matrix3d rotation = matrix.topLeftCorner<3, 3>();
  if (!is_rotation(rotation, tolerance)) {
    throw std::invalid_argument(name +
                                ": expected the upper-left 3x3 block to be a rotation matrix "
                                "(orthonormal, determinant +1)");
  }
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = rotation;
  transform.translation() = matrix.topRightCorner<3, 1>();
  return transform;
}

void check_rigid_transform(const Eigen::Isometry3d& transform, const std::string& name,
                           double tolerance) {
  rigid_transform_from_matrix(transform.matrix(), name, tolerance);
}

Points transform_points(const Eigen::Isometry3d& transform,
                        const Eigen::Ref<const Points>& points) {
  return (points * transform.linear().transpose()).rowwise() + transform.translation().transpose();
}

}  // namespace cplace
