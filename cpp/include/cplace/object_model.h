#pragma once
/// The object representation of Sec. IV of the paper: two disjoint sets of voxels in the object's
/// own frame, observed S (occupied, on the observed surface) and unobserved U (not yet seen,
/// possibly object). S ∪ U is the conservative estimate of the object, S the optimistic one;
/// everything else within max_dim of the origin is known to be empty.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cplace/camera.h"
#include "cplace/types.h"
#include "cplace/voxel_set.h"

namespace fcl {
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace cplace {

/// Parameters of the voxel model. Lengths are in metres.
struct ObjectModelParams {
  /// Edge length of a voxel. At 5 mm the box around S ∪ U of a fully sensed object grows past the
  /// opening's 2 cm tolerance (a sugar box's B_O: 6.3 cm against a 5.9 cm opening).
  double resolution = 0.004;
  /// D_max: voxels whose centre is at least this far from the origin are never part of the model.
  double max_dim = 0.30;
  /// δc: a point of a new view within this distance of an S voxel centre is already known; else
  /// the nearest U voxel centre within it moves to S. 0 selects one voxel (`resolution`).
  double correspondence_threshold = 0.0;
  /// A voxel belongs to U only if its centre is at least this far above the table plane (so the
  /// table's own surface does not become part of the object). Keep it below resolution / 2.
  double table_margin = 0.002;
  /// A voxel is carved (known empty) only if its centre lies at least this far (along the optical
  /// axis) in front of the depth measured at its pixel; absorbs sensor noise.
  double depth_margin = 0.002;
  /// A voxel is carved only if it lies in front of the depth of every target (mask) pixel within
  /// this many pixels (a square) of the pixel its centre projects to, and none of those pixels is
  /// invalid or an occluder. 0 uses that pixel alone; 1 (the default) dilates the target's
  /// silhouette by a pixel, so that voxels inside thin parts whose pixel rays graze past them onto
  /// the background are not carved (depth is sampled only at pixel centres).
  int carve_footprint = 1;
  /// A pixel without a return (a sensor drop-out, typically at a depth discontinuity) carves in
  /// front of the nearest valid depth within this many pixels (a square), less one voxel of slack
  /// for the unseen surface's slope; 0, or no valid depth around it, and it never carves. Without
  /// it every ray through a drop-out along the object's silhouette stays unobserved, a curtain of
  /// U from the silhouette to the camera.
  int dropout_fill = 2;
  /// The first view's table: a valid pixel outside the target and the occluders whose point lies
  /// within this height of the known table plane sees the table, and carves along each voxel
  /// centre's own ray down to the plane itself rather than to the pixel's noisy depth. Without it
  /// the sensor's noise and the pixel's slope across the table leave a layer of U on the table
  /// around the object. Set it to about three standard deviations of the sensor's height noise at
  /// the table (the simulated Azure Kinect: 2 mm of depth noise at 1 m, 4 mm at 1.5 m, and 1 mm
  /// quantisation). 0: the table's pixels carve like any other.
  double table_band = 0.01;
  /// Remove the U voxels that are not 26-connected to S through S ∪ U, after every view: a single
  /// connected object cannot contain them (drop-outs and noise leave such islands far from it).
  bool keep_connected = true;

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
  /// δc in metres (correspondence_threshold, or resolution when that is 0).
  double effective_correspondence_threshold() const {
    return correspondence_threshold > 0.0 ? correspondence_threshold : resolution;
  }
};

/// Which frame points and boxes are expressed in.
enum class Frame { kObject, kWorld };

/// Parses "object" or "world"; throws std::invalid_argument naming `argument` otherwise.
Frame frame_from_string(const std::string& name, const std::string& argument = "frame");

/// An oriented box: `pose` maps box coordinates to the frame it is expressed in; the box spans
/// ±extents/2 along its own axes.
struct OrientedBox {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();  ///< full side lengths, sorted descending

  double volume() const { return extents.prod(); }
  /// True when `point` (in the box's frame of expression) lies inside the box grown by `tolerance`.
  bool contains(const Eigen::Vector3d& point, double tolerance = 0.0) const;
};

/// What an update did with the points of the new view and with U.
struct ViewUpdateStats {
  std::size_t points = 0;            ///< masked points with a valid depth
  std::size_t already_observed = 0;  ///< points within δc of an S voxel
  std::size_t newly_observed = 0;    ///< U voxels moved to S
  std::size_t unmatched = 0;         ///< points near neither S nor U (in known-empty space)
  std::size_t carved = 0;            ///< U voxels the depth image showed to be empty
  std::size_t disconnected = 0;      ///< U voxels removed as not connected to S (keep_connected)
};

/// The voxel model of one unknown object (Sec. IV). Voxel (i, j, k) spans [i, i + 1) · resolution
/// along x of the object frame (likewise y, z), so its centre is (i + ½, j + ½, k + ½) ·
/// resolution.
class ObjectModel {
 public:
  /// Builds the model from a first view. `mask` marks the target's pixels; `occluder_mask`
  /// (optional) marks pixels that must never carve (a robot or gripper in front of the object).
  /// `table_height` is the world z of the support plane (world z is up). The origin is the centroid
  /// of the masked points and the frame's rotation is the camera's. S holds the voxels of the
  /// masked points; U every other voxel within max_dim of the origin and above the table whose
  /// centre projects outside the image, onto an invalid or occluder pixel, or not in front of the
  /// measured depth (of the table plane itself where the pixel sees the table, see table_band),
  /// and, with keep_connected, that is connected to S through S ∪ U. Throws std::invalid_argument
  /// naming the bad argument: an empty mask, shapes that differ, no valid depth, a pose that is not
  /// rigid, a table above every masked point.
  static ObjectModel from_view(const CameraIntrinsics& intrinsics,
                               const Eigen::Ref<const DepthImage>& depth, const MaskImage& mask,
                               const Eigen::Isometry3d& T_world_camera, double table_height,
                               const ObjectModelParams& params = {},
                               const MaskImage* occluder_mask = nullptr);

  /// Updates S and U with a new view in which the object is at `T_world_object` (from tracking or
  /// from the gripper), which becomes the model's pose. Each masked point within δc of S is known;
  /// otherwise the nearest U voxel within δc moves to S. Then every U voxel that the new depth
  /// image shows to be empty is removed; occluder pixels never carve; with keep_connected, so is
  /// every U voxel no longer connected to S. S ∪ U never grows.
  ViewUpdateStats update(const CameraIntrinsics& intrinsics,
                         const Eigen::Ref<const DepthImage>& depth, const MaskImage& mask,
                         const Eigen::Isometry3d& T_world_camera,
                         const Eigen::Isometry3d& T_world_object,
                         const MaskImage* occluder_mask = nullptr);

  const ObjectModelParams& params() const { return params_; }
  double resolution() const { return params_.resolution; }
  /// Object frame to world frame.
  const Eigen::Isometry3d& T_world_object() const { return T_world_object_; }
  /// Moves the model (e.g. to a tracked pose) without changing S or U.
  void set_T_world_object(const Eigen::Isometry3d& T_world_object);

  /// S: observed, occupied voxels (the optimistic estimate).
  const VoxelSet& observed() const { return observed_; }
  /// U: unobserved voxels that may belong to the object.
  const VoxelSet& unobserved() const { return unobserved_; }
  std::size_t num_observed() const { return observed_.size(); }
  std::size_t num_unobserved() const { return unobserved_.size(); }
  /// |S ∪ U| (S and U are disjoint).
  std::size_t num_conservative() const { return observed_.size() + unobserved_.size(); }

  /// The key of the voxel holding `point_object` (object frame).
  VoxelKey key_of(const Eigen::Vector3d& point_object) const;
  /// The centre of voxel `key` in the object frame.
  Eigen::Vector3d centre_of(const VoxelKey& key) const {
    return (key.cast<double>().array() + 0.5).matrix() * params_.resolution;
  }
  bool is_observed(const VoxelKey& key) const { return observed_.contains(pack_voxel_key(key)); }
  bool is_unobserved(const VoxelKey& key) const {
    return unobserved_.contains(pack_voxel_key(key));
  }

  /// Voxel centres of S, of U, and of S ∪ U (S first), N×3, in the object or world frame.
  Points observed_points(Frame frame = Frame::kObject) const;
  Points unobserved_points(Frame frame = Frame::kObject) const;
  Points conservative_points(Frame frame = Frame::kObject) const;
  /// The cloud to register new segments against (tracking, Sec. V): centres of the voxels of S ∪ U
  /// that have an empty face neighbour, i.e. the boundary of the conservative estimate.
  Points surface_points(Frame frame = Frame::kObject) const;

  /// Minimum-volume box enclosing the voxel cubes of S ∪ U (conservative) or the voxel centres
  /// of S (optimistic: within half a voxel of observed surface points), in the object or world
  /// frame. Throws std::invalid_argument when the chosen set is empty.
  OrientedBox enclosing_box(bool conservative = true, Frame frame = Frame::kObject) const;
  /// The same set's box upright on the table of the first view: one axis along the table's normal
  /// as the first view saw it (support_normal()), the smallest rectangle across it. A second B_O
  /// for placements: an object resting on a face is boxed along it, where the minimum-volume box
  /// of a partial view can come out slanted (the top and a sliver of the sides of a standing box).
  OrientedBox upright_box(bool conservative = true, Frame frame = Frame::kObject) const;
  /// The table's normal (world up) at the first view, in the object frame: the object rested on
  /// the table then, so it is the normal of the face it rested on.
  const Eigen::Vector3d& support_normal() const { return support_normal_; }

  /// Collision geometry of the voxel cubes of S ∪ U (conservative) or of S, in the object frame:
  /// an fcl::OcTree built with OctoMap at the model's resolution, every voxel occupied (see
  /// object_model.cpp for why an octree rather than a BVH of boxes). Built anew on each call.
  std::shared_ptr<fcl::CollisionGeometry<double>> collision_geometry(
      bool conservative = true) const;

 private:
  ObjectModel(const ObjectModelParams& params, const Eigen::Isometry3d& T_world_object);
  Points centres(const std::vector<const VoxelSet*>& sets, Frame frame) const;
  /// Centres of the voxels of S (∪ U) that can be vertices of the set's convex hull.
  Points hull_candidates(bool conservative) const;
  /// Erases the U voxels not 26-connected to S through S ∪ U; returns how many.
  std::size_t remove_disconnected();

  ObjectModelParams params_;
  Eigen::Isometry3d T_world_object_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d support_normal_ = Eigen::Vector3d::UnitZ();
  VoxelSet observed_;
  VoxelSet unobserved_;
};

/// Next-best-view scores (Sec. IV): for each candidate object pose in the camera frame, renders
/// the voxel cubes of S into a z-buffer and counts the U voxels whose centre projects inside the
/// image and in front of the rendered S depth (at every pixel within the model's carve_footprint,
/// as the update carves). The best view has the largest score. Throws std::invalid_argument when a
/// candidate is not a rigid transform.
///
/// `occluder_depth`, when not empty, holds one depth image per candidate (intrinsics.height ×
/// intrinsics.width, metres along the optical axis; 0 or not finite where nothing is drawn, and
/// an empty image for none): what else stands between the camera and the object at that view,
/// typically the robot's own body rendered at the viewpoint's configuration. A U voxel behind it
/// is not counted, as the robot's pixels never carve (ObjectModel::update). Throws
/// std::invalid_argument when its size or an image's shape does not match, or a depth is negative.
std::vector<double> next_best_view_scores(
    const ObjectModel& model, const std::vector<Eigen::Isometry3d>& candidate_T_camera_object,
    const CameraIntrinsics& intrinsics, const std::vector<DepthImage>& occluder_depth = {});

/// The index of the best candidate (the first of equal scores). Throws std::invalid_argument on
/// an empty candidate list.
std::size_t next_best_view(const ObjectModel& model,
                           const std::vector<Eigen::Isometry3d>& candidate_T_camera_object,
                           const CameraIntrinsics& intrinsics);

/// Minimum-volume oriented box enclosing axis-aligned cubes of half-edge `half_edge` centred at
/// `centres` (N×3, N >= 1). Searches box orientations (principal axes, a spherical set of
/// directions and local refinement, each with the minimum-area rectangle of the projection), then
/// fits the box to every cube, so containment is exact and the volume near-minimal.
OrientedBox minimum_volume_box(const Eigen::Ref<const Points>& centres, double half_edge);

/// The smallest box with one axis along `axis` (any length) enclosing the same cubes: the
/// minimum-area rectangle of their projection across it. Throws std::invalid_argument on an empty
/// or non-finite input or a zero axis.
OrientedBox box_about_axis(const Eigen::Ref<const Points>& centres, double half_edge,
                           const Eigen::Vector3d& axis);

}  // namespace cplace
