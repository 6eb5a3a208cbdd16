#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "task_search_fixture.h"

namespace cplace {
namespace {

using detail::kLeft;
using detail::kRight;

using PlaceStageTest = testing::TaskSearchTest;

TEST_F(PlaceStageTest, InsertsTheCarriedBoxStraightDownIntoTheOpening) {
  auto search = this->search();
  const detail::Pick p = pick_top(search);
  const detail::PlaceStage place(search, box_.conservative);
  std::vector<Action> actions;
  const Placement* placed = nullptr;
  const std::vector<Placement> candidates = placements();
  for (const auto& placement : candidates) {
    if (place(kLeft, p.q_lift, q_home_[kRight], p.T_tool_object, placement, actions)) {
      placed = &placement;
      break;
    }
  }
  ASSERT_NE(placed, nullptr) << "no placement of the box was reached";
  std::vector<std::string> labels;
  for (const auto& a : actions) labels.push_back(a.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"transfer", "insert", "release", "retreat"}));
  EXPECT_EQ(actions[1].type, ActionType::kInsert);
  EXPECT_TRUE(actions[0].carrying && actions[1].carrying && !actions[3].carrying);
  testing::expect_continuous(actions, {p.q_lift, q_home_[kRight]});
  // Straight down: the object keeps its x, y and orientation and only descends.
  const auto& insert = actions[1].path;
  const Eigen::Isometry3d first = held_pose(kLeft, insert.front(), p.T_tool_object);
  double previous_z = first.translation().z();
  for (const auto& q : insert) {
    const Eigen::Isometry3d T = held_pose(kLeft, q, p.T_tool_object);
    EXPECT_LT((T.translation() - first.translation()).head<2>().norm(), 2e-3);
    EXPECT_LT(T.translation().z(), previous_z + 1e-6);
    previous_z = T.translation().z();
  }
  // Released at the target's x, y and orientation, above where it rests on the receptacle's
  // floor by no more than the fall that a shortened insertion allows, and with the box's lowest
  // point inside the opening. The top grasp's tool follows the box into the opening: the box
  // goes below the receptacle's centre (the placement), to release_height over the floor.
  const Eigen::Isometry3d released = held_pose(kLeft, insert.back(), p.T_tool_object);
  EXPECT_LT((released.translation() - placed->T_world_object.translation()).head<2>().norm(), 2e-3);
  EXPECT_TRUE(released.linear().isApprox(placed->T_world_object.linear(), 2e-3));
  const double rest_z = placed->T_world_object.translation().z() - placed->floor_clearance;
  EXPECT_GT(placed->floor_clearance, 0.0);
  EXPECT_GE(released.translation().z(), rest_z - 1e-3);
  EXPECT_LT(released.translation().z(), placed->T_world_object.translation().z());
  const double lowest = search.lowest_point(box_.conservative, released);
  EXPECT_LT(lowest, kTableTop - params_.insertion_depth + 1e-6);
}

TEST_F(PlaceStageTest, ReportsTheReleaseHeightAndRejectsAPlacementThatReleasesHigher) {
  auto search = this->search();
  const detail::Pick p = pick_top(search);
  const detail::PlaceStage place(search, box_.conservative);
  const std::vector<Placement> candidates = placements();
  std::vector<Action> actions;
  double height = -1.0;
  const Placement* placed = nullptr;
  for (const auto& placement : candidates) {
    actions.clear();
    if (place(kLeft, p.q_lift, q_home_[kRight], p.T_tool_object, placement, actions,
              std::numeric_limits<double>::infinity(), &height)) {
      placed = &placement;
      break;
    }
  }
  ASSERT_NE(placed, nullptr);
  // The box's drop: its lowest point at the release over the receptacle's floor (its lowest
  // point where it rests there).
  const Eigen::Isometry3d released = held_pose(kLeft, actions[1].path.back(), p.T_tool_object);
  const double floor = kTableTop - opening_.depth;
  EXPECT_NEAR(
      search.lowest_point(box_.conservative, placed->T_world_object) - placed->floor_clearance,
      floor, 1e-9);
  EXPECT_NEAR(height, search.lowest_point(box_.conservative, released) - floor, 1e-9);
  EXPECT_GE(height, 0.0);
  // Asked for a release lower than that one, the same placement is given up before its roadmap
  // query, and nothing is appended.
  std::vector<Action> none;
  const int queries = search.stats.roadmap_queries;
  EXPECT_FALSE(
      place(kLeft, p.q_lift, q_home_[kRight], p.T_tool_object, *placed, none, height - 1e-3));
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(search.stats.roadmap_queries, queries);
  EXPECT_GE(search.stats.rejections["place: released higher than a solution found"], 1);
}

TEST_F(PlaceStageTest, TheToolsBoundIsALowerBoundAndSparesTheIkOfWhatItRejects) {
  auto search = this->search();
  const detail::Pick p = pick_top(search);
  const detail::PlaceStage place(search, box_.conservative);
  int placed = 0;
  for (const auto& placement : placements()) {
    std::vector<Action> actions;
    double height = -1.0;
    const double bound = place.release_bound(kLeft, p.T_tool_object, placement);
    const bool ok = place(kLeft, p.q_lift, q_home_[kRight], p.T_tool_object, placement, actions,
                          std::numeric_limits<double>::infinity(), &height);
    if (ok) {
      ++placed;
      // The arm can only stop the insertion higher than the tool and the object alone do.
      EXPECT_LE(bound, height + 1e-9);
    }
    // A release no lower than the bound is sought: given up before any inverse kinematics.
    std::vector<Action> none;
    const std::uint64_t ik_mid = search.stats.ik_calls;
    if (std::isfinite(bound)) {
      EXPECT_FALSE(
          place(kLeft, p.q_lift, q_home_[kRight], p.T_tool_object, placement, none, bound - 1e-3));
      EXPECT_EQ(search.stats.ik_calls, ik_mid);
    } else {
      EXPECT_FALSE(ok);  // the tool or the object cannot go deep enough: no placement
    }
  }
  EXPECT_GT(placed, 0);
}

TEST_F(PlaceStageTest, AnInsertionWhoseToolWouldTouchTheRimStopsClearOfIt) {
  auto search = this->search();
  const detail::Pick p = pick_top(search);
  const detail::PlaceStage place(search, box_.conservative);
  // The box upright against the opening's wall (20 cm along x), 21 cm down: there the cup's
  // 6 cm flange, 14 cm above the box's top at the release, would be in the 4 cm table top's rim.
  Placement centred = placements().front();
  Placement at_wall = centred;
  const double half_gap = 0.5 * (opening_.size.x() - kBox.x()) - 0.002;
  at_wall.T_world_object.linear() = Eigen::Matrix3d::Identity();
  at_wall.T_world_object.translation() =
      opening_.T_world_opening.translation() + Eigen::Vector3d(half_gap, 0.0, -0.21);
  centred.T_world_object = at_wall.T_world_object;
  centred.T_world_object.translation().x() -= half_gap;
  double centre_height = 0.0, wall_height = 0.0;
  std::vector<Action> to_centre, to_wall;
  ASSERT_TRUE(place(kLeft, p.q_lift, q_home_[kRight], p.T_tool_object, centred, to_centre,
                    std::numeric_limits<double>::infinity(), &centre_height));
  const bool placed = place(kLeft, p.q_lift, q_home_[kRight], p.T_tool_object, at_wall, to_wall,
                            std::numeric_limits<double>::infinity(), &wall_height);
  if (!placed) {
    // Rejected: the box could not go deep enough before the tool met the rim.
    EXPECT_GE(search.stats.rejections["place: insertion blocked above the opening"], 1);
    return;
  }
  // Else shortened: released higher than in the middle of the opening...
  EXPECT_GT(wall_height, centre_height + 0.01);
  // ... and every pose of the insertion keeps the robot clear of the cell by the planner's
  // margin: none collides in a world whose links are grown by all but half a millimetre of it.
  CollisionWorldParams grown = params_.world;
  grown.mesh_padding -= 0.0005;
  const CollisionWorld margin(*robot_, environment_, grown);
  for (const auto& q : to_wall[1].path) {
    EXPECT_FALSE(margin.in_collision({q, q_home_[kRight]})) << "the tool within the margin";
  }
}

TEST_F(PlaceStageTest, RejectsAPlacementOutOfReach) {
  auto search = this->search();
  const detail::Pick p = pick_top(search);
  const detail::PlaceStage place(search, box_.conservative);
  Placement far;
  far.T_world_object = testing::translation(2.5, 0.0, kTableTop - 0.1);
  std::vector<Action> actions;
  EXPECT_FALSE(place(kLeft, p.q_lift, q_home_[kRight], p.T_tool_object, far, actions));
  EXPECT_TRUE(actions.empty());
  EXPECT_EQ(search.stats.rejections.count("place: no IK at the pre-place pose"), 1u);
}

TEST_F(PlaceStageTest, AReleasedObjectOverTheTiltedShaftFallsOntoItOneBesideItFallsClear) {
  // The vacuum tool tilted 45° (its axis down and along +x), and a slab of 1 x 4 x 2 cm hovering
  // 1 cm over the middle of the shaft: where it is released it touches nothing, but it falls onto
  // the shaft within its first 2 cm of fall. The same slab 3 cm to the side of the shaft falls
  // past it.
  auto search = this->search();
  Eigen::Isometry3d T_tip = testing::translation(0.45, 0.20, 1.00);
  T_tip.linear() = Eigen::AngleAxisd(M_PI - M_PI / 4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto solutions = search.ik(kLeft, T_tip, &q_home_[kLeft]);
  ASSERT_FALSE(solutions.empty()) << "no IK for the tilted tool";
  const std::vector<Eigen::VectorXd> scene{solutions.front(), q_home_[kRight]};
  const Eigen::Isometry3d tip = robot_->tip_pose(kLeft, scene[kLeft]);
  const Eigen::Vector3d axis = tip.linear().col(2);
  ASSERT_NEAR(axis.z(), -std::cos(M_PI / 4), 1e-3);
  // The shaft's top surface lies r / sin 45° above its axis; the slab's bottom 1 cm over that.
  const Eigen::Vector3d middle = tip.translation() - 0.07 * axis;
  const double shaft_top = 0.01 / std::sin(M_PI / 4);
  ObjectState released;
  released.geometry = box_geometry(Eigen::Vector3d(0.01, 0.04, 0.02));
  released.gripper_contact_arms = 1u << kLeft;
  released.pose =
      testing::translation(middle.x(), middle.y(), middle.z() + shaft_top + 0.005 + 0.01 + 0.01);
  const detail::PlaceStage place(search, box_.conservative);
  ASSERT_TRUE(search.state_free(scene, released)) << "the slab touches the tool where released";
  ObjectState landed;
  EXPECT_TRUE(place.falls_clear(scene, released, 0.0, landed));
  EXPECT_FALSE(place.falls_clear(scene, released, 0.05, landed));
  EXPECT_LT(landed.pose.translation().z(), released.pose.translation().z() - 1e-3);
  EXPECT_GT(landed.pose.translation().z(), released.pose.translation().z() - 0.02 - 1e-9);
  // Beside the shaft (3 cm along y), it falls 5 cm and lands 5 cm lower, clear of the robot.
  ObjectState beside = released;
  beside.pose.translation().y() += 0.03 + 0.02;
  EXPECT_TRUE(place.falls_clear(scene, beside, 0.05, landed));
  EXPECT_NEAR(landed.pose.translation().z(), beside.pose.translation().z() - 0.05, 1e-12);
  EXPECT_FALSE(landed.check_environment);  // the receptacle's walls are the judge's business
}

}  // namespace
}  // namespace cplace
