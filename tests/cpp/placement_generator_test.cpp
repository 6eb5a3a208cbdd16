#include "cplace/placement_generator.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>

namespace cplace {
namespace {

Opening opening(double x, double y, double depth) {
  Opening o;
  o.T_world_opening.translation() = Eigen::Vector3d(0.5, 0.0, 0.75);
  o.size = Eigen::Vector2d(x, y);
  o.depth = depth;
  return o;
}

TEST(AxisAlignedRotations, AreTheTwentyFourProperRotationsOfTheCube) {
  const auto& rotations = axis_aligned_rotations();
  ASSERT_EQ(rotations.size(), 24u);
  std::set<std::vector<int>> distinct;
  for (const auto& R : rotations) {
    EXPECT_TRUE((R * R.transpose()).isIdentity(1e-12));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    std::vector<int> entries;
    for (int i = 0; i < 9; ++i) {
      const double v = R(i / 3, i % 3);
      EXPECT_TRUE(v == 0.0 || v == 1.0 || v == -1.0);
      entries.push_back(static_cast<int>(v));
    }
    distinct.insert(entries);
  }
  EXPECT_EQ(distinct.size(), 24u);
}

TEST(PlacementGenerator, KeepsTheOrientationsThatFitAndCentresTheBox) {
  OrientedBox box;
  box.extents = Eigen::Vector3d(0.20, 0.10, 0.05);  // a x b x c, sorted descending
  // 12 x 22 cm opening, 30 cm deep: the 20 cm side must lie along y and the 10 cm side along x,
  // or stand upright (20 cm down) with 10 x 5 cm in the footprint.
  const Opening hole = opening(0.12, 0.22, 0.30);
  const auto placements = PlacementGenerator().generate(box, hole);
  ASSERT_FALSE(placements.empty());
  EXPECT_LT(placements.size(), 24u);
  for (const auto& p : placements) {
    // The box's world extents fit the receptacle (B_place), and B_O sits at its centre.
    const Eigen::Matrix3d R = p.T_world_object.linear();
    const Eigen::Vector3d extent = (R.cwiseAbs() * box.extents);
    EXPECT_LE(extent.x(), 0.12 + 1e-12);
    EXPECT_LE(extent.y(), 0.22 + 1e-12);
    EXPECT_LE(extent.z(), 0.30 + 1e-12);
    EXPECT_TRUE(p.T_world_object.translation().isApprox(Eigen::Vector3d(0.5, 0.0, 0.75 - 0.15)));
    EXPECT_NEAR(p.clearance.x(), (0.12 - extent.x()) / 2, 1e-12);
    EXPECT_NEAR(p.clearance.y(), (0.22 - extent.y()) / 2, 1e-12);
    EXPECT_NEAR(p.clearance.z(), 0.15 - extent.z() / 2, 1e-12);
    ASSERT_GE(p.down_axis, 0);
    ASSERT_LE(p.down_axis, 5);
    // down_axis names the box axis that points down: 2k for +axis k, 2k + 1 for -axis k.
    const double sign = p.down_axis % 2 == 0 ? 1.0 : -1.0;
    EXPECT_NEAR((sign * R.col(p.down_axis / 2)).z(), -1.0, 1e-12);
  }
  // Each fitting orientation appears, the rest do not: count them by hand. Lying flat (5 cm
  // down): 20 cm along y, 4 ways (2 turns x 2 flips); on its 10 cm side: 20 along y, 5 along x,
  // 4 ways; upright on the 20 cm axis: 10 x 5 cm fits either way, 8 ways.
  EXPECT_EQ(placements.size(), 16u);
  // With 1.5 cm of room required on every side, only the upright box with its 5 cm side along x
  // keeps it (the 10 cm side along x leaves 1 cm a side, the 20 cm side along y 1 cm a side).
  PlacementParams tight;
  tight.min_clearance = 0.015;
  const auto fewer = PlacementGenerator(tight).generate(box, hole);
  EXPECT_EQ(fewer.size(), 4u);
  for (const auto& p : fewer) EXPECT_GE(p.clearance.minCoeff(), 0.015 - 1e-12);
}

TEST(PlacementGenerator, NothingFitsATooSmallOpeningAndBadInputIsRefused) {
  OrientedBox box;
  box.extents = Eigen::Vector3d(0.20, 0.10, 0.08);
  EXPECT_TRUE(PlacementGenerator().generate(box, opening(0.06, 0.06, 0.5)).empty());
  EXPECT_THROW(PlacementGenerator().generate(box, opening(0.0, 0.2, 0.3)), std::invalid_argument);
  PlacementParams bad;
  bad.min_clearance = -0.01;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cplace
