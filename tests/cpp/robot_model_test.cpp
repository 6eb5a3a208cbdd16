#include "cplace/robot_model.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "planning_test_util.h"

namespace cplace {
namespace {

class RobotModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = testing::dual_panda_urdf();
    if (path_.empty()) GTEST_SKIP() << "pybullet_data's Panda meshes not found";
  }
  std::string path_;
};

TEST_F(RobotModelTest, ReadsBothArmsWithFrankaLimits) {
  const RobotModel robot = RobotModel::from_urdf(path_);
  ASSERT_EQ(robot.num_arms(), 2);
  for (int a = 0; a < 2; ++a) {
    const ArmInfo& arm = robot.arm(a);
    ASSERT_EQ(arm.dof(), 7);
    EXPECT_NEAR(arm.lower[3], -3.0718, 1e-9);
    EXPECT_NEAR(arm.upper[5], 3.7525, 1e-9);
    EXPECT_NEAR(arm.velocity[6], 2.61, 1e-9);
  }
  EXPECT_EQ(robot.arm(robot.arm_index("left")).joint_names[0], "left_panda_joint1");
  EXPECT_THROW(robot.arm_index("middle"), std::invalid_argument);
}

TEST_F(RobotModelTest, TipPoseAgreesWithLinkPoses) {
  const RobotModel robot = RobotModel::from_urdf(path_);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::VectorXd> q = robot.home();
    for (int a = 0; a < 2; ++a) {
      for (int j = 0; j < 7; ++j) {
        q[a][j] = std::uniform_real_distribution<double>(robot.arm(a).lower[j],
                                                         robot.arm(a).upper[j])(rng);
      }
    }
    const auto links = robot.link_poses(q);
    for (int a = 0; a < 2; ++a) {
      const int tip = robot.link_index(robot.arm(a).spec.tip_link);
      EXPECT_TRUE(links[tip].isApprox(robot.tip_pose(a, q[a]), 1e-12));
    }
  }
  // The left arm's base is 0.3 m to the +y side of the torso at shoulder height.
  const auto links = robot.link_poses(robot.home());
  const auto base = links[robot.link_index("left_panda_link0")].translation();
  EXPECT_NEAR(base.y(), 0.3, 1e-12);
  EXPECT_NEAR(base.z(), 0.75, 1e-12);
}

TEST_F(RobotModelTest, InverseKinematicsRoundTripWithinTolerance) {
  const RobotModel robot = RobotModel::from_urdf(path_);
  std::mt19937 rng(7);
  IkParams params;
  params.max_solutions = 2;
  for (int a = 0; a < 2; ++a) {
    int solved = 0;
    for (int trial = 0; trial < 40; ++trial) {
      Eigen::VectorXd q(7);
      for (int j = 0; j < 7; ++j) {
        q[j] = std::uniform_real_distribution<double>(robot.arm(a).lower[j],
                                                      robot.arm(a).upper[j])(rng);
      }
      const Eigen::Isometry3d goal = robot.tip_pose(a, q);
      params.seed = trial;
      const auto solutions = robot.inverse_kinematics(a, goal, params);
      if (!solutions.empty()) ++solved;
      for (const auto& s : solutions) {
        EXPECT_TRUE(robot.within_limits(a, s));
        const Eigen::Isometry3d T = robot.tip_pose(a, s);
        EXPECT_LT((T.translation() - goal.translation()).norm(), 1e-3);
        EXPECT_LT(Eigen::AngleAxisd(T.linear().transpose() * goal.linear()).angle(),
                  0.1 * M_PI / 180);
      }
      for (std::size_t i = 0; i < solutions.size(); ++i) {
        for (std::size_t k = 0; k < i; ++k) {
          EXPECT_GT((solutions[i] - solutions[k]).cwiseAbs().maxCoeff(),
                    params.min_solution_distance);
        }
      }
    }
    EXPECT_GE(solved, 38) << "arm " << a;
  }
}

TEST_F(RobotModelTest, SameSeedSameSolutions) {
  const RobotModel robot = RobotModel::from_urdf(path_);
  Eigen::VectorXd q = robot.arm(0).spec.home;
  q[0] += 0.3;
  const Eigen::Isometry3d goal = robot.tip_pose(0, q);
  IkParams params;
  params.seed = 11;
  const auto first = robot.inverse_kinematics(0, goal, params);
  const auto second = robot.inverse_kinematics(0, goal, params);
  ASSERT_EQ(first.size(), second.size());
  ASSERT_FALSE(first.empty());
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(first[i], second[i]);
}

TEST_F(RobotModelTest, UnreachablePoseHasNoSolution) {
  const RobotModel robot = RobotModel::from_urdf(path_);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 3.0, 0.0, 1.0;
  IkParams params;
  params.max_attempts = 5;
  EXPECT_TRUE(robot.inverse_kinematics(0, far, params).empty());
}

TEST_F(RobotModelTest, RejectsBadInput) {
  EXPECT_THROW(RobotModel::from_urdf("/nonexistent.urdf"), std::invalid_argument);
  std::vector<ArmSpec> arms = RobotModel::dual_panda_arms();
  arms[0].tip_link = "no_such_link";
  EXPECT_THROW(RobotModel::from_urdf(path_, arms), std::invalid_argument);
  arms = RobotModel::dual_panda_arms();
  arms[1].home = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(RobotModel::from_urdf(path_, arms), std::invalid_argument);
  const RobotModel robot = RobotModel::from_urdf(path_);
  EXPECT_THROW(robot.check_configuration(0, Eigen::VectorXd::Zero(6), "q"), std::invalid_argument);
  Eigen::VectorXd outside = robot.arm(0).spec.home;
  outside[3] = 0.5;  // joint 4 must stay below -0.0698
  EXPECT_THROW(robot.check_configuration(0, outside, "q"), std::invalid_argument);
  IkParams bad;
  bad.max_attempts = 0;
  EXPECT_THROW(robot.inverse_kinematics(0, Eigen::Isometry3d::Identity(), bad),
               std::invalid_argument);
}

}  // namespace
}  // namespace cplace
