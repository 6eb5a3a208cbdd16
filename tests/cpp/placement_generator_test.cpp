#include "cplace/placement_generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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
    // Lowered by its floor clearance, the box rests on the receptacle's floor.
    EXPECT_NEAR(p.T_world_object.translation().z() - p.floor_clearance - extent.z() / 2,
                0.75 - 0.30, 1e-12);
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

Eigen::Isometry3d region_frame(double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.55, -0.2, 0.75);
  return T;
}

// A box lying yawed by 20 degrees on the table, as the first view found it: its z side up.
OrientedBox lying_box() {
  OrientedBox box;
  box.extents = Eigen::Vector3d(0.16, 0.06, 0.21);
  box.pose.linear() = Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return box;
}

TEST(PlacementTask, OnATableRegionTheBoxRestsOnTheTopInsideTheFootprint) {
  const OrientedBox box = lying_box();
  const PlacementTask task = PlacementTask::on_table(region_frame(0.3), {0.25, 0.25});
  const auto placements = PlacementGenerator().generate(box, task);
  // Footprints that fit 25 x 25 cm: 16 x 6, 16 x 21, 6 x 21 in both turns: six faces down, two
  // quarter turns of the footprint each that fit, times two half turns: 24 - nothing excluded.
  EXPECT_EQ(placements.size(), 24u);
  for (const auto& p : placements) {
    // Every corner of the box inside the region's volume, the lowest ones on the table top.
    double lowest = std::numeric_limits<double>::infinity();
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local(((corner & 1) ? 0.5 : -0.5) * box.extents.x(),
                                  ((corner & 2) ? 0.5 : -0.5) * box.extents.y(),
                                  ((corner & 4) ? 0.5 : -0.5) * box.extents.z());
      const Eigen::Vector3d world = p.T_world_object * box.pose * local;
      EXPECT_TRUE(task.contains(world, 1e-9)) << world.transpose();
      lowest = std::min(lowest, world.z());
    }
    EXPECT_NEAR(lowest, 0.75, 1e-9);
    EXPECT_TRUE(std::isinf(p.clearance.z()));
    EXPECT_EQ(p.floor_clearance, 0.0);  // it rests where it is placed
  }
  // The footprint's corners: on the table top, 25 cm apart along the region's axes.
  const auto corners = task.corners_world();
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(task.contains(corners[i], 1e-9));
    EXPECT_NEAR(corners[i].z(), 0.75, 1e-12);
    EXPECT_NEAR((corners[i] - corners[(i + 1) % 4]).norm(), 0.25, 1e-12);
  }
  const Opening hole = opening(0.12, 0.22, 0.30);
  EXPECT_TRUE(
      PlacementTask::into_opening(hole).corners_world()[2].isApprox(hole.corners_world()[2]));
}

TEST(PlacementTask, UpsideDownCandidatesTurnTheInitialUpDownAndNothingElse) {
  const OrientedBox box = lying_box();
  const Eigen::Matrix3d R_initial = Eigen::Matrix3d::Identity();  // the object frame at the start
  const Eigen::Matrix3d half_turn =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double tolerance = 5.0 * M_PI / 180.0;
  const auto constraint = OrientationConstraint::relative(R_initial, half_turn, true, tolerance);
  const PlacementTask task =
      PlacementTask::on_table(region_frame(0.3), {0.25, 0.25}).with_orientation(constraint);
  const auto placements = PlacementGenerator().generate(box, task);
  // The box rests on its former top face, in the four turns that align it with the region (its
  // 16 x 6 cm footprint fits every way).
  ASSERT_EQ(placements.size(), 4u);
  for (const auto& p : placements) {
    const Eigen::Vector3d up_then = R_initial.transpose() * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR((p.T_world_object.linear() * up_then).z(), -1.0, 1e-9);
    EXPECT_TRUE(constraint.satisfied(p.T_world_object.linear()));
    // Aligned with the region: the box's sides along the region's axes.
    const Eigen::Matrix3d R =
        region_frame(0.3).linear().transpose() * p.T_world_object.linear() * box.pose.linear();
    EXPECT_NEAR(R.cwiseAbs().maxCoeff(), 1.0, 1e-9);
    EXPECT_NEAR(R.cwiseAbs().rowwise().sum().sum(), 3.0, 1e-9);
  }
  // Not flipped is refused, by the error that the judge uses too.
  EXPECT_NEAR(constraint.error(R_initial), M_PI, 1e-9);
  EXPECT_FALSE(
      constraint.satisfied(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix()));
}

TEST(PlacementTask, AFixedTurnAboutTheNormalGivesExactlyThatTurn) {
  const OrientedBox box = lying_box();
  const Eigen::Matrix3d R_initial = box.pose.linear();
  const Eigen::Matrix3d quarter =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto constraint = OrientationConstraint::relative(R_initial, quarter, false, 1e-3);
  const PlacementTask task =
      PlacementTask::on_table(region_frame(0.0), {0.3, 0.3}).with_orientation(constraint);
  const auto placements = PlacementGenerator().generate(box, task);
  ASSERT_EQ(placements.size(), 1u);
  EXPECT_TRUE(placements[0].T_world_object.linear().isApprox(quarter * R_initial, 1e-9));
}

TEST(PlacementTask, ASlotKeepsTheBoxBelowItsWallsAndBadTasksAreRefused) {
  OrientedBox box;
  box.extents = Eigen::Vector3d(0.20, 0.10, 0.05);
  // 7 cm between the walls (x), 30 cm long, 12 cm tall: only the 5 cm side across the slot and the
  // 10 cm side up (the 20 cm one along it).
  const PlacementTask slot = PlacementTask::in_slot(region_frame(0.0), {0.07, 0.30}, 0.12);
  const auto placements = PlacementGenerator().generate(box, slot);
  ASSERT_EQ(placements.size(), 4u);
  for (const auto& p : placements) {
    const Eigen::Vector3d extent = p.T_world_object.linear().cwiseAbs() * box.extents;
    EXPECT_NEAR(extent.x(), 0.05, 1e-9);
    EXPECT_NEAR(extent.z(), 0.10, 1e-9);
    EXPECT_NEAR(p.clearance.z(), 0.02, 1e-9);
  }
  EXPECT_THROW(PlacementTask::in_slot(region_frame(0.0), {0.07, 0.30},
                                      std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  EXPECT_THROW(PlacementTask::on_table(region_frame(0.0), {0.0, 0.3}), std::invalid_argument);
  Eigen::Isometry3d tilted = region_frame(0.0);
  tilted.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_THROW(PlacementTask::on_table(tilted, {0.3, 0.3}), std::invalid_argument);
  EXPECT_THROW(OrientationConstraint::relative(2.0 * Eigen::Matrix3d::Identity(),
                                               Eigen::Matrix3d::Identity(), false),
               std::invalid_argument);
}

}  // namespace
}  // namespace cplace
