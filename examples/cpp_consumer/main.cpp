// Projects a point into a camera, back-projects a depth image of it, and checks the round trip.
#include <cplace/build_info.h>
#include <cplace/camera.h>

#include <cmath>
#include <iostream>

int main() {
  const auto intrinsics = cplace::CameraIntrinsics::from_vertical_fov(640, 480, 60.0);
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  T_world_camera.translation() << 0.1, -0.2, 1.0;

  cplace::Points point(1, 3);
  point << 0.15, -0.1, 2.5;
  const cplace::Projection projection = cplace::project(intrinsics, point, T_world_camera);
  const long u = std::lround(projection.pixels(0, 0));
  const long v = std::lround(projection.pixels(0, 1));

  cplace::DepthImage depth = cplace::DepthImage::Zero(intrinsics.height, intrinsics.width);
  depth(v, u) = static_cast<float>(projection.depth(0));
  const cplace::Points cloud = cplace::back_project(intrinsics, depth, nullptr, T_world_camera);

  const double error = cloud.rows() == 1 ? (cloud.row(0) - point.row(0)).norm() : INFINITY;
  std::cout << "cplace " << cplace::version() << ": point at pixel (" << u << ", " << v
            << "), depth " << projection.depth(0) << " m, back-projected within " << error
            << " m\n";
  // A pixel is about 2.2 mm wide at 2.5 m: the round trip is exact up to rounding to a pixel.
  if (error > 0.003) {
    std::cout << "round trip failed\n";
    return 1;
  }
  std::cout << "round trip ok\n";
  return 0;
}
