#include "cplace/manipulation_planner.h"

#include <fcl/geometry/collision_geometry.h>
#include <fcl/geometry/octree/octree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>

#include "cplace/object_model.h"
#include "cplace/pose.h"
#include "task_search.h"

namespace cplace {

using detail::kLeft;
using detail::kRight;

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
  positive(load_check_step, "load_check_step");
  if (support_clearance >= lift_height) {
    throw std::invalid_argument("support_clearance must be below lift_height");
  }
  if (max_grasps < 1) throw std::invalid_argument("max_grasps must be at least 1");
  if (max_finger_grasps < 1) throw std::invalid_argument("max_finger_grasps must be at least 1");
  if (handoff_samples < 0) throw std::invalid_argument("handoff_samples must be non-negative");
  if (!(max_release_height >= 0.0)) {
    throw std::invalid_argument("max_release_height: expected a height >= 0 (or infinity)");
  }
  seal.validate();
  grip.validate();
  if (release_search_placements < 0) {
    throw std::invalid_argument("release_search_placements: expected a count >= 0");
  }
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
                                         const Environment* roadmap_environment,
                                         const RoadmapProgressCallback& progress)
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
  rp.progress = progress;
  const CollisionWorld& build_world = roadmap_world ? *roadmap_world : *world_;
  // The world's checks are const and thread-safe; each arm's roadmap depends on its own seeded
  // sampler only, so building them side by side gives the roadmaps built one after the other.
  auto right = std::async(std::launch::async, [&build_world, &rp] {
    return Roadmap::build_or_load(build_world, 1, rp);
  });
  std::exception_ptr left_error;
  try {
    roadmaps_.push_back(Roadmap::build_or_load(build_world, 0, rp));
  } catch (...) {
    left_error = std::current_exception();
  }
  Roadmap right_roadmap = right.get();  // waits for the thread, and rethrows its exception
  if (left_error) std::rethrow_exception(left_error);
  roadmaps_.push_back(std::move(right_roadmap));
}

ManipulationPlanner::~ManipulationPlanner() = default;

namespace {

void check_planning_object(const PlanningObject& object) {
  if (!object.conservative) throw std::invalid_argument("object: no conservative geometry");
  if (!object.optimistic) throw std::invalid_argument("object: no optimistic geometry");
  check_rigid_transform(object.T_world_object, "object.T_world_object");
  object.load.validate();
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
                                     bool conservative,
                                     const std::vector<Grasp>* hand_pick_grasps) const {
  check_planning_object(object);
  robot_.check_configuration(kLeft, q_left, "q_left");
  robot_.check_configuration(kRight, q_right, "q_right");
  check_grasps(vacuum_grasps, GripperKind::kVacuum, "vacuum_grasps");
  check_grasps(finger_grasps, GripperKind::kFingers, "finger_grasps");
  if (hand_pick_grasps != nullptr) {
    check_grasps(*hand_pick_grasps, GripperKind::kFingers, "hand_pick_grasps");
  }
  check_placements(placements);
  return search(object, vacuum_grasps, nullptr, finger_grasps, placements, q_left, q_right,
                conservative, false, hand_pick_grasps);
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

PlanResult ManipulationPlanner::search(
    const PlanningObject& object, const std::vector<Grasp>& vacuum_grasps, const Grasp* held,
    const std::vector<Grasp>& finger_grasps, const std::vector<Placement>& placements,
    const Eigen::VectorXd& q_left, const Eigen::VectorXd& q_right, bool conservative,
    bool pick_only, const std::vector<Grasp>* hand_pick_grasps) const {
  using detail::Pick;
  detail::Search search(robot_, *world_, roadmaps_, params_);
  search.load = object.load;
  PlanResult result;
  const auto finish = [&](PlanStatus status) { return search.finish(result, status); };
  if (placements.empty() && !pick_only) return finish(PlanStatus::kNotSolvable);

  const CollisionGeometryPtr carry = conservative ? object.conservative : object.optimistic;
  const detail::PickStage pick(search, object, q_left, q_right);
  const detail::PlaceStage place(search, carry, object.optimistic);
  const detail::HandoffStage handoff(search, carry, q_right);

  // Grasps best first. The limits count only grasps whose gripper bears the object: the seal at
  // the pick pose (known now), the grip at each handoff pose (below); a heavy object's best
  // grasps are often the ones that cannot carry it.
  std::vector<Grasp> bearable;
  for (const auto& g : vacuum_grasps) {
    if (search.bears(kLeft, object.T_world_object * g.T_object_tool, g.T_object_tool.inverse())) {
      bearable.push_back(g);
    } else {
      search.reject("pick: the seal cannot bear the object");
    }
  }
  const auto vacuum = detail::best_first(bearable, params_.max_grasps);
  const auto fingers = detail::best_first(finger_grasps, std::numeric_limits<int>::max());
  const auto hand_picks =
      hand_pick_grasps == nullptr
          ? fingers
          : detail::best_first(*hand_pick_grasps, std::numeric_limits<int>::max());
  std::vector<std::pair<const Grasp*, Pick>> picks;

  // The lowest release wins (PlannerParams::max_release_height): a solution that releases within
  // the limit ends the search; one that releases higher is kept while the search goes on, and a
  // later candidate is completed (its roadmap queries made) only if it lets go a centimetre lower,
  // for at most PlannerParams::release_search_placements more placements after the first in each
  // phase (direct placements, handoffs).
  constexpr double kLowerBy = 0.01;
  std::optional<Plan> best;
  const auto bar = [&] {
    return best ? std::max(params_.max_release_height, best->release_height - kLowerBy)
                : std::numeric_limits<double>::infinity();
  };
  // True when `plan` is good enough to return (it is then the result's plan).
  const auto offer = [&](Plan plan, double height) {
    plan.release_height = height;
    if (height <= params_.max_release_height) {
      result.plan = std::move(plan);
      return true;
    }
    ++search.stats.high_releases;
    if (!best) search.hurry(params_.release_search_placements);
    if (!best || height < best->release_height) best = std::move(plan);
    return false;
  };
  // The search is over: the lowest solution found, if any.
  const auto conclude = [&] {
    if (!best) return finish(PlanStatus::kNoSolution);
    result.plan = *best;
    return finish(PlanStatus::kSolved);
  };

  // pick–place: the left arm picks (unless it holds the object already) and places.
  const auto place_directly = [&](const Grasp* g, const Pick& p) {
    for (const auto& placement : placements) {
      if (search.out_of_time()) return false;
      std::vector<Action> tail;
      double height = 0.0;
      if (!place(kLeft, p.q_lift, q_right, p.T_tool_object, placement, tail, bar(), &height)) {
        continue;
      }
      Plan plan;
      plan.mode = "place";
      plan.actions = p.actions;
      plan.actions.insert(plan.actions.end(), tail.begin(), tail.end());
      plan.placement = placement;
      plan.vacuum_grasp = *g;
      plan.T_left_tool_object = p.T_tool_object;
      if (offer(std::move(plan), height)) return true;
    }
    return false;
  };
  // pick–place with the hand (mode "hand-place"): when no plan with the cup is found, the right
  // hand picks the object from the table with a finger grasp and places it — the answer for what
  // the cup cannot seal on.
  const auto hand_pick_place = [&] {
    int tried = 0;
    for (const Grasp* f : hand_picks) {
      if (search.out_of_time() || tried == params_.max_grasps) return false;
      ++tried;
      ++search.stats.grasps_tried;
      const auto p = pick(*f);
      if (!p) continue;
      for (const auto& placement : placements) {
        if (search.out_of_time()) return false;
        std::vector<Action> tail;
        double height = 0.0;
        if (!place(kRight, p->q_lift, q_left, p->T_tool_object, placement, tail, bar(), &height)) {
          continue;
        }
        Plan plan;
        plan.mode = "hand-place";
        plan.actions = p->actions;
        plan.actions.insert(plan.actions.end(), tail.begin(), tail.end());
        plan.placement = placement;
        plan.finger_grasp = *f;
        plan.T_right_tool_object = p->T_tool_object;
        if (offer(std::move(plan), height)) return true;
      }
    }
    return false;
  };
  if (held != nullptr && held->gripper == GripperKind::kFingers) {
    // The right arm holds the object: it places it.
    const Eigen::Isometry3d T_tool_object =
        robot_.tip_pose(kRight, q_right).inverse() * object.T_world_object;
    for (const auto& placement : placements) {
      if (search.out_of_time()) break;
      std::vector<Action> tail;
      double height = 0.0;
      if (!place(kRight, q_right, q_left, T_tool_object, placement, tail, bar(), &height)) {
        continue;
      }
      Plan plan;
      plan.mode = "place";
      plan.actions = tail;
      plan.placement = placement;
      plan.finger_grasp = *held;
      plan.T_right_tool_object = T_tool_object;
      if (offer(std::move(plan), height)) return finish(PlanStatus::kSolved);
    }
    return conclude();
  }
  if (held != nullptr) {
    Pick p;
    p.q_lift = q_left;
    p.T_tool_object = robot_.tip_pose(kLeft, q_left).inverse() * object.T_world_object;
    picks.emplace_back(held, p);
    if (place_directly(held, p)) return finish(PlanStatus::kSolved);
  }
  // A grasp that reaches no placement before any inverse kinematics (at each, the place stage's
  // first checks fail: the grasp cannot bear the object there, or the tool or the object collide
  // on the insertion's line) can place nothing directly: in a flip the cup ends under the object.
  // Its pick, the expensive part, waits for the handoffs, which try the grasps in the same order;
  // the rejections are the ones the place stage would have counted.
  const auto places_nowhere = [&](const Grasp& g) {
    const Eigen::Isometry3d T_tool_object = g.T_object_tool.inverse();
    std::vector<const char*> why;
    for (const auto& placement : placements) {
      const char* reason = place.unreachable(kLeft, T_tool_object, placement);
      if (reason == nullptr) return false;
      why.push_back(reason);
    }
    for (const char* reason : why) search.reject(reason);
    return true;
  };
  std::vector<const Grasp*> deferred;    // in the grasps' order, each before the later picks
  std::vector<std::size_t> deferred_at;  // how many picks preceded it
  for (const Grasp* g : vacuum) {
    if (search.out_of_time()) break;
    if (!pick_only && places_nowhere(*g)) {
      deferred.push_back(g);
      deferred_at.push_back(picks.size());
      continue;
    }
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
  }
  // pick–handoff–place: the left arm picks, hands the object to the right arm, which places it.
  // A direct solution that lets go too high spent the release search's budget on direct
  // placements; handoffs, the other way to let go lower, get a budget of their own.
  const auto by_hand_or_conclude = [&] {
    if (!best && conservative && params_.hand_picks && !search.out_of_time() && hand_pick_place()) {
      return finish(PlanStatus::kSolved);
    }
    return conclude();
  };
  if (search.time_left() <= 0.0) return conclude();
  if (fingers.empty()) return by_hand_or_conclude();
  search.renew(params_.release_search_placements);
  // The picks in the grasps' order, a deferred grasp's still to be made (nullopt).
  std::vector<std::pair<const Grasp*, std::optional<Pick>>> order;
  for (std::size_t i = 0, next = 0; i <= picks.size(); ++i) {
    for (; next < deferred.size() && deferred_at[next] == i; ++next) {
      order.emplace_back(deferred[next], std::nullopt);
    }
    if (i < picks.size()) order.emplace_back(picks[i].first, std::move(picks[i].second));
  }
  if (order.empty()) return by_hand_or_conclude();  // no vacuum pick: no handoff either
  // The lowest release each finger grasp allows at any placement, by the hand and the object
  // alone (PlaceStage::release_bound, found once per grasp when a solution is in hand): a grasp
  // that cannot let go lower than the bar is not worth a handoff's inverse kinematics.
  std::map<const Grasp*, double> hand_release;
  const auto hand_cannot_go_lower = [&](const Grasp* f) {
    if (!best) return false;
    auto [it, fresh] = hand_release.try_emplace(f, std::numeric_limits<double>::infinity());
    if (fresh) {
      for (const auto& placement : placements) {
        it->second = std::min(it->second,
                              place.release_bound(kRight, f->T_object_tool.inverse(), placement));
      }
    }
    return it->second > bar();
  };
  // The bar only falls: once no finger grasp can go under it, no handoff can.
  const auto no_hand_goes_lower = [&] {
    return std::all_of(fingers.begin(), fingers.end(), hand_cannot_go_lower);
  };
  for (auto& [g, maybe] : order) {
    if (!maybe) {
      if (search.out_of_time()) return conclude();
      ++search.stats.grasps_tried;
      maybe = pick(*g);
      if (!maybe) continue;
    }
    const Pick& p = *maybe;
    // The cup and the hand both hold the object at the exchange: a finger grasp whose hand meets
    // the cup there meets it at every handoff pose, and is not worth a pose's inverse kinematics.
    std::vector<const Grasp*> exchangeable;
    for (const Grasp* f : fingers) {
      if (search.world.tips_collide(kLeft, p.T_tool_object.inverse(), kRight, f->T_object_tool)) {
        search.reject("handoff: the hand meets the cup at the grasp (at every handoff pose)");
      } else {
        exchangeable.push_back(f);
      }
    }
    for (int h = 0; h < params_.handoff_samples && !exchangeable.empty(); ++h) {
      if (search.out_of_time() || no_hand_goes_lower()) return conclude();
      ++search.stats.handoffs_tried;
      const Eigen::Isometry3d T_handoff = handoff.sample_pose(h, p, placements);
      ObjectState held_left;
      held_left.geometry = carry;
      held_left.attached_arm = kLeft;
      held_left.pose = p.T_tool_object;
      const Eigen::Isometry3d T_left_tool = T_handoff * p.T_tool_object.inverse();
      if (!search.bears(kLeft, T_left_tool, p.T_tool_object)) {
        search.reject("handoff: the seal cannot bear the object at the handoff pose");
        continue;
      }
      const auto left_solutions = search.ik(kLeft, T_left_tool, &p.q_lift);
      if (left_solutions.empty()) search.reject("handoff: no IK for the cup at the handoff pose");
      for (const auto& q_lh : left_solutions) {
        if (search.out_of_time()) return conclude();
        if (!search.state_free({q_lh, q_right}, held_left)) {
          search.reject("handoff: the cup's arm or the object collides at the handoff pose");
          continue;
        }
        bool left_reaches = false;
        std::vector<Eigen::VectorXd> to_handoff;
        int fingers_tried = 0;
        for (const Grasp* f : exchangeable) {
          if (search.out_of_time()) return conclude();
          if (fingers_tried == params_.max_finger_grasps) break;
          if (hand_cannot_go_lower(f)) {
            search.reject("handoff: the hand cannot let go lower than a solution found");
            continue;
          }
          const Eigen::Isometry3d T_right_tool = T_handoff * f->T_object_tool;
          if (!search.bears(kRight, T_right_tool, f->T_object_tool.inverse())) {
            search.reject("handoff: the grip cannot bear the object");
            continue;
          }
          ++fingers_tried;
          const auto right_solutions = search.ik(kRight, T_right_tool, &q_right);
          if (right_solutions.empty()) search.reject("handoff: no IK for the hand at the grasp");
          for (const auto& q_rh : right_solutions) {
            if (search.out_of_time()) return conclude();
            const auto exchange = handoff.exchange(T_handoff, p.T_tool_object, q_lh, q_rh, *f);
            if (!exchange) continue;
            std::vector<Action> tail;
            const Placement* placed = nullptr;
            double height = 0.0;
            for (const auto& placement : placements) {
              if (search.out_of_time()) return conclude();
              tail.clear();
              if (place(kRight, q_rh, exchange->left_retreat.back(), exchange->T_right_tool_object,
                        placement, tail, bar(), &height)) {
                placed = &placement;
                break;
              }
            }
            if (placed == nullptr) continue;
            // Motions to the handoff, found last (roadmap queries are the expensive part).
            if (!left_reaches) {
              to_handoff =
                  search.roadmap_path(kLeft, p.q_lift, q_lh, {p.q_lift, q_right}, held_left);
              left_reaches = true;
            }
            if (!to_handoff.empty() && !search.bears_along(kLeft, to_handoff, p.T_tool_object)) {
              search.reject("handoff: the seal cannot bear the object on the way");
              to_handoff.clear();
            }
            if (to_handoff.empty()) break;
            auto right_to = search.roadmap_path(kRight, q_right, exchange->right_approach.front(),
                                                {q_lh, q_right}, held_left);
            if (right_to.empty()) continue;
            Plan plan;
            plan.mode = "hoff-place";
            plan.placement = *placed;
            plan.actions = p.actions;
            auto& acts = plan.actions;
            acts.push_back(detail::move(kLeft, "to_handoff", to_handoff, true));
            acts.push_back(detail::move(kRight, "to_prehandoff", right_to, false));
            acts.push_back(detail::move(kRight, "approach", exchange->right_approach, false,
                                        detail::approach_contact(kRight, f->gripper)));
            acts.push_back(detail::event(ActionType::kHandoff, kRight, "handoff", *f));
            acts.push_back(
                detail::move(kLeft, "retreat", exchange->left_retreat, false, 1u << kLeft));
            acts.insert(acts.end(), tail.begin(), tail.end());
            plan.vacuum_grasp = *g;
            plan.finger_grasp = *f;
            plan.T_left_tool_object = p.T_tool_object;
            plan.T_right_tool_object = exchange->T_right_tool_object;
            if (offer(std::move(plan), height)) return finish(PlanStatus::kSolved);
          }
        }
      }
    }
  }
  return by_hand_or_conclude();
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
  detail::Search search(robot_, *world_, roadmaps_, params_);
  PlanResult result;
  const auto finish = [&](PlanStatus status) { return search.finish(result, status); };
  ObjectState carried;
  carried.geometry = object.conservative;
  carried.attached_arm = arm;
  carried.pose = robot_.tip_pose(arm, scene[arm]).inverse() * object.T_world_object;
  search.load = object.load;
  const Eigen::Isometry3d T_tool_goal = T_world_object_goal * carried.pose.inverse();
  if (!search.bears(arm, T_tool_goal, carried.pose)) {
    search.reject("view: the grasp cannot bear the object at the viewpoint");
    return finish(PlanStatus::kNoSolution);
  }
  const auto solutions = search.ik(arm, T_tool_goal, &scene[arm]);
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
    if (!search.bears_along(arm, path, carried.pose)) {
      search.reject("view: the grasp cannot bear the object on the way");
      continue;
    }
    result.plan.mode = "view";
    result.plan.actions.push_back(detail::move(arm, "to_view", path, true));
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
