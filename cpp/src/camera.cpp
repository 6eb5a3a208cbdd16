#include "cplace/camera.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "cplace/pose.h"

namespace cplace {
namespace {

void require_positive_finite(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string(name) + ": expected a positive finite value, got " +
                                std::to_string(value));
  }
}

void require_image_size(const CameraIntrinsics& intrinsics, Eigen::Index rows, Eigen::Index cols,
                        const char* name) {
  if (rows != intrinsics.height || cols != intrinsics.width) {
    throw std::invalid_argument(std::string(name) + ": expected an image of " +
                                std::to_string(intrinsics.height) + "x" +
                                std::to_string(intrinsics.width) +
                                " (height x width) to match the "
                                "intrinsics, got " +
                                std::to_string(rows) + "x" + std::to_string(cols));
  }
}

}  // namespace

CameraIntrinsics::CameraIntrinsics(double fx_, double fy_, double cx_, double cy_, int width_,
                                   int height_)
    : fx(fx_), fy(fy_), cx(cx_), cy(cy_), width(width_), height(height_) {
  require_positive_finite(fx, "fx");
  require_positive_finite(fy, "fy");
  if (!std::isfinite(cx)) throw std::invalid_argument("cx: expected a finite value");
  if (!std::isfinite(cy)) throw std::invalid_argument("cy: expected a finite value");
  if (width <= 0) {
    throw std::invalid_argument("width: expected a positive number of pixels, got " +
                                std::to_string(width));
  }
  if (height <= 0) {
    throw std::invalid_argument("height: expected a positive number of pixels, got " +
                                std::to_string(height));
  }
}

CameraIntrinsics CameraIntrinsics::from_vertical_fov(int width, int height,
                                                     double vertical_fov_deg) {
  if (!std::isfinite(vertical_fov_deg) || vertical_fov_deg <= 0.0 || vertical_fov_deg >= 180.0) {
    throw std::invalid_argument("vertical_fov_deg: expected a value in (0, 180) degrees, got " +
                                std::to_string(vertical_fov_deg));
  }
  if (height <= 0) {
    throw std::invalid_argument("height: expected a positive number of pixels, got " +
                                std::to_string(height));
  }
  const double f = 0.5 * height / std::tan(0.5 * vertical_fov_deg * M_PI / 180.0);
  return CameraIntrinsics(f, f, 0.5 * (width - 1), 0.5 * (height - 1), width, height);
}

Eigen::Matrix3d CameraIntrinsics::matrix() const {
  Eigen::Matrix3d k;
  k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return k;
}

Points back_project(const CameraIntrinsics& intrinsics, const Eigen::Ref<const DepthImage>& depth,
                    const MaskImage* mask, const std::optional<Eigen::Isometry3d>& T_world_camera) {
  require_image_size(intrinsics, depth.rows(), depth.cols(), "depth");
  if (mask != nullptr) require_image_size(intrinsics, mask->rows(), mask->cols(), "mask");
  if (T_world_camera) check_rigid_transform(*T_world_camera, "T_world_camera");

  auto selected = [&](Eigen::Index r, Eigen::Index c) {
    const float z = depth(r, c);
    return std::isfinite(z) && z > 0.0f && (mask == nullptr || (*mask)(r, c) != 0);
  };
  Eigen::Index count = 0;
  for (Eigen::Index r = 0; r < depth.rows(); ++r)
    for (Eigen::Index c = 0; c < depth.cols(); ++c) count += selected(r, c) ? 1 : 0;

  Points points(count, 3);
  Eigen::Index i = 0;
  for (Eigen::Index r = 0; r < depth.rows(); ++r) {
    for (Eigen::Index c = 0; c < depth.cols(); ++c) {
      if (!selected(r, c)) continue;
      const double z = depth(r, c);
      points.row(i++) =
          (intrinsics.ray(static_cast<double>(c), static_cast<double>(r)) * z).transpose();
    }
  }
  if (T_world_camera) points = transform_points(*T_world_camera, points);
  return points;
}

Projection project(const CameraIntrinsics& intrinsics, const Eigen::Ref<const Points>& points,
                   const std::optional<Eigen::Isometry3d>& T_world_camera) {
  if (!points.allFinite()) {
    throw std::invalid_argument("points: expected finite coordinates");
  }
  if (T_world_camera) check_rigid_transform(*T_world_camera, "T_world_camera");
  const Points in_camera =
      T_world_camera ? transform_points(T_world_camera->inverse(), points) : Points(points);
  Projection projection;
  projection.pixels.resize(in_camera.rows(), 2);
  projection.depth = in_camera.col(2);
  for (Eigen::Index i = 0; i < in_camera.rows(); ++i) {
    const double z = in_camera(i, 2);
    if (z <= 0.0) {
      projection.pixels.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    projection.pixels(i, 0) = intrinsics.fx * in_camera(i, 0) / z + intrinsics.cx;
    projection.pixels(i, 1) = intrinsics.fy * in_camera(i, 1) / z + intrinsics.cy;
  }
  return projection;
}

}  // namespace cplace
