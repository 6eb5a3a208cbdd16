#include <algorithm>
#include <cmath>

#include "task_search.h"

namespace cplace::detail {

HandoffStage::HandoffStage(Search& search, CollisionGeometryPtr carried,
                           const Eigen::VectorXd& q_right)
    : search_(search), carried_(std::move(carried)), q_right_home_(q_right) {}

Eigen::Isometry3d HandoffStage::sample_pose(int h, const Pick& pick,
                                            const std::vector<Placement>& placements) const {
  const PlannerParams& params = search_.params;
  Eigen::Isometry3d T_handoff = Eigen::Isometry3d::Identity();
  if (h % 4 == 3 || placements.empty()) {
    Eigen::Vector4d quat;
    std::normal_distribution<double> normal;
    for (int k = 0; k < 4; ++k) quat[k] = normal(search_.rng);
    T_handoff.linear() =
        Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]).normalized().toRotationMatrix();
  } else {
    const Placement& target = placements[(h / 4) % placements.size()];
    const Eigen::Quaterniond lifted(
        (search_.robot.tip_pose(kLeft, pick.q_lift) * pick.T_tool_object).linear());
    const Eigen::Quaterniond placed(target.T_world_object.linear());
    const double share = h % 4 == 0 ? 1.0 : h % 4 == 1 ? 0.5 : 0.0;
    std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
    T_handoff.linear() = (Eigen::AngleAxisd(yaw(search_.rng), Eigen::Vector3d::UnitZ()) *
                          lifted.slerp(share, placed))
                             .toRotationMatrix();
  }
  for (int k = 0; k < 3; ++k) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    T_handoff.translation()[k] =
        params.handoff_centre[k] + params.handoff_half_extent[k] * u(search_.rng);
  }
  return T_handoff;
}

std::optional<Exchange> HandoffStage::exchange(const Eigen::Isometry3d& T_handoff,
                                               const Eigen::Isometry3d& T_left_tool_object,
                                               const Eigen::VectorXd& q_left,
                                               const Eigen::VectorXd& q_right,
                                               const Grasp& finger) const {
  const PlannerParams& params = search_.params;
  ObjectState both;
  both.geometry = carried_;
  both.attached_arm = kLeft;
  both.pose = T_left_tool_object;
  // The open hand at the grasp and along its approach clears S ∪ U: it closes only once there.
  both.gripper_contact_arms = approach_contact(kRight, finger.gripper);
  if (!search_.grasp_free({q_left, q_right}, both, kRight, "handoff")) return std::nullopt;
  const Eigen::Isometry3d T_right_tool = T_handoff * finger.T_object_tool;
  Exchange out;
  out.right_approach = search_.cartesian_line(
      kRight, q_right, along_tool_z(T_right_tool, -params.approach_distance));
  if (out.right_approach.empty()) {
    search_.reject("handoff: no straight approach");
    return std::nullopt;
  }
  std::reverse(out.right_approach.begin(), out.right_approach.end());
  if (!search_.path_free(kRight, out.right_approach, {q_left, q_right_home_}, both)) {
    search_.reject("handoff: approach collides");
    return std::nullopt;
  }
  // The left arm lets go and backs off while the right arm holds the object.
  out.T_right_tool_object = search_.robot.tip_pose(kRight, q_right).inverse() * T_handoff;
  ObjectState leaving;
  leaving.geometry = carried_;
  leaving.attached_arm = kRight;
  leaving.pose = out.T_right_tool_object;
  leaving.gripper_contact_arms = 1u << kLeft;
  const Eigen::Isometry3d T_left_tool = T_handoff * T_left_tool_object.inverse();
  out.left_retreat =
      search_.cartesian_line(kLeft, q_left, along_tool_z(T_left_tool, -params.approach_distance));
  if (out.left_retreat.empty()) {
    search_.reject("handoff: no straight retreat of the cup");
    return std::nullopt;
  }
  if (!search_.path_free(kLeft, out.left_retreat, {q_left, q_right}, leaving)) {
    search_.reject("handoff: the cup's retreat collides");
    return std::nullopt;
  }
  return out;
}

}  // namespace cplace::detail
