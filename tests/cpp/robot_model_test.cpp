#include "cplace/robot_model.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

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

TEST_F(RobotModelTest, CartesianPathMovesTheTipOnAStraightLine) {
  const RobotModel robot = RobotModel::from_urdf(path_);
  const Eigen::VectorXd q0 = robot.arm(0).spec.home;
  const Eigen::Isometry3d start = robot.tip_pose(0, q0);
  Eigen::Isometry3d goal = start;
  goal.translation() += Eigen::Vector3d(0.05, -0.04, -0.10);
  const auto path = robot.cartesian_path(0, q0, goal, 0.005);
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), q0);
  const double length = (goal.translation() - start.translation()).norm();
  EXPECT_EQ(path.size(), 1u + static_cast<std::size_t>(std::ceil(length / 0.005)));
  const Eigen::Vector3d direction = (goal.translation() - start.translation()).normalized();
  double travelled = 0.0;
  for (const auto& q : path) {
    const Eigen::Isometry3d T = robot.tip_pose(0, q);
    const Eigen::Vector3d offset = T.translation() - start.translation();
    EXPECT_LT((offset - offset.dot(direction) * direction).norm(), 2e-4);  // on the line
    EXPECT_GE(offset.dot(direction), travelled - 1e-6);                    // never back
    travelled = offset.dot(direction);
    EXPECT_TRUE(T.linear().isApprox(start.linear(), 2e-3));  // the orientation kept
    EXPECT_TRUE(robot.within_limits(0, q));
  }
  EXPECT_LT((robot.tip_pose(0, path.back()).translation() - goal.translation()).norm(), 2e-4);
  // A turn is spread over the line (slerp): half-way, half the angle.
  Eigen::Isometry3d turned = goal;
  turned.linear() = goal.linear() * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());
  const auto turning = robot.cartesian_path(0, q0, turned, 0.005);
  ASSERT_GE(turning.size(), 3u);
  const Eigen::Isometry3d middle = robot.tip_pose(0, turning[turning.size() / 2]);
  EXPECT_NEAR(Eigen::AngleAxisd(start.linear().transpose() * middle.linear()).angle(),
              0.4 * (turning.size() / 2) / (turning.size() - 1), 0.01);
  // Out of reach: no path, and bad steps are refused by name.
  Eigen::Isometry3d far = start;
  far.translation().x() += 2.0;
  EXPECT_TRUE(robot.cartesian_path(0, q0, far, 0.01).empty());
  EXPECT_THROW(robot.cartesian_path(0, q0, goal, 0.0), std::invalid_argument);
  // Partial: the line as far as the arm follows it, on the line and short of the goal.
  const auto reached = robot.cartesian_path(0, q0, far, 0.01, {}, 0.2, true);
  ASSERT_GE(reached.size(), 2u);
  EXPECT_EQ(reached.front(), q0);
  const Eigen::Vector3d out = (far.translation() - start.translation()).normalized();
  const Eigen::Vector3d end = robot.tip_pose(0, reached.back()).translation() - start.translation();
  EXPECT_LT((end - end.dot(out) * out).norm(), 2e-4);
  EXPECT_GT(end.dot(out), 0.05);
  EXPECT_LT(end.dot(out), 2.0 - 0.5);
  for (const auto& q : reached) EXPECT_TRUE(robot.within_limits(0, q));
  // ... and the whole line where the arm follows all of it.
  EXPECT_EQ(robot.cartesian_path(0, q0, goal, 0.005, {}, 0.2, true), path);
}

TEST_F(RobotModelTest, CartesianPathTurnsInSmallSteps) {
  // A correction of an object turned in the gripper: a large turn over a short line goes in
  // steps of at most kMaxTurnStep, not in the line's one or two steps of length.
  const RobotModel robot = RobotModel::from_urdf(path_);
  const Eigen::VectorXd q0 = robot.arm(0).spec.home;
  const Eigen::Isometry3d start = robot.tip_pose(0, q0);
  Eigen::Isometry3d goal = start;
  goal.translation() += Eigen::Vector3d(0.002, 0.0, 0.0);
  const double angle = 0.25;  // 14 degrees
  goal.linear() = start.linear() * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX());
  const auto path = robot.cartesian_path(0, q0, goal, 0.005);
  ASSERT_EQ(path.size(),
            1u + static_cast<std::size_t>(std::ceil(angle / RobotModel::kMaxTurnStep)));
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::Matrix3d a = robot.tip_pose(0, path[k - 1]).linear();
    const Eigen::Matrix3d b = robot.tip_pose(0, path[k]).linear();
    EXPECT_LE(Eigen::AngleAxisd(a.transpose() * b).angle(), RobotModel::kMaxTurnStep + 2e-3) << k;
    EXPECT_LE((path[k] - path[k - 1]).cwiseAbs().maxCoeff(), 0.2) << k;
  }
  const Eigen::Isometry3d end = robot.tip_pose(0, path.back());
  EXPECT_LT((end.translation() - goal.translation()).norm(), 2e-4);
  EXPECT_LT(Eigen::AngleAxisd(end.linear().transpose() * goal.linear()).angle(), 2e-3);
}

TEST_F(RobotModelTest, ReadsTheRobotDescriptionBesideTheUrdf) {
  const auto arms = RobotModel::arms_from_file(RobotModel::arms_path(path_));
  ASSERT_EQ(arms.size(), 2u);
  EXPECT_EQ(arms[0].name, "left");
  EXPECT_EQ(arms[0].gripper, "vacuum");
  EXPECT_EQ(arms[1].gripper, "fingers");
  EXPECT_EQ(arms[1].tip_link, "right_tcp");
  EXPECT_EQ(arms[0].contact_links, (std::vector<std::string>{"left_suction_cup", "left_tool_tip"}));
  ASSERT_EQ(arms[0].home.size(), 7);
  EXPECT_DOUBLE_EQ(arms[0].home[0], 1.35);
  const RobotModel robot = RobotModel::from_urdf(path_);
  EXPECT_EQ(robot.arm_with_gripper("vacuum"), robot.arm_index("left"));
  EXPECT_EQ(robot.arm_with_gripper("fingers"), robot.arm_index("right"));
  EXPECT_THROW(robot.arm_with_gripper("magnet"), std::invalid_argument);
  EXPECT_EQ(robot.arm(0).joint_names, arms[0].joints);
  EXPECT_TRUE(robot.home()[1].isApprox(arms[1].home));
  // Malformed descriptions are refused with the file and the line.
  const auto bad = std::filesystem::temp_directory_path() / "cplace_bad.arms";
  std::ofstream(bad) << "arm left\nbase_link torso\ntip_link left_tool_tip\nhome 1 x 3\n";
  try {
    RobotModel::arms_from_file(bad.string());
    ADD_FAILURE() << "a home with a word in it was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cplace_bad.arms:4"), std::string::npos) << e.what();
  }
  std::ofstream(bad) << "tip_link left_tool_tip\n";
  EXPECT_THROW(RobotModel::arms_from_file(bad.string()), std::invalid_argument);
  std::ofstream(bad) << "arm left\nbase_link torso\ntip_link x\ncolour red\n";
  EXPECT_THROW(RobotModel::arms_from_file(bad.string()), std::invalid_argument);
  EXPECT_THROW(RobotModel::arms_from_file("/nonexistent.arms"), std::invalid_argument);
}

TEST_F(RobotModelTest, GeometryDigestNamesTheMeshesByContentNotByPlace) {
  // The same robot with its meshes copied to another folder: another URDF text, the same digest.
  const std::filesystem::path meshes = CPLACE_TEST_PANDA_MESHES;
  const std::filesystem::path copy =
      std::filesystem::temp_directory_path() / ("cplace_digest_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(copy);
  std::filesystem::create_directories(copy);
  std::filesystem::copy(meshes, copy / "meshes", std::filesystem::copy_options::recursive);
  std::ifstream in(path_);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const auto write_copy = [&](const std::string& name) {
    std::string text = buffer.str();
    const std::string from = meshes.string();
    const std::string to = (copy / "meshes").string();
    for (auto pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos)) {
      text.replace(pos, from.size(), to);
      pos += to.size();
    }
    const std::filesystem::path urdf = copy / name;
    std::ofstream(urdf) << text;
    std::filesystem::copy_file(RobotModel::arms_path(path_), RobotModel::arms_path(urdf.string()));
    return urdf.string();
  };
  const RobotModel original = RobotModel::from_urdf(path_);
  const RobotModel moved = RobotModel::from_urdf(write_copy("moved.urdf"));
  EXPECT_NE(original.urdf_text(), moved.urdf_text());
  EXPECT_EQ(original.geometry_digest(), moved.geometry_digest());
  EXPECT_EQ(original.geometry_digest().find(meshes.string()), std::string::npos);

  // Another collision mesh is another robot.
  std::ofstream(copy / "meshes" / "collision" / "link3.obj", std::ios::app) << "v 0 0 0.5\n";
  const RobotModel changed = RobotModel::from_urdf(write_copy("changed.urdf"));
  EXPECT_NE(original.geometry_digest(), changed.geometry_digest());
  std::filesystem::remove_all(copy);
}

TEST_F(RobotModelTest, RejectsBadInput) {
  EXPECT_THROW(RobotModel::from_urdf("/nonexistent.urdf"), std::invalid_argument);
  const std::vector<ArmSpec> described = RobotModel::arms_from_file(RobotModel::arms_path(path_));
  std::vector<ArmSpec> arms = described;
  arms[0].tip_link = "no_such_link";
  EXPECT_THROW(RobotModel::from_urdf(path_, arms), std::invalid_argument);
  arms = described;
  arms[1].home = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(RobotModel::from_urdf(path_, arms), std::invalid_argument);
  arms = described;
  std::swap(arms[0].joints[0], arms[0].joints[1]);  // not the chain's order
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
