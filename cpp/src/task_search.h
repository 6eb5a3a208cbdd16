#pragma once
/// The task search of ManipulationPlanner (Sec. V) as stages, in the manner of MoveIt Task
/// Constructor. A `Search` holds one plan call's robot, collision world, roadmaps, budget and
/// statistics; `PickStage`, `HandoffStage` and `PlaceStage` each expand one step of the paper's
/// pick–place and pick–handoff–place sequences and can be run, and tested, alone. The planner's
/// search (manipulation_planner.cpp) only orders them: grasps best first, direct placement before
/// handoffs. Internal: not installed, not part of the library's API.

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cplace/collision_world.h"
#include "cplace/grasp.h"
#include "cplace/manipulation_planner.h"
#include "cplace/placement.h"
#include "cplace/roadmap.h"
#include "cplace/robot_model.h"

namespace cplace::detail {

using Clock = std::chrono::steady_clock;
constexpr int kLeft = 0;
constexpr int kRight = 1;

/// `T` moved by `distance` along its own z axis (the tool's approach direction).
Eigen::Isometry3d along_tool_z(const Eigen::Isometry3d& T, double distance);
/// `T` moved up (world z) by `height`.
Eigen::Isometry3d raised(const Eigen::Isometry3d& T, double height);
/// The ObjectState::gripper_contact_arms of a grasp's approach by `gripper`: the suction cup
/// ends its approach pressed on the surface, so it may touch S ∪ U; the hand approaches open and
/// closes only once there, so its fingers may not (the sampler keeps them clear of S ∪ U, and a
/// finger that sweeps it would push the object, in the cup at a handoff, before the grasp).
unsigned approach_contact(int arm, GripperKind gripper);

/// Lowest world z of collision geometries at a pose: exact for voxel sets (cached per geometry),
/// the local bounding box's lowest corner for other shapes.
class LowestPoints {
 public:
  double operator()(const CollisionGeometryPtr& geometry, const Eigen::Isometry3d& T);

 private:
  struct Voxels;
  std::map<const void*, std::shared_ptr<const Voxels>> voxels_;
};

/// The grasps best first (stable in score), at most `limit`.
std::vector<const Grasp*> best_first(const std::vector<Grasp>& grasps, int limit);

/// One plan call: the scene, the budget (time limit from `start`), the statistics and the
/// seeded random source of handoff samples.
struct Search {
  Search(const RobotModel& robot, const CollisionWorld& world, const std::vector<Roadmap>& roadmaps,
         const PlannerParams& params);

  const RobotModel& robot;
  const CollisionWorld& world;
  const std::vector<Roadmap>& roadmaps;
  const PlannerParams& params;
  Clock::time_point start;
  PlanStats stats;
  std::mt19937_64 rng;
  std::uint64_t checks_before;
  LowestPoints lowest_point;
  /// The carried object's weight (PlanningObject::load; mass 0: not checked).
  ObjectLoad load;
  /// The memos of the scenes queried most recently (at most kMemos; the oldest is dropped).
  static constexpr std::size_t kMemos = 64;
  std::deque<RoadmapQueryMemo> memos;

  /// `result` with `status` and the statistics of the search so far.
  PlanResult finish(PlanResult& result, PlanStatus status) const;
  /// The search gives up when PlanStats::placements_tried reaches this (no limit until a
  /// solution is in hand: see `hurry`).
  int placement_budget;

  /// Counts a candidate given up at `stage` (PlanStats::rejections).
  void reject(const std::string& stage) { ++stats.rejections[stage]; }
  /// The budget is spent: PlannerParams::time_limit, or the placements allowed by `hurry`.
  bool out_of_time() const;
  /// Seconds of PlannerParams::time_limit left (0 when it is spent).
  double time_left() const;
  /// From now on, at most `placements` more placements tried (the budget never grows). A count,
  /// not a time: the same search on a slower machine ends with the same plan.
  void hurry(int placements);
  /// A new phase of the search gets a budget of its own: `placements` more from now, when `hurry`
  /// has set one (no effect otherwise).
  void renew(int placements);
  bool state_free(const std::vector<Eigen::VectorXd>& q, const ObjectState& object) const {
    return !world.in_collision(q, object);
  }
  /// Whether the grasp state of `arm` at `q` (`object` with the contacts its approach allows,
  /// approach_contact) is free; if not, rejected by `stage` with why: "<stage>: the open hand
  /// meets the object at the grasp" where only that arm's gripper touching it collides, else
  /// "<stage>: collision at the grasp (<what_collides>)".
  bool grasp_free(const std::vector<Eigen::VectorXd>& q, const ObjectState& object, int arm,
                  const char* stage);
  /// What a colliding state at `q` has `arm` meet, in words: of its colliding pairs with a link of
  /// `arm`, the first of "the arms meet", "the arm meets the object", "... the robot's body",
  /// "... the <environment body>" (the table), "... itself"; else the first pair's bodies; empty
  /// when nothing collides. For rejection reasons (a full pair check).
  std::string what_collides(const std::vector<Eigen::VectorXd>& q, const ObjectState& object,
                            int arm) const;
  /// Whether the gripper of `arm` (the left arm's seal, the right arm's grip) bears the object's
  /// weight with its tool at `T_world_tool`, holding the object as `T_tool_object`
  /// (PlannerParams::seal, grip); true while the mass is unknown.
  bool bears(int arm, const Eigen::Isometry3d& T_world_tool,
             const Eigen::Isometry3d& T_tool_object) const;
  /// ... at every state of the arm's `path` as the arm follows it: its waypoints and the
  /// states between them, at most PlannerParams::load_check_step apart in each joint.
  bool bears_along(int arm, const std::vector<Eigen::VectorXd>& path,
                   const Eigen::Isometry3d& T_tool_object) const;
  /// Inverse kinematics of `arm` at `T` (seeded restarts offset by the calls so far).
  std::vector<Eigen::VectorXd> ik(int arm, const Eigen::Isometry3d& T,
                                  const Eigen::VectorXd* seed = nullptr);
  /// Joint path of `arm` moving its tool on a straight line from its pose at `q0` to `T1`
  /// (RobotModel::cartesian_path at the planner's step); empty when a step fails or jumps, or
  /// with `partial` the line as far as the arm follows it.
  std::vector<Eigen::VectorXd> cartesian_line(int arm, const Eigen::VectorXd& q0,
                                              const Eigen::Isometry3d& T1, bool partial = false);
  /// Whether every motion between consecutive states of `path` is collision-free.
  bool path_free(int arm, const std::vector<Eigen::VectorXd>& path,
                 const std::vector<Eigen::VectorXd>& scene, const ObjectState& object) const;
  /// A roadmap path of `arm` (empty when none within the query's and the search's budget). The
  /// queries of one scene share a memo (`memos`): a carry queried once per placement checks each
  /// milestone and edge once.
  std::vector<Eigen::VectorXd> roadmap_path(int arm, const Eigen::VectorXd& from,
                                            const Eigen::VectorXd& to,
                                            const std::vector<Eigen::VectorXd>& scene,
                                            const ObjectState& object);
  /// The number of leading states of `path` joined by collision-free motions (0 when the first
  /// state collides, path.size() when the whole path is free).
  std::size_t free_prefix(int arm, const std::vector<Eigen::VectorXd>& path,
                          const std::vector<Eigen::VectorXd>& scene,
                          const ObjectState& object) const;
  /// The tool moved on the straight line from `T0` to `T1` in the steps of `cartesian_line`: the
  /// number of leading poses at which the links rigid with `arm`'s tip and the object it carries
  /// are clear of the environment (CollisionWorld::tip_in_collision; steps + 1 when all are).
  /// No inverse kinematics: an upper bound on `free_prefix` of that line's joint path.
  /// With `bisect`, the first collision is found by bisection (a few checks): it can only be
  /// found deeper than it is, so the count can only grow (a bound, not a verdict).
  std::size_t tip_free_prefix(int arm, const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                              const ObjectState& object, bool bisect = false) const;
  /// The steps of `cartesian_line` from `T0` to `T1` (the line has one pose more).
  std::size_t line_steps(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1) const;
  /// The pose of that line's step `i`.
  Eigen::Isometry3d line_pose(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                              std::size_t i) const;
  /// The table top around `position`: the highest top of the static environment's boxes within
  /// 30 cm horizontally (a wall or a shelf farther away does not count).
  double table_top(const Eigen::Vector3d& position) const;
  /// How far above its target pose the object starts its straight-down insertion.
  double preplace_raise(const Placement& placement, const CollisionGeometryPtr& geometry);
};

/// A motion action of `arm` along `path`.
Action move(int arm, const std::string& label, std::vector<Eigen::VectorXd> path, bool carrying,
            unsigned contact = 0, bool against_env = true, ActionType type = ActionType::kMove);
/// An action without motion (attach, detach, handoff).
Action event(ActionType type, int arm, const std::string& label, const Grasp& grasp = {});

/// A pick made: its actions, the left arm's configuration after the lift and the grasp as
/// T_tool_object.
struct Pick {
  int arm = kLeft;  ///< the arm that picked (the vacuum's left, the hand's right)
  std::vector<Action> actions;
  Eigen::VectorXd q_lift;
  Eigen::Isometry3d T_tool_object = Eigen::Isometry3d::Identity();
};

/// Stage pick: the arm of the grasp's gripper (the left for a vacuum grasp, the right for a finger
/// grasp) picks the object where it stands — a roadmap motion to the pre-grasp, the straight
/// approach along the tool axis, attach (seal, or close the hand), a straight lift-off until the
/// object clears its support and the straight lift, all checked over S ∪ U.
class PickStage {
 public:
  PickStage(Search& search, const PlanningObject& object, const Eigen::VectorXd& q_left,
            const Eigen::VectorXd& q_right);
  /// The pick of `grasp`, or nothing (each candidate given up is counted in the rejections).
  std::optional<Pick> operator()(const Grasp& grasp) const;

 private:
  Search& search_;
  const PlanningObject& object_;
  Eigen::VectorXd q_left_, q_right_;
  ObjectState standing_;
  double lift_off_;
};

/// Stage place: the arm that carries the object (held as T_tool_object) moves on its roadmap to
/// the pre-place pose above the opening, inserts the object straight down as deep as the robot
/// allows (to PlannerParams::release_height above the placement, or, when the arm or the object
/// would collide first, PlannerParams::insertion_clearance short of that, and then at least
/// PlannerParams::insertion_depth below the table top), releases it and retreats along the tool
/// axis.
class PlaceStage {
 public:
  /// `carried`: the geometry the carried object is checked with (S ∪ U, or S when planning over
  /// S); `observed`: S, whose lowest point bounds how far the released object falls (null: the
  /// carried geometry, an object known whole).
  PlaceStage(Search& search, CollisionGeometryPtr carried, CollisionGeometryPtr observed = nullptr);
  /// Appends the place's actions (transfer, insert, release, retreat) to `out`; false when no
  /// pre-place configuration leads to a release at `placement` from at most `max_release_height`
  /// above it (the carried geometry's lowest point over the placement's, metres; checked before
  /// the roadmap query). The release height found goes to `release_height` when given.
  bool operator()(int arm, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_other,
                  const Eigen::Isometry3d& T_tool_object, const Placement& placement,
                  std::vector<Action>& out,
                  double max_release_height = std::numeric_limits<double>::infinity(),
                  double* release_height = nullptr) const;
  /// The lowest release at `placement` that the tool and the object alone allow (no inverse
  /// kinematics; the rest of the arm can only stop the insertion higher): a lower bound of the
  /// release height operator() finds, infinity when they cannot go deep enough.
  double release_bound(int arm, const Eigen::Isometry3d& T_tool_object,
                       const Placement& placement) const;
  /// Why operator() would reject `placement` before any inverse kinematics (the grasp cannot
  /// bear the object there, or the tool or the object collide on the insertion's line), with the
  /// same checks in the same order; nullptr when it would go on.
  const char* unreachable(int arm, const Eigen::Isometry3d& T_tool_object,
                          const Placement& placement) const;
  /// The released object where it lands: `released` lowered `height` straight down (`landed`).
  /// Whether it falls there clear of the robot at `scene` (the releasing arm's contact links
  /// excepted), checked every `cartesian_step` of the fall.
  bool falls_clear(const std::vector<Eigen::VectorXd>& scene, const ObjectState& released,
                   double height, ObjectState& landed) const;

 private:
  /// The placement's straight descent, and what its checks compare with.
  struct Descent {
    Eigen::Isometry3d T_tool_preplace, T_tool_release;
    double table_top = 0.0;  ///< the table's top at the placement
    double floor = 0.0;      ///< the object's lowest point at the placement (on the floor)
  };
  ObjectState held(int arm, const Eigen::Isometry3d& T_tool_object) const;
  Descent descent(const Eigen::Isometry3d& T_tool_object, const Placement& placement) const;
  /// The tool-and-object bound of the descent: its release height, or infinity with `why` set
  /// to the rejection (the pre-place pose collides, the insertion is blocked above the opening).
  double bound(int arm, const Eigen::Isometry3d& T_tool_object, const Descent& d, bool bisect,
               const char** why) const;

  Search& search_;
  CollisionGeometryPtr carried_;
  CollisionGeometryPtr observed_;
};

/// The exchange at a handoff pose: the right arm's straight approach to its finger grasp, and
/// the left arm's retreat once the right arm holds the object.
struct Exchange {
  std::vector<Eigen::VectorXd> right_approach;  ///< from the pre-handoff pose to the grasp
  std::vector<Eigen::VectorXd> left_retreat;    ///< from the handoff pose, along the tool axis
  Eigen::Isometry3d T_right_tool_object = Eigen::Isometry3d::Identity();
};

/// Stage handoff: object poses sampled between the arms, and the exchange of the object from the
/// left arm's vacuum grasp to a finger grasp of the right arm there.
class HandoffStage {
 public:
  HandoffStage(Search& search, CollisionGeometryPtr carried, const Eigen::VectorXd& q_right);
  /// The `h`-th sampled handoff pose of the object for a pick: its orientation part of the way
  /// (all, half, none) from its orientation after the lift to that of a target placement, turned
  /// about the vertical by a random angle, every fourth sample uniformly random; its position
  /// uniform in the handoff box (PlannerParams::handoff_centre, handoff_half_extent). Draws from
  /// the search's random source.
  Eigen::Isometry3d sample_pose(int h, const Pick& pick,
                                const std::vector<Placement>& placements) const;
  /// The exchange with the left arm at `q_left` holding the object (T_left_tool_object) at
  /// `T_handoff` and the right arm at `q_right` at the finger grasp `finger`; nothing when the
  /// approach or the retreat has no straight collision-free path.
  std::optional<Exchange> exchange(const Eigen::Isometry3d& T_handoff,
                                   const Eigen::Isometry3d& T_left_tool_object,
                                   const Eigen::VectorXd& q_left, const Eigen::VectorXd& q_right,
                                   const Grasp& finger) const;

 private:
  Search& search_;
  CollisionGeometryPtr carried_;
  Eigen::VectorXd q_right_home_;
};

}  // namespace cplace::detail
