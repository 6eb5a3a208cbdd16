#pragma once
/// Pinhole camera model in the OpenCV convention: x right, y down, z forward (the optical axis).
/// A pixel (u, v) has u along image columns and v along rows; the centre of the pixel in column c
/// and row r is at (u, v) = (c, r). Depth is the z coordinate in the camera frame, in metres.

#include <Eigen/Geometry>
#include <optional>

#include "cplace/types.h"

namespace cplace {

/// Intrinsic parameters of a pinhole camera without lens distortion.
struct CameraIntrinsics {
  double fx = 0.0;  ///< focal length along u, pixels
  double fy = 0.0;  ///< focal length along v, pixels
  double cx = 0.0;  ///< principal point, u coordinate, pixels
  double cy = 0.0;  ///< principal point, v coordinate, pixels
  int width = 0;    ///< image width, pixels (number of columns)
  int height = 0;   ///< image height, pixels (number of rows)

  /// Builds and validates the intrinsics; throws std::invalid_argument naming the bad parameter.
  CameraIntrinsics(double fx, double fy, double cx, double cy, int width, int height);

  /// Intrinsics of an ideal camera whose vertical field of view is `vertical_fov_deg` degrees, with
  /// square pixels and the principal point at the image centre.
  static CameraIntrinsics from_vertical_fov(int width, int height, double vertical_fov_deg);

  /// The 3×3 matrix K = [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d matrix() const;

  /// Direction in the camera frame of the ray through pixel (u, v), scaled so that z = 1.
  Eigen::Vector3d ray(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }

  /// True when (u, v) falls on a pixel of the image: -0.5 <= u < width - 0.5, likewise v.
  bool contains(double u, double v) const {
    return u >= -0.5 && v >= -0.5 && u < width - 0.5 && v < height - 0.5;
  }
};

/// Back-projects every valid pixel of `depth` (finite and > 0), restricted to the non-zero pixels
/// of `mask` when one is given, to a 3-D point. Points are in the camera frame, or in the world
/// frame when `T_world_camera` is given. Rows are in row-major pixel order.
/// Throws std::invalid_argument when depth or mask does not match the intrinsics' size, or when
/// T_world_camera is not a rigid transform.
Points back_project(const CameraIntrinsics& intrinsics, const Eigen::Ref<const DepthImage>& depth,
                    const MaskImage* mask = nullptr,
                    const std::optional<Eigen::Isometry3d>& T_world_camera = std::nullopt);

/// Pixel coordinates and depths of a set of projected points.
struct Projection {
  Pixels pixels;  ///< (u, v) of each point; NaN where the point is not in front (depth <= 0)
  Eigen::VectorXd depth;  ///< z of each point in the camera frame; <= 0 means behind the camera
};

/// Projects `points` (in the world frame when `T_world_camera` is given, otherwise in the camera
/// frame) into the image. Callers decide visibility with depth > 0 and intrinsics.contains(u, v).
/// Throws std::invalid_argument on non-finite points or a T_world_camera that is not rigid.
Projection project(const CameraIntrinsics& intrinsics, const Eigen::Ref<const Points>& points,
                   const std::optional<Eigen::Isometry3d>& T_world_camera = std::nullopt);

}  // namespace cplace
