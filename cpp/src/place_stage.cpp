#include <algorithm>
#include <cmath>
#include <limits>

#include "task_search.h"

namespace cplace::detail {

PlaceStage::PlaceStage(Search& search, CollisionGeometryPtr carried, CollisionGeometryPtr observed)
    : search_(search), carried_(std::move(carried)), observed_(std::move(observed)) {
  if (!observed_) observed_ = carried_;
}

PlaceStage::Descent PlaceStage::descent(const Eigen::Isometry3d& T_tool_object,
                                        const Placement& placement) const {
  Descent d;
  // The descent's deepest end: the object `release_height` above where it rests, on the
  // receptacle's floor (the placement is the receptacle's centre, the paper's B_place).
  const Eigen::Isometry3d T_rest = raised(placement.T_world_object, -placement.floor_clearance);
  d.T_tool_release = raised(T_rest, search_.params.release_height) * T_tool_object.inverse();
  const double raise = search_.preplace_raise(placement, carried_) + placement.floor_clearance;
  d.T_tool_preplace = raised(d.T_tool_release, raise - search_.params.release_height);
  d.table_top = search_.table_top(placement.T_world_object.translation());
  d.floor = search_.lowest_point(carried_, T_rest);
  return d;
}

ObjectState PlaceStage::held(int arm, const Eigen::Isometry3d& T_tool_object) const {
  ObjectState held;
  held.geometry = carried_;
  held.attached_arm = arm;
  held.pose = T_tool_object;
  return held;
}

double PlaceStage::bound(int arm, const Eigen::Isometry3d& T_tool_object, const Descent& d,
                         bool bisect, const char** why) const {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  const std::size_t free = search_.tip_free_prefix(arm, d.T_tool_preplace, d.T_tool_release,
                                                   held(arm, T_tool_object), bisect);
  if (free == 0) {
    *why = "place: collision at the pre-place pose";
    return kNone;
  }
  const double lowest = search_.lowest_point(
      carried_, search_.line_pose(d.T_tool_preplace, d.T_tool_release, free - 1) * T_tool_object);
  const bool blocked = free <= search_.line_steps(d.T_tool_preplace, d.T_tool_release);
  if (blocked && lowest > d.table_top - search_.params.insertion_depth) {
    *why = "place: insertion blocked above the opening";
    return kNone;
  }
  return lowest - d.floor;
}

double PlaceStage::release_bound(int arm, const Eigen::Isometry3d& T_tool_object,
                                 const Placement& placement) const {
  const char* why = nullptr;
  return bound(arm, T_tool_object, descent(T_tool_object, placement), true, &why);
}

const char* PlaceStage::unreachable(int arm, const Eigen::Isometry3d& T_tool_object,
                                    const Placement& placement) const {
  const Descent d = descent(T_tool_object, placement);
  if (!search_.bears(arm, d.T_tool_preplace, T_tool_object)) {
    return "place: the grasp cannot bear the object at the placement";
  }
  const char* why = nullptr;
  bound(arm, T_tool_object, d, false, &why);
  return why;
}

bool PlaceStage::falls_clear(const std::vector<Eigen::VectorXd>& scene, const ObjectState& released,
                             double height, ObjectState& landed) const {
  landed = released;
  // On its way down it may graze the receptacle's walls (the judge's business, not the
  // robot's): only the robot is checked against it.
  landed.check_environment = false;
  const double step = search_.params.cartesian_step;
  const int steps = height > 0.0 ? static_cast<int>(std::ceil(height / step - 1e-9)) : 0;
  for (int k = 1; k <= steps; ++k) {
    landed.pose = released.pose;
    landed.pose.translation().z() -= std::min(height, k * step);
    if (!search_.state_free(scene, landed)) return false;
  }
  return true;
}

bool PlaceStage::operator()(int arm, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_other,
                            const Eigen::Isometry3d& T_tool_object, const Placement& placement,
                            std::vector<Action>& out, double max_release_height,
                            double* release_height) const {
  ++search_.stats.placements_tried;
  const ObjectState held = this->held(arm, T_tool_object);
  std::vector<Eigen::VectorXd> scene = arm == kLeft ? std::vector<Eigen::VectorXd>{q_from, q_other}
                                                    : std::vector<Eigen::VectorXd>{q_other, q_from};
  const Descent d = descent(T_tool_object, placement);
  const Eigen::Isometry3d& T_tool_release = d.T_tool_release;
  const Eigen::Isometry3d& T_tool_preplace = d.T_tool_preplace;
  // The insertion keeps the orientation of the pre-place pose.
  if (!search_.bears(arm, T_tool_preplace, T_tool_object)) {
    search_.reject("place: the grasp cannot bear the object at the placement");
    return false;
  }
  // Before any inverse kinematics: the tool and the object alone (their poses follow from the
  // tool's) bound how deep the insertion goes; the rest of the arm can only stop it higher. The
  // same rejections as below, from the same line's poses: the bound changes no verdict (up to the
  // inverse kinematics' tolerance on those poses), it only spares the IK of hopeless candidates.
  {
    const char* why = nullptr;
    const double lowest = bound(arm, T_tool_object, d, false, &why);
    if (why != nullptr) {
      search_.reject(why);
      return false;
    }
    if (lowest > max_release_height) {
      search_.reject("place: released higher than a solution found");
      return false;
    }
  }
  const auto solutions = search_.ik(arm, T_tool_preplace, &q_from);
  if (solutions.empty()) search_.reject("place: no IK at the pre-place pose");
  for (const auto& q_pre : solutions) {
    if (search_.out_of_time()) return false;
    scene[arm] = q_pre;
    if (!search_.state_free(scene, held)) {
      search_.reject("place: collision at the pre-place pose");
      continue;
    }
    // Down as far as the arm follows the line (the paper: until a joint limit) and fits through
    // the opening; released there, the object drops the rest of the way, which it may only do
    // once it is inside the opening.
    auto insert = search_.cartesian_line(arm, q_pre, T_tool_release, true);
    if (insert.size() < 2) {
      search_.reject("place: no straight insertion");
      continue;
    }
    const bool whole =
        (search_.robot.tip_pose(arm, insert.back()).translation() - T_tool_release.translation())
            .norm() < 0.5 * search_.params.cartesian_step;
    const std::size_t free = search_.free_prefix(arm, insert, scene, held);
    const bool blocked = free < insert.size();
    if (blocked || !whole) {
      const auto back_off = static_cast<std::size_t>(
          std::ceil(search_.params.insertion_clearance / search_.params.cartesian_step - 1e-9));
      if (blocked) insert.resize(free > back_off ? free - back_off : 0);
      const bool deep_enough =
          insert.size() >= 2 &&
          search_.lowest_point(carried_,
                               search_.robot.tip_pose(arm, insert.back()) * T_tool_object) <=
              d.table_top - search_.params.insertion_depth;
      if (!deep_enough) {
        search_.reject(blocked ? "place: insertion blocked above the opening"
                               : "place: the arm cannot follow the insertion into the opening");
        continue;
      }
    }
    ObjectState released;
    released.geometry = carried_;
    released.pose = search_.robot.tip_pose(arm, insert.back()) * T_tool_object;
    // The drop after the release: the object's lowest point above where it comes to rest.
    const double height = search_.lowest_point(carried_, released.pose) - d.floor;
    if (height > max_release_height) {
      search_.reject("place: released higher than a solution found");
      continue;
    }
    released.gripper_contact_arms = 1u << arm;
    // Released, the object falls past the gripper before the retreat has begun: a cup tilted in
    // a hollow of the object let it fall against the vacuum tool's shaft (the development set's
    // blob_010: 1 cm of fall over S ∪ U, 3 cm in truth, 8 mm across the shaft). The true object
    // holds S, so it falls at most as far as S's lowest point lies above the floor; the retreat
    // then leaves it where it landed.
    scene[arm] = insert.back();
    const double longest_fall =
        std::max(height, search_.lowest_point(observed_, released.pose) - d.floor);
    ObjectState landed;
    if (!falls_clear(scene, released, longest_fall, landed)) {
      search_.reject("place: the object would fall against the gripper");
      continue;
    }
    auto retreat = search_.cartesian_line(arm, insert.back(),
                                          along_tool_z(search_.robot.tip_pose(arm, insert.back()),
                                                       -search_.params.approach_distance));
    if (retreat.empty() || !search_.path_free(arm, retreat, scene, released) ||
        !search_.path_free(arm, retreat, scene, landed)) {
      search_.reject("place: retreat fails");
      continue;
    }
    scene[arm] = q_from;
    auto transfer = search_.roadmap_path(arm, q_from, q_pre, scene, held);
    if (transfer.empty()) {
      search_.reject("place: no roadmap path to the pre-place pose");
      continue;
    }
    if (!search_.bears_along(arm, transfer, T_tool_object)) {
      search_.reject("place: the grasp cannot bear the object on the way");
      continue;
    }
    out.push_back(move(arm, "transfer", transfer, true));
    out.push_back(move(arm, "insert", insert, true, 0, true, ActionType::kInsert));
    out.push_back(event(ActionType::kDetach, arm, "release"));
    out.push_back(move(arm, "retreat", retreat, false, 1u << arm));
    if (release_height != nullptr) *release_height = height;
    return true;
  }
  return false;
}

}  // namespace cplace::detail
