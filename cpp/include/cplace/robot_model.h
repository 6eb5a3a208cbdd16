#pragma once
/// The robot as data (Sec. V): the URDF the simulator loads, read with urdfdom, with one
/// kinematic chain per arm for forward and inverse kinematics, and forward kinematics of every
/// link for collision checking. (Not orocos-kdl's solvers: see third_party_notes.md.)

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cplace {

/// One arm of the robot: the chain from `base_link` to `tip_link` of the URDF.
struct ArmSpec {
  /// Name used to refer to the arm ("left", "right").
  std::string name;
  /// First link of the chain (fixed to the world, e.g. the torso).
  std::string base_link;
  /// Tool frame (TCP) at the end of the chain; grasps are poses of this frame.
  std::string tip_link;
  /// Links of the gripper that may touch the object while grasping it (the suction cup, the
  /// fingers, the tool frame). Empty: every link below the child of the last moving joint of the
  /// chain.
  std::vector<std::string> contact_links;
  /// Home configuration (one value per moving joint of the chain). Empty: the middle of the
  /// joint limits.
  Eigen::VectorXd home;
  /// The gripper the arm carries: "vacuum", "fingers", or "" when not said.
  std::string gripper;
  /// The chain's moving joints, base first, when the description lists them (checked against
  /// the URDF); empty: not checked.
  std::vector<std::string> joints;
  /// Every link of the gripper (the simulator labels them in its camera and lets them touch a
  /// held object); the planner uses contact_links.
  std::vector<std::string> gripper_links;
};

/// Settings of the inverse kinematics: damped least squares on the geometric Jacobian, started
/// from a seed configuration, then from seeded random configurations within the limits.
struct IkParams {
  /// Solver starts (the given seed first, then random configurations).
  int max_attempts = 40;
  /// Stop after this many distinct solutions.
  int max_solutions = 4;
  /// Two solutions are distinct when some joint differs by more than this, radians.
  double min_solution_distance = 0.2;
  /// A solution is accepted when the tool position is within this distance of the goal, metres.
  double position_tolerance = 1e-4;
  /// ... and the tool orientation within this angle of the goal, radians.
  double orientation_tolerance = 1e-3;
  /// Iterations of one LMA solve.
  int max_iterations = 300;
  /// Seed of the random restarts (same seed, same solutions).
  std::uint64_t seed = 0;

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// Joint names and limits of one arm, in chain order.
struct ArmInfo {
  ArmSpec spec;
  std::vector<std::string> joint_names;
  Eigen::VectorXd lower;                ///< position limits, radians (metres for prismatic joints)
  Eigen::VectorXd upper;                ///< position limits
  Eigen::VectorXd velocity;             ///< velocity limits, rad/s (m/s)
  std::vector<std::string> link_names;  ///< links moved by the arm's joints
  std::vector<std::string> contact_links;  ///< resolved ArmSpec::contact_links

  int dof() const { return static_cast<int>(joint_names.size()); }
};

/// A robot read from a URDF with one chain per arm. Cheap to copy (shares immutable data).
class RobotModel {
 public:
  /// Reads `urdf_path` (mesh file names: absolute, or relative to the URDF's folder) with the
  /// arms `arms`. The URDF's root link is placed at `T_world_root`. Throws std::invalid_argument
  /// naming the argument when the file cannot be read or parsed, an arm names a missing link, a
  /// chain has no moving joint or other joints than the arm lists, or a home configuration has the
  /// wrong size or lies outside the limits.
  static RobotModel from_urdf(
      const std::string& urdf_path, const std::vector<ArmSpec>& arms,
      const Eigen::Isometry3d& T_world_root = Eigen::Isometry3d::Identity());
  /// The same with the arms of the description beside the URDF (`arms_path(urdf_path)`).
  static RobotModel from_urdf(const std::string& urdf_path, const Eigen::Isometry3d& T_world_root =
                                                                Eigen::Isometry3d::Identity());

  /// The arms of a robot description file (cplace's own: python/cplace/data/dual_panda.arms):
  /// blocks that start with a line "arm NAME", then one "KEY VALUE..." line per field —
  /// base_link, tip_link, gripper, joints, gripper_links, contact_links and home (radians); '#'
  /// starts a comment. Throws std::invalid_argument naming the file and the line of anything
  /// else.
  static std::vector<ArmSpec> arms_from_file(const std::string& path);
  /// The robot description beside a URDF: the URDF's path with the extension ".arms".
  static std::string arms_path(const std::string& urdf_path);

  const std::string& urdf_path() const;
  /// The URDF text as read.
  const std::string& urdf_text() const;
  /// The URDF text with every mesh file name replaced by a hash of the file's content: what the
  /// robot is, not where its files lie, so that copies of one robot installed in different
  /// folders share their roadmap cache (hashed into its keys). Made on the first call.
  const std::string& geometry_digest() const;
  const Eigen::Isometry3d& T_world_root() const;

  int num_arms() const;
  const ArmInfo& arm(int index) const;
  /// Index of the arm called `name`; throws std::invalid_argument naming `argument` otherwise.
  int arm_index(const std::string& name, const std::string& argument = "arm") const;
  /// Index of the arm that carries the gripper `gripper` ("vacuum", "fingers"); throws
  /// std::invalid_argument when no arm does.
  int arm_with_gripper(const std::string& gripper) const;
  /// Home configurations of every arm.
  std::vector<Eigen::VectorXd> home() const;

  /// Every link of the URDF, root first (parents before children).
  const std::vector<std::string>& link_names() const;
  /// Index into link_names(); -1 when there is no such link.
  int link_index(const std::string& name) const;
  /// Index of the link's parent, -1 for the root.
  int parent_link(int link) const;
  /// The arm whose joints move `link`, -1 for links fixed to the root.
  int arm_of_link(int link) const;

  /// Throws std::invalid_argument naming `argument` when `q` has the wrong size or a non-finite
  /// entry (and, when `check_limits`, lies outside the joint limits by more than 1e-9).
  void check_configuration(int arm, const Eigen::VectorXd& q, const std::string& argument,
                           bool check_limits = true) const;
  /// True when `q` is within the joint limits of `arm` (tolerance 1e-9).
  bool within_limits(int arm, const Eigen::VectorXd& q) const;

  /// World pose of the arm's tip link at `q` (no checks beyond the size).
  Eigen::Isometry3d tip_pose(int arm, const Eigen::VectorXd& q) const;
  /// World poses of every link (order of link_names()) with each arm at its configuration;
  /// joints outside the arms are at 0.
  std::vector<Eigen::Isometry3d> link_poses(const std::vector<Eigen::VectorXd>& q) const;
  /// As link_poses, writing into `poses` (resized), for hot loops.
  void link_poses(const std::vector<Eigen::VectorXd>& q,
                  std::vector<Eigen::Isometry3d>& poses) const;

  /// Configurations of `arm` that put its tip at `T_world_tip` within the IkParams tolerances and
  /// within the joint limits, distinct from each other; the one nearest `seed` (if given) first,
  /// then in the order found. Empty when none was found within `params.max_attempts`.
  std::vector<Eigen::VectorXd> inverse_kinematics(int arm, const Eigen::Isometry3d& T_world_tip,
                                                  const IkParams& params = {},
                                                  const Eigen::VectorXd* seed = nullptr) const;

  /// The largest turn of the tip between two waypoints of cartesian_path, radians (2 degrees: the
  /// correction of an object tracked 14 degrees turned in the hand, over 3 mm, went in two steps,
  /// and the arm could not follow them).
  static constexpr double kMaxTurnStep = 0.035;
  /// Joint path of `arm` that moves its tip on a straight line from its pose at `q0` to
  /// `T_world_tip_goal` (the orientation interpolated by slerp, kept when the two agree), in steps
  /// of at most `step` metres and kMaxTurnStep radians, each solved by inverse kinematics seeded
  /// with the previous configuration (one solver start per step, `params`' tolerances). `q0` comes
  /// first. Empty when a step has no solution or moves some joint by more than `max_joint_jump`
  /// radians (a branch change of the arm, not a straight motion); with `partial`, the path up to
  /// that step instead (as far as the arm can follow the line: `q0` alone when it cannot start).
  std::vector<Eigen::VectorXd> cartesian_path(int arm, const Eigen::VectorXd& q0,
                                              const Eigen::Isometry3d& T_world_tip_goal,
                                              double step, const IkParams& params = {},
                                              double max_joint_jump = 0.2,
                                              bool partial = false) const;

  /// Solver calls made by inverse_kinematics so far (all copies of this model).
  std::uint64_t ik_solver_calls() const;

  /// Collision elements of the URDF: for each link, its collision geometries.
  struct CollisionShape {
    enum class Type { kBox, kCylinder, kSphere, kMesh };
    Type type = Type::kBox;
    Eigen::Isometry3d T_link_shape = Eigen::Isometry3d::Identity();
    Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box sides; (radius, length) for cylinders;
                                                     ///< radius for spheres
    std::string mesh_path;                           ///< resolved absolute path
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< mesh scale
  };
  const std::vector<CollisionShape>& collision_shapes(int link) const;

  struct Impl;

 private:
  explicit RobotModel(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace cplace
