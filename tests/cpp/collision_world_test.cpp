#include "cplace/collision_world.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <stdexcept>

#include "cplace/roadmap.h"
#include "planning_test_util.h"

namespace cplace {
namespace {

Opening test_opening() {
  Opening opening;
  opening.T_world_opening.translation() << 0.52, 0.0, 0.75;
  opening.size << 0.20, 0.15;
  opening.depth = 0.30;
  return opening;
}

Environment test_environment() {
  Eigen::Isometry3d top = Eigen::Isometry3d::Identity();
  top.translation() << 0.60, 0.0, 0.75;
  return Environment::table_with_opening(top, {0.8, 1.2}, 0.04, test_opening());
}

class CollisionWorldTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = testing::dual_panda_urdf();
    if (path.empty()) GTEST_SKIP() << "pybullet_data's Panda meshes not found";
    robot_ = std::make_unique<RobotModel>(RobotModel::from_urdf(path));
    CollisionWorldParams params;
    params.acm_samples = 300;
    world_ = std::make_unique<CollisionWorld>(*robot_, test_environment(), params);
  }
  /// The names ("link:...") of each arm's links that keep their pose in its tip frame between
  /// two random configurations: they move with the tip.
  std::vector<std::set<std::string>> rigid_links(std::mt19937& rng) const {
    const auto q0 = random_q(rng);
    const auto q1 = random_q(rng);
    const auto links0 = robot_->link_poses(q0);
    const auto links1 = robot_->link_poses(q1);
    std::vector<std::set<std::string>> rigid(2);
    for (int a = 0; a < 2; ++a) {
      const int tip = robot_->link_index(robot_->arm(a).spec.tip_link);
      for (const auto& name : world_->collision_links()) {
        const int l = robot_->link_index(name);
        if (robot_->arm_of_link(l) != a) continue;
        const Eigen::Isometry3d T0 = links0[tip].inverse() * links0[l];
        if (T0.isApprox(links1[tip].inverse() * links1[l], 1e-9)) rigid[a].insert("link:" + name);
      }
      EXPECT_FALSE(rigid[a].empty());
    }
    return rigid;
  }

  std::vector<Eigen::VectorXd> random_q(std::mt19937& rng) const {
    std::vector<Eigen::VectorXd> q = robot_->home();
    for (int a = 0; a < 2; ++a) {
      for (int j = 0; j < 7; ++j) {
        q[a][j] = std::uniform_real_distribution<double>(robot_->arm(a).lower[j],
                                                         robot_->arm(a).upper[j])(rng);
      }
    }
    return q;
  }
  std::unique_ptr<RobotModel> robot_;
  std::unique_ptr<CollisionWorld> world_;
};

TEST_F(CollisionWorldTest, TableWithOpeningLeavesTheHoleFree) {
  const Environment env = test_environment();
  const Opening opening = test_opening();
  const Eigen::Vector3d centre = opening.T_world_opening.translation();
  for (const auto& box : env.boxes) {
    // No box contains a point of the hole's column between the table top and the floor.
    for (double z = -0.29; z < 0.0; z += 0.01) {
      const Eigen::Vector3d p = box.pose.inverse() * (centre + Eigen::Vector3d(0.09, 0.07, z));
      EXPECT_FALSE((p.cwiseAbs().array() < box.size.array() / 2).all()) << box.name;
    }
  }
  Opening outside = opening;
  outside.T_world_opening.translation().x() = 1.5;
  EXPECT_THROW(
      Environment::table_with_opening(Eigen::Isometry3d::Identity(), {0.8, 1.2}, 0.05, outside),
      std::invalid_argument);
}

TEST_F(CollisionWorldTest, HomeIsFreeAndAdjacentLinksAreAllowed) {
  EXPECT_FALSE(world_->in_collision(robot_->home()));
  EXPECT_GT(world_->min_distance(robot_->home()), 0.0);
  bool adjacent = false;
  for (const auto& [a, b] : world_->allowed_link_pairs()) {
    if (a == "left_panda_link3" && b == "left_panda_link4") adjacent = true;
    if (b == "left_panda_link3" && a == "left_panda_link4") adjacent = true;
  }
  EXPECT_TRUE(adjacent);
  // Links on different arms, and moving links against the torso, are always checked.
  for (const auto& [a, b] : world_->allowed_link_pairs()) {
    EXPECT_EQ(a.substr(0, 4), b.substr(0, 4)) << a << " " << b;
  }
}

TEST_F(CollisionWorldTest, ToolTipInsideTheTableIsACollision) {
  std::mt19937 rng(5);
  const Environment env = test_environment();
  int inside = 0;
  for (int trial = 0; trial < 3000 && inside < 20; ++trial) {
    const auto q = random_q(rng);
    for (int a = 0; a < 2; ++a) {
      const Eigen::Vector3d tip = robot_->tip_pose(a, q[a]).translation();
      for (const auto& box : env.boxes) {
        const Eigen::Vector3d p = box.pose.inverse() * tip;
        if (((p.cwiseAbs() + Eigen::Vector3d::Constant(0.005)).array() < box.size.array() / 2)
                .all()) {
          ++inside;
          EXPECT_TRUE(world_->in_collision(q)) << box.name;
          EXPECT_TRUE(world_->in_collision(q, {}, a));
          EXPECT_EQ(world_->min_distance(q), 0.0);
        }
      }
    }
  }
  EXPECT_GT(inside, 0);
}

TEST_F(CollisionWorldTest, TipCheckIsTheToolsShareOfTheFullCheck) {
  std::mt19937 rng(11);
  const auto rigid = rigid_links(rng);
  ObjectState carried;
  carried.geometry = box_geometry({0.06, 0.06, 0.06});
  carried.pose.translation() << 0, 0, 0.04;
  int tip_hits = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const auto q = random_q(rng);
    for (int a = 0; a < 2; ++a) {
      carried.attached_arm = trial % 2 == 0 ? a : -1;
      ObjectState object = carried;
      if (object.attached_arm < 0) object.geometry = nullptr;
      const bool tip_hit = world_->tip_in_collision(a, robot_->tip_pose(a, q[a]), object);
      // Whatever the tip check finds, the full check of that arm finds too ...
      if (tip_hit) {
        ++tip_hits;
        EXPECT_TRUE(world_->in_collision(q, object, a));
      }
      // ... and it finds every collision of a tip-rigid link or the carried object with the cell.
      bool tip_pair = false;
      for (const auto& [x, y] : world_->colliding_pairs(q, object)) {
        const bool env = x.rfind("env:", 0) == 0 || y.rfind("env:", 0) == 0;
        const bool mine = rigid[a].count(x) || rigid[a].count(y) ||
                          (object.geometry && (x == "object" || y == "object"));
        tip_pair = tip_pair || (env && mine);
      }
      EXPECT_EQ(tip_hit, tip_pair) << "trial " << trial << " arm " << a;
    }
  }
  EXPECT_GT(tip_hits, 10);
  EXPECT_THROW(world_->tip_in_collision(2, Eigen::Isometry3d::Identity()), std::invalid_argument);
}

TEST_F(CollisionWorldTest, TheTipsCheckIsTheGrippersShareOfTheFullCheck) {
  std::mt19937 rng(13);
  const auto rigid = rigid_links(rng);
  // The arms' tips drawn near each other: the left tip from a random configuration, the right
  // tip's configuration random too, both checked by the full check; the tips check sees only
  // the two grippers (the links rigid with each tip), wherever the arms are.
  int hits = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const auto q = random_q(rng);
    const Eigen::Isometry3d T_left = robot_->tip_pose(0, q[0]);
    const Eigen::Isometry3d T_right = robot_->tip_pose(1, q[1]);
    const bool hit = world_->tips_collide(0, T_left, 1, T_right);
    bool gripper_pair = false;
    for (const auto& [x, y] : world_->colliding_pairs(q)) {
      gripper_pair = gripper_pair || (rigid[0].count(x) && rigid[1].count(y)) ||
                     (rigid[1].count(x) && rigid[0].count(y));
    }
    EXPECT_EQ(hit, gripper_pair) << "trial " << trial;
    EXPECT_EQ(hit, world_->tips_collide(1, T_right, 0, T_left));
    hits += hit;
  }
  EXPECT_GT(hits, 0);
  // It depends on the tips' relative pose alone: two grippers at one pose meet, a metre apart
  // they do not, wherever that is.
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d T = robot_->tip_pose(0, random_q(rng)[0]);
    EXPECT_TRUE(world_->tips_collide(0, T, 1, T));
    Eigen::Isometry3d apart = T;
    apart.translation().x() += 1.0;
    EXPECT_FALSE(world_->tips_collide(0, T, 1, apart));
  }
  EXPECT_THROW(
      world_->tips_collide(0, Eigen::Isometry3d::Identity(), 0, Eigen::Isometry3d::Identity()),
      std::invalid_argument);
  EXPECT_THROW(
      world_->tips_collide(0, Eigen::Isometry3d::Identity(), 2, Eigen::Isometry3d::Identity()),
      std::invalid_argument);
}

TEST_F(CollisionWorldTest, ACarriedObjectCollidesWithItsCarrierInEveryStateOrInNone) {
  std::mt19937 rng(5);
  const auto rigid = rigid_links(rng);
  std::uniform_real_distribution<double> offset(-0.12, 0.12);
  int colliding = 0, free = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int a = trial % 2;
    ObjectState carried;
    carried.geometry = box_geometry({0.05, 0.05, 0.05});
    carried.attached_arm = a;
    // Beside, behind and in front of the tip: some of these overlap the wrist or the flange.
    carried.pose.translation() << offset(rng), offset(rng), offset(rng) + 0.02;
    const bool with_carrier = world_->collides_with_carrier(carried);
    (with_carrier ? colliding : free) += 1;
    ObjectState skipped = carried;
    skipped.carrier_pairs_free = true;
    for (int k = 0; k < 10; ++k) {
      const auto q = random_q(rng);
      // A pair of the object and a tip-rigid body collides in this state iff it does in all.
      bool carrier_pair = false;
      for (const auto& [x, y] : world_->colliding_pairs(q, carried)) {
        carrier_pair = carrier_pair || (x == "object" && rigid[a].count(y)) ||
                       (y == "object" && rigid[a].count(x));
      }
      EXPECT_EQ(carrier_pair, with_carrier) << "trial " << trial << " state " << k;
      if (with_carrier) {
        EXPECT_TRUE(world_->in_collision(q, carried, a));
      } else {
        // Skipping those pairs changes no verdict when they are free.
        EXPECT_EQ(world_->in_collision(q, skipped, a), world_->in_collision(q, carried, a));
      }
    }
    // The motion check answers for every state with the one check.
    const auto q0 = random_q(rng);
    auto q1 = q0;
    q1[a] = random_q(rng)[a];
    if (with_carrier) {
      std::uint64_t states = 0;
      EXPECT_TRUE(motion_in_collision(*world_, a, q0[a], q1[a], q0, carried, {}, &states));
      EXPECT_EQ(states, 1u);
    }
  }
  EXPECT_GT(colliding, 3);
  EXPECT_GT(free, 3);
  ObjectState standing;
  standing.geometry = box_geometry({0.05, 0.05, 0.05});
  EXPECT_FALSE(world_->collides_with_carrier(standing));
  standing.attached_arm = 2;
  EXPECT_THROW(world_->collides_with_carrier(standing), std::invalid_argument);
}

TEST_F(CollisionWorldTest, ObjectStandingAttachedAndGripperContact) {
  // The left tool pointing down over the table, beside the hole.
  std::vector<Eigen::VectorXd> q = robot_->home();
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();
  down.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  down.translation() << 0.45, 0.3, 1.0;
  const auto solutions = robot_->inverse_kinematics(0, down);
  ASSERT_FALSE(solutions.empty());
  q[0] = solutions[0];
  const Eigen::Isometry3d tip = robot_->tip_pose(0, q[0]);
  ObjectState object;
  object.geometry = box_geometry({0.06, 0.06, 0.06});
  // Standing so that the suction cup touches its top face.
  object.pose = tip;
  object.pose.translate(Eigen::Vector3d(0, 0, 0.028));
  EXPECT_TRUE(world_->in_collision(q, object));
  object.gripper_contact_arms = 1u << 0;
  EXPECT_FALSE(world_->in_collision(q, object));
  // Swallowing the whole hand is a collision even when the cup may touch.
  object.geometry = box_geometry({0.3, 0.3, 0.3});
  object.pose = tip;
  EXPECT_TRUE(world_->in_collision(q, object));
  // Attached below the tool and carried into the table.
  ObjectState carried;
  carried.geometry = box_geometry({0.06, 0.06, 0.06});
  carried.attached_arm = 0;
  carried.pose.translation() << 0, 0, 0.03;
  EXPECT_FALSE(world_->in_collision(q, carried));
  // The tool points down at home: an offset of (tip height - table height) along the tool's z puts
  // the object's centre in the table top's surface.
  ASSERT_GT((tip.linear() * Eigen::Vector3d::UnitZ()).dot(-Eigen::Vector3d::UnitZ()), 0.99);
  carried.pose.translation() << 0, 0, tip.translation().z() - 0.75;
  const Eigen::Vector3d centre = (tip * carried.pose).translation();
  ASSERT_NEAR(centre.z(), 0.75, 0.01);
  ASSERT_GT(centre.x(), 0.25);  // over the table, beside the hole (|y| > 0.075 + 0.03)
  ASSERT_GT(std::abs(centre.y()), 0.11);
  EXPECT_TRUE(world_->in_collision(q, carried));
  EXPECT_TRUE(world_->in_collision(q, carried, 0));
  EXPECT_FALSE(world_->in_collision(q, carried, 1));  // only the right arm moves: not checked
  carried.check_environment = false;
  EXPECT_FALSE(world_->in_collision(q, carried));
}

TEST_F(CollisionWorldTest, ArmsTouchingEachOther) {
  // Both tools at the same pose above the table.
  std::vector<Eigen::VectorXd> q = robot_->home();
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();
  down.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  down.translation() << 0.5, 0.0, 1.0;
  for (int a = 0; a < 2; ++a) {
    const auto solutions = robot_->inverse_kinematics(a, down);
    ASSERT_FALSE(solutions.empty());
    q[a] = solutions[0];
  }
  bool between = false;
  for (const auto& [a, b] : world_->colliding_pairs(q)) {
    if (a.rfind("link:left", 0) == 0 && b.rfind("link:right", 0) == 0) between = true;
    if (b.rfind("link:left", 0) == 0 && a.rfind("link:right", 0) == 0) between = true;
  }
  EXPECT_TRUE(between);
  EXPECT_TRUE(world_->in_collision(q));
  EXPECT_TRUE(world_->in_collision(q, {}, 1));
}

}  // namespace
}  // namespace cplace
