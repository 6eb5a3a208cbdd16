#pragma once
/// The task search of Sec. V: a forward search over pick–place (the left arm picks and places)
/// and pick–handoff–place (the left arm picks, both arms meet at a handoff pose, the right arm
/// places) on the arms' PRM* roadmaps, with grasps in descending score and every motion that
/// carries the object checked with the object attached.

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cplace/collision_world.h"
#include "cplace/grasp.h"
#include "cplace/load.h"
#include "cplace/placement.h"
#include "cplace/roadmap.h"
#include "cplace/robot_model.h"

namespace cplace {

class ObjectModel;

/// Settings of the planner. Lengths in metres, times in seconds.
struct PlannerParams {
  /// Milestones of each arm's PRM* roadmap.
  int roadmap_nodes = 5000;
  /// Roadmap cache folder ("" = build every time).
  std::string cache_dir;
  /// Seed of roadmaps, IK restarts and handoff samples.
  std::uint64_t seed = 0;
  /// The search gives up ("no_solution") after this long.
  double time_limit = 30.0;
  /// Length of the straight-line approach to a grasp and retreat from it, along the tool's z.
  double approach_distance = 0.06;
  /// Height of the straight-up lift after a pick.
  double lift_height = 0.10;
  /// The object leaves the table within this height of the lift; its contact with the support is
  /// ignored below it.
  double support_clearance = 0.005;
  /// Height above the target pose at which the object is released (insertion ends there).
  double release_height = 0.01;
  /// Clearance between the object's lowest possible point and the table top at the pre-place pose
  /// where the straight-down insertion starts.
  double preplace_clearance = 0.02;
  /// When the arm cannot follow the object all the way down to the release height (its wrist would
  /// enter the opening), the object is released once its lowest point is at least this far below
  /// the table top and drops the rest of the way; a placement that cannot reach that deep fails.
  double insertion_depth = 0.03;
  /// A shortened insertion ends this far (along its path) above the first pose at which the arm
  /// or the object would collide (on top of the robot's mesh padding, `world.mesh_padding`): the
  /// executed arm lags and sways by millimetres under load.
  double insertion_clearance = 0.003;
  /// The release the search looks for: the object's lowest point at most this far above its
  /// placement (the receptacle's floor) when the gripper lets go. A solution that releases
  /// higher is kept only while none meets it; the search then returns the lowest it found (a
  /// handoff that lets the object go deeper is preferred over a direct placement that drops it).
  /// Infinity (the default for now): the first solution found, whatever its height. 0.03 is the
  /// value the task asks for; in simulation its handoffs now succeed, but the hand's insertions
  /// and re-plans from the hand cost more successes than the lower release gains (README,
  /// results/release_preference).
  double max_release_height = std::numeric_limits<double>::infinity();
  /// Once a solution that releases higher is in hand, the search goes on for a lower one for at
  /// most this many more placements tried (PlanStats::placements_tried; within `time_limit`)
  /// among the direct placements, and as many again among the handoffs.
  int release_search_placements = 300;
  /// Vacuum grasps tried (best first, of those whose seal bears the object at the pick): a pick
  /// is cheap to reject, and the grasps that suit the placement are often far down the ranking.
  int max_grasps = 100;
  /// Finger grasps tried per handoff pose (best first, of those whose grip bears the object
  /// there).
  int max_finger_grasps = 10;
  /// Object poses sampled for handoffs per vacuum grasp.
  int handoff_samples = 12;
  /// When no plan with a vacuum pick is found over S ∪ U, the right hand picks the object from
  /// the table with a finger grasp (best first, at most max_grasps) and places it: mode
  /// "hand-place", the answer for what the cup cannot seal on. Not tried over S (plan() with
  /// conservative = false), where the pick is followed by sensing with the object in the cup.
  bool hand_picks = true;
  /// Centre and half-extents of the box in which handoff positions are sampled (in front of the
  /// torso between the arms).
  Eigen::Vector3d handoff_centre = Eigen::Vector3d(0.45, 0.0, 1.10);
  Eigen::Vector3d handoff_half_extent = Eigen::Vector3d(0.10, 0.10, 0.10);
  /// Step of the straight-line Cartesian motions.
  double cartesian_step = 0.005;
  /// Inverse kinematics of grasp, handoff and placement configurations (its seed is offset per
  /// call from `seed`).
  IkParams ik;
  /// Limits of each roadmap query.
  RoadmapQueryParams query;
  /// The collision world. The planner pads the robot's meshes by 4 mm (the bare collision world's
  /// default is 1 mm, PyBullet's margin): the executed arm lags its path by a few milliradians,
  /// millimetres at the links, and 1 mm lets the arms graze each other.
  CollisionWorldParams world = padded_world_params(0.004);
  /// Largest joint-space step between the states checked along an edge while a roadmap is grown.
  double roadmap_build_resolution = 0.05;
  /// What the left arm's suction seal and the right arm's finger grip bear: every carried
  /// configuration of a plan (the pick, the carried paths' states, the handoff, the insertion)
  /// keeps the object's weight (PlanningObject::load) within them.
  SealCapacity seal;
  GripCapacity grip;
  /// A carried path's load is checked at its waypoints and between them, at most this far
  /// apart in any joint (radians): the arm moves linearly in joint space between waypoints, and
  /// between two far-apart roadmap nodes the tool can turn the object far past what both ends
  /// bear.
  double load_check_step = 0.05;

  void validate() const;
};

/// The object as the planner sees it: collision geometry of the conservative estimate S ∪ U and of
/// the optimistic estimate S, in the object frame, and the object's pose.
struct PlanningObject {
  CollisionGeometryPtr conservative;
  CollisionGeometryPtr optimistic;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  /// The object's weight and centre of mass, as far as they are known (mass 0: unknown, the
  /// grasps' loads are not checked).
  ObjectLoad load;

  /// A box of full sides `size` known completely (S ∪ U = S).
  static PlanningObject box(const Eigen::Vector3d& size, const Eigen::Isometry3d& T_world_object);
  /// From a voxel model: its octree geometries and its pose. `conservative` (the default): S ∪ U
  /// is the conservative geometry and S the optimistic one; false: S alone stands for the object
  /// in both roles (what a pipeline that ignores U believes; the baselines').
  static PlanningObject from_model(const ObjectModel& model, bool conservative = true);
};

enum class ActionType {
  kMove,     ///< an arm follows a joint path
  kAttach,   ///< the arm's gripper takes the object with a grasp
  kDetach,   ///< the arm's gripper releases the object
  kHandoff,  ///< the object passes from the left gripper to the right one
  kInsert,   ///< straight-down insertion into the opening (a joint path of the placing arm)
};
std::string to_string(ActionType type);

/// One step of a plan.
struct Action {
  ActionType type = ActionType::kMove;
  int arm = 0;
  /// What the step is for ("to_pregrasp", "approach", "lift", "transfer", "retreat", ...).
  std::string label;
  /// Joint path of `arm` (kMove, kInsert); consecutive entries checked densely.
  std::vector<Eigen::VectorXd> path;
  /// The grasp (kAttach, kHandoff: the receiving grasp).
  Grasp grasp;
  /// Whether the arm carries the object along the path.
  bool carrying = false;
  /// Bit a set: arm a's gripper links may touch the object along the path (approach, retreat,
  /// handoff).
  unsigned gripper_contact = 0;
  /// Whether the object is checked against the environment along the path (off while it leaves
  /// its support).
  bool object_against_environment = true;
};

/// A complete plan: the actions of both arms in order, from the robot's configuration when it was
/// planned to the release at the placement (and the retreat). Joint paths are radians; poses are
/// world frame, metres.
struct Plan {
  std::string mode;  ///< "place", "hoff-place" or "hand-place" (the right hand picks and places)
  std::vector<Action> actions;  ///< executed in order; each move's path starts where the last ended
  Placement placement;          ///< the object's pose at the release (world)
  Grasp vacuum_grasp;           ///< the left arm's grasp (place and hoff-place)
  Grasp finger_grasp;           ///< hoff-place and hand-place only
  /// T_tool_object of the carrying arm for the vacuum and finger grasps.
  Eigen::Isometry3d T_left_tool_object = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_right_tool_object = Eigen::Isometry3d::Identity();
  /// The drop after the release: the object's lowest point (of the geometry it was planned with)
  /// above its placement when the gripper lets go, metres (0 for plans without a placement).
  double release_height = 0.0;
};

/// What a planning call did: its time and its counts of work, and why candidates were rejected.
struct PlanStats {
  double planning_time = 0.0;          ///< seconds of wall time
  std::uint64_t ik_calls = 0;          ///< inverse kinematics solves
  std::uint64_t collision_checks = 0;  ///< narrow-phase checks of body pairs
  int edges_invalidated = 0;           ///< roadmap edges found in collision (lazy search)
  int nodes_invalidated = 0;           ///< roadmap milestones found in collision (lazy search)
  int roadmap_queries = 0;             ///< shortest-path queries on the roadmaps
  int grasps_tried = 0;                ///< vacuum (or hand) picks whose pick stage ran
  int handoffs_tried = 0;              ///< handoff poses tried
  /// Calls of the place stage (a placement tried from one carrying configuration).
  int placements_tried = 0;
  /// Solutions found that released higher than PlannerParams::max_release_height (the search
  /// went on for a lower one).
  int high_releases = 0;
  /// Candidates given up, by the stage that rejected them ("pick: approach collides", ...): why a
  /// search found no solution.
  std::map<std::string, int> rejections;
};

/// How a planning call ended.
enum class PlanStatus {
  kSolved,       ///< a plan was found
  kNoSolution,   ///< the time limit or the candidates ran out
  kNotSolvable,  ///< there is nothing to plan for (no placement fits the object's estimate)
};

/// "solved", "no_solution" or "not_solvable".
const char* to_string(PlanStatus status);

/// The outcome of a planning call: how it ended, the plan (when solved) and what the search did.
struct PlanResult {
  PlanStatus status = PlanStatus::kNoSolution;
  Plan plan;
  PlanStats stats;

  bool solved() const { return status == PlanStatus::kSolved; }
};

/// The planner: the collision world and one roadmap per arm, built or loaded at construction.
class ManipulationPlanner {
 public:
  /// `roadmap_environment` (optional): the environment the roadmaps are built in, when it is not
  /// `environment` — typically the cell without the task's opening (a solid table), so that one
  /// cached roadmap serves every opening. Queries check every edge they use against
  /// `environment` itself, so any environment gives valid plans; the closer it is to
  /// `environment`, the fewer edges a query invalidates.
  ///
  /// The arms' roadmaps are built (or loaded) at the same time, one thread each; `progress`
  /// (optional) hears from both threads, so it must be safe to call from either.
  ManipulationPlanner(const RobotModel& robot, const Environment& environment,
                      const PlannerParams& params = {},
                      const Environment* roadmap_environment = nullptr,
                      const RoadmapProgressCallback& progress = {});
  ~ManipulationPlanner();

  const CollisionWorld& world() const { return *world_; }
  const Roadmap& roadmap(int arm) const { return roadmaps_.at(arm); }
  const PlannerParams& params() const { return params_; }

  /// Plans a pick–place or pick–handoff–place of the object. `conservative`: plan over S ∪ U;
  /// otherwise over S for every action after the pick (the pick itself is always over S ∪ U).
  /// "not_solvable" when `placements` is empty. `hand_pick_grasps`: the finger grasps of the
  /// hand's pick from the table (PlannerParams::hand_picks), sampled with the table top as an
  /// obstacle: a grasp of the object in the air for a handoff may reach below its support, and a
  /// ring too thin for the cup had no hand pick whose fingers cleared the table. nullptr: the
  /// finger grasps serve the hand's picks too.
  PlanResult plan(const PlanningObject& object, const std::vector<Grasp>& vacuum_grasps,
                  const std::vector<Grasp>& finger_grasps, const std::vector<Placement>& placements,
                  const Eigen::VectorXd& q_left, const Eigen::VectorXd& q_right,
                  bool conservative = true,
                  const std::vector<Grasp>* hand_pick_grasps = nullptr) const;

  /// Plans the rest of the task when an arm already holds the object with `held` (after a sensing
  /// action, or to re-plan after tracking saw the object slip): a vacuum grasp is the left arm's,
  /// which places or hands off and places; a finger grasp is the right arm's, which places.
  /// `object`'s pose is where the object is now (its tracked pose in the hand). The plan starts
  /// at (q_left, q_right), with no pick; its mode is "place" or "hoff-place".
  PlanResult plan_holding(const PlanningObject& object, const Grasp& held,
                          const std::vector<Grasp>& finger_grasps,
                          const std::vector<Placement>& placements, const Eigen::VectorXd& q_left,
                          const Eigen::VectorXd& q_right, bool conservative = true) const;

  /// A task-agnostic pick (the baselines'): the first vacuum grasp, best first, that the left arm
  /// can reach, approach, attach and lift, with no regard for any placement. Mode "pick".
  PlanResult plan_pick(const PlanningObject& object, const std::vector<Grasp>& vacuum_grasps,
                       const Eigen::VectorXd& q_left, const Eigen::VectorXd& q_right) const;

  /// A roadmap motion of the arm holding the object with `held` (as in plan_holding) that brings
  /// the object to `T_world_object_goal` (a sensing viewpoint), the carried object checked over
  /// S ∪ U. "solved" with one carrying move labelled "to_view", or "no_solution".
  PlanResult plan_move_holding(const PlanningObject& object, const Grasp& held,
                               const Eigen::Isometry3d& T_world_object_goal,
                               const Eigen::VectorXd& q_left, const Eigen::VectorXd& q_right) const;

  /// Re-checks every path of `plan` at `check` density with the object where the plan puts it
  /// (standing at `object`'s pose, attached after an attach); returns a description of the first
  /// collision, "" when there is none.
  /// `held`: the plan is one of plan_holding (the object starts attached to `held_arm`).
  std::string verify(const Plan& plan, const PlanningObject& object, const Eigen::VectorXd& q_left,
                     const Eigen::VectorXd& q_right, bool conservative = true,
                     const MotionCheckParams& check = {}, bool held = false,
                     int held_arm = 0) const;

 private:
  /// The search of plan() (held == nullptr) and plan_holding() after validation.
  PlanResult search(const PlanningObject& object, const std::vector<Grasp>& vacuum_grasps,
                    const Grasp* held, const std::vector<Grasp>& finger_grasps,
                    const std::vector<Placement>& placements, const Eigen::VectorXd& q_left,
                    const Eigen::VectorXd& q_right, bool conservative, bool pick_only,
                    const std::vector<Grasp>* hand_pick_grasps = nullptr) const;

  RobotModel robot_;
  PlannerParams params_;
  std::unique_ptr<CollisionWorld> world_;
  std::vector<Roadmap> roadmaps_;
};

}  // namespace cplace
