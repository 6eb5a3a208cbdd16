#include <algorithm>

#include "task_search.h"

namespace cplace::detail {

PickStage::PickStage(Search& search, const PlanningObject& object, const Eigen::VectorXd& q_left,
                     const Eigen::VectorXd& q_right)
    : search_(search), object_(object), q_left_(q_left), q_right_(q_right) {
  standing_.geometry = object.conservative;
  standing_.pose = object.T_world_object;
  // Lift-off: straight up until the lowest voxel of S ∪ U (whose rotated voxels may reach a few
  // millimetres into the table, with the sensor's noise) is support_clearance above the table.
  lift_off_ = std::max(0.0, search.table_top(object.T_world_object.translation()) -
                                search.lowest_point(object.conservative, object.T_world_object)) +
              search.params.support_clearance;
}

std::optional<Pick> PickStage::operator()(const Grasp& g) const {
  // The vacuum's grasps are the left arm's, the hand's the right arm's.
  const int arm = g.gripper == GripperKind::kVacuum ? kLeft : kRight;
  const Eigen::VectorXd& q_arm = arm == kLeft ? q_left_ : q_right_;
  const std::vector<Eigen::VectorXd> scene0{q_left_, q_right_};
  const Eigen::Isometry3d T_grasp = object_.T_world_object * g.T_object_tool;
  // The lift keeps the grasp's orientation: the seal (or the grip) bears the object there or
  // nowhere.
  if (!search_.bears(arm, T_grasp, g.T_object_tool.inverse())) {
    search_.reject(arm == kLeft ? "pick: the seal cannot bear the object"
                                : "pick: the grip cannot bear the object");
    return std::nullopt;
  }
  ObjectState touching = standing_;
  touching.gripper_contact_arms = approach_contact(arm, g.gripper);
  const auto solutions = search_.ik(arm, T_grasp, &q_arm);
  if (solutions.empty()) search_.reject("pick: no IK at the grasp");
  for (const auto& q_grasp : solutions) {
    if (search_.out_of_time()) return std::nullopt;
    std::vector<Eigen::VectorXd> at_grasp = scene0;
    at_grasp[arm] = q_grasp;
    if (!search_.grasp_free(at_grasp, touching, arm, "pick")) continue;
    auto back = search_.cartesian_line(arm, q_grasp,
                                       along_tool_z(T_grasp, -search_.params.approach_distance));
    if (back.empty()) {
      search_.reject("pick: no straight approach");
      continue;
    }
    std::reverse(back.begin(), back.end());
    if (!search_.path_free(arm, back, scene0, touching)) {
      search_.reject("pick: approach collides");
      continue;
    }
    ObjectState held;
    held.geometry = object_.conservative;
    held.attached_arm = arm;
    held.pose = search_.robot.tip_pose(arm, q_grasp).inverse() * object_.T_world_object;
    held.check_environment = false;
    auto off = search_.cartesian_line(arm, q_grasp, raised(T_grasp, lift_off_));
    if (off.empty() || !search_.path_free(arm, off, scene0, held)) {
      search_.reject(off.empty() ? "pick: no straight lift-off" : "pick: lift-off collides");
      continue;
    }
    held.check_environment = true;
    auto lift = search_.cartesian_line(
        arm, off.back(),
        raised(T_grasp,
               std::max(search_.params.lift_height, lift_off_ + search_.params.support_clearance)));
    if (lift.empty()) {
      search_.reject("pick: no straight lift");
      continue;
    }
    if (!search_.path_free(arm, lift, scene0, held)) {
      search_.reject("pick: lift collides");
      continue;
    }
    auto to_pregrasp = search_.roadmap_path(arm, q_arm, back.front(), scene0, standing_);
    if (to_pregrasp.empty()) {
      search_.reject("pick: no roadmap path to the pre-grasp");
      continue;
    }
    Pick p;
    p.arm = arm;
    p.actions.push_back(move(arm, "to_pregrasp", to_pregrasp, false));
    p.actions.push_back(move(arm, "approach", back, false, touching.gripper_contact_arms));
    p.actions.push_back(event(ActionType::kAttach, arm, "attach", g));
    p.actions.push_back(move(arm, "lift_off", off, true, 0, false));
    p.actions.push_back(move(arm, "lift", lift, true));
    p.q_lift = lift.back();
    p.T_tool_object = held.pose;
    return p;
  }
  return std::nullopt;
}

}  // namespace cplace::detail
