#include "cplace/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace cplace {
namespace {

/// An axis-aligned box centred at the origin, 12 triangles.
void box_mesh(const Eigen::Vector3d& half, Points& vertices, Triangles& triangles) {
  vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    vertices.row(i) << (i & 1 ? half.x() : -half.x()), (i & 2 ? half.y() : -half.y()),
        (i & 4 ? half.z() : -half.z());
  }
  triangles.resize(12, 3);
  triangles << 0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0,
      6, 4, 1, 5, 7, 1, 7, 3;
}

/// Distance along a ray from the origin to a box given by centre and half extents (slab method);
/// infinity when the ray misses.
double ray_box(const Eigen::Vector3d& direction, const Eigen::Vector3d& centre,
               const Eigen::Vector3d& half) {
  double t_near = 0.0, t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double t1 = (centre[a] - half[a]) / direction[a];
    const double t2 = (centre[a] + half[a]) / direction[a];
    t_near = std::max(t_near, std::min(t1, t2));
    t_far = std::min(t_far, std::max(t1, t2));
  }
  return t_near <= t_far ? t_near : std::numeric_limits<double>::infinity();
}

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << x, y, z;
  return T;
}

TEST(MeshRasterizer, BoxDepthMatchesRayCastingAtEveryPixel) {
  const auto k = CameraIntrinsics::from_vertical_fov(120, 90, 60.0);
  MeshRasterizer rasterizer;
  Points v;
  Triangles t;
  const Eigen::Vector3d half(0.15, 0.1, 0.2);
  box_mesh(half, v, t);
  const int box = rasterizer.add_mesh(v, t);
  const Eigen::Vector3d centre(0.05, -0.03, 1.5);
  const RenderedImage image =
      rasterizer.render(k, Eigen::Isometry3d::Identity(),
                        {{box, translation(centre.x(), centre.y(), centre.z()), 7}});
  int covered = 0, disagreements = 0;
  for (int r = 0; r < k.height; ++r) {
    for (int c = 0; c < k.width; ++c) {
      const Eigen::Vector3d ray = k.ray(c, r);
      const double z = ray_box(ray, centre, half);  // ray has z = 1: t is the depth
      const bool hit = std::isfinite(z);
      // Pixels whose centre lies within a hair of the silhouette may go either way.
      const bool edge = std::isfinite(ray_box(ray, centre, half * 1.01)) !=
                        std::isfinite(ray_box(ray, centre, half * 0.99));
      if (edge) continue;
      if (hit) {
        ++covered;
        EXPECT_EQ(image.ids(r, c), 7);
        if (std::abs(image.depth(r, c) - z) > 1e-5) ++disagreements;
      } else {
        EXPECT_EQ(image.ids(r, c), -1);
        EXPECT_EQ(image.depth(r, c), 0.0f);
      }
    }
  }
  EXPECT_GT(covered, 150);  // the front face alone spans about 17 x 11 pixels
  EXPECT_EQ(disagreements, 0);
}

TEST(MeshRasterizer, TiltedPlaneIsPerspectiveCorrect) {
  const auto k = CameraIntrinsics::from_vertical_fov(80, 60, 70.0);
  // The plane z = 2 + 0.5 x, as a large quad.
  Points v(4, 3);
  v << -3, -3, 2 - 1.5, 3, -3, 2 + 1.5, 3, 3, 2 + 1.5, -3, 3, 2 - 1.5;
  Triangles t(2, 3);
  t << 0, 1, 2, 0, 2, 3;
  MeshRasterizer rasterizer;
  const int plane = rasterizer.add_mesh(v, t);
  const RenderedImage image = rasterizer.render(k, Eigen::Isometry3d::Identity(),
                                                {{plane, Eigen::Isometry3d::Identity(), 1}});
  for (int r = 0; r < k.height; ++r) {
    for (int c = 0; c < k.width; ++c) {
      const Eigen::Vector3d ray = k.ray(c, r);
      const double z = 2.0 / (1.0 - 0.5 * ray.x());  // z = 2 + 0.5 x with x = z * ray.x
      if (std::abs(z * ray.x()) > 2.99 || std::abs(z * ray.y()) > 2.99) continue;  // off the quad
      ASSERT_NEAR(image.depth(r, c), z, 1e-5 * z) << "pixel " << r << "," << c;
    }
  }
}

TEST(MeshRasterizer, NearerInstanceOccludesAndCameraPoseIsApplied) {
  const auto k = CameraIntrinsics::from_vertical_fov(64, 48, 60.0);
  MeshRasterizer rasterizer;
  Points v;
  Triangles t;
  box_mesh({0.1, 0.1, 0.1}, v, t);
  const int box = rasterizer.add_mesh(v, t);
  // The camera at (0, 0, -1) looking along +z: the boxes are 2 and 3 m in front of it.
  const RenderedImage image =
      rasterizer.render(k, translation(0, 0, -1),
                        {{box, translation(0, 0, 2.0), 2}, {box, translation(0, 0, 1.0), 1}});
  EXPECT_EQ(image.ids(24, 32), 1);
  EXPECT_NEAR(image.depth(24, 32), 1.9, 1e-5);
}

TEST(MeshRasterizer, ClipsGeometryBehindTheNearPlane) {
  const auto k = CameraIntrinsics::from_vertical_fov(64, 48, 90.0);
  // A floor at y = 0.5 (below the camera: y points down) reaching from behind the camera to 10 m.
  Points v(4, 3);
  v << -10, 0.5, -10, 10, 0.5, -10, 10, 0.5, 10, -10, 0.5, 10;
  Triangles t(2, 3);
  t << 0, 1, 2, 0, 2, 3;
  MeshRasterizer rasterizer(0.05);
  const int floor = rasterizer.add_mesh(v, t);
  const RenderedImage image = rasterizer.render(k, Eigen::Isometry3d::Identity(),
                                                {{floor, Eigen::Isometry3d::Identity(), 3}});
  for (int r = 0; r < k.height; ++r) {
    const double dy = (r - k.cy) / k.fy;
    const double z = dy > 0 ? 0.5 / dy : 0.0;
    for (int c = 0; c < k.width; ++c) {
      const double x = z * (c - k.cx) / k.fx;
      if (z > 0.0 && z <= 10.0 && std::abs(x) <= 10.0) {
        ASSERT_NEAR(image.depth(r, c), z, 1e-5 * z) << r << "," << c;
      } else if (z == 0.0) {
        ASSERT_EQ(image.ids(r, c), -1) << r << "," << c;
      }
    }
  }
}

TEST(MeshRasterizer, RejectsBadInput) {
  EXPECT_THROW(MeshRasterizer(0.0), std::invalid_argument);
  MeshRasterizer rasterizer;
  Points v(3, 3);
  v << 0, 0, 1, 1, 0, 1, 0, 1, 1;
  Triangles bad(1, 3);
  bad << 0, 1, 3;
  EXPECT_THROW(rasterizer.add_mesh(v, bad), std::invalid_argument);
  Points non_finite = v;
  non_finite(1, 1) = NAN;
  Triangles good(1, 3);
  good << 0, 1, 2;
  EXPECT_THROW(rasterizer.add_mesh(non_finite, good), std::invalid_argument);
  const int mesh = rasterizer.add_mesh(v, good);
  const auto k = CameraIntrinsics::from_vertical_fov(8, 6, 60.0);
  EXPECT_THROW(rasterizer.render(k, Eigen::Isometry3d::Identity(), {{mesh + 1, {}, 0}}),
               std::invalid_argument);
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.linear()(0, 2) = 0.4;
  EXPECT_THROW(rasterizer.render(k, Eigen::Isometry3d::Identity(), {{mesh, sheared, 0}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace cplace
