#include "cplace/manipulation_planner.h"

#include <fcl/geometry/collision_geometry.h>
#include <fcl/geometry/octree/octree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>

#include "cplace/object_model.h"
#include "cplace/pose.h"

namespace cplace {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kLeft = 0;
constexpr int kRight = 1;

Eigen::Isometry3d along_tool_z(const Eigen::Isometry3d& T, double distance) {
  Eigen::Isometry3d out = T;
  out.translate(Eigen::Vector3d(0, 0, distance));
  return out;
}

Eigen::Isometry3d raised(const Eigen::Isometry3d& T, double height) {
  Eigen::Isometry3d out = T;
  out.translation().z() += height;
  return out;
}

/// The lowest world z of the local bounding box of `geometry` at pose `T` (computeLocalAABB done).
double lowest_box_point(const fcl::CollisionGeometry<double>& geometry,
                        const Eigen::Isometry3d& T) {
  const auto& box = geometry.aabb_local;
  double lowest = std::numeric_limits<double>::infinity();
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1) ? box.max_.x() : box.min_.x(),
                            (corner & 2) ? box.max_.y() : box.min_.y(),
                            (corner & 4) ? box.max_.z() : box.min_.z());
    lowest = std::min(lowest, (T * p).z());
  }
  return lowest;
}

/// The occupied voxels of an octree geometry (centres and half sizes), for exact lowest points:
/// the bounding box of a voxel set turned by the object's pose reaches far below its voxels.
struct VoxelBoxes {
  Eigen::Matrix3Xd centres;
  Eigen::VectorXd half_sizes;

  explicit VoxelBoxes(const fcl::OcTree<double>& tree) {
    const auto boxes = tree.toBoxes();
    centres.resize(3, static_cast<Eigen::Index>(boxes.size()));
    half_sizes.resize(static_cast<Eigen::Index>(boxes.size()));
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const auto& b = boxes[i];
      centres.col(static_cast<Eigen::Index>(i)) = Eigen::Vector3d(b[0], b[1], b[2]);
      half_sizes[static_cast<Eigen::Index>(i)] = 0.5 * b[3];
    }
  }

  /// The lowest world z of any voxel's corner at pose `T`.
  double lowest(const Eigen::Isometry3d& T) const {
    if (centres.cols() == 0) return std::numeric_limits<double>::infinity();
    const Eigen::RowVector3d up = T.linear().row(2);
    const double reach = up.cwiseAbs().sum();
    return ((up * centres).array() - reach * half_sizes.transpose().array()).minCoeff() +
           T.translation().z();
  }
};

/// Lowest points of collision geometries, exact for voxel sets (cached per geometry).
class LowestPoints {
 public:
  double operator()(const CollisionGeometryPtr& geometry, const Eigen::Isometry3d& T) {
    const auto* tree = dynamic_cast<const fcl::OcTree<double>*>(geometry.get());
    if (tree == nullptr) return lowest_box_point(*geometry, T);
    auto it = voxels_.find(geometry.get());
    if (it == voxels_.end()) it = voxels_.emplace(geometry.get(), VoxelBoxes(*tree)).first;
    return it->second.lowest(T);
  }

 private:
  std::map<const void*, VoxelBoxes> voxels_;
};

std::vector<const Grasp*> best_first(const std::vector<Grasp>& grasps, int limit) {
  std::vector<const Grasp*> out;
  for (const auto& g : grasps) out.push_back(&g);
  std::stable_sort(out.begin(), out.end(),
                   [](const Grasp* a, const Grasp* b) { return a->score > b->score; });
  if (static_cast<int>(out.size()) > limit) out.resize(limit);
  return out;
}

}  // namespace

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kNoSolution:
      return "no_solution";
    case PlanStatus::kNotSolvable:
      return "not_solvable";
  }
  return "no_solution";
}

std::string to_string(ActionType type) {
  switch (type) {
    case ActionType::kMove:
      return "move";
    case ActionType::kAttach:
      return "attach";
    case ActionType::kDetach:
      return "detach";
    case ActionType::kHandoff:
      return "handoff";
    case ActionType::kInsert:
      return "insert";
  }
  return "move";
}

void PlannerParams::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string(name) + " must be positive and finite");
    }
  };
  if (roadmap_nodes < 2) throw std::invalid_argument("roadmap_nodes must be at least 2");
  positive(time_limit, "time_limit");
  positive(approach_distance, "approach_distance");
  positive(lift_height, "lift_height");
  positive(support_clearance, "support_clearance");
  positive(release_height, "release_height");
  positive(preplace_clearance, "preplace_clearance");
  positive(insertion_depth, "insertion_depth");
  if (!(insertion_clearance >= 0.0) || !std::isfinite(insertion_clearance)) {
    throw std::invalid_argument("insertion_clearance: expected a finite value >= 0");
  }
  positive(cartesian_step, "cartesian_step");
  positive(roadmap_build_resolution, "roadmap_build_resolution");
  if (support_clearance >= lift_height) {
    throw std::invalid_argument("support_clearance must be below lift_height");
  }
  if (max_grasps < 1) throw std::invalid_argument("max_grasps must be at least 1");
  if (max_finger_grasps < 1) throw std::invalid_argument("max_finger_grasps must be at least 1");
  if (handoff_samples < 0) throw std::invalid_argument("handoff_samples must be non-negative");
  if (!handoff_centre.allFinite() || !handoff_half_extent.allFinite() ||
      (handoff_half_extent.array() < 0).any()) {
    throw std::invalid_argument("handoff_centre/handoff_half_extent must be finite, extent >= 0");
  }
  ik.validate();
  query.validate();
  world.validate();
}

PlanningObject PlanningObject::box(const Eigen::Vector3d& size,
                                   const Eigen::Isometry3d& T_world_object) {
  check_rigid_transform(T_world_object, "T_world_object");
  PlanningObject object;
  object.conservative = box_geometry(size);
  object.optimistic = object.conservative;
  object.T_world_object = T_world_object;
  return object;
}

namespace {

/// FCL gives an octree the bounds of its whole key space (hundreds of metres at 5 mm voxels), which
/// would make every bound the planner derives from them (pre-place height, reach of a carried
/// object, bounding spheres) useless: set them to the box around the voxel centres +- half a voxel.
void bound_voxels(fcl::CollisionGeometry<double>& geometry, const Points& centres, double voxel) {
  if (centres.rows() == 0) return;
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * voxel);
  const Eigen::Vector3d low = centres.colwise().minCoeff().transpose() - half;
  const Eigen::Vector3d high = centres.colwise().maxCoeff().transpose() + half;
  geometry.aabb_local = fcl::AABB<double>(low, high);
  geometry.aabb_center = 0.5 * (low + high);
  geometry.aabb_radius = 0.5 * (high - low).norm();
}

}  // namespace

PlanningObject PlanningObject::from_model(const ObjectModel& model, bool conservative) {
  if (!conservative && model.num_observed() == 0) {
    throw std::invalid_argument("model: no observed voxels (S is empty)");
  }
  PlanningObject object;
  object.T_world_object = model.T_world_object();
  if (!conservative) {
    object.conservative = model.collision_geometry(false);
    bound_voxels(*object.conservative, model.observed_points(), model.resolution());
    object.optimistic = object.conservative;
    return object;
  }
  object.conservative = model.collision_geometry(true);
  bound_voxels(*object.conservative, model.conservative_points(), model.resolution());
  if (model.num_observed() > 0) {
    object.optimistic = model.collision_geometry(false);
    bound_voxels(*object.optimistic, model.observed_points(), model.resolution());
  } else {
    object.optimistic = object.conservative;
  }
  object.T_world_object = model.T_world_object();
  return object;
}

ManipulationPlanner::ManipulationPlanner(const RobotModel& robot, const Environment& environment,
                                         const PlannerParams& params,
                                         const Environment* roadmap_environment)
    : robot_(robot), params_(params) {
  params.validate();
  if (robot.num_arms() != 2) throw std::invalid_argument("robot: expected two arms (left, right)");
  world_ = std::make_unique<CollisionWorld>(robot, environment, params.world);
  RoadmapParams rp;
  rp.nodes = params.roadmap_nodes;
  rp.cache_dir = params.cache_dir;
  rp.seed = params.seed;
  rp.build_resolution = params.roadmap_build_resolution;
  std::unique_ptr<CollisionWorld> roadmap_world;
  if (roadmap_environment != nullptr) {
    roadmap_world = std::make_unique<CollisionWorld>(robot, *roadmap_environment, params.world);
  }
  const CollisionWorld& build_world = roadmap_world ? *roadmap_world : *world_;
  for (int a = 0; a < 2; ++a) roadmaps_.push_back(Roadmap::build_or_load(build_world, a, rp));
}

ManipulationPlanner::~ManipulationPlanner() = default;

namespace {

/// The search of one plan call: scene state, budget, statistics.
struct Search {
  const RobotModel& robot;
  const CollisionWorld& world;
  const std::vector<Roadmap>& roadmaps;
  const PlannerParams& params;
  Clock::time_point start;
  PlanStats stats;
  std::mt19937_64 rng;
  std::uint64_t checks_before = world.collision_checks();
  LowestPoints lowest_point;

  /// `result` with `status` and the statistics of the search so far.
  PlanResult finish(PlanResult& result, PlanStatus status) const {
    result.status = status;
    result.stats = stats;
    result.stats.collision_checks = world.collision_checks() - checks_before;
    result.stats.planning_time = std::chrono::duration<double>(Clock::now() - start).count();
    return result;
  }

  /// Counts a candidate given up at `stage` (PlanStats::rejections); returns false for `continue`.
  void reject(const char* stage) { ++stats.rejections[stage]; }

  bool out_of_time() const {
    return std::chrono::duration<double>(Clock::now() - start).count() > params.time_limit;
  }

  bool state_free(const std::vector<Eigen::VectorXd>& q, const ObjectState& object) {
    return !world.in_collision(q, object);
  }

  std::vector<Eigen::VectorXd> ik(int arm, const Eigen::Isometry3d& T,
                                  const Eigen::VectorXd* seed = nullptr) {
    IkParams p = params.ik;
    p.seed = params.seed + static_cast<std::uint64_t>(stats.ik_calls);
    const std::uint64_t before = robot.ik_solver_calls();
    auto solutions = robot.inverse_kinematics(arm, T, p, seed);
    stats.ik_calls += robot.ik_solver_calls() - before;
    return solutions;
  }

  /// Joint path of `arm` moving its tip on a straight line from its pose at `q0` to `T1`, by IK
  /// seeded with the previous step; empty when a step fails or jumps.
  std::vector<Eigen::VectorXd> cartesian_line(int arm, const Eigen::VectorXd& q0,
                                              const Eigen::Isometry3d& T1) {
    const std::uint64_t before = robot.ik_solver_calls();
    auto path = robot.cartesian_path(arm, q0, T1, params.cartesian_step, params.ik);
    stats.ik_calls += robot.ik_solver_calls() - before;
    return path;
  }

  bool path_free(int arm, const std::vector<Eigen::VectorXd>& path,
                 const std::vector<Eigen::VectorXd>& scene, const ObjectState& object) {
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      if (motion_in_collision(world, arm, path[i], path[i + 1], scene, object,
                              params.query.check)) {
        return false;
      }
    }
    return true;
  }

  std::vector<Eigen::VectorXd> roadmap_path(int arm, const Eigen::VectorXd& from,
                                            const Eigen::VectorXd& to,
                                            const std::vector<Eigen::VectorXd>& scene,
                                            const ObjectState& object) {
    ++stats.roadmap_queries;
    RoadmapQueryParams q = params.query;
    const double left =
        params.time_limit - std::chrono::duration<double>(Clock::now() - start).count();
    q.time_limit = std::max(0.01, std::min(q.time_limit, left));
    const RoadmapQueryResult r = roadmaps[arm].query(world, from, to, scene, object, q);
    stats.edges_invalidated += r.edges_invalidated;
    return r.found ? r.path : std::vector<Eigen::VectorXd>{};
  }

  /// The number of leading states of `path` joined by collision-free motions (0 when the first
  /// state collides, path.size() when the whole path is free).
  std::size_t free_prefix(int arm, const std::vector<Eigen::VectorXd>& path,
                          const std::vector<Eigen::VectorXd>& scene, const ObjectState& object) {
    std::vector<Eigen::VectorXd> q = scene;
    q[arm] = path.front();
    if (world.in_collision(q, object, arm)) return 0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      if (motion_in_collision(world, arm, path[i], path[i + 1], scene, object,
                              params.query.check)) {
        return i + 1;
      }
    }
    return path.size();
  }

  /// The table top around a placement: the highest top of the static environment's boxes that
  /// come within kSurroundings horizontally of `position` (a wall or a shelf farther away does not
  /// count).
  double table_top(const Eigen::Vector3d& position) const {
    constexpr double kSurroundings = 0.3;
    double top = -std::numeric_limits<double>::infinity();
    for (const auto& box : world.environment().boxes) {
      const Eigen::Vector3d local = box.pose.inverse() * position;
      const Eigen::Vector3d half = 0.5 * box.size;
      const double dx = std::max(0.0, std::abs(local.x()) - half.x());
      const double dy = std::max(0.0, std::abs(local.y()) - half.y());
      if (std::hypot(dx, dy) > kSurroundings) continue;
      top = std::max(top, box.pose.translation().z() + 0.5 * box.size.z());
    }
    return std::isfinite(top) ? top : position.z();
  }

  /// Pre-place → release: the object goes straight down into the opening.
  double preplace_raise(const Placement& placement, const CollisionGeometryPtr& geometry) {
    return std::max(params.release_height, table_top(placement.T_world_object.translation()) +
                                               params.preplace_clearance -
                                               lowest_point(geometry, placement.T_world_object));
  }
};

Action move(int arm, const std::string& label, std::vector<Eigen::VectorXd> path, bool carrying,
            unsigned contact = 0, bool against_env = true, ActionType type = ActionType::kMove) {
  Action a;
  a.type = type;
  a.arm = arm;
  a.label = label;
  a.path = std::move(path);
  a.carrying = carrying;
  a.gripper_contact = contact;
  a.object_against_environment = against_env;
  return a;
}

Action event(ActionType type, int arm, const std::string& label, const Grasp& grasp = {}) {
  Action a;
  a.type = type;
  a.arm = arm;
  a.label = label;
  a.grasp = grasp;
  return a;
}

struct Pick {
  std::vector<Action> actions;
  Eigen::VectorXd q_lift;
  Eigen::Isometry3d T_tool_object;
};

}  // namespace

namespace {

void check_planning_object(const PlanningObject& object) {
  if (!object.conservative) throw std::invalid_argument("object: no conservative geometry");
  if (!object.optimistic) throw std::invalid_argument("object: no optimistic geometry");
  check_rigid_transform(object.T_world_object, "object.T_world_object");
}

void check_grasps(const std::vector<Grasp>& grasps, GripperKind kind, const std::string& name) {
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    const std::string where = name + "[" + std::to_string(i) + "]";
    if (grasps[i].gripper != kind) {
      throw std::invalid_argument(where + ": not a " + to_string(kind) + " grasp");
    }
    check_rigid_transform(grasps[i].T_object_tool, where + ".T_object_tool");
  }
}

void check_placements(const std::vector<Placement>& placements) {
  for (const auto& p : placements) check_rigid_transform(p.T_world_object, "placements");
}

}  // namespace

PlanResult ManipulationPlanner::plan(const PlanningObject& object,
                                     const std::vector<Grasp>& vacuum_grasps,
                                     const std::vector<Grasp>& finger_grasps,
                                     const std::vector<Placement>& placements,
                                     const Eigen::VectorXd& q_left, const Eigen::VectorXd& q_right,
                                     bool conservative) const {
  check_planning_object(object);
  robot_.check_configuration(kLeft, q_left, "q_left");
  robot_.check_configuration(kRight, q_right, "q_right");
  check_grasps(vacuum_grasps, GripperKind::kVacuum, "vacuum_grasps");
  check_grasps(finger_grasps, GripperKind::kFingers, "finger_grasps");
  check_placements(placements);
  return search(object, vacuum_grasps, nullptr, finger_grasps, placements, q_left, q_right,
                conservative, false);
}

PlanResult ManipulationPlanner::plan_holding(const PlanningObject& object, const Grasp& held,
                                             const std::vector<Grasp>& finger_grasps,
                                             const std::vector<Placement>& placements,
                                             const Eigen::VectorXd& q_left,
                                             const Eigen::VectorXd& q_right,
                                             bool conservative) const {
  check_planning_object(object);
  robot_.check_configuration(kLeft, q_left, "q_left");
  robot_.check_configuration(kRight, q_right, "q_right");
  check_rigid_transform(held.T_object_tool, "held.T_object_tool");
  check_grasps(finger_grasps, GripperKind::kFingers, "finger_grasps");
  check_placements(placements);
  return search(object, {}, &held, finger_grasps, placements, q_left, q_right, conservative, false);
}

PlanResult ManipulationPlanner::plan_pick(const PlanningObject& object,
                                          const std::vector<Grasp>& vacuum_grasps,
                                          const Eigen::VectorXd& q_left,
                                          const Eigen::VectorXd& q_right) const {
  check_planning_object(object);
  robot_.check_configuration(kLeft, q_left, "q_left");
  robot_.check_configuration(kRight, q_right, "q_right");
  check_grasps(vacuum_grasps, GripperKind::kVacuum, "vacuum_grasps");
  return search(object, vacuum_grasps, nullptr, {}, {}, q_left, q_right, true, true);
}

PlanResult ManipulationPlanner::search(const PlanningObject& object,
                                       const std::vector<Grasp>& vacuum_grasps, const Grasp* held,
                                       const std::vector<Grasp>& finger_grasps,
                                       const std::vector<Placement>& placements,
                                       const Eigen::VectorXd& q_left,
                                       const Eigen::VectorXd& q_right, bool conservative,
                                       bool pick_only) const {
  Search search{
      robot_, *world_, roadmaps_, params_, Clock::now(), {}, std::mt19937_64(params_.seed)};
  PlanResult result;
  const auto finish = [&](PlanStatus status) { return search.finish(result, status); };
  if (placements.empty() && !pick_only) return finish(PlanStatus::kNotSolvable);

  const CollisionGeometryPtr carry = conservative ? object.conservative : object.optimistic;
  const std::vector<Eigen::VectorXd> scene0{q_left, q_right};
  ObjectState standing;
  standing.geometry = object.conservative;
  standing.pose = object.T_world_object;

  // Lift-off: straight up until the lowest voxel of S ∪ U (whose rotated voxels may reach a few
  // millimetres into the table, with the sensor's noise) is support_clearance above the table.
  const double lift_off =
      std::max(0.0, search.table_top(object.T_world_object.translation()) -
                        search.lowest_point(object.conservative, object.T_world_object)) +
      params_.support_clearance;
  // The pick of grasp g by the left arm: to pre-grasp, approach, attach, lift (all over S ∪ U).
  const auto pick = [&](const Grasp& g) -> std::optional<Pick> {
    const Eigen::Isometry3d T_grasp = object.T_world_object * g.T_object_tool;
    ObjectState touching = standing;
    touching.gripper_contact_arms = 1u << kLeft;
    const auto solutions = search.ik(kLeft, T_grasp, &q_left);
    if (solutions.empty()) search.reject("pick: no IK at the grasp");
    for (const auto& q_grasp : solutions) {
      if (search.out_of_time()) return std::nullopt;
      if (!search.state_free({q_grasp, q_right}, touching)) {
        search.reject("pick: arm collides at the grasp");
        continue;
      }
      auto back =
          search.cartesian_line(kLeft, q_grasp, along_tool_z(T_grasp, -params_.approach_distance));
      if (back.empty()) {
        search.reject("pick: no straight approach");
        continue;
      }
      std::reverse(back.begin(), back.end());
      if (!search.path_free(kLeft, back, scene0, touching)) {
        search.reject("pick: approach collides");
        continue;
      }
      ObjectState held;
      held.geometry = object.conservative;
      held.attached_arm = kLeft;
      held.pose = robot_.tip_pose(kLeft, q_grasp).inverse() * object.T_world_object;
      held.check_environment = false;
      auto off = search.cartesian_line(kLeft, q_grasp, raised(T_grasp, lift_off));
      if (off.empty() || !search.path_free(kLeft, off, scene0, held)) {
        search.reject(off.empty() ? "pick: no straight lift-off" : "pick: lift-off collides");
        continue;
      }
      held.check_environment = true;
      auto lift = search.cartesian_line(
          kLeft, off.back(),
          raised(T_grasp, std::max(params_.lift_height, lift_off + params_.support_clearance)));
      if (lift.empty()) {
        search.reject("pick: no straight lift");
        continue;
      }
      if (!search.path_free(kLeft, lift, scene0, held)) {
        search.reject("pick: lift collides");
        continue;
      }
      auto to_pregrasp = search.roadmap_path(kLeft, q_left, back.front(), scene0, standing);
      if (to_pregrasp.empty()) {
        search.reject("pick: no roadmap path to the pre-grasp");
        continue;
      }
      Pick p;
      p.actions.push_back(move(kLeft, "to_pregrasp", to_pregrasp, false));
      p.actions.push_back(move(kLeft, "approach", back, false, 1u << kLeft));
      p.actions.push_back(event(ActionType::kAttach, kLeft, "attach", g));
      p.actions.push_back(move(kLeft, "lift_off", off, true, 0, false));
      p.actions.push_back(move(kLeft, "lift", lift, true));
      p.q_lift = lift.back();
      p.T_tool_object = held.pose;
      return p;
    }
    return std::nullopt;
  };

  // Placing with `arm` carrying the object (T_tool_object) from q_from, the other arm at q_other:
  // transfer on the roadmap, insert straight down, release, retreat.
  const auto place = [&](int arm, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_other,
                         const Eigen::Isometry3d& T_tool_object, const Placement& placement,
                         std::vector<Action>& out) -> bool {
    ObjectState held;
    held.geometry = carry;
    held.attached_arm = arm;
    held.pose = T_tool_object;
    std::vector<Eigen::VectorXd> scene = arm == kLeft
                                             ? std::vector<Eigen::VectorXd>{q_from, q_other}
                                             : std::vector<Eigen::VectorXd>{q_other, q_from};
    const Eigen::Isometry3d T_tool_release =
        raised(placement.T_world_object, params_.release_height) * T_tool_object.inverse();
    const double raise = search.preplace_raise(placement, carry);
    const Eigen::Isometry3d T_tool_preplace =
        raised(T_tool_release, raise - params_.release_height);
    const auto solutions = search.ik(arm, T_tool_preplace, &q_from);
    if (solutions.empty()) search.reject("place: no IK at the pre-place pose");
    for (const auto& q_pre : solutions) {
      if (search.out_of_time()) return false;
      scene[arm] = q_pre;
      if (!search.state_free(scene, held)) {
        search.reject("place: collision at the pre-place pose");
        continue;
      }
      auto insert = search.cartesian_line(arm, q_pre, T_tool_release);
      if (insert.empty()) {
        search.reject("place: no straight insertion");
        continue;
      }
      // Down as far as the arm fits through the opening; released there, the object drops the
      // rest of the way, which it may only do once it is inside the opening.
      const std::size_t free = search.free_prefix(arm, insert, scene, held);
      if (free < insert.size()) {
        const auto back_off = static_cast<std::size_t>(
            std::ceil(params_.insertion_clearance / params_.cartesian_step - 1e-9));
        insert.resize(free > back_off ? free - back_off : 0);
        const bool deep_enough =
            insert.size() >= 2 &&
            search.lowest_point(carry, robot_.tip_pose(arm, insert.back()) * T_tool_object) <=
                search.table_top(placement.T_world_object.translation()) - params_.insertion_depth;
        if (!deep_enough) {
          search.reject("place: insertion blocked above the opening");
          continue;
        }
      }
      ObjectState released;
      released.geometry = carry;
      released.pose = robot_.tip_pose(arm, insert.back()) * T_tool_object;
      released.gripper_contact_arms = 1u << arm;
      auto retreat = search.cartesian_line(
          arm, insert.back(),
          along_tool_z(robot_.tip_pose(arm, insert.back()), -params_.approach_distance));
      if (retreat.empty() || !search.path_free(arm, retreat, scene, released)) {
        search.reject("place: retreat fails");
        continue;
      }
      scene[arm] = q_from;
      auto transfer = search.roadmap_path(arm, q_from, q_pre, scene, held);
      if (transfer.empty()) {
        search.reject("place: no roadmap path to the pre-place pose");
        continue;
      }
      out.push_back(move(arm, "transfer", transfer, true));
      out.push_back(move(arm, "insert", insert, true, 0, true, ActionType::kInsert));
      out.push_back(event(ActionType::kDetach, arm, "release"));
      out.push_back(move(arm, "retreat", retreat, false, 1u << arm));
      return true;
    }
    return false;
  };

  const auto vacuum = best_first(vacuum_grasps, params_.max_grasps);
  const auto fingers = best_first(finger_grasps, params_.max_finger_grasps);
  std::vector<std::pair<const Grasp*, Pick>> picks;
  // pick–place: the left arm picks (unless it holds the object already) and places.
  const auto place_directly = [&](const Grasp* g, const Pick& p) {
    for (const auto& placement : placements) {
      std::vector<Action> tail;
      if (place(kLeft, p.q_lift, q_right, p.T_tool_object, placement, tail)) {
        result.plan.mode = "place";
        result.plan.actions = p.actions;
        result.plan.actions.insert(result.plan.actions.end(), tail.begin(), tail.end());
        result.plan.placement = placement;
        result.plan.vacuum_grasp = *g;
        result.plan.T_left_tool_object = p.T_tool_object;
        return true;
      }
      if (search.out_of_time()) return false;
    }
    return false;
  };
  if (held != nullptr && held->gripper == GripperKind::kFingers) {
    // The right arm holds the object: it places it.
    const Eigen::Isometry3d T_tool_object =
        robot_.tip_pose(kRight, q_right).inverse() * object.T_world_object;
    for (const auto& placement : placements) {
      std::vector<Action> tail;
      if (place(kRight, q_right, q_left, T_tool_object, placement, tail)) {
        result.plan.mode = "place";
        result.plan.actions = tail;
        result.plan.placement = placement;
        result.plan.finger_grasp = *held;
        result.plan.T_right_tool_object = T_tool_object;
        return finish(PlanStatus::kSolved);
      }
      if (search.out_of_time()) break;
    }
    return finish(PlanStatus::kNoSolution);
  }
  if (held != nullptr) {
    Pick p;
    p.q_lift = q_left;
    p.T_tool_object = robot_.tip_pose(kLeft, q_left).inverse() * object.T_world_object;
    picks.emplace_back(held, p);
    if (place_directly(held, p)) return finish(PlanStatus::kSolved);
  }
  for (const Grasp* g : vacuum) {
    if (search.out_of_time()) return finish(PlanStatus::kNoSolution);
    ++search.stats.grasps_tried;
    auto p = pick(*g);
    if (!p) continue;
    picks.emplace_back(g, *p);
    if (pick_only) {
      result.plan.mode = "pick";
      result.plan.actions = p->actions;
      result.plan.vacuum_grasp = *g;
      result.plan.T_left_tool_object = p->T_tool_object;
      return finish(PlanStatus::kSolved);
    }
    if (place_directly(g, *p)) return finish(PlanStatus::kSolved);
    if (search.out_of_time()) return finish(PlanStatus::kNoSolution);
  }
  // pick–handoff–place: the left arm picks, hands the object to the right arm, which places it.
  for (auto& [g, p] : picks) {
    for (int h = 0; h < params_.handoff_samples; ++h) {
      if (search.out_of_time()) return finish(PlanStatus::kNoSolution);
      ++search.stats.handoffs_tried;
      // The object's orientation at the handoff: part of the way (all, half, none) from its
      // orientation after the lift to a target placement's, turned about the vertical by a random
      // angle; every fourth sample uniformly random.
      Eigen::Isometry3d T_handoff = Eigen::Isometry3d::Identity();
      if (h % 4 == 3) {
        Eigen::Vector4d quat;
        std::normal_distribution<double> normal;
        for (int k = 0; k < 4; ++k) quat[k] = normal(search.rng);
        T_handoff.linear() =
            Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]).normalized().toRotationMatrix();
      } else {
        const Placement& target = placements[(h / 4) % placements.size()];
        const Eigen::Quaterniond lifted(
            (robot_.tip_pose(kLeft, p.q_lift) * p.T_tool_object).linear());
        const Eigen::Quaterniond placed(target.T_world_object.linear());
        const double share = h % 4 == 0 ? 1.0 : h % 4 == 1 ? 0.5 : 0.0;
        std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
        T_handoff.linear() = (Eigen::AngleAxisd(yaw(search.rng), Eigen::Vector3d::UnitZ()) *
                              lifted.slerp(share, placed))
                                 .toRotationMatrix();
      }
      for (int k = 0; k < 3; ++k) {
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        T_handoff.translation()[k] =
            params_.handoff_centre[k] + params_.handoff_half_extent[k] * u(search.rng);
      }
      ObjectState held_left;
      held_left.geometry = carry;
      held_left.attached_arm = kLeft;
      held_left.pose = p.T_tool_object;
      const Eigen::Isometry3d T_left_tool = T_handoff * p.T_tool_object.inverse();
      for (const auto& q_lh : search.ik(kLeft, T_left_tool, &p.q_lift)) {
        if (search.out_of_time()) return finish(PlanStatus::kNoSolution);
        if (!search.state_free({q_lh, q_right}, held_left)) continue;
        bool left_reaches = false;
        std::vector<Eigen::VectorXd> to_handoff;
        for (const Grasp* f : fingers) {
          if (search.out_of_time()) return finish(PlanStatus::kNoSolution);
          const Eigen::Isometry3d T_right_tip = T_handoff * f->T_object_tool;
          ObjectState both = held_left;
          both.gripper_contact_arms = 1u << kRight;
          for (const auto& q_rh : search.ik(kRight, T_right_tip, &q_right)) {
            if (search.out_of_time()) return finish(PlanStatus::kNoSolution);
            if (!search.state_free({q_lh, q_rh}, both)) continue;
            auto back = search.cartesian_line(
                kRight, q_rh, along_tool_z(T_right_tip, -params_.approach_distance));
            if (back.empty()) continue;
            std::reverse(back.begin(), back.end());
            const std::vector<Eigen::VectorXd> scene_lh{q_lh, q_right};
            if (!search.path_free(kRight, back, scene_lh, both)) continue;
            // The left arm lets go and backs off while the right arm holds the object.
            ObjectState held_right;
            held_right.geometry = carry;
            held_right.attached_arm = kRight;
            held_right.pose = robot_.tip_pose(kRight, q_rh).inverse() * T_handoff;
            ObjectState leaving = held_right;
            leaving.gripper_contact_arms = 1u << kLeft;
            auto left_back = search.cartesian_line(
                kLeft, q_lh, along_tool_z(T_left_tool, -params_.approach_distance));
            if (left_back.empty() || !search.path_free(kLeft, left_back, {q_lh, q_rh}, leaving))
              continue;
            std::vector<Action> tail;
            bool placed = false;
            for (const auto& placement : placements) {
              if (search.out_of_time()) return finish(PlanStatus::kNoSolution);
              tail.clear();
              if (place(kRight, q_rh, left_back.back(), held_right.pose, placement, tail)) {
                result.plan.placement = placement;
                placed = true;
                break;
              }
            }
            if (!placed) continue;
            // Motions to the handoff, found last (roadmap queries are the expensive part).
            if (!left_reaches) {
              to_handoff =
                  search.roadmap_path(kLeft, p.q_lift, q_lh, {p.q_lift, q_right}, held_left);
              left_reaches = true;
            }
            if (to_handoff.empty()) break;
            auto right_to = search.roadmap_path(kRight, q_right, back.front(), scene_lh, held_left);
            if (right_to.empty()) continue;
            result.plan.mode = "hoff-place";
            result.plan.actions = p.actions;
            auto& acts = result.plan.actions;
            acts.push_back(move(kLeft, "to_handoff", to_handoff, true));
            acts.push_back(move(kRight, "to_prehandoff", right_to, false));
            acts.push_back(move(kRight, "approach", back, false, 1u << kRight));
            acts.push_back(event(ActionType::kHandoff, kRight, "handoff", *f));
            acts.push_back(move(kLeft, "retreat", left_back, false, 1u << kLeft));
            acts.insert(acts.end(), tail.begin(), tail.end());
            result.plan.vacuum_grasp = *g;
            result.plan.finger_grasp = *f;
            result.plan.T_left_tool_object = p.T_tool_object;
            result.plan.T_right_tool_object = held_right.pose;
            return finish(PlanStatus::kSolved);
          }
        }
      }
    }
  }
  return finish(PlanStatus::kNoSolution);
}

PlanResult ManipulationPlanner::plan_move_holding(const PlanningObject& object, const Grasp& held,
                                                  const Eigen::Isometry3d& T_world_object_goal,
                                                  const Eigen::VectorXd& q_left,
                                                  const Eigen::VectorXd& q_right) const {
  check_planning_object(object);
  robot_.check_configuration(kLeft, q_left, "q_left");
  robot_.check_configuration(kRight, q_right, "q_right");
  check_rigid_transform(held.T_object_tool, "held.T_object_tool");
  check_rigid_transform(T_world_object_goal, "T_world_object_goal");
  const int arm = held.gripper == GripperKind::kVacuum ? kLeft : kRight;
  const std::vector<Eigen::VectorXd> scene{q_left, q_right};
  Search search{
      robot_, *world_, roadmaps_, params_, Clock::now(), {}, std::mt19937_64(params_.seed)};
  PlanResult result;
  const auto finish = [&](PlanStatus status) { return search.finish(result, status); };
  ObjectState carried;
  carried.geometry = object.conservative;
  carried.attached_arm = arm;
  carried.pose = robot_.tip_pose(arm, scene[arm]).inverse() * object.T_world_object;
  const auto solutions = search.ik(arm, T_world_object_goal * carried.pose.inverse(), &scene[arm]);
  if (solutions.empty()) search.reject("view: no IK at the viewpoint");
  for (const auto& q_goal : solutions) {
    if (search.out_of_time()) break;
    std::vector<Eigen::VectorXd> at_goal = scene;
    at_goal[arm] = q_goal;
    if (!search.state_free(at_goal, carried)) {
      search.reject("view: collision at the viewpoint");
      continue;
    }
    auto path = search.roadmap_path(arm, scene[arm], q_goal, scene, carried);
    if (path.empty()) {
      search.reject("view: no roadmap path to the viewpoint");
      continue;
    }
    result.plan.mode = "view";
    result.plan.actions.push_back(move(arm, "to_view", path, true));
    (arm == kLeft ? result.plan.T_left_tool_object : result.plan.T_right_tool_object) =
        carried.pose;
    (arm == kLeft ? result.plan.vacuum_grasp : result.plan.finger_grasp) = held;
    return finish(PlanStatus::kSolved);
  }
  return finish(PlanStatus::kNoSolution);
}

std::string ManipulationPlanner::verify(const Plan& plan, const PlanningObject& object,
                                        const Eigen::VectorXd& q_left,
                                        const Eigen::VectorXd& q_right, bool conservative,
                                        const MotionCheckParams& check, bool held,
                                        int held_arm) const {
  std::vector<Eigen::VectorXd> q{q_left, q_right};
  ObjectState state;
  state.geometry = object.conservative;
  state.pose = object.T_world_object;
  bool picked = held;
  if (held) {
    if (held_arm != kLeft && held_arm != kRight) {
      throw std::invalid_argument("held_arm: expected 0 (left) or 1 (right)");
    }
    state.attached_arm = held_arm;
    state.pose = robot_.tip_pose(held_arm, q[held_arm]).inverse() * object.T_world_object;
  }
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const Action& a = plan.actions[i];
    const std::string where = "action " + std::to_string(i) + " (" + a.label + ")";
    if (a.type == ActionType::kAttach || a.type == ActionType::kHandoff) {
      // The gripper must be at its grasp of the object where the object is.
      const Eigen::Isometry3d T_world_object =
          state.attached_arm < 0
              ? state.pose
              : robot_.tip_pose(state.attached_arm, q[state.attached_arm]) * state.pose;
      const Eigen::Isometry3d error =
          (T_world_object * a.grasp.T_object_tool).inverse() * robot_.tip_pose(a.arm, q[a.arm]);
      if (error.translation().norm() > 2e-3 ||
          Eigen::AngleAxisd(error.linear()).angle() > 0.2 * M_PI / 180.0) {
        return where + ": the gripper is not at the grasp";
      }
    }
    if (a.type == ActionType::kAttach) {
      state.attached_arm = a.arm;
      state.pose = robot_.tip_pose(a.arm, q[a.arm]).inverse() * state.pose;
      picked = true;
      continue;
    }
    if (a.type == ActionType::kHandoff) {
      const Eigen::Isometry3d T_world_object =
          robot_.tip_pose(state.attached_arm, q[state.attached_arm]) * state.pose;
      state.attached_arm = a.arm;
      state.pose = robot_.tip_pose(a.arm, q[a.arm]).inverse() * T_world_object;
      continue;
    }
    if (a.type == ActionType::kDetach) {
      state.pose = robot_.tip_pose(state.attached_arm, q[state.attached_arm]) * state.pose;
      state.attached_arm = -1;
      continue;
    }
    if (a.path.empty()) return where + ": empty path";
    if ((a.path.front() - q[a.arm]).cwiseAbs().maxCoeff() > 1e-6) {
      return where + ": does not start where the arm is";
    }
    ObjectState s = state;
    // Everything after the pick's lift uses the planned estimate; the pick uses S ∪ U.
    const bool after_lift = picked && a.label != "lift_off" && a.label != "lift";
    s.geometry = (after_lift && !conservative) ? object.optimistic : object.conservative;
    s.gripper_contact_arms = a.gripper_contact;
    s.check_environment = a.object_against_environment;
    for (std::size_t k = 0; k + 1 < a.path.size(); ++k) {
      if (motion_in_collision(*world_, a.arm, a.path[k], a.path[k + 1], q, s, check)) {
        return where + ": collision on segment " + std::to_string(k);
      }
    }
    q[a.arm] = a.path.back();
  }
  return "";
}

}  // namespace cplace
