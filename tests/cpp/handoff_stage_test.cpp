#include <gtest/gtest.h>

#include <utility>

#include "task_search_fixture.h"

namespace cplace {
namespace {

using detail::kLeft;
using detail::kRight;

using HandoffStageTest = testing::TaskSearchTest;

TEST_F(HandoffStageTest, SamplesPosesInTheHandoffBoxTheSameWayForTheSameSeed) {
  auto first = search();
  auto second = search();
  const detail::Pick p = pick_top(first);
  const auto targets = placements();
  ASSERT_FALSE(targets.empty());
  const detail::HandoffStage a(first, box_.conservative, q_home_[kRight]);
  const detail::HandoffStage b(second, box_.conservative, q_home_[kRight]);
  for (int h = 0; h < 12; ++h) {
    const Eigen::Isometry3d T = a.sample_pose(h, p, targets);
    EXPECT_TRUE(T.isApprox(b.sample_pose(h, p, targets), 0.0)) << h;
    const Eigen::Vector3d offset = T.translation() - params_.handoff_centre;
    EXPECT_TRUE((offset.cwiseAbs().array() <= params_.handoff_half_extent.array() + 1e-12).all());
    EXPECT_TRUE((T.linear() * T.linear().transpose()).isIdentity(1e-9));
    if (h % 4 == 0) {
      // All the way to the target's orientation, turned about the vertical only: the object's
      // axes have the target's vertical components.
      const auto& target = targets[(h / 4) % targets.size()];
      EXPECT_TRUE(T.linear().row(2).isApprox(target.T_world_object.linear().row(2), 1e-9)) << h;
    }
  }
}

/// A handoff of the fixture's box found by the stage: its pose, the arms there, the finger grasp.
struct Found {
  std::optional<detail::Exchange> exchange;
  Eigen::Isometry3d T_handoff = Eigen::Isometry3d::Identity();
  Grasp finger;
  Eigen::VectorXd q_left;
};

class HandoffExchangeTest : public HandoffStageTest {
 protected:
  Found find_exchange(detail::Search& search, const detail::Pick& p,
                      const detail::HandoffStage& handoff) const {
    const auto targets = placements();
    const auto fingers = bottom_finger_grasps();
    Found out;
    for (int h = 0; h < params_.handoff_samples; ++h) {
      out.T_handoff = handoff.sample_pose(h, p, targets);
      for (const auto& q_lh :
           search.ik(kLeft, out.T_handoff * p.T_tool_object.inverse(), &p.q_lift)) {
        for (const auto& f : fingers) {
          for (const auto& q_rh :
               search.ik(kRight, out.T_handoff * f.T_object_tool, &q_home_[kRight])) {
            out.exchange = handoff.exchange(out.T_handoff, p.T_tool_object, q_lh, q_rh, f);
            if (out.exchange) {
              out.finger = f;
              out.q_left = q_lh;
              return out;
            }
          }
        }
      }
    }
    return out;
  }

  /// Offers `grasp` at the found exchange's handoff pose for every IK solution of the right arm
  /// there (seeded at the found grasp), each expected to be refused; how many were offered, and
  /// how many more times the search gave `reason` than before.
  static std::pair<int, int> refusals(detail::Search& search, const detail::Pick& p,
                                      const detail::HandoffStage& handoff, const Found& f,
                                      const Grasp& grasp, const char* reason) {
    const auto count = [&] {
      const auto it = search.stats.rejections.find(reason);
      return it == search.stats.rejections.end() ? 0 : it->second;
    };
    const int before = count();
    int offered = 0;
    for (const auto& q_rh :
         search.ik(kRight, f.T_handoff * grasp.T_object_tool, &f.exchange->right_approach.back())) {
      ++offered;
      EXPECT_FALSE(handoff.exchange(f.T_handoff, p.T_tool_object, f.q_left, q_rh, grasp));
    }
    return {offered, count() - before};
  }
};

TEST_F(HandoffExchangeTest, ExchangesTheObjectFromTheCupToTheFingers) {
  auto search = this->search();
  const detail::Pick p = pick_top(search);
  const detail::HandoffStage handoff(search, box_.conservative, q_home_[kRight]);
  const Found f = find_exchange(search, p, handoff);
  const auto& found = f.exchange;
  const Eigen::Isometry3d& T_handoff = f.T_handoff;
  const Grasp& finger = f.finger;
  const Eigen::VectorXd& q_left = f.q_left;
  ASSERT_TRUE(found.has_value()) << "no handoff exchange among the samples";
  // The right arm's approach ends at its finger grasp of the object at the handoff pose, and the
  // object as the right hand holds it is where the left hand held it.
  const Eigen::Isometry3d T_grasp = T_handoff * finger.T_object_tool;
  const Eigen::VectorXd& q_rh = found->right_approach.back();
  EXPECT_LT((robot_->tip_pose(kRight, q_rh).translation() - T_grasp.translation()).norm(), 1e-3);
  EXPECT_TRUE(
      (robot_->tip_pose(kRight, q_rh) * found->T_right_tool_object).isApprox(T_handoff, 1e-9));
  // The left tool backs off along its own axis by the approach distance.
  const Eigen::Isometry3d left_start = robot_->tip_pose(kLeft, found->left_retreat.front());
  const Eigen::Isometry3d left_end = robot_->tip_pose(kLeft, found->left_retreat.back());
  const Eigen::Vector3d moved = left_end.translation() - left_start.translation();
  EXPECT_NEAR(moved.norm(), params_.approach_distance, 2e-3);
  EXPECT_GT(-moved.dot(left_start.linear().col(2)), params_.approach_distance - 2e-3);
  EXPECT_LT((found->left_retreat.front() - q_left).cwiseAbs().maxCoeff(), 1e-9);
  // The hand approaches open and closes only at the grasp: no waypoint of its approach, the
  // grasp included, has a finger in the box.
  ObjectState held;
  held.geometry = box_.conservative;
  held.attached_arm = kLeft;
  held.pose = p.T_tool_object;
  for (std::size_t k = 0; k < found->right_approach.size(); ++k) {
    EXPECT_FALSE(world_->in_collision({q_left, found->right_approach[k]}, held, kRight)) << k;
  }
}

TEST_F(HandoffExchangeTest, RefusesAFingerGraspWhoseOpenHandMeetsTheObject) {
  auto search = this->search();
  const detail::Pick p = pick_top(search);
  const detail::HandoffStage handoff(search, box_.conservative, q_home_[kRight]);
  const Found f = find_exchange(search, p, handoff);
  ASSERT_TRUE(f.exchange.has_value()) << "no handoff exchange among the samples";
  // The same grasp moved 2 cm along the closing direction: the open finger on that side (4 cm
  // from the TCP) lies 1.6 cm from the box's axis, inside the 5 cm box, where a hand allowed
  // to touch the object would be let through.
  Grasp shifted = f.finger;
  shifted.T_object_tool = f.finger.T_object_tool * testing::translation(0.0, 0.02, 0.0);
  const auto [offered, refused] = refusals(search, p, handoff, f, shifted,
                                           "handoff: the open hand meets the object at the grasp");
  ASSERT_GT(offered, 0) << "no IK at the shifted grasp";
  EXPECT_GT(refused, 0);
}

TEST_F(HandoffExchangeTest, SaysWhatTheHandsArmMeetsAtTheGrasp) {
  auto search = this->search();
  const detail::Pick p = pick_top(search);
  const detail::HandoffStage handoff(search, box_.conservative, q_home_[kRight]);
  const Found f = find_exchange(search, p, handoff);
  ASSERT_TRUE(f.exchange.has_value()) << "no handoff exchange among the samples";
  // The hand asked to grasp where the cup holds the object: its tip at the cup's tip, it meets
  // the cup's arm, and the rejection says so (not only "collision at the grasp").
  Grasp onto_cup = f.finger;
  onto_cup.T_object_tool = p.T_tool_object.inverse();
  const auto [offered, refused] =
      refusals(search, p, handoff, f, onto_cup, "handoff: collision at the grasp (the arms meet)");
  ASSERT_GT(offered, 0) << "the right arm reaches no tip pose of the cup at the handoff";
  EXPECT_EQ(refused, offered);
  // Nothing collides: nothing to say.
  ObjectState held;
  held.geometry = box_.conservative;
  held.attached_arm = kLeft;
  held.pose = p.T_tool_object;
  EXPECT_EQ(search.what_collides({f.q_left, f.exchange->right_approach.front()}, held, kRight), "");
}

}  // namespace
}  // namespace cplace
