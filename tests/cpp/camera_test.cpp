#include "cplace/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace cplace {
namespace {

Eigen::Isometry3d example_pose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-2.2, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() << 0.4, -0.1, 1.2;
  return T;
}

TEST(CameraIntrinsics, FromVerticalFovMatchesGeometry) {
  const auto k = CameraIntrinsics::from_vertical_fov(640, 480, 90.0);
  EXPECT_NEAR(k.fy, 240.0, 1e-9);  // tan(45°) = 1: half the height spans the focal length
  EXPECT_DOUBLE_EQ(k.fx, k.fy);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  EXPECT_EQ(k.matrix()(0, 2), k.cx);
}

TEST(CameraIntrinsics, RejectsInvalidParameters) {
  EXPECT_THROW(CameraIntrinsics(0.0, 500, 320, 240, 640, 480), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(500, -1.0, 320, 240, 640, 480), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(500, 500, NAN, 240, 640, 480), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(500, 500, 320, INFINITY, 640, 480), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(500, 500, 320, 240, 0, 480), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics(500, 500, 320, 240, 640, -3), std::invalid_argument);
  EXPECT_THROW(CameraIntrinsics::from_vertical_fov(640, 480, 180.0), std::invalid_argument);
  try {
    CameraIntrinsics(500, 500, 320, 240, 640, 0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("height"), std::string::npos) << error.what();
  }
}

TEST(CameraIntrinsics, ContainsCoversExactlyThePixels) {
  const CameraIntrinsics k(500, 500, 3.5, 2.5, 8, 6);
  EXPECT_TRUE(k.contains(0.0, 0.0));
  EXPECT_TRUE(k.contains(-0.5, -0.5));
  EXPECT_TRUE(k.contains(7.49, 5.49));
  EXPECT_FALSE(k.contains(7.5, 0.0));
  EXPECT_FALSE(k.contains(0.0, -0.51));
}

TEST(BackProject, PixelCentresLandOnTheirRays) {
  const CameraIntrinsics k(400.0, 420.0, 160.0, 120.0, 320, 240);
  DepthImage depth = DepthImage::Zero(240, 320);
  depth(120, 160) = 2.0f;  // the principal point: straight ahead
  depth(0, 0) = 1.0f;
  const Points points = back_project(k, depth);
  ASSERT_EQ(points.rows(), 2);
  // Row-major pixel order: (0, 0) first.
  EXPECT_NEAR(points(0, 0), -160.0 / 400.0, 1e-12);
  EXPECT_NEAR(points(0, 1), -120.0 / 420.0, 1e-12);
  EXPECT_NEAR(points(0, 2), 1.0, 1e-12);
  EXPECT_TRUE(points.row(1).isApprox(Eigen::RowVector3d(0.0, 0.0, 2.0)));
}

TEST(BackProject, SkipsInvalidDepthAndUnmaskedPixels) {
  const auto k = CameraIntrinsics::from_vertical_fov(4, 3, 60.0);
  DepthImage depth(3, 4);
  depth << 1, 0, NAN, -1,                               //
      std::numeric_limits<float>::infinity(), 2, 3, 4,  //
      5, 6, 7, 8;
  EXPECT_EQ(back_project(k, depth).rows(), 8);  // 0, NaN, negative and infinite are invalid
  MaskImage mask = MaskImage::Zero(3, 4);
  mask(0, 0) = 1;
  mask(0, 1) = 1;  // masked but depth 0
  mask(2, 3) = 255;
  const Points masked = back_project(k, depth, &mask);
  ASSERT_EQ(masked.rows(), 2);
  EXPECT_NEAR(masked(0, 2), 1.0, 1e-12);
  EXPECT_NEAR(masked(1, 2), 8.0, 1e-12);
}

TEST(BackProject, RoundTripThroughProjectInWorldFrame) {
  const auto k = CameraIntrinsics::from_vertical_fov(64, 48, 70.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> z(0.3f, 4.0f);
  DepthImage depth(48, 64);
  for (Eigen::Index i = 0; i < depth.size(); ++i) depth.data()[i] = z(rng);
  const Eigen::Isometry3d T_world_camera = example_pose();
  const Points world = back_project(k, depth, nullptr, T_world_camera);
  ASSERT_EQ(world.rows(), 48 * 64);
  const Projection projection = project(k, world, T_world_camera);
  for (Eigen::Index r = 0; r < 48; ++r) {
    for (Eigen::Index c = 0; c < 64; ++c) {
      const Eigen::Index i = r * 64 + c;
      EXPECT_NEAR(projection.pixels(i, 0), static_cast<double>(c), 1e-6);
      EXPECT_NEAR(projection.pixels(i, 1), static_cast<double>(r), 1e-6);
      EXPECT_NEAR(projection.depth(i), depth(r, c), 1e-5);
    }
  }
}

TEST(Project, PointsBehindTheCameraHaveNoPixel) {
  const auto k = CameraIntrinsics::from_vertical_fov(64, 48, 70.0);
  Points points(3, 3);
  points << 0, 0, 1, 0.1, 0.2, -1, 0, 0, 0;
  const Projection projection = project(k, points);
  EXPECT_TRUE(projection.pixels.row(0).allFinite());
  EXPECT_TRUE(std::isnan(projection.pixels(1, 0)));
  EXPECT_TRUE(std::isnan(projection.pixels(2, 1)));
  EXPECT_LT(projection.depth(1), 0.0);
}

TEST(Camera, RejectsMismatchedImagesAndBadPoses) {
  const auto k = CameraIntrinsics::from_vertical_fov(64, 48, 70.0);
  const DepthImage wrong = DepthImage::Ones(48, 63);
  EXPECT_THROW(back_project(k, wrong), std::invalid_argument);
  const DepthImage depth = DepthImage::Ones(48, 64);
  const MaskImage mask = MaskImage::Ones(47, 64);
  EXPECT_THROW(back_project(k, depth, &mask), std::invalid_argument);
  Eigen::Isometry3d skew = Eigen::Isometry3d::Identity();
  skew.linear()(0, 1) = 0.5;
  EXPECT_THROW(back_project(k, depth, nullptr, skew), std::invalid_argument);
  Points bad(1, 3);
  bad << 0, NAN, 1;
  EXPECT_THROW(project(k, bad), std::invalid_argument);
}

}  // namespace
}  // namespace cplace
