#include "task_search.h"

#include <fcl/geometry/collision_geometry.h>
#include <fcl/geometry/octree/octree.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cplace::detail {

Eigen::Isometry3d along_tool_z(const Eigen::Isometry3d& T, double distance) {
  Eigen::Isometry3d out = T;
  out.translate(Eigen::Vector3d(0, 0, distance));
  return out;
}

unsigned approach_contact(int arm, GripperKind gripper) {
  return gripper == GripperKind::kVacuum ? 1u << arm : 0u;
}

Eigen::Isometry3d raised(const Eigen::Isometry3d& T, double height) {
  Eigen::Isometry3d out = T;
  out.translation().z() += height;
  return out;
}

namespace {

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

}  // namespace

/// The occupied voxels of an octree geometry (centres and half sizes), for exact lowest points:
/// the bounding box of a voxel set turned by the object's pose reaches far below its voxels.
struct LowestPoints::Voxels {
  Eigen::Matrix3Xd centres;
  Eigen::VectorXd half_sizes;

  explicit Voxels(const fcl::OcTree<double>& tree) {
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

double LowestPoints::operator()(const CollisionGeometryPtr& geometry, const Eigen::Isometry3d& T) {
  const auto* tree = dynamic_cast<const fcl::OcTree<double>*>(geometry.get());
  if (tree == nullptr) return lowest_box_point(*geometry, T);
  auto it = voxels_.find(geometry.get());
  if (it == voxels_.end()) {
    it = voxels_.emplace(geometry.get(), std::make_shared<const Voxels>(*tree)).first;
  }
  return it->second->lowest(T);
}

bool Search::bears(int arm, const Eigen::Isometry3d& T_world_tool,
                   const Eigen::Isometry3d& T_tool_object) const {
  if (load.mass <= 0.0) return true;
  const GraspLoad l =
      grasp_load(T_world_tool, T_world_tool * T_tool_object * load.center_of_mass, load.mass);
  return (arm == kLeft ? seal_utilization(l, params.seal) : grip_utilization(l, params.grip)) <=
         1.0;
}

bool Search::bears_along(int arm, const std::vector<Eigen::VectorXd>& path,
                         const Eigen::Isometry3d& T_tool_object) const {
  if (load.mass <= 0.0) return true;
  const auto holds = [&](const Eigen::VectorXd& q) {
    return bears(arm, robot.tip_pose(arm, q), T_tool_object);
  };
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!holds(path[i])) return false;
    if (i == 0) continue;
    // Between the waypoints, as the arm moves: linearly in joint space.
    const Eigen::VectorXd step = path[i] - path[i - 1];
    const int n = static_cast<int>(std::ceil(step.cwiseAbs().maxCoeff() / params.load_check_step));
    for (int k = 1; k < n; ++k) {
      if (!holds(path[i - 1] + step * (static_cast<double>(k) / n))) return false;
    }
  }
  return true;
}

std::vector<const Grasp*> best_first(const std::vector<Grasp>& grasps, int limit) {
  std::vector<const Grasp*> out;
  for (const auto& g : grasps) out.push_back(&g);
  std::stable_sort(out.begin(), out.end(),
                   [](const Grasp* a, const Grasp* b) { return a->score > b->score; });
  if (static_cast<int>(out.size()) > limit) out.resize(limit);
  return out;
}

Search::Search(const RobotModel& robot_, const CollisionWorld& world_,
               const std::vector<Roadmap>& roadmaps_, const PlannerParams& params_)
    : robot(robot_),
      world(world_),
      roadmaps(roadmaps_),
      params(params_),
      start(Clock::now()),
      rng(params_.seed),
      checks_before(world_.collision_checks()),
      placement_budget(std::numeric_limits<int>::max()) {}

PlanResult Search::finish(PlanResult& result, PlanStatus status) const {
  result.status = status;
  result.stats = stats;
  result.stats.collision_checks = world.collision_checks() - checks_before;
  result.stats.planning_time = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

bool Search::out_of_time() const {
  return stats.placements_tried >= placement_budget || time_left() <= 0.0;
}

double Search::time_left() const {
  return std::max(0.0,
                  params.time_limit - std::chrono::duration<double>(Clock::now() - start).count());
}

void Search::hurry(int placements) {
  placement_budget = std::min(placement_budget, stats.placements_tried + placements);
}

void Search::renew(int placements) {
  if (placement_budget != std::numeric_limits<int>::max()) {
    placement_budget = stats.placements_tried + placements;
  }
}

std::vector<Eigen::VectorXd> Search::ik(int arm, const Eigen::Isometry3d& T,
                                        const Eigen::VectorXd* seed) {
  IkParams p = params.ik;
  p.seed = params.seed + static_cast<std::uint64_t>(stats.ik_calls);
  const std::uint64_t before = robot.ik_solver_calls();
  auto solutions = robot.inverse_kinematics(arm, T, p, seed);
  stats.ik_calls += robot.ik_solver_calls() - before;
  return solutions;
}

std::vector<Eigen::VectorXd> Search::cartesian_line(int arm, const Eigen::VectorXd& q0,
                                                    const Eigen::Isometry3d& T1, bool partial) {
  const std::uint64_t before = robot.ik_solver_calls();
  auto path = robot.cartesian_path(arm, q0, T1, params.cartesian_step, params.ik, 0.2, partial);
  stats.ik_calls += robot.ik_solver_calls() - before;
  return path;
}

std::string Search::what_collides(const std::vector<Eigen::VectorXd>& q, const ObjectState& object,
                                  int arm) const {
  // The arm that moves a body named "link:<name>" (-1: fixed to the root, -2: not a link).
  const auto arm_of = [&](const std::string& body) {
    if (body.rfind("link:", 0) != 0) return -2;
    const int link = robot.link_index(body.substr(5));
    return link < 0 ? -2 : robot.arm_of_link(link);
  };
  // Of the pairs with a link of `arm`, the most telling: the other arm, the object, the robot's
  // body, the cell, the arm itself.
  const auto pairs = world.colliding_pairs(q, object);
  int best = 5;
  std::string what;
  for (const auto& [a, b] : pairs) {
    const bool a_moves = arm_of(a) == arm;
    if (!a_moves && arm_of(b) != arm) continue;
    const std::string& other = a_moves ? b : a;
    const int other_arm = arm_of(other);
    const int rank = other_arm >= 0 && other_arm != arm ? 0
                     : other == "object"                ? 1
                     : other_arm == -1                  ? 2
                     : other_arm == -2                  ? 3
                                                        : 4;
    if (rank >= best) continue;
    best = rank;
    what = rank == 0   ? "the arms meet"
           : rank == 1 ? "the arm meets the object"
           : rank == 2 ? "the arm meets the robot's body"
           : rank == 3
               ? "the arm meets the " + (other.rfind("env:", 0) == 0 ? other.substr(4) : other)
               : "the arm meets itself";
  }
  if (what.empty() && !pairs.empty()) what = pairs.front().first + " meets " + pairs.front().second;
  return what;
}

bool Search::grasp_free(const std::vector<Eigen::VectorXd>& q, const ObjectState& object, int arm,
                        const char* stage) {
  if (state_free(q, object)) return true;
  ObjectState touching = object;
  touching.gripper_contact_arms |= 1u << arm;
  const bool open_hand =
      touching.gripper_contact_arms != object.gripper_contact_arms && state_free(q, touching);
  if (open_hand) {
    reject(std::string(stage) + ": the open hand meets the object at the grasp");
    return false;
  }
  const std::string what = what_collides(q, object, arm);
  reject(std::string(stage) + ": collision at the grasp" + (what.empty() ? "" : " (" + what + ")"));
  return false;
}

bool Search::path_free(int arm, const std::vector<Eigen::VectorXd>& path,
                       const std::vector<Eigen::VectorXd>& scene, const ObjectState& object) const {
  ObjectState checked = object;  // the carried object's fixed pairs: once for the whole path
  if (!carried_pairs_checked(world, arm, checked)) return false;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (motion_in_collision(world, arm, path[i], path[i + 1], scene, checked, params.query.check)) {
      return false;
    }
  }
  return true;
}

std::vector<Eigen::VectorXd> Search::roadmap_path(int arm, const Eigen::VectorXd& from,
                                                  const Eigen::VectorXd& to,
                                                  const std::vector<Eigen::VectorXd>& scene,
                                                  const ObjectState& object) {
  ++stats.roadmap_queries;
  RoadmapQueryParams q = params.query;
  q.time_limit = std::max(0.01, std::min(q.time_limit, time_left()));
  const Roadmap& roadmap = roadmaps[arm];
  auto memo = std::find_if(memos.begin(), memos.end(), [&](const RoadmapQueryMemo& m) {
    return m.bound() && m.matches(roadmap, scene, object, q.check);
  });
  if (memo == memos.end()) {
    if (memos.size() == kMemos) memos.pop_front();
    memos.emplace_back();
    memo = std::prev(memos.end());
  }
  const RoadmapQueryResult r = roadmap.query(world, from, to, scene, object, q, &*memo);
  stats.edges_invalidated += r.edges_invalidated;
  stats.nodes_invalidated += r.nodes_invalidated;
  return r.found ? r.path : std::vector<Eigen::VectorXd>{};
}

std::size_t Search::free_prefix(int arm, const std::vector<Eigen::VectorXd>& path,
                                const std::vector<Eigen::VectorXd>& scene,
                                const ObjectState& object) const {
  std::vector<Eigen::VectorXd> q = scene;
  q[arm] = path.front();
  if (world.in_collision(q, object, arm)) return 0;
  ObjectState checked = object;  // the first state was checked whole: the fixed pairs are free
  checked.carrier_pairs_free = checked.carrier_pairs_free || object.attached_arm == arm;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (motion_in_collision(world, arm, path[i], path[i + 1], scene, checked, params.query.check)) {
      return i + 1;
    }
  }
  return path.size();
}

std::size_t Search::line_steps(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1) const {
  // As RobotModel::cartesian_path divides the line.
  const double length = (T1.translation() - T0.translation()).norm();
  return static_cast<std::size_t>(
      std::max(1, static_cast<int>(std::ceil(length / params.cartesian_step))));
}

Eigen::Isometry3d Search::line_pose(const Eigen::Isometry3d& T0, const Eigen::Isometry3d& T1,
                                    std::size_t i) const {
  const std::size_t n = line_steps(T0, T1);
  const double t = static_cast<double>(std::min(i, n)) / static_cast<double>(n);
  Eigen::Isometry3d T = T0;
  T.translation() = (1 - t) * T0.translation() + t * T1.translation();
  return T;
}

std::size_t Search::tip_free_prefix(int arm, const Eigen::Isometry3d& T0,
                                    const Eigen::Isometry3d& T1, const ObjectState& object,
                                    bool bisect) const {
  const std::size_t n = line_steps(T0, T1);
  const auto hits = [&](std::size_t i) {
    return world.tip_in_collision(arm, line_pose(T0, T1, i), object);
  };
  if (!bisect) {
    for (std::size_t i = 0; i <= n; ++i) {
      if (hits(i)) return i;
    }
    return n + 1;
  }
  if (hits(0)) return 0;
  if (!hits(n)) return n + 1;
  // A free pose before a colliding one; every colliding pose lies at or after the first.
  std::size_t free = 0, colliding = n;
  while (colliding - free > 1) {
    const std::size_t mid = (free + colliding) / 2;
    (hits(mid) ? colliding : free) = mid;
  }
  return colliding;
}

double Search::table_top(const Eigen::Vector3d& position) const {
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

double Search::preplace_raise(const Placement& placement, const CollisionGeometryPtr& geometry) {
  return std::max(params.release_height, table_top(placement.T_world_object.translation()) +
                                             params.preplace_clearance -
                                             lowest_point(geometry, placement.T_world_object));
}

Action move(int arm, const std::string& label, std::vector<Eigen::VectorXd> path, bool carrying,
            unsigned contact, bool against_env, ActionType type) {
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

Action event(ActionType type, int arm, const std::string& label, const Grasp& grasp) {
  Action a;
  a.type = type;
  a.arm = arm;
  a.label = label;
  a.grasp = grasp;
  return a;
}

}  // namespace cplace::detail
