#pragma once
/// The planner's collision world (Sec. V), on FCL: the robot's links from the URDF (meshes as the
/// convex hulls PyBullet collides with), an allowed-collision matrix, static boxes (table with the
/// opening, receptacle), the object standing or attached to a tool, and both arms.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cplace/placement.h"
#include "cplace/robot_model.h"

namespace fcl {
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace cplace {

/// Collision geometry in its own frame (an FCL shape, BVH or octree).
using CollisionGeometryPtr = std::shared_ptr<fcl::CollisionGeometry<double>>;

/// A solid box of the static environment: `pose` is the box centre's pose in the world.
struct EnvironmentBox {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< full side lengths, metres
};

/// The static obstacles around the robot.
struct Environment {
  std::vector<EnvironmentBox> boxes;

  /// Appends a box; throws std::invalid_argument naming `size` or `pose` when the sides are not
  /// positive and finite or the pose is not rigid.
  void add_box(const std::string& name, const Eigen::Isometry3d& pose, const Eigen::Vector3d& size);

  /// A table whose top surface is centred at `T_world_table_top` (z up) with sides `table_size`
  /// and `thickness`, with the opening cut out of it (four slabs around the hole), and a receptacle
  /// under the opening: four walls of `wall_thickness` around it down to `opening.depth`, and a
  /// floor. The opening must lie inside the table top. Throws std::invalid_argument naming the
  /// argument otherwise.
  static Environment table_with_opening(const Eigen::Isometry3d& T_world_table_top,
                                        const Eigen::Vector2d& table_size, double thickness,
                                        const Opening& opening, double wall_thickness = 0.01);

  /// A solid table, one box named "table", whose top surface is centred at `T_world_table_top`:
  /// the cell of table_with_opening without the opening. Throws std::invalid_argument naming the
  /// argument when the sizes are not positive and finite or the pose is not rigid.
  static Environment table(const Eigen::Isometry3d& T_world_table_top,
                           const Eigen::Vector2d& table_size, double thickness);

  /// A canonical text of every box (names, poses, sizes), for cache keys.
  std::string digest() const;
};

/// Collision geometry of a solid box of full side lengths `size`, centred on its frame.
CollisionGeometryPtr box_geometry(const Eigen::Vector3d& size);

/// The object's place in a query.
struct ObjectState {
  /// The object's geometry in its own frame; null: no object in the scene.
  CollisionGeometryPtr geometry;
  /// Arm whose tip carries the object; -1: the object stands in the world.
  int attached_arm = -1;
  /// T_world_object when standing; T_tool_object when attached.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /// Bit a set: arm a's gripper links may touch the object (it grasps or is about to grasp it).
  /// The carrying arm's gripper links always may.
  unsigned gripper_contact_arms = 0;
  /// Whether the object is checked against the static environment (off only while a pick lifts it
  /// off its support).
  bool check_environment = true;
  /// The carried object's pairs with the bodies rigid with its carrier's tip are known to be free
  /// (CollisionWorld::collides_with_carrier is false), and are skipped. They keep their relative
  /// pose however the arm moves, so one check answers for every state of a motion; the motion
  /// checks set this after that check (the held object lies against these bodies, and they were
  /// half of the cost of a carrying query).
  bool carrier_pairs_free = false;
};

/// Settings of the collision world.
struct CollisionWorldParams {
  /// Random configurations of both arms sampled to find link pairs that never collide (MoveIt's
  /// setup assistant does the same); 0 disables the search.
  int acm_samples = 1000;
  /// Seed of that sampling.
  std::uint64_t seed = 0;
  /// Whether the sampling may disable pairs other than two links moved by the same arm (links of
  /// different arms, or a moving link and a fixed one such as the torso). Off by default: that two
  /// hands never met in random samples says little about a handoff.
  bool sample_pairs_between_arms = false;
  /// Link meshes (convex hulls) are grown by this distance, metres: PyBullet's contact queries
  /// include its 1 mm collision margin of convex meshes, so the default makes verdicts agree.
  double mesh_padding = 0.001;

  void validate() const;
};

/// The default collision-world settings with the link meshes grown by `mesh_padding` metres.
inline CollisionWorldParams padded_world_params(double mesh_padding) {
  CollisionWorldParams params;
  params.mesh_padding = mesh_padding;
  return params;
}

/// Two named bodies ("link:<name>", "env:<name>", "object").
using BodyPair = std::pair<std::string, std::string>;

/// FCL collision checking of the robot, the static environment and the object.
class CollisionWorld {
 public:
  /// Loads every link's collision geometry (meshes through assimp, reduced to their convex hull
  /// as PyBullet does with .obj meshes) and builds the allowed-collision matrix. Throws
  /// std::invalid_argument when a mesh cannot be read.
  CollisionWorld(const RobotModel& robot, const Environment& environment,
                 const CollisionWorldParams& params = {});
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;

  const RobotModel& robot() const;
  const Environment& environment() const;
  const CollisionWorldParams& params() const;

  /// True when any checked pair collides with the arms at `q` (one configuration per arm).
  /// `moving_arm` >= 0 restricts the check to pairs with at least one body moved by that arm (its
  /// links, or the object when it carries it): what changes when only that arm moves.
  bool in_collision(const std::vector<Eigen::VectorXd>& q, const ObjectState& object = {},
                    int moving_arm = -1) const;
  /// True when a link that moves rigidly with `arm`'s tip (the gripper, and every link after the
  /// arm's last joint) or the object the arm carries (`object.attached_arm == arm`; ignored
  /// otherwise) collides with the static environment, the tip at `T_world_tip`. It needs no
  /// joint configuration: a bound before inverse kinematics (the rest of the arm is not
  /// checked, so false says only that the tip and the object are free).
  bool tip_in_collision(int arm, const Eigen::Isometry3d& T_world_tip,
                        const ObjectState& object = {}) const;
  /// True when a checked pair of a link rigid with arm `a`'s tip (at `T_world_tip_a`) and one
  /// rigid with arm `b`'s tip (at `T_world_tip_b`) collides: the two grippers meet. It needs no
  /// joint configuration: two tips whose relative pose is fixed (a handoff's cup and hand, both
  /// holding the object) meet wherever the exchange is made. The arms must differ.
  bool tips_collide(int a, const Eigen::Isometry3d& T_world_tip_a, int b,
                    const Eigen::Isometry3d& T_world_tip_b) const;
  /// True when the object that `object.attached_arm` carries collides with a body rigid with that
  /// arm's tip (other than the gripper links, which may touch it): then it does so in every
  /// configuration. False when the object is not carried.
  bool collides_with_carrier(const ObjectState& object) const;
  /// Every checked pair in collision.
  std::vector<BodyPair> colliding_pairs(const std::vector<Eigen::VectorXd>& q,
                                        const ObjectState& object = {}) const;
  /// The smallest distance between any checked pair (0 when some pair collides), metres.
  double min_distance(const std::vector<Eigen::VectorXd>& q, const ObjectState& object = {}) const;

  /// Pairs of links whose collisions are checked / ignored (adjacent, or never or always in
  /// collision in the sampling), by link name.
  std::vector<BodyPair> checked_link_pairs() const;
  std::vector<BodyPair> allowed_link_pairs() const;
  /// Links that have collision geometry.
  std::vector<std::string> collision_links() const;
  /// Digest of what the roadmaps depend on: URDF text, environment, ACM settings.
  std::string digest() const;

  /// Pair tests made so far (after the bounding-sphere filter).
  std::uint64_t collision_checks() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cplace
