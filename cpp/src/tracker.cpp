#include "cplace/tracker.h"

#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/correspondence_estimation.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "cplace/pose.h"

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

Points to_points(const Cloud& cloud) {
  Points points(static_cast<Eigen::Index>(cloud.size()), 3);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    points.row(static_cast<Eigen::Index>(i)) = cloud[i].getVector3fMap().cast<double>().transpose();
  }
  return points;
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

/// The cloud with normals from `normals` (or +z placeholders: point-to-plane ICP reads only the
/// target's normals).
NormalCloud::Ptr as_normal_cloud(const Cloud& cloud, const NormalCloud* normals = nullptr) {
  NormalCloud::Ptr out(new NormalCloud);
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    (*out)[i].getVector3fMap() = cloud[i].getVector3fMap();
    if (normals != nullptr) {
      (*out)[i].getNormalVector3fMap() = (*normals)[i].getNormalVector3fMap();
    } else {
      (*out)[i].getNormalVector3fMap() = Eigen::Vector3f::UnitZ();
    }
  }
  return out;
}

/// Exact nearest neighbours within a radius, by hashing the points into cubic cells twice the
/// radius wide: a query's ball lies in at most 2 x 2 x 2 cells, looked up in a hash map. ICP asks
/// one nearest neighbour per source point per iteration; PCL's k-d tree (FLANN) answers each
/// single query in an OpenMP parallel region of its own, whose start-up cost more than the
/// search (measured: 40 % of a tracked frame in libgomp and futex calls).
class RadiusGrid {
 public:
  RadiusGrid(const Cloud& cloud, double radius) : cell_(static_cast<float>(2.0 * radius)) {
    std::vector<std::pair<std::int64_t, int>> sorted;
    sorted.reserve(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f& p = cloud[i].getVector3fMap();
      if (p.allFinite()) sorted.emplace_back(key(cell_of(p)), static_cast<int>(i));
    }
    std::sort(sorted.begin(), sorted.end());
    points_.reserve(sorted.size());
    indices_.reserve(sorted.size());
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      if (i == 0 || sorted[i].first != sorted[i - 1].first) {
        ranges_[sorted[i].first] = {static_cast<int>(i), static_cast<int>(i)};
      }
      ++ranges_[sorted[i].first].second;
      points_.push_back(cloud[static_cast<std::size_t>(sorted[i].second)].getVector3fMap());
      indices_.push_back(sorted[i].second);
    }
  }

  /// The index of the point nearest `q` within `max_distance` (at most the grid's radius), and
  /// its squared distance; -1 when there is none.
  int nearest(const Eigen::Vector3f& q, double max_distance, float& squared) const {
    squared = std::numeric_limits<float>::max();
    if (!q.allFinite()) return -1;
    const auto r = static_cast<float>(std::min<double>(max_distance, 0.5 * cell_));
    const Eigen::Vector3i lo = cell_of((q.array() - r).matrix());
    const Eigen::Vector3i hi = cell_of((q.array() + r).matrix());
    const float limit = r * r;
    int best = -1;
    for (int x = lo.x(); x <= hi.x(); ++x) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const auto it = ranges_.find(key(Eigen::Vector3i(x, y, z)));
          if (it == ranges_.end()) continue;
          for (int k = it->second.first; k < it->second.second; ++k) {
            const float d = (points_[static_cast<std::size_t>(k)] - q).squaredNorm();
            if (d <= limit && d < squared) {
              squared = d;
              best = indices_[static_cast<std::size_t>(k)];
            }
          }
        }
      }
    }
    return best;
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3f& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static std::int64_t key(const Eigen::Vector3i& c) {
    constexpr std::int64_t kOffset = 1 << 20;  // 21 bits a coordinate: +-2^20 cells
    return ((c.x() + kOffset) << 42) | ((c.y() + kOffset) << 21) | (c.z() + kOffset);
  }

  float cell_;
  std::unordered_map<std::int64_t, std::pair<int, int>> ranges_;  ///< cell -> [begin, end)
  std::vector<Eigen::Vector3f> points_;                           ///< grouped by cell
  std::vector<int> indices_;  ///< each grouped point's index in the cloud
};

/// PCL's correspondence estimation for ICP, answered by a RadiusGrid of the target: the nearest
/// target point of each source point within the maximum correspondence distance (the squared
/// distance in `distance`, as PCL's own estimation reports it).
template <typename PointT>
class GridCorrespondences : public pcl::registration::CorrespondenceEstimationBase<PointT, PointT> {
 public:
  using Base = pcl::registration::CorrespondenceEstimationBase<PointT, PointT>;
  explicit GridCorrespondences(std::shared_ptr<const RadiusGrid> grid) : grid_(std::move(grid)) {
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
  std::shared_ptr<const RadiusGrid> grid_;
};

/// A target for registration: the cloud and, when point-to-plane, its normals (from a k-d tree),
/// built once and reused by every ICP run against it; its radius grids, built on first use per
/// radius, answer the correspondences. The trees handed to PCL's registration stay unbuilt.
struct Target {
  Cloud::Ptr points;
  NormalCloud::Ptr with_normals;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree{new pcl::search::KdTree<pcl::PointXYZ>};
  pcl::search::KdTree<pcl::PointNormal>::Ptr normal_tree{new pcl::search::KdTree<pcl::PointNormal>};

  Target(const Cloud::Ptr& cloud, bool point_to_plane) : points(cloud) {
    // Correspondences come from the radius grids. PCL's registration only holds the trees and
    // never builds them (force_no_recompute), so the one tree built is the normals' search.
    if (!point_to_plane) return;
    tree->setInputCloud(points);
    pcl::NormalEstimation<pcl::PointXYZ, pcl::PointNormal> estimation;
    estimation.setInputCloud(points);
    estimation.setSearchMethod(tree);
    estimation.setKSearch(std::min<int>(10, static_cast<int>(points->size())));
    NormalCloud normals;
    estimation.compute(normals);
    for (auto& n : normals) {
      if (!std::isfinite(n.normal_x)) n.getNormalVector3fMap() = Eigen::Vector3f::UnitZ();
    }
    with_normals = as_normal_cloud(*points, &normals);
  }

  /// The grid of cells of size `radius` (built once per radius).
  std::shared_ptr<const RadiusGrid> grid(double radius) const {
    auto& g = grids[radius];
    if (!g) g = std::make_shared<const RadiusGrid>(*points, radius);
    return g;
  }
  mutable std::map<double, std::shared_ptr<const RadiusGrid>> grids;
};

/// PCL's point-to-plane linear least squares, guarded: where the correspondences leave the 6x6
/// system singular (a segment that is one plane seen edge-on, a few points on a line) its solve
/// yields NaN, which PCL's next iteration hands to the k-d tree, and the Debian build asserts on
/// it and aborts the process. A step that is not finite is no step (identity), which ends the
/// iterations as converged on the last finite estimate.
class GuardedPointToPlane
    : public pcl::registration::TransformationEstimation<pcl::PointNormal, pcl::PointNormal> {
 public:
  void estimateRigidTransformation(const NormalCloud& src, const NormalCloud& tgt,
                                   Matrix4& T) const override {
    lls_.estimateRigidTransformation(src, tgt, T);
    guard(T);
  }
  void estimateRigidTransformation(const NormalCloud& src, const pcl::Indices& indices_src,
                                   const NormalCloud& tgt, Matrix4& T) const override {
    lls_.estimateRigidTransformation(src, indices_src, tgt, T);
    guard(T);
  }
  void estimateRigidTransformation(const NormalCloud& src, const pcl::Indices& indices_src,
                                   const NormalCloud& tgt, const pcl::Indices& indices_tgt,
                                   Matrix4& T) const override {
    lls_.estimateRigidTransformation(src, indices_src, tgt, indices_tgt, T);
    guard(T);
  }
  void estimateRigidTransformation(const NormalCloud& src, const NormalCloud& tgt,
                                   const pcl::Correspondences& correspondences,
                                   Matrix4& T) const override {
    lls_.estimateRigidTransformation(src, tgt, correspondences, T);
    guard(T);
  }

 private:
  static void guard(Matrix4& T) {
    if (!T.allFinite()) T.setIdentity();
  }
  pcl::registration::TransformationEstimationPointToPlaneLLS<pcl::PointNormal, pcl::PointNormal>
      lls_;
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
/// when it does not converge.
Eigen::Isometry3d icp(const Cloud::Ptr& source, const Target& target, double max_distance,
                      int max_iterations) {
  std::pair<Eigen::Matrix4f, bool> outcome;
  if (target.with_normals) {
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> registration;
    registration.setTransformationEstimation(std::make_shared<GuardedPointToPlane>());
    registration.setCorrespondenceEstimation(
        std::make_shared<GridCorrespondences<pcl::PointNormal>>(target.grid(max_distance)));
    outcome = align(registration, as_normal_cloud(*source), target.with_normals, target.normal_tree,
                    max_distance, max_iterations);
  } else {
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> registration;
    registration.setCorrespondenceEstimation(
        std::make_shared<GridCorrespondences<pcl::PointXYZ>>(target.grid(max_distance)));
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
    const auto grid = model->grid(params.refine_icp_max_distance);
    std::size_t inliers = 0;
    double sum = 0.0;
    for (const auto& p : *local) {
      float squared = 0.0F;
      if (grid->nearest(p.getVector3fMap(), params.refine_icp_max_distance, squared) >= 0) {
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
  if (!scene_points.allFinite())
    throw std::invalid_argument("scene_points: expected finite points");
  const TrackerParams& p = impl_->params;
  // The region of interest is a box in the tool frame: test each point there without
  // materialising the transformed cloud (a full frame has 307,200 points).
  const Eigen::Isometry3d T_tool_world = T_world_tool.inverse();
  const Eigen::Matrix3d R = T_tool_world.linear();
  const Eigen::Vector3d t = T_tool_world.translation();
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < scene_points.rows(); ++i) {
    const double x = scene_points(i, 0), y = scene_points(i, 1), z = scene_points(i, 2);
    const Eigen::Vector3d q(R(0, 0) * x + R(0, 1) * y + R(0, 2) * z + t.x(),
                            R(1, 0) * x + R(1, 1) * y + R(1, 2) * z + t.y(),
                            R(2, 0) * x + R(2, 1) * y + R(2, 2) * z + t.z());
    if ((q.array() >= p.roi_min.array()).all() && (q.array() <= p.roi_max.array()).all()) {
      kept.push_back(i);
    }
  }
  if (robot_points != nullptr && robot_points->rows() > 0 && p.robot_clearance > 0.0) {
    if (!robot_points->allFinite()) {
      throw std::invalid_argument("robot_points: expected finite points");
    }
    pcl::KdTreeFLANN<pcl::PointXYZ> robot_tree;
    robot_tree.setInputCloud(to_cloud(*robot_points));
    std::vector<int> index(1);
    std::vector<float> squared(1);
    const float clearance2 = static_cast<float>(p.robot_clearance * p.robot_clearance);
    std::vector<Eigen::Index> free;
    for (Eigen::Index i : kept) {
      pcl::PointXYZ q;
      q.getVector3fMap() = scene_points.row(i).transpose().cast<float>();
      if (robot_tree.nearestKSearch(q, 1, index, squared) == 1 && squared[0] < clearance2) continue;
      free.push_back(i);
    }
    kept.swap(free);
  }
  Points out(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t j = 0; j < kept.size(); ++j)
    out.row(static_cast<Eigen::Index>(j)) = scene_points.row(kept[j]);
  return out;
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
    const Eigen::Isometry3d delta_icp = icp(expected, Target(current, p.point_to_plane),
                                            p.frame_icp_max_distance, p.icp_max_iterations);
    pose = delta_icp * predicted;
  }

  // Step 3: strict ICP of the observed segment onto the model at that pose (object frame):
  // T · P⁻¹ · s ≈ model, hence the refined pose P · T⁻¹.
  const Cloud::Ptr local = transformed(*current, pose.inverse());
  const Eigen::Isometry3d refine =
      icp(local, *s.model, p.refine_icp_max_distance, p.icp_max_iterations);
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
