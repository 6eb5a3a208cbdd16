#include "cplace/tracker.h"

#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/correspondence_estimation.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cplace/pose.h"
#include "point_grid.h"

namespace cplace {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using NormalCloud = pcl::PointCloud<pcl::PointNormal>;

Cloud::Ptr to_cloud(const Eigen::Ref<const Points>& points) {
  Cloud::Ptr cloud(new Cloud);
  cloud->resize(static_cast<std::size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    (*cloud)[static_cast<std::size_t>(i)].getVector3fMap() =
        points.row(i).transpose().cast<float>();
  }
  return cloud;
}

Cloud::Ptr transformed(const Cloud& cloud, const Eigen::Isometry3d& T) {
  Cloud::Ptr out(new Cloud);
  out->resize(cloud.size());
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    (*out)[i].getVector3fMap() = R * cloud[i].getVector3fMap() + t;
  }
  return out;
}

Cloud::Ptr downsampled(const Cloud::Ptr& cloud, double leaf) {
  if (leaf <= 0.0 || cloud->empty()) return cloud;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  const auto l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  grid.setInputCloud(cloud);
  Cloud::Ptr out(new Cloud);
  grid.filter(*out);
  return out;
}

/// The cloud with +z placeholder normals (point-to-plane ICP reads only the target's normals).
NormalCloud::Ptr as_normal_cloud(const Cloud& cloud) {
  NormalCloud::Ptr out(new NormalCloud);
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    (*out)[i].getVector3fMap() = cloud[i].getVector3fMap();
    (*out)[i].getNormalVector3fMap() = Eigen::Vector3f::UnitZ();
  }
  return out;
}

/// PCL's correspondence estimation for ICP, answered by a PointGrid of the target: the nearest
/// target point of each source point within the maximum correspondence distance (the squared
/// distance in `distance`, as PCL's own estimation reports it).
template <typename PointT>
class GridCorrespondences : public pcl::registration::CorrespondenceEstimationBase<PointT, PointT> {
 public:
  using Base = pcl::registration::CorrespondenceEstimationBase<PointT, PointT>;
  explicit GridCorrespondences(std::shared_ptr<const PointGrid> grid) : grid_(std::move(grid)) {
    Base::corr_name_ = "GridCorrespondences";
  }
  void determineCorrespondences(pcl::Correspondences& out, double max_distance) override {
    out.clear();
    const auto& source = *Base::input_;
    out.reserve(source.size());
    for (std::size_t i = 0; i < source.size(); ++i) {
      float squared = 0.0F;
      const int j = grid_->nearest(source[i].getVector3fMap(), max_distance, squared);
      if (j >= 0) out.emplace_back(static_cast<int>(i), j, squared);
    }
  }
  void determineReciprocalCorrespondences(pcl::Correspondences& out, double max_distance) override {
    determineCorrespondences(out, max_distance);  // the tracker's ICP is not reciprocal
  }
  typename Base::Ptr clone() const override { return std::make_shared<GridCorrespondences>(*this); }

 private:
  std::shared_ptr<const PointGrid> grid_;
};

/// A target for registration: the cloud, its point grid and, when point-to-plane, its normals,
/// built once and reused by every ICP run against it. The grid answers the correspondences; the
/// trees handed to PCL's registration stay unbuilt.
struct Target {
  static constexpr std::size_t kNormalNeighbours = 10;

  Cloud::Ptr points;
  std::shared_ptr<const PointGrid> grid;  ///< the nearest neighbours of the points
  NormalCloud::Ptr with_normals;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree{new pcl::search::KdTree<pcl::PointXYZ>};
  pcl::search::KdTree<pcl::PointNormal>::Ptr normal_tree{new pcl::search::KdTree<pcl::PointNormal>};

  Target(const Cloud::Ptr& cloud, bool point_to_plane)
      : points(cloud), grid(std::make_shared<const PointGrid>(*cloud)) {
    // Correspondences come from the point grid. PCL's registration only holds the trees and
    // never builds them (force_no_recompute).
    if (!point_to_plane) return;
    // Each normal: PCL's plane fit (as pcl::NormalEstimation) to the point's 10 nearest
    // neighbours, found in the grid. A k-d tree built per frame for these queries was 16 % of a
    // tracked frame (benchmarks/bench_tracker.py).
    with_normals = as_normal_cloud(*points);
    std::vector<int> indices;
    std::vector<float> squared;
    for (std::size_t i = 0; i < points->size(); ++i) {
      const pcl::PointXYZ& p = (*points)[i];
      pcl::PointNormal& n = (*with_normals)[i];
      grid->nearest_k(p.getVector3fMap(), kNormalNeighbours, indices, squared);
      Eigen::Vector4f plane;
      float curvature = 0.0F;
      if (!pcl::computePointNormal(*points, indices, plane, curvature) ||
          !plane.head<3>().allFinite()) {
        n.getNormalVector3fMap() = Eigen::Vector3f::UnitZ();
        continue;
      }
      pcl::flipNormalTowardsViewpoint(p, 0.0F, 0.0F, 0.0F, plane);
      n.getNormalVector3fMap() = plane.head<3>();
    }
  }
};

/// Point-to-plane ICP's step, the linear least squares of PCL's
/// TransformationEstimationPointToPlaneLLS (small rotations, the residual n · (p - q) per
/// correspondence) with a prior: the step also pays `damping` x the correspondences' count x the
/// squared motion of the source (a rotation weighed by the source's spread about its centroid)
/// accumulated since the run began. Directions the correspondences constrain well move as they
/// say; the ones they leave flat (a single face seen: sliding along it; a small segment that fits
/// anywhere on a larger face) stay where the run started, the prediction. Undamped, such a
/// segment let the track slide 20-40 mm with a perfect fitness (issue 17's traces). A step that
/// is not finite is no step (identity), which ends the iterations as converged: PCL's own solve
/// yields NaN on a singular system, which the next iteration hands to a search structure.
class DampedPointToPlane
    : public pcl::registration::TransformationEstimation<pcl::PointNormal, pcl::PointNormal> {
 public:
  explicit DampedPointToPlane(double damping) : damping_(damping) {}

  void estimateRigidTransformation(const NormalCloud& src, const NormalCloud& tgt,
                                   Matrix4& T) const override {
    solve(
        src.size(), [&](std::size_t i) { return std::pair(&src[i], &tgt[i]); }, T);
  }
  void estimateRigidTransformation(const NormalCloud& src, const pcl::Indices& indices_src,
                                   const NormalCloud& tgt, Matrix4& T) const override {
    solve(
        indices_src.size(), [&](std::size_t i) { return std::pair(&src[indices_src[i]], &tgt[i]); },
        T);
  }
  void estimateRigidTransformation(const NormalCloud& src, const pcl::Indices& indices_src,
                                   const NormalCloud& tgt, const pcl::Indices& indices_tgt,
                                   Matrix4& T) const override {
    solve(
        indices_src.size(),
        [&](std::size_t i) { return std::pair(&src[indices_src[i]], &tgt[indices_tgt[i]]); }, T);
  }
  void estimateRigidTransformation(const NormalCloud& src, const NormalCloud& tgt,
                                   const pcl::Correspondences& correspondences,
                                   Matrix4& T) const override {
    solve(
        correspondences.size(),
        [&](std::size_t i) {
          const pcl::Correspondence& c = correspondences[i];
          return std::pair(&src[static_cast<std::size_t>(c.index_query)],
                           &tgt[static_cast<std::size_t>(c.index_match)]);
        },
        T);
  }

 private:
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;

  static Eigen::Vector3d xyz(const pcl::PointNormal& p) {
    return p.getVector3fMap().cast<double>();
  }
  static Eigen::Vector3d normal_of(const pcl::PointNormal& p) {
    return p.getNormalVector3fMap().cast<double>();
  }

  /// The step from `n` pairs (source point, target point with its normal), about the first
  /// call's source centroid: x = (rotation vector, translation) minimising
  /// sum (a_i · x - b_i)^2 + λ |W (x + accumulated)|^2.
  template <typename Pair>
  void solve(std::size_t n, Pair&& pair, Matrix4& T) const {
    T.setIdentity();
    if (n < 3) return;
    if (!centered_) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < n; ++i) sum += xyz(*pair(i).first);
      center_ = sum / static_cast<double>(n);
      double spread = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        spread += (xyz(*pair(i).first) - center_).squaredNorm();
      }
      spread_ = std::max(1e-6, spread / static_cast<double>(n));  // squared RMS radius
      centered_ = true;
    }
    Matrix6 AtA = Matrix6::Zero();
    Vector6 Atb = Vector6::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const auto [s, t] = pair(i);
      const Eigen::Vector3d p = xyz(*s) - center_;
      const Eigen::Vector3d q = xyz(*t) - center_;
      const Eigen::Vector3d normal = normal_of(*t);
      Vector6 a;
      a << p.cross(normal), normal;
      AtA.selfadjointView<Eigen::Upper>().rankUpdate(a);
      Atb += a * normal.dot(q - p);
    }
    AtA = AtA.selfadjointView<Eigen::Upper>();
    Vector6 weights;
    weights << Eigen::Vector3d::Constant(spread_), Eigen::Vector3d::Ones();
    const Vector6 prior = damping_ * static_cast<double>(n) * weights;
    const Vector6 x =
        (AtA + Matrix6(prior.asDiagonal())).ldlt().solve(Atb - prior.cwiseProduct(accumulated_));
    if (!x.allFinite()) return;
    accumulated_ += x;
    const Eigen::Vector3d w = x.head<3>();
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    if (w.norm() > 0.0) R = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    // About the centre: p -> R (p - c) + c + t.
    T.topLeftCorner<3, 3>() = R.cast<float>();
    T.topRightCorner<3, 1>() = (center_ - R * center_ + x.tail<3>()).cast<float>();
  }

  double damping_;
  mutable bool centered_ = false;
  mutable Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  mutable double spread_ = 1.0;
  mutable Vector6 accumulated_ = Vector6::Zero();
};

/// Runs `registration` from `source` to `target` (searched with `tree`, built once); returns the
/// final transformation and whether it converged.
template <typename Registration, typename Source, typename Target, typename Tree>
std::pair<Eigen::Matrix4f, bool> align(Registration& registration, const Source& source,
                                       const Target& target, const Tree& tree, double max_distance,
                                       int max_iterations) {
  registration.setInputSource(source);
  registration.setInputTarget(target);
  registration.setSearchMethodTarget(tree, true);
  registration.setMaxCorrespondenceDistance(max_distance);
  registration.setMaximumIterations(max_iterations);
  registration.setTransformationEpsilon(1e-8);  // (0.1 mm)^2 between iterations
  typename Registration::PointCloudSource aligned;
  {
    // Too few correspondences is an outcome here (a lost frame, judged by fitness), not an error
    // for PCL to print on every such frame; its console level is restored afterwards.
    const pcl::console::VERBOSITY_LEVEL level = pcl::console::getVerbosityLevel();
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    registration.align(aligned);
    pcl::console::setVerbosityLevel(level);
  }
  return {registration.getFinalTransformation(), registration.hasConverged()};
}

/// The rigid transform that ICP finds from `source` to `target` (T · source ≈ target), identity
/// when it does not converge; point-to-plane steps damped by `damping` (DampedPointToPlane).
Eigen::Isometry3d icp(const Cloud::Ptr& source, const Target& target, double max_distance,
                      int max_iterations, double damping) {
  std::pair<Eigen::Matrix4f, bool> outcome;
  if (target.with_normals) {
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> registration;
    registration.setTransformationEstimation(std::make_shared<DampedPointToPlane>(damping));
    registration.setCorrespondenceEstimation(
        std::make_shared<GridCorrespondences<pcl::PointNormal>>(target.grid));
    outcome = align(registration, as_normal_cloud(*source), target.with_normals, target.normal_tree,
                    max_distance, max_iterations);
  } else {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> registration;
    registration.setCorrespondenceEstimation(
        std::make_shared<GridCorrespondences<pcl::PointXYZ>>(target.grid));
    outcome = align(registration, source, target.points, target.tree, max_distance, max_iterations);
  }
  const auto& [transform, converged] = outcome;
  Eigen::Isometry3d result = Eigen::Isometry3d::Identity();
  if (!converged || !transform.allFinite()) return result;
  // Re-orthonormalise the single-precision rotation.
  result.linear() = Eigen::Quaterniond(transform.topLeftCorner<3, 3>().cast<double>())
                        .normalized()
                        .toRotationMatrix();
  result.translation() = transform.topRightCorner<3, 1>().cast<double>();
  return result;
}

void check_box(const Eigen::Vector3d& low, const Eigen::Vector3d& high) {
  if (!low.allFinite() || !high.allFinite() || (low.array() >= high.array()).any()) {
    throw std::invalid_argument("roi_min, roi_max: expected finite corners with roi_min < roi_max");
  }
}

void require(bool ok, const char* name, const char* expected) {
  if (!ok) throw std::invalid_argument(std::string(name) + ": expected " + expected);
}

}  // namespace

void TrackerParams::validate() const {
  check_box(roi_min, roi_max);
  require(std::isfinite(robot_clearance) && robot_clearance >= 0, "robot_clearance", ">= 0");
  require(std::isfinite(downsample_leaf) && downsample_leaf >= 0, "downsample_leaf", ">= 0");
  require(std::isfinite(frame_icp_max_distance) && frame_icp_max_distance > 0,
          "frame_icp_max_distance", "> 0");
  require(std::isfinite(refine_icp_max_distance) && refine_icp_max_distance > 0,
          "refine_icp_max_distance", "> 0");
  require(icp_max_iterations > 0, "icp_max_iterations", "> 0");
  require(std::isfinite(icp_damping) && icp_damping >= 0, "icp_damping", ">= 0");
  require(min_segment_points >= 3, "min_segment_points", ">= 3");
  require(min_fitness >= 0 && min_fitness <= 1, "min_fitness", "a value in [0, 1]");
  require(std::isfinite(max_inlier_rmse) && max_inlier_rmse > 0, "max_inlier_rmse", "> 0");
  require(std::isfinite(max_jump_translation) && max_jump_translation > 0, "max_jump_translation",
          "> 0");
  require(std::isfinite(max_jump_rotation) && max_jump_rotation > 0, "max_jump_rotation", "> 0");
}

struct Tracker::Impl {
  TrackerParams params;
  std::unique_ptr<Target> model;  ///< object frame
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_tool = Eigen::Isometry3d::Identity();
  Cloud::Ptr previous_segment;  ///< world frame, at the previous frame; null when none

  void set_model(const Eigen::Ref<const Points>& points) {
    if (points.rows() < 3 || !points.allFinite()) {
      throw std::invalid_argument("model_points: expected at least 3 finite points");
    }
    model = std::make_unique<Target>(to_cloud(points), params.point_to_plane);
  }

  /// Fitness and inlier RMSE of `segment` (world) against the model at `T_world_object_`.
  std::pair<double, double> fit(const Cloud& segment, const Eigen::Isometry3d& pose) const {
    const Cloud::Ptr local = transformed(segment, pose.inverse());
    const PointGrid& grid = *model->grid;
    std::size_t inliers = 0;
    double sum = 0.0;
    for (const auto& p : *local) {
      float squared = 0.0F;
      if (grid.nearest(p.getVector3fMap(), params.refine_icp_max_distance, squared) >= 0) {
        ++inliers;
        sum += squared;
      }
    }
    if (inliers == 0) return {0.0, 0.0};
    return {static_cast<double>(inliers) / static_cast<double>(local->size()),
            std::sqrt(sum / static_cast<double>(inliers))};
  }
};

Tracker::Tracker(const TrackerParams& params, const Eigen::Ref<const Points>& model_points,
                 const Eigen::Isometry3d& T_world_object, const Eigen::Isometry3d& T_world_tool)
    : impl_(std::make_unique<Impl>()) {
  params.validate();
  impl_->params = params;
  impl_->set_model(model_points);
  reset(T_world_object, T_world_tool);
}

Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

void Tracker::set_model_points(const Eigen::Ref<const Points>& model_points) {
  impl_->set_model(model_points);
}

void Tracker::reset(const Eigen::Isometry3d& T_world_object,
                    const Eigen::Isometry3d& T_world_tool) {
  check_rigid_transform(T_world_object, "T_world_object");
  check_rigid_transform(T_world_tool, "T_world_tool");
  impl_->T_world_object = T_world_object;
  impl_->T_world_tool = T_world_tool;
  impl_->previous_segment.reset();
}

const TrackerParams& Tracker::params() const { return impl_->params; }
const Eigen::Isometry3d& Tracker::T_world_object() const { return impl_->T_world_object; }

Points Tracker::segment(const Eigen::Ref<const Points>& scene_points,
                        const Eigen::Isometry3d& T_world_tool, const Points* robot_points) const {
  check_rigid_transform(T_world_tool, "T_world_tool");
  const TrackerParams& p = impl_->params;
  // The region of interest is a box in the tool frame: each point is tested there without
  // materialising the transformed cloud, in one pass over the frame (a full frame has 307,200
  // points, 7 MB: reading them is most of the cost). A point outside the box's bounds in the
  // world is rejected before its transform.
  const Eigen::Isometry3d T_tool_world = T_world_tool.inverse();
  const Eigen::Matrix3d R = T_tool_world.linear();
  const Eigen::Vector3d t = T_tool_world.translation();
  const Eigen::Vector3d half = 0.5 * (p.roi_max - p.roi_min);
  const Eigen::Vector3d center = T_world_tool * (0.5 * (p.roi_max + p.roi_min));
  const Eigen::Vector3d reach = T_world_tool.linear().cwiseAbs() * half;
  const Eigen::Vector3d lo = center - reach;
  const Eigen::Vector3d hi = center + reach;
  std::vector<Eigen::Index> kept;
  bool finite = true;
  for (Eigen::Index i = 0; i < scene_points.rows(); ++i) {
    const double x = scene_points(i, 0), y = scene_points(i, 1), z = scene_points(i, 2);
    finite &= std::isfinite(x) & std::isfinite(y) & std::isfinite(z);
    if (x < lo.x() || x > hi.x() || y < lo.y() || y > hi.y() || z < lo.z() || z > hi.z()) continue;
    const Eigen::Vector3d q(R(0, 0) * x + R(0, 1) * y + R(0, 2) * z + t.x(),
                            R(1, 0) * x + R(1, 1) * y + R(1, 2) * z + t.y(),
                            R(2, 0) * x + R(2, 1) * y + R(2, 2) * z + t.z());
    if ((q.array() >= p.roi_min.array()).all() && (q.array() <= p.roi_max.array()).all()) {
      kept.push_back(i);
    }
  }
  if (!finite) throw std::invalid_argument("scene_points: expected finite points");
  if (robot_points != nullptr && robot_points->rows() > 0 && p.robot_clearance > 0.0) {
    if (!robot_points->allFinite()) {
      throw std::invalid_argument("robot_points: expected finite points");
    }
    // Only the robot's points within the clearance of the region's bounds can remove a point.
    const double c = p.robot_clearance;
    Cloud near;
    for (Eigen::Index i = 0; i < robot_points->rows(); ++i) {
      const Eigen::Vector3d r = robot_points->row(i).transpose();
      if ((r.array() >= lo.array() - c).all() && (r.array() <= hi.array() + c).all()) {
        near.push_back(pcl::PointXYZ(static_cast<float>(r.x()), static_cast<float>(r.y()),
                                     static_cast<float>(r.z())));
      }
    }
    const PointGrid robot(near);
    const auto clearance2 = static_cast<float>(c * c);
    std::vector<Eigen::Index> free;
    for (Eigen::Index i : kept) {
      float squared = 0.0F;
      const Eigen::Vector3f q = scene_points.row(i).transpose().cast<float>();
      if (robot.nearest(q, c, squared) >= 0 && squared < clearance2) continue;
      free.push_back(i);
    }
    kept.swap(free);
  }
  Points out(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t j = 0; j < kept.size(); ++j)
    out.row(static_cast<Eigen::Index>(j)) = scene_points.row(kept[j]);
  return out;
}

TrackingResult Tracker::evaluate(const Eigen::Ref<const Points>& scene_points,
                                 const Eigen::Isometry3d& T_world_tool,
                                 const Eigen::Isometry3d& T_world_object,
                                 const Points* robot_points) const {
  check_rigid_transform(T_world_object, "T_world_object");
  const Impl& s = *impl_;
  const TrackerParams& p = s.params;
  const Cloud::Ptr current =
      downsampled(to_cloud(segment(scene_points, T_world_tool, robot_points)), p.downsample_leaf);
  TrackingResult result;
  result.T_world_object = T_world_object;
  result.segment_points = current->size();
  if (static_cast<int>(current->size()) < p.min_segment_points) return result;
  const auto [fitness, rmse] = s.fit(*current, T_world_object);
  result.fitness = fitness;
  result.inlier_rmse = rmse;
  result.lost = fitness < p.min_fitness || rmse > p.max_inlier_rmse;
  return result;
}

TrackingResult Tracker::track(const Eigen::Ref<const Points>& scene_points,
                              const Eigen::Isometry3d& T_world_tool, const Points* robot_points) {
  Impl& s = *impl_;
  const TrackerParams& p = s.params;
  const Points segment_points = segment(scene_points, T_world_tool, robot_points);
  const Cloud::Ptr current = downsampled(to_cloud(segment_points), p.downsample_leaf);

  // Step 1: the tool's motion ΔE (world frame) predicts the object's, for a rigid grasp.
  const Eigen::Isometry3d delta_tool = T_world_tool * s.T_world_tool.inverse();
  const Eigen::Isometry3d predicted = delta_tool * s.T_world_object;
  s.T_world_tool = T_world_tool;

  TrackingResult result;
  result.T_world_object = predicted;
  result.segment_points = current->size();
  if (static_cast<int>(current->size()) < p.min_segment_points) {
    s.T_world_object = predicted;
    s.previous_segment.reset();
    return result;  // lost: nothing to register against
  }

  // Step 2: ICP from the predicted segment s'^t = ΔE · s^{t-1} to the observed one s^t.
  Eigen::Isometry3d pose = predicted;
  if (s.previous_segment && static_cast<int>(s.previous_segment->size()) >= p.min_segment_points) {
    const Cloud::Ptr expected = transformed(*s.previous_segment, delta_tool);
    const Eigen::Isometry3d delta_icp =
        icp(expected, Target(current, p.point_to_plane), p.frame_icp_max_distance,
            p.icp_max_iterations, p.icp_damping);
    pose = delta_icp * predicted;
  }

  // Step 3: strict ICP of the observed segment onto the model at that pose (object frame):
  // T · P⁻¹ · s ≈ model, hence the refined pose P · T⁻¹.
  const Cloud::Ptr local = transformed(*current, pose.inverse());
  const Eigen::Isometry3d refine =
      icp(local, *s.model, p.refine_icp_max_distance, p.icp_max_iterations, p.icp_damping);
  pose = pose * refine.inverse();

  const auto [fitness, rmse] = s.fit(*current, pose);
  result.fitness = fitness;
  result.inlier_rmse = rmse;
  const Eigen::Isometry3d jump = predicted.inverse() * pose;
  const bool implausible = jump.translation().norm() > p.max_jump_translation ||
                           Eigen::AngleAxisd(jump.linear()).angle() > p.max_jump_rotation;
  result.lost = fitness < p.min_fitness || rmse > p.max_inlier_rmse || implausible;
  s.previous_segment = current;
  s.T_world_object = result.lost ? predicted : pose;
  result.T_world_object = s.T_world_object;
  return result;
}

}  // namespace cplace
