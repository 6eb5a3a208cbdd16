#include <gtest/gtest.h>

#include <optional>
#include <random>

#include "task_search_fixture.h"

namespace cplace {
namespace {

using detail::kLeft;
using detail::kRight;

using PickStageTest = testing::TaskSearchTest;

TEST_F(PickStageTest, PicksTheStandingBoxFromAbove) {
  auto search = this->search();
  const detail::PickStage pick(search, box_, q_home_[kLeft], q_home_[kRight]);
  const Grasp grasp = top_vacuum_grasp();
  const auto picked = pick(grasp);
  ASSERT_TRUE(picked.has_value());
  std::vector<std::string> labels;
  for (const auto& a : picked->actions) labels.push_back(a.label);
  EXPECT_EQ(labels,
            (std::vector<std::string>{"to_pregrasp", "approach", "attach", "lift_off", "lift"}));
  for (const auto& a : picked->actions) EXPECT_EQ(a.arm, kLeft) << a.label;
  testing::expect_continuous(picked->actions, q_home_);
  // The approach ends with the tool at the grasp; from there the object moves with the tool.
  const Eigen::VectorXd& at_grasp = picked->actions[1].path.back();
  const Eigen::Isometry3d T_grasp = box_.T_world_object * grasp.T_object_tool;
  EXPECT_LT((robot_->tip_pose(kLeft, at_grasp).translation() - T_grasp.translation()).norm(), 1e-3);
  EXPECT_LT((held_pose(kLeft, at_grasp, picked->T_tool_object).translation() -
             box_.T_world_object.translation())
                .norm(),
            1e-9);
  // The approach is straight along the tool axis, the lift straight up by the lift height.
  const auto& approach = picked->actions[1].path;
  const Eigen::Vector3d axis = T_grasp.linear().col(2);
  for (const auto& q : approach) {
    const Eigen::Vector3d offset = robot_->tip_pose(kLeft, q).translation() - T_grasp.translation();
    EXPECT_LT((offset - offset.dot(axis) * axis).norm(), 1e-3);
  }
  const Eigen::Isometry3d lifted = held_pose(kLeft, picked->q_lift, picked->T_tool_object);
  EXPECT_NEAR(lifted.translation().z() - box_.T_world_object.translation().z(), params_.lift_height,
              2e-3);
  EXPECT_LT((lifted.translation() - box_.T_world_object.translation()).head<2>().norm(), 2e-3);
  EXPECT_EQ(picked->q_lift, picked->actions.back().path.back());
  EXPECT_TRUE(search.stats.rejections.empty());
}

TEST_F(PickStageTest, RefusesAGraspWhoseSealCannotBearTheObject) {
  // The cup on a side face of the 10 cm box, 4 cm up from its centre: 1.5 kg hangs from it as a
  // shear of 14.7 N and a moment of 0.37 N m (the 2.5 cm half-width across the weight): 1.5 ×
  // (14.7 / 24 + 0.37) = 1.47 of the seal's capacity. Without the mass the same pick is made.
  Grasp side = top_vacuum_grasp();
  side.T_object_tool = testing::translation(kBox.x() / 2, 0.0, 0.04);
  side.T_object_tool.linear() =
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Isometry3d T_tool = box_.T_world_object * side.T_object_tool;
  const GraspLoad load = grasp_load(T_tool, box_.T_world_object.translation(), 1.5);
  EXPECT_NEAR(load.shear(), 1.5 * kGravity, 1e-9);
  EXPECT_NEAR(load.pull(), 0.0, 1e-9);
  EXPECT_NEAR(load.moment.norm(), 1.5 * kGravity * kBox.x() / 2, 1e-9);
  EXPECT_GT(seal_utilization(load, params_.seal), 1.0);

  auto search = this->search();
  search.load.mass = 1.5;
  const detail::PickStage pick(search, box_, q_home_[kLeft], q_home_[kRight]);
  EXPECT_FALSE(pick(side).has_value());
  EXPECT_EQ(search.stats.rejections["pick: the seal cannot bear the object"], 1);
  EXPECT_EQ(search.stats.ik_calls, 0u);  // refused before any inverse kinematics
  // From above the seal bears it (pull 14.7 N: 0.74 with the factor).
  EXPECT_TRUE(pick(top_vacuum_grasp()).has_value());
}

TEST_F(PickStageTest, ACarriedPathsLoadIsCheckedBetweenItsWaypoints) {
  // The 1.5 kg box held from above: 0.74 of the seal with the factor while the cup points down,
  // over 1 once it tilts by about 8 degrees (the moment of the weight, 5 cm under the cup). The
  // arm moves linearly in joint space between waypoints: two lifted configurations that both
  // bear it can be joined by a step along which the tool tilts further.
  auto search = this->search();
  search.load.mass = 1.5;
  const detail::PickStage pick(search, box_, q_home_[kLeft], q_home_[kRight]);
  const auto picked = pick(top_vacuum_grasp());
  ASSERT_TRUE(picked.has_value());
  const Eigen::Isometry3d& T_held = picked->T_tool_object;
  const auto bears_at = [&](const Eigen::VectorXd& q) {
    return search.bears(kLeft, robot_->tip_pose(kLeft, q), T_held);
  };
  const auto bears_between = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    for (int k = 0; k <= 200; ++k) {
      if (!bears_at(a + (b - a) * (k / 200.0))) return false;
    }
    return true;
  };
  const Eigen::VectorXd q_a = picked->q_lift;
  ASSERT_TRUE(bears_at(q_a));
  std::mt19937 rng(7);
  std::normal_distribution<double> joint(0.0, 0.5);
  std::optional<Eigen::VectorXd> q_b;
  for (int attempt = 0; attempt < 5000 && !q_b; ++attempt) {
    Eigen::VectorXd q = q_a;
    for (int j = 0; j < q.size(); ++j) q[j] += joint(rng);
    if (robot_->within_limits(kLeft, q) && bears_at(q) && !bears_between(q_a, q)) q_b = q;
  }
  ASSERT_TRUE(q_b.has_value()) << "no step whose ends bear the box and whose middle does not";
  EXPECT_FALSE(search.bears_along(kLeft, {q_a, *q_b}, T_held));
  EXPECT_FALSE(search.bears_along(kLeft, {*q_b, q_a}, T_held));
  // A step whose every state bears passes, however long: the check follows the motion.
  std::optional<Eigen::VectorXd> q_c;
  for (int attempt = 0; attempt < 5000 && !q_c; ++attempt) {
    Eigen::VectorXd q = q_a;
    for (int j = 0; j < q.size(); ++j) q[j] += joint(rng);
    if (robot_->within_limits(kLeft, q) && (q - q_a).cwiseAbs().maxCoeff() > 0.5 &&
        bears_between(q_a, q)) {
      q_c = q;
    }
  }
  ASSERT_TRUE(q_c.has_value());
  EXPECT_TRUE(search.bears_along(kLeft, {q_a, *q_c}, T_held));
}

TEST_F(PickStageTest, GivesUpAGraspThroughTheTableAndSaysWhy) {
  auto search = this->search();
  const detail::PickStage pick(search, box_, q_home_[kLeft], q_home_[kRight]);
  Grasp from_below = top_vacuum_grasp();
  from_below.T_object_tool = testing::translation(0.0, 0.0, -kBox.z() / 2);  // tool z up
  EXPECT_FALSE(pick(from_below).has_value());
  int rejected = 0;
  for (const auto& [stage, count] : search.stats.rejections) {
    EXPECT_EQ(stage.rfind("pick: ", 0), 0u) << stage;
    rejected += count;
  }
  EXPECT_GT(rejected, 0);
}

TEST_F(PickStageTest, AFingerGraspIsTheRightHandsPickAndTheHandPlacesWhatItPicked) {
  auto search = this->search();
  const detail::PickStage pick(search, box_, q_home_[kLeft], q_home_[kRight]);
  // The hand from above (tool z down), its fingers around the top 3 cm of the box, closing
  // across its 5 cm.
  Grasp top;
  top.gripper = GripperKind::kFingers;
  top.T_object_tool = testing::translation(0.0, 0.0, kBox.z() / 2 - 0.02);
  top.T_object_tool.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  top.width = kBox.y();
  top.score = 1.0;
  const auto picked = pick(top);
  ASSERT_TRUE(picked.has_value()) << "the right hand could not pick the box from above";
  EXPECT_EQ(picked->arm, kRight);
  std::vector<std::string> labels;
  for (const auto& a : picked->actions) {
    labels.push_back(a.label);
    EXPECT_EQ(a.arm, kRight) << a.label;  // the left arm does not move
  }
  EXPECT_EQ(labels,
            (std::vector<std::string>{"to_pregrasp", "approach", "attach", "lift_off", "lift"}));
  EXPECT_EQ(picked->actions[2].grasp.gripper, GripperKind::kFingers);
  // The hand comes down open and closes only at the grasp: along its approach, the grasp
  // included, no finger is in the box (a shifted grasp, one finger over the box's top, is
  // refused).
  ObjectState standing;
  standing.geometry = box_.conservative;
  standing.pose = box_.T_world_object;
  EXPECT_EQ(picked->actions[1].gripper_contact, 0u);
  for (const auto& q : picked->actions[1].path) {
    EXPECT_FALSE(world_->in_collision({q_home_[kLeft], q}, standing, kRight));
  }
  Grasp shifted = top;
  shifted.T_object_tool = top.T_object_tool * testing::translation(0.0, 0.02, 0.0);
  EXPECT_FALSE(pick(shifted).has_value());
  EXPECT_GT(search.stats.rejections["pick: the open hand meets the object at the grasp"], 0);
  // Held as grasped: the tool at the grasp over the box where it stood, then lifted straight up.
  const Eigen::Isometry3d T_held = picked->T_tool_object.inverse();
  EXPECT_TRUE(T_held.isApprox(top.T_object_tool, 1e-3));
  const Eigen::Isometry3d lifted = held_pose(kRight, picked->q_lift, picked->T_tool_object);
  EXPECT_GT(lifted.translation().z(), box_.T_world_object.translation().z() + 0.05);
  // And the hand places it: a placement in the opening from the lifted configuration.
  const detail::PlaceStage place(search, box_.conservative);
  bool placed = false;
  for (const auto& placement : placements()) {
    std::vector<Action> tail;
    if (place(kRight, picked->q_lift, q_home_[kLeft], picked->T_tool_object, placement, tail)) {
      placed = true;
      for (const auto& a : tail) EXPECT_EQ(a.arm, kRight) << a.label;
      break;
    }
  }
  EXPECT_TRUE(placed) << "no placement of the box the hand picked";
}

}  // namespace
}  // namespace cplace
