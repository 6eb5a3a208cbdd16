#pragma once
/// In-hand pose tracking of the held object (Sec. V, "Shape and Pose Tracking"). Each frame:
/// segment the object as the points inside a region of interest fixed in the holding tool's frame,
/// minus the points explained by the robot's own geometry; then update the pose in three steps:
/// (1) move the previous segment by the tool's motion ΔE to predict the current one, (2) ICP from
/// the prediction to the observed segment gives ΔP = ΔP_ICP · ΔE, (3) ICP with a strict
/// correspondence threshold between the observed segment and the object model at the predicted
/// pose refines the pose and limits drift.

#include <Eigen/Geometry>
#include <cstddef>
#include <memory>

#include "cplace/types.h"

namespace cplace {

/// Settings of the tracker. Lengths in metres.
struct TrackerParams {
  /// Region of interest: an axis-aligned box in the holding tool's frame.
  Eigen::Vector3d roi_min = Eigen::Vector3d(-0.25, -0.25, -0.10);
  Eigen::Vector3d roi_max = Eigen::Vector3d(0.25, 0.25, 0.40);
  /// Scene points closer than this to a point of the robot's own geometry are not the object.
  double robot_clearance = 0.008;
  /// Leaf size of the voxel-grid filter applied to segments before registration (0: none).
  double downsample_leaf = 0.005;
  /// Step 2: maximum correspondence distance of the frame-to-frame ICP.
  double frame_icp_max_distance = 0.02;
  /// Step 3: the strict maximum correspondence distance of the model-to-segment refinement.
  double refine_icp_max_distance = 0.006;
  /// Iteration cap of each ICP run.
  int icp_max_iterations = 30;
  /// Point-to-plane ICP's prior on the motion of each run (both steps): a step pays this many
  /// times the correspondences' count times its squared motion from where the run started (a
  /// rotation weighed by the segment's spread), so directions the segment leaves unconstrained
  /// (sliding along a lone face) stay at the prediction; a direction that constrains with
  /// strength e per point keeps e / (e + icp_damping) of its motion. 0: PCL's undamped step.
  double icp_damping = 0.02;
  /// Point-to-plane (true) or point-to-point (false) error in both ICP steps. Point-to-plane is
  /// the default: in benchmarks/bench_tracker.py point-to-point lets a box slide along its faces
  /// (70 mm of drift against 1.6 mm) and is no faster.
  bool point_to_plane = true;
  /// Fewer segment points than this (after filtering) and the frame cannot be tracked.
  int min_segment_points = 30;
  /// Fitness (fraction of segment points within refine_icp_max_distance of the model after the
  /// refinement) below which the object is lost. While S is incomplete, faces never seen before
  /// can be half of the segment of a good fit.
  double min_fitness = 0.3;
  /// Inlier RMSE above which the object is lost.
  double max_inlier_rmse = 0.004;
  /// A registration that moves the object farther than this from the gripper's prediction in one
  /// frame is implausible for a held object (a wrong fit, e.g. a flipped face): the frame is lost.
  double max_jump_translation = 0.02;
  double max_jump_rotation = 0.2617993877991494;  // 15°, radians

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
};

/// The outcome of one frame.
struct TrackingResult {
  /// The tracked object pose (object frame to world). When `lost`, the rigid-grasp prediction
  /// (previous pose moved with the tool), not to be trusted for risky actions.
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  /// Fraction of segment points within the strict threshold of the model (0 when untracked).
  double fitness = 0.0;
  /// RMSE of those inliers, metres (0 when untracked).
  double inlier_rmse = 0.0;
  /// Points in the segment used (after region of interest, robot removal and downsampling).
  std::size_t segment_points = 0;
  /// True when the fit is below the thresholds: the pose is not trusted.
  bool lost = true;
};

/// Tracks one held object over a stream of frames. Not thread-safe; one tracker per object.
class Tracker {
 public:
  /// `model_points`: the object model's surface in the object frame (for example the boundary
  /// voxels of S ∪ U); `T_world_object` and `T_world_tool`: the poses at the first frame.
  Tracker(const TrackerParams& params, const Eigen::Ref<const Points>& model_points,
          const Eigen::Isometry3d& T_world_object, const Eigen::Isometry3d& T_world_tool);
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;

  /// Replaces the model (after a view update improved it); the pose is kept.
  void set_model_points(const Eigen::Ref<const Points>& model_points);
  /// Re-initialises the pose, e.g. after re-grasping (handoff).
  void reset(const Eigen::Isometry3d& T_world_object, const Eigen::Isometry3d& T_world_tool);

  /// The segment of `scene_points` (world frame) that belongs to the held object, given the tool
  /// pose and, optionally, points sampled on the robot's own geometry (world frame).
  Points segment(const Eigen::Ref<const Points>& scene_points,
                 const Eigen::Isometry3d& T_world_tool, const Points* robot_points = nullptr) const;

  /// Processes one frame: `scene_points` (world frame; the caller may restrict them to the target
  /// mask), the tool pose at the frame, and optionally robot geometry points to exclude.
  TrackingResult track(const Eigen::Ref<const Points>& scene_points,
                       const Eigen::Isometry3d& T_world_tool, const Points* robot_points = nullptr);

  /// How well the frame's segment fits the model with the object at `T_world_object` (a
  /// hypothesis, e.g. the gripper's prediction), by the measure `track` judges its own fit with:
  /// the fitness and inlier RMSE of the segment (region of interest, robot removal, downsampling
  /// as in `track`) at the strict threshold `refine_icp_max_distance`, without registration.
  /// `lost` by the same thresholds as `track`'s (there is no jump to judge). The tracker's state is
  /// unchanged. Comparing it with `track`'s result on the same frame says whether the fit moved
  /// the object to where the frame shows it (a slip) or only slid along what the segment cannot
  /// constrain (the fitness hardly changes).
  TrackingResult evaluate(const Eigen::Ref<const Points>& scene_points,
                          const Eigen::Isometry3d& T_world_tool,
                          const Eigen::Isometry3d& T_world_object,
                          const Points* robot_points = nullptr) const;

  const TrackerParams& params() const;
  /// The current pose estimate.
  const Eigen::Isometry3d& T_world_object() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cplace
