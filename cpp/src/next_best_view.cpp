// Next-best view (Sec. IV): render S at each candidate pose, count the U voxels left visible.
// What else stands in front of the object at a view (the robot's own body, rendered by the caller
// at the viewpoint's configuration) may be drawn into the same z-buffer as an occluder.
//
// "Visible" follows the carving rule of ObjectModel::update with S taken as the object: a U voxel
// counts when its centre is in front of the rendered S depth at every pixel within
// carve_footprint of its own, so the score predicts how much of U the view would carve.
//
// S is drawn by splatting each voxel cube as a screen-aligned square that covers the cube's whole
// projection (the projection of its circumscribed sphere), at the depth of the cube's nearest
// point. This covers every pixel the cube covers, so S has no cracks between neighbouring voxels,
// and it is cheaper than rasterizing the 12 triangles of each cube (see the benchmark).

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "cplace/object_model.h"
#include "cplace/pose.h"

namespace cplace {
namespace {

class VoxelSplatter {
 public:
  VoxelSplatter(const CameraIntrinsics& intrinsics, double resolution)
      : k_(intrinsics),
        radius_(0.5 * std::sqrt(3.0) * resolution),
        zbuffer_(static_cast<std::size_t>(intrinsics.width) * intrinsics.height, kFar),
        scratch_(zbuffer_.size(), kFar) {}

  // Resets the pixels drawn since the last clear (the bounding rectangle of the splats).
  void clear() {
    for (int r = row0_; r <= row1_; ++r) {
      std::fill_n(zbuffer_.data() + static_cast<std::size_t>(r) * k_.width + col0_,
                  col1_ - col0_ + 1, kFar);
    }
    row0_ = k_.height;
    col0_ = k_.width;
    row1_ = col1_ = -1;
  }

  // Replaces each drawn depth by the minimum over the (2·footprint + 1)² square around it.
  void erode(int footprint) {
    if (footprint <= 0 || row1_ < 0) return;
    row0_ = std::max(0, row0_ - footprint);
    col0_ = std::max(0, col0_ - footprint);
    row1_ = std::min(k_.height - 1, row1_ + footprint);
    col1_ = std::min(k_.width - 1, col1_ + footprint);
    auto at = [&](std::vector<float>& image, int r, int c) -> float& {
      return image[static_cast<std::size_t>(r) * k_.width + c];
    };
    for (int r = row0_; r <= row1_; ++r) {
      for (int c = col0_; c <= col1_; ++c) {
        float m = kFar;
        for (int d = std::max(col0_, c - footprint); d <= std::min(col1_, c + footprint); ++d) {
          m = std::min(m, at(zbuffer_, r, d));
        }
        at(scratch_, r, c) = m;
      }
    }
    for (int r = row0_; r <= row1_; ++r) {
      for (int c = col0_; c <= col1_; ++c) {
        float m = kFar;
        for (int d = std::max(row0_, r - footprint); d <= std::min(row1_, r + footprint); ++d) {
          m = std::min(m, at(scratch_, d, c));
        }
        at(zbuffer_, r, c) = m;
      }
    }
  }

  // Draws the cube whose centre is `p` (camera frame).
  void splat(const Eigen::Vector3d& p) {
    const double near = p.z() - radius_;
    if (near <= 1e-6) return;  // touches or crosses the camera plane: not drawn
    const double u = k_.fx * p.x() / p.z() + k_.cx;
    const double v = k_.fy * p.y() / p.z() + k_.cy;
    // The sphere of radius r at depth z projects within r / (z - r) of its centre's projection
    // (times the focal length), including the perspective spread off the optical axis.
    const double spread = radius_ / near;
    const double off_axis_u = std::abs(p.x() / p.z());
    const double off_axis_v = std::abs(p.y() / p.z());
    const double ru = k_.fx * spread * (1.0 + off_axis_u);
    const double rv = k_.fy * spread * (1.0 + off_axis_v);
    const int c0 = std::max(0, static_cast<int>(std::ceil(u - ru)));
    const int c1 = std::min(k_.width - 1, static_cast<int>(std::floor(u + ru)));
    const int r0 = std::max(0, static_cast<int>(std::ceil(v - rv)));
    const int r1 = std::min(k_.height - 1, static_cast<int>(std::floor(v + rv)));
    if (r0 > r1 || c0 > c1) return;
    row0_ = std::min(row0_, r0);
    row1_ = std::max(row1_, r1);
    col0_ = std::min(col0_, c0);
    col1_ = std::max(col1_, c1);
    const float depth = static_cast<float>(near);
    for (int r = r0; r <= r1; ++r) {
      float* row = zbuffer_.data() + static_cast<std::size_t>(r) * k_.width;
      for (int c = c0; c <= c1; ++c) row[c] = std::min(row[c], depth);
    }
  }

  // Draws `depth` (0 or not finite: nothing) inside the rectangle of rows r0..r1 and columns
  // c0..c1, as an opaque surface in front of whatever lies behind it.
  void occlude(const DepthImage& depth, int r0, int r1, int c0, int c1) {
    r0 = std::max(0, r0);
    c0 = std::max(0, c0);
    r1 = std::min(k_.height - 1, r1);
    c1 = std::min(k_.width - 1, c1);
    if (r0 > r1 || c0 > c1) return;
    row0_ = std::min(row0_, r0);
    row1_ = std::max(row1_, r1);
    col0_ = std::min(col0_, c0);
    col1_ = std::max(col1_, c1);
    for (int r = r0; r <= r1; ++r) {
      float* row = zbuffer_.data() + static_cast<std::size_t>(r) * k_.width;
      for (int c = c0; c <= c1; ++c) {
        const float d = depth(r, c);
        if (d > 0.0f && std::isfinite(d)) row[c] = std::min(row[c], d);
      }
    }
  }

  // The pixel `p` (camera frame) projects to, as (row, column); false when it is behind the
  // camera or outside the image.
  bool pixel(const Eigen::Vector3d& p, std::size_t& r, std::size_t& c) const {
    if (p.z() <= 0.0) return false;
    const double u = k_.fx * p.x() / p.z() + k_.cx;
    const double v = k_.fy * p.y() / p.z() + k_.cy;
    if (!k_.contains(u, v)) return false;
    c = static_cast<std::size_t>(std::floor(u + 0.5));
    r = static_cast<std::size_t>(std::floor(v + 0.5));
    return true;
  }

  // Whether the point `p` (camera frame) is inside the image and in front of everything drawn.
  bool visible(const Eigen::Vector3d& p) const {
    std::size_t r = 0, c = 0;
    return pixel(p, r, c) && p.z() < zbuffer_[r * k_.width + c];
  }

 private:
  static constexpr float kFar = std::numeric_limits<float>::infinity();
  const CameraIntrinsics& k_;
  double radius_;
  std::vector<float> zbuffer_;
  std::vector<float> scratch_;
  int row0_ = 0, row1_ = -1, col0_ = 0, col1_ = -1;  // drawn rectangle (empty when row1_ < 0)
};

}  // namespace

std::vector<double> next_best_view_scores(
    const ObjectModel& model, const std::vector<Eigen::Isometry3d>& candidate_T_camera_object,
    const CameraIntrinsics& intrinsics, const std::vector<DepthImage>& occluder_depth) {
  for (std::size_t n = 0; n < candidate_T_camera_object.size(); ++n) {
    check_rigid_transform(candidate_T_camera_object[n],
                          "candidate_T_camera_object[" + std::to_string(n) + "]");
  }
  if (!occluder_depth.empty() && occluder_depth.size() != candidate_T_camera_object.size()) {
    throw std::invalid_argument("occluder_depth: expected one image per candidate (" +
                                std::to_string(candidate_T_camera_object.size()) + "), got " +
                                std::to_string(occluder_depth.size()));
  }
  for (std::size_t n = 0; n < occluder_depth.size(); ++n) {
    const DepthImage& d = occluder_depth[n];
    if (d.size() != 0 && (d.rows() != intrinsics.height || d.cols() != intrinsics.width)) {
      throw std::invalid_argument("occluder_depth[" + std::to_string(n) + "]: expected " +
                                  std::to_string(intrinsics.height) + "x" +
                                  std::to_string(intrinsics.width) + " (the intrinsics), got " +
                                  std::to_string(d.rows()) + "x" + std::to_string(d.cols()));
    }
    if ((d.array() < 0.0f).any()) {
      throw std::invalid_argument("occluder_depth[" + std::to_string(n) +
                                  "]: expected depths >= 0 (0 where nothing is drawn)");
    }
  }
  const int footprint = model.params().carve_footprint;
  const Points observed = model.observed_points();
  const Points unobserved = model.unobserved_points();
  VoxelSplatter splatter(intrinsics, model.resolution());
  std::vector<double> scores;
  scores.reserve(candidate_T_camera_object.size());
  for (std::size_t k = 0; k < candidate_T_camera_object.size(); ++k) {
    const Eigen::Isometry3d& T = candidate_T_camera_object[k];
    splatter.clear();
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    for (Eigen::Index n = 0; n < observed.rows(); ++n) {
      splatter.splat(R * observed.row(n).transpose() + t);
    }
    if (k < occluder_depth.size() && occluder_depth[k].size() != 0) {
      // The occluder matters only where U projects (and within the footprint of it).
      long r0 = intrinsics.height, r1 = -1, c0 = intrinsics.width, c1 = -1;
      for (Eigen::Index n = 0; n < unobserved.rows(); ++n) {
        std::size_t r = 0, c = 0;
        if (!splatter.pixel(R * unobserved.row(n).transpose() + t, r, c)) continue;
        r0 = std::min(r0, static_cast<long>(r));
        r1 = std::max(r1, static_cast<long>(r));
        c0 = std::min(c0, static_cast<long>(c));
        c1 = std::max(c1, static_cast<long>(c));
      }
      if (r1 >= 0) {
        splatter.occlude(occluder_depth[k], static_cast<int>(r0) - footprint,
                         static_cast<int>(r1) + footprint, static_cast<int>(c0) - footprint,
                         static_cast<int>(c1) + footprint);
      }
    }
    splatter.erode(footprint);
    std::size_t visible = 0;
    for (Eigen::Index n = 0; n < unobserved.rows(); ++n) {
      visible += splatter.visible(R * unobserved.row(n).transpose() + t) ? 1 : 0;
    }
    scores.push_back(static_cast<double>(visible));
  }
  return scores;
}

std::size_t next_best_view(const ObjectModel& model,
                           const std::vector<Eigen::Isometry3d>& candidate_T_camera_object,
                           const CameraIntrinsics& intrinsics) {
  if (candidate_T_camera_object.empty()) {
    throw std::invalid_argument("candidate_T_camera_object: expected at least one candidate");
  }
  const std::vector<double> scores =
      next_best_view_scores(model, candidate_T_camera_object, intrinsics);
  return static_cast<std::size_t>(std::max_element(scores.begin(), scores.end()) - scores.begin());
}

}  // namespace cplace
