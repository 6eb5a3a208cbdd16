#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "cplace/object_model.h"

namespace cplace {
namespace {

TEST(MinimumVolumeBox, EnclosesEveryCubeAndFindsATurnedBox) {
  // Voxel centres of a 12 x 6 x 4 cm box turned by 30 degrees about z.
  const double voxel = 0.005;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5236, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Vector3d> centres;
  for (double x = -0.0575; x < 0.06; x += voxel) {
    for (double y = -0.0275; y < 0.03; y += voxel) {
      for (double z = -0.0175; z < 0.02; z += voxel)
        centres.push_back(R * Eigen::Vector3d(x, y, z));
    }
  }
  Points points(static_cast<Eigen::Index>(centres.size()), 3);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    points.row(static_cast<Eigen::Index>(i)) = centres[i].transpose();
  }
  const OrientedBox box = minimum_volume_box(points, voxel / 2);
  EXPECT_GE(box.extents.x(), box.extents.y());
  EXPECT_GE(box.extents.y(), box.extents.z());
  // Near the true 12 x 6 x 4 cm (cube corners included), far below the axis-aligned box's volume.
  EXPECT_NEAR(box.extents.x(), 0.12, 0.004);
  EXPECT_NEAR(box.extents.y(), 0.06, 0.004);
  EXPECT_NEAR(box.extents.z(), 0.04, 0.002);
  const Eigen::Vector3d aligned =
      (points.colwise().maxCoeff() - points.colwise().minCoeff()).transpose().array() + voxel;
  EXPECT_LT(box.volume(), 0.8 * aligned.prod());
  // Every cube corner lies inside.
  for (const auto& c : centres) {
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner =
          c + 0.5 * voxel * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
      EXPECT_TRUE(box.contains(corner, 1e-9));
    }
  }
}

TEST(BoxAboutAxis, EnclosesEveryCubeWithAnAxisAlongTheGivenOne) {
  // An L of voxels (a 10 x 4 cm plate and a 2 x 10 cm wall along one edge of it): the
  // minimum-volume box may lean; the box about the wall's axis stands along it.
  const double voxel = 0.004;
  std::vector<Eigen::Vector3d> centres;
  for (double x = -0.05; x < 0.05; x += voxel) {
    for (double y = -0.02; y < 0.02; y += voxel) centres.emplace_back(x, y, 0.0);
  }
  for (double x = -0.05; x < 0.05; x += voxel) {
    for (double z = 0.0; z < 0.1; z += voxel) centres.emplace_back(x, -0.02, z);
  }
  Points points(static_cast<Eigen::Index>(centres.size()), 3);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    points.row(static_cast<Eigen::Index>(i)) = centres[i].transpose();
  }
  const Eigen::Vector3d up = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) *
                             Eigen::Vector3d::UnitZ();  // any axis, here a tilted one
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d(Eigen::Vector3d::UnitZ()), up}) {
    const OrientedBox box = box_about_axis(points, voxel / 2, axis);
    const Eigen::Vector3d along = (box.pose.linear().transpose() * axis.normalized()).cwiseAbs();
    EXPECT_NEAR(along.maxCoeff(), 1.0, 1e-9) << "no box axis along the given one";
    EXPECT_GE(box.extents.x(), box.extents.y());
    EXPECT_GE(box.extents.y(), box.extents.z());
    EXPECT_GE(box.volume(), minimum_volume_box(points, voxel / 2).volume() * (1.0 - 1e-3));
    for (const auto& c : centres) {
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d corner =
            c + 0.5 * voxel * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
        ASSERT_TRUE(box.contains(corner, 1e-9));
      }
    }
  }
  // About z, the box is the L's own: 10 x 4 x 10 cm (cubes included).
  const OrientedBox upright = box_about_axis(points, voxel / 2, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(upright.extents.x(), 0.1, voxel);
  EXPECT_NEAR(upright.extents.y(), 0.1, voxel);
  EXPECT_NEAR(upright.extents.z(), 0.04, voxel);
  EXPECT_THROW(box_about_axis(points, voxel / 2, Eigen::Vector3d::Zero()), std::invalid_argument);
}

}  // namespace
}  // namespace cplace
