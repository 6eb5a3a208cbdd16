#pragma once
// The scene of the stage tests: the dual-arm robot, the simulator's table with an opening in
// front of it, small PRM* roadmaps (cached in the temporary folder, so that the test processes
// share one build) and a 5 x 5 x 10 cm box standing on the table within the left arm's reach.

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include "cplace/collision_world.h"
#include "cplace/manipulation_planner.h"
#include "cplace/placement_generator.h"
#include "cplace/roadmap.h"
#include "cplace/robot_model.h"
#include "planning_test_util.h"
#include "task_search.h"

namespace cplace::testing {

inline Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

inline Eigen::Isometry3d rotation_z(double angle) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

class TaskSearchTest : public ::testing::Test {
 protected:
  static constexpr double kTableTop = 0.75;

  void SetUp() override {
    const std::string urdf = dual_panda_urdf();
    if (urdf.empty()) GTEST_SKIP() << "pybullet_data's Panda meshes not found";
    robot_ = std::make_unique<RobotModel>(RobotModel::from_urdf(urdf));
    opening_.T_world_opening = translation(0.52, 0.0, kTableTop);
    opening_.size = Eigen::Vector2d(0.20, 0.15);
    opening_.depth = 0.30;
    environment_ = Environment::table_with_opening(translation(0.60, 0.0, kTableTop),
                                                   Eigen::Vector2d(0.80, 1.20), 0.04, opening_);
    params_.roadmap_nodes = 300;
    params_.world.acm_samples = 300;
    world_ = std::make_unique<CollisionWorld>(*robot_, environment_, params_.world);
    RoadmapParams rp;
    rp.nodes = params_.roadmap_nodes;
    rp.cache_dir = (std::filesystem::temp_directory_path() / "cplace_stage_test_roadmaps").string();
    for (int arm = 0; arm < 2; ++arm) roadmaps_.push_back(Roadmap::build_or_load(*world_, arm, rp));
    box_ = PlanningObject::box(kBox, translation(0.45, 0.25, kTableTop + kBox.z() / 2));
    q_home_ = robot_->home();
  }

  detail::Search search() const { return detail::Search(*robot_, *world_, roadmaps_, params_); }

  /// The suction cup on the box's top face, tool z pointing down into it.
  static Grasp top_vacuum_grasp() {
    Grasp g;
    g.gripper = GripperKind::kVacuum;
    g.T_object_tool = translation(0.0, 0.0, kBox.z() / 2);
    g.T_object_tool.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    g.score = 1.0;
    return g;
  }

  /// Fingers around the end of the box opposite the vacuum grasp, approaching along +z.
  static std::vector<Grasp> bottom_finger_grasps() {
    std::vector<Grasp> grasps;
    for (int k = 0; k < 4; ++k) {
      Grasp g;
      g.gripper = GripperKind::kFingers;
      g.T_object_tool = rotation_z(k * M_PI / 2) * translation(0, 0, -0.035);
      g.score = 1.0;
      g.width = kBox.x();
      grasps.push_back(g);
    }
    return grasps;
  }

  /// The box in the left hand after the pick of the top grasp (the start of the later stages).
  detail::Pick pick_top(detail::Search& search) const {
    const detail::PickStage pick(search, box_, q_home_[detail::kLeft], q_home_[detail::kRight]);
    auto picked = pick(top_vacuum_grasp());
    if (!picked) throw std::runtime_error("the fixture's pick of the box failed");
    return *picked;
  }

  /// The generator's placements of the box in the opening.
  std::vector<Placement> placements() const {
    OrientedBox box;
    box.extents = kBox;
    return PlacementGenerator().generate(box, opening_);
  }

  /// The world pose of the object held by `arm` at `q` with the grasp T_tool_object.
  Eigen::Isometry3d held_pose(int arm, const Eigen::VectorXd& q,
                              const Eigen::Isometry3d& T_tool_object) const {
    return robot_->tip_pose(arm, q) * T_tool_object;
  }

  inline static const Eigen::Vector3d kBox{0.05, 0.05, 0.10};
  std::unique_ptr<RobotModel> robot_;
  Opening opening_;
  Environment environment_;
  PlannerParams params_;
  std::unique_ptr<CollisionWorld> world_;
  std::vector<Roadmap> roadmaps_;
  PlanningObject box_;
  std::vector<Eigen::VectorXd> q_home_;
};

/// Every path of `actions` starts where the previous motion of the same arm ended.
inline void expect_continuous(const std::vector<Action>& actions,
                              const std::vector<Eigen::VectorXd>& q0) {
  std::vector<Eigen::VectorXd> q = q0;
  for (const auto& a : actions) {
    if (a.path.empty()) continue;
    EXPECT_LT((a.path.front() - q[a.arm]).cwiseAbs().maxCoeff(), 1e-9) << a.label;
    q[a.arm] = a.path.back();
  }
}

}  // namespace cplace::testing
