#include "cplace/object_model.h"

#include <fcl/geometry/octree/octree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "cplace/pose.h"

// Collision geometry: an fcl::OcTree rather than a BVH of voxel boxes. Measured by
// benchmarks/object_model_benchmark.cpp (build, then collision queries of a finger-sized box):
// the octree builds several times faster than a BVH over the boundary faces of the voxels, and it
// is volumetric — a tool entirely inside U collides — where a hollow boundary mesh would miss it.

namespace cplace {
namespace {

// Voxel models larger than this many voxels across the radius are refused: the first view
// enumerates the ball of radius max_dim, and (4/3)π·200³ voxels is already 33 million.
constexpr double kMaxVoxelsAcrossRadius = 200.0;

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
}

std::string shape_text(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

bool valid_depth(float z) { return std::isfinite(z) && z > 0.0f; }

// The masked points of a view in the camera frame, after the checks every view must pass.
Points checked_view_points(const CameraIntrinsics& intrinsics,
                           const Eigen::Ref<const DepthImage>& depth, const MaskImage& mask,
                           const MaskImage* occluder_mask) {
  require(mask.rows() == depth.rows() && mask.cols() == depth.cols(),
          "mask: shape " + shape_text(mask.rows(), mask.cols()) + " differs from depth's " +
              shape_text(depth.rows(), depth.cols()));
  if (occluder_mask != nullptr) {
    require(occluder_mask->rows() == depth.rows() && occluder_mask->cols() == depth.cols(),
            "occluder_mask: shape " + shape_text(occluder_mask->rows(), occluder_mask->cols()) +
                " differs from depth's " + shape_text(depth.rows(), depth.cols()));
  }
  require(depth.rows() == intrinsics.height && depth.cols() == intrinsics.width,
          "depth: shape " + shape_text(depth.rows(), depth.cols()) +
              " differs from the intrinsics' " + shape_text(intrinsics.height, intrinsics.width) +
              " (height x width)");
  const float* const z = depth.data();
  require(std::any_of(z, z + depth.size(), valid_depth),
          "depth: no valid pixel (every value is 0, negative or not finite)");
  std::vector<Eigen::Index> masked;
  bool any_masked = false;
  for (Eigen::Index i = 0; i < mask.size(); ++i) {
    if (mask.data()[i] == 0) continue;
    any_masked = true;
    if (valid_depth(z[i])) masked.push_back(i);
  }
  require(any_masked, "mask: empty (no pixel is set)");
  require(!masked.empty(), "mask: none of the masked pixels has a valid depth");

  Points points(static_cast<Eigen::Index>(masked.size()), 3);
  for (std::size_t n = 0; n < masked.size(); ++n) {
    const Eigen::Index r = masked[n] / depth.cols();
    const Eigen::Index c = masked[n] % depth.cols();
    points.row(static_cast<Eigen::Index>(n)) =
        (intrinsics.ray(static_cast<double>(c), static_cast<double>(r)) *
         static_cast<double>(z[masked[n]]))
            .transpose();
  }
  return points;
}

// Decides whether a voxel centre at `p` (camera frame) is shown empty by a view: it projects into
// the image and lies more than `depth_margin` in front of the depth at its pixel and of every
// target pixel within `footprint` pixels; an invalid or occluder pixel there forbids carving.
// Only the target's pixels dilate: thin parts of the target whose pixel rays graze past them onto
// a farther background stay unobserved, while smooth surfaces (the table at a grazing angle) carve
// exactly at their pixel.
//
// Given the table plane (the first view), a pixel that sees the table (valid, neither target nor
// occluder, its point within table_band of the plane) carves each voxel centre along the centre's
// own ray down to the plane: the plane is known exactly, the pixel's depth only to the sensor's
// noise, and across a pixel at a grazing angle the table's depth changes by millimetres.
struct TablePlane {
  Eigen::Vector3d up_in_camera;  // world z in the camera frame
  double drop = 0.0;             // table height − camera height (world z)
  double band = 0.0;
};

class Carver {
 public:
  Carver(const CameraIntrinsics& intrinsics, const Eigen::Ref<const DepthImage>& depth,
         const MaskImage& mask, const MaskImage* occluder_mask, const ObjectModelParams& params,
         const TablePlane* table = nullptr)
      : intrinsics_(intrinsics),
        depth_margin_(params.depth_margin),
        nearest_(depth.rows(), depth.cols()),
        sees_table_(table != nullptr && table->band > 0.0 ? depth.size() : 0, 0) {
    if (table != nullptr) table_ = *table;
    constexpr float kFar = std::numeric_limits<float>::infinity();
    const int footprint = params.carve_footprint;
    const Eigen::Index h = depth.rows(), w = depth.cols();
    Eigen::Index r0 = h, r1 = -1, c0 = w, c1 = -1;  // bounding box of the mask
    bool dropouts = false;
    for (Eigen::Index i = 0; i < depth.size(); ++i) {
      const float z = depth.data()[i];
      const bool occluder = occluder_mask && occluder_mask->data()[i] != 0;
      const bool valid = valid_depth(z);
      nearest_.data()[i] = (!valid || occluder) ? 0.0f : z;
      dropouts = dropouts || (!valid && !occluder);
      if (!sees_table_.empty() && valid && !occluder && mask.data()[i] == 0) {
        const Eigen::Vector3d point =
            intrinsics.ray(static_cast<double>(i % w), static_cast<double>(i / w)) * z;
        if (std::abs(table_.up_in_camera.dot(point) - table_.drop) <= table_.band) {
          sees_table_[static_cast<std::size_t>(i)] = 1;
          nearest_.data()[i] = kFar;  // the plane decides (and target pixels nearby)
        }
      }
      if (mask.data()[i] != 0) {
        r0 = std::min(r0, i / w);
        r1 = std::max(r1, i / w);
        c0 = std::min(c0, i % w);
        c1 = std::max(c1, i % w);
      }
    }
    if (dropouts && params.dropout_fill > 0) {
      fill_dropouts(depth, occluder_mask, params.dropout_fill,
                    static_cast<float>(params.resolution));
    }
    if (footprint <= 0 || r1 < 0) return;
    // Around the target: the minimum over the (2·footprint + 1)² square of the target's depths and
    // of the blocked pixels (0), separably; each pixel's own depth also counts.
    r0 = std::max<Eigen::Index>(0, r0 - footprint);
    c0 = std::max<Eigen::Index>(0, c0 - footprint);
    r1 = std::min<Eigen::Index>(h - 1, r1 + footprint);
    c1 = std::min<Eigen::Index>(w - 1, c1 + footprint);
    const Eigen::Index bh = r1 - r0 + 1, bw = c1 - c0 + 1;
    DepthImage source(bh, bw), rows(bh, bw);
    for (Eigen::Index r = 0; r < bh; ++r) {
      for (Eigen::Index c = 0; c < bw; ++c) {
        const float z = nearest_(r0 + r, c0 + c);
        source(r, c) = (z == 0.0f || mask(r0 + r, c0 + c) != 0) ? z : kFar;
      }
    }
    for (Eigen::Index r = 0; r < bh; ++r) {
      for (Eigen::Index c = 0; c < bw; ++c) {
        float m = kFar;
        const Eigen::Index end = std::min(bw - 1, c + footprint);
        for (Eigen::Index d = std::max<Eigen::Index>(0, c - footprint); d <= end; ++d) {
          m = std::min(m, source(r, d));
        }
        rows(r, c) = m;
      }
    }
    for (Eigen::Index r = 0; r < bh; ++r) {
      const Eigen::Index end = std::min(bh - 1, r + footprint);
      for (Eigen::Index c = 0; c < bw; ++c) {
        float m = nearest_(r0 + r, c0 + c);
        for (Eigen::Index d = std::max<Eigen::Index>(0, r - footprint); d <= end; ++d) {
          m = std::min(m, rows(d, c));
        }
        nearest_(r0 + r, c0 + c) = m;
      }
    }
  }

  /// A drop-out pixel's reference: the nearest valid depth within `radius` pixels less `slack`
  /// (separable square minimum; occluders and drop-outs do not count). Where every valid pixel
  /// within `radius` sees the table, the drop-out's ray passed through free space to the table
  /// too (the target's pixels are not the table's): the drop-out sees the table.
  void fill_dropouts(const Eigen::Ref<const DepthImage>& depth, const MaskImage* occluder_mask,
                     int radius, float slack) {
    constexpr float kFar = std::numeric_limits<float>::infinity();
    const Eigen::Index h = depth.rows(), w = depth.cols();
    const bool table = !sees_table_.empty();
    DepthImage rows(h, w);
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> not_table;
    if (table) not_table.setZero(h, w);  // a valid pixel that does not see the table, in the row
    for (Eigen::Index r = 0; r < h; ++r) {
      for (Eigen::Index c = 0; c < w; ++c) {
        float m = kFar;
        std::uint8_t other = 0;
        const Eigen::Index end = std::min(w - 1, c + radius);
        for (Eigen::Index d = std::max<Eigen::Index>(0, c - radius); d <= end; ++d) {
          const float z = depth(r, d);
          if (valid_depth(z) && !(occluder_mask && (*occluder_mask)(r, d) != 0)) {
            m = std::min(m, z);
            other |= table && sees_table_[static_cast<std::size_t>(r * w + d)] == 0 ? 1 : 0;
          }
        }
        rows(r, c) = m;
        if (table) not_table(r, c) = other;
      }
    }
    for (Eigen::Index r = 0; r < h; ++r) {
      for (Eigen::Index c = 0; c < w; ++c) {
        const Eigen::Index i = r * w + c;
        if (valid_depth(depth.data()[i]) || (occluder_mask && occluder_mask->data()[i] != 0)) {
          continue;
        }
        float m = kFar;
        bool other = false;
        const Eigen::Index end = std::min(h - 1, r + radius);
        for (Eigen::Index d = std::max<Eigen::Index>(0, r - radius); d <= end; ++d) {
          m = std::min(m, rows(d, c));
          other = other || (table && not_table(d, c) != 0);
        }
        if (table && !other && m < kFar) {
          sees_table_[static_cast<std::size_t>(i)] = 1;
          nearest_(r, c) = kFar;  // the plane decides, as for the neighbours
        } else {
          nearest_(r, c) = m < kFar ? std::max(0.0f, m - slack) : 0.0f;
        }
      }
    }
  }

  /// The reference depths of image row `r` (0: never carve; where the pixel sees the table,
  /// table_carves() decides too).
  const float* row(Eigen::Index r) const { return nearest_.data() + r * nearest_.cols(); }
  /// Whether each pixel of image row `r` sees the table (nullptr: no table was given).
  const std::uint8_t* table_row(Eigen::Index r) const {
    return sees_table_.empty() ? nullptr : sees_table_.data() + r * nearest_.cols();
  }

  /// Where a pixel sees the table: whether the voxel centre `p` (camera frame; `down` = the up
  /// direction · p) is shown empty. The pixel's ray met the table, whose plane is known exactly,
  /// so the space above the plane along the neighbouring ray through p is free: p is carved when
  /// it lies above the plane (U's candidates lie table_margin above it) on a descending ray. No
  /// depth margin: the noise is in the pixel's depth, which the plane replaces.
  bool table_carves(double down) const { return down < 0.0 && down > table_.drop; }
  const Eigen::Vector3d& up_in_camera() const { return table_.up_in_camera; }

  bool shown_empty(const Eigen::Vector3d& p) const {
    if (p.z() <= 0.0) return false;
    const double u = intrinsics_.fx * p.x() / p.z() + intrinsics_.cx;
    const double v = intrinsics_.fy * p.y() / p.z() + intrinsics_.cy;
    if (!intrinsics_.contains(u, v)) return false;
    // contains() gives u, v >= -0.5, so truncation rounds to the nearest pixel.
    const Eigen::Index r = static_cast<Eigen::Index>(v + 0.5);
    const Eigen::Index c = static_cast<Eigen::Index>(u + 0.5);
    const float nearest = nearest_(r, c);
    if (!(nearest > 0.0f && p.z() < static_cast<double>(nearest) - depth_margin_)) return false;
    const std::uint8_t* table = table_row(r);
    return table == nullptr || table[c] == 0 || table_carves(table_.up_in_camera.dot(p));
  }

 private:
  const CameraIntrinsics& intrinsics_;
  double depth_margin_;
  DepthImage nearest_;
  std::vector<std::uint8_t> sees_table_;  // row-major, empty without a table
  TablePlane table_;
};

}  // namespace

void ObjectModelParams::validate() const {
  require(std::isfinite(resolution) && resolution > 0.0,
          "resolution: expected a positive finite voxel size in metres, got " +
              std::to_string(resolution));
  require(std::isfinite(max_dim) && max_dim >= resolution,
          "max_dim: expected a finite value >= resolution, got " + std::to_string(max_dim));
  require(max_dim / resolution <= kMaxVoxelsAcrossRadius,
          "max_dim: expected at most " + std::to_string(static_cast<int>(kMaxVoxelsAcrossRadius)) +
              " voxels from the origin (max_dim / resolution), got " +
              std::to_string(max_dim / resolution));
  require(std::isfinite(correspondence_threshold) && correspondence_threshold >= 0.0 &&
              correspondence_threshold <= 4.0 * resolution,
          "correspondence_threshold: expected a value in [0, 4 * resolution] (0 = one voxel), "
          "got " +
              std::to_string(correspondence_threshold));
  require(std::isfinite(table_margin) && table_margin >= 0.0,
          "table_margin: expected a finite value >= 0, got " + std::to_string(table_margin));
  require(std::isfinite(depth_margin) && depth_margin >= 0.0,
          "depth_margin: expected a finite value >= 0, got " + std::to_string(depth_margin));
  require(carve_footprint >= 0 && carve_footprint <= 16,
          "carve_footprint: expected 0 to 16 pixels, got " + std::to_string(carve_footprint));
  require(dropout_fill >= 0 && dropout_fill <= 16,
          "dropout_fill: expected 0 to 16 pixels, got " + std::to_string(dropout_fill));
  require(std::isfinite(table_band) && table_band >= 0.0 && table_band <= 0.05,
          "table_band: expected a height in [0, 0.05] metres, got " + std::to_string(table_band));
}

Frame frame_from_string(const std::string& name, const std::string& argument) {
  if (name == "object") return Frame::kObject;
  if (name == "world") return Frame::kWorld;
  throw std::invalid_argument(argument + ": expected \"object\" or \"world\", got \"" + name +
                              "\"");
}

bool OrientedBox::contains(const Eigen::Vector3d& point, double tolerance) const {
  const Eigen::Vector3d local = pose.inverse() * point;
  return ((local.cwiseAbs() - 0.5 * extents).array() <= tolerance).all();
}

ObjectModel::ObjectModel(const ObjectModelParams& params, const Eigen::Isometry3d& T_world_object)
    : params_(params), T_world_object_(T_world_object) {}

ObjectModel ObjectModel::from_view(const CameraIntrinsics& intrinsics,
                                   const Eigen::Ref<const DepthImage>& depth, const MaskImage& mask,
                                   const Eigen::Isometry3d& T_world_camera, double table_height,
                                   const ObjectModelParams& params,
                                   const MaskImage* occluder_mask) {
  params.validate();
  check_rigid_transform(T_world_camera, "T_world_camera");
  require(std::isfinite(table_height), "table_height: expected a finite world z in metres");
  const Points points = checked_view_points(intrinsics, depth, mask, occluder_mask);

  // World z of a camera-frame point: row 2 of T_world_camera.
  const Eigen::Vector3d up_in_camera = T_world_camera.linear().row(2).transpose();
  const double camera_height = T_world_camera.translation().z();
  const double highest = ((points * up_in_camera).array() + camera_height).maxCoeff();
  require(highest > table_height,
          "table_height: the table (z = " + std::to_string(table_height) +
              ") is above every masked point (highest z = " + std::to_string(highest) + ")");

  const Eigen::Vector3d origin = points.colwise().mean().transpose();  // camera frame
  Eigen::Isometry3d T_world_object = T_world_camera;
  T_world_object.translate(origin);
  ObjectModel model(params, T_world_object);
  model.support_normal_ = up_in_camera;  // the object frame's rotation is the camera's

  const double res = params.resolution;
  const double max_dim2 = params.max_dim * params.max_dim;
  for (Eigen::Index n = 0; n < points.rows(); ++n) {
    const Eigen::Vector3d p = points.row(n).transpose() - origin;
    if (p.squaredNorm() >= max_dim2 + 3.0 * res * res + 4.0 * res * params.max_dim) continue;
    const VoxelKey key = model.key_of(p);
    if (model.centre_of(key).squaredNorm() < max_dim2) model.observed_.insert(pack_voxel_key(key));
  }

  // U: every voxel of the ball above the table that the view does not show to be empty. The
  // object frame is the camera frame shifted to `origin`, so centres map to the camera by a
  // translation; the innermost loop runs along x, along an image row.
  const TablePlane table{up_in_camera, table_height - camera_height, params.table_band};
  const Carver carver(intrinsics, depth, mask, occluder_mask, params, &table);
  const double min_height = table_height + params.table_margin;
  const double height_at_origin = up_in_camera.dot(origin) + camera_height;
  const int radius = static_cast<int>(std::ceil(params.max_dim / res));
  model.unobserved_.reserve(1 << 17);
  const double width_limit = intrinsics.width - 0.5;
  for (int k = -radius - 1; k <= radius; ++k) {
    const double z = (k + 0.5) * res;
    const double pz = origin.z() + z;  // camera depth of the whole row
    for (int j = -radius - 1; j <= radius; ++j) {
      const double y = (j + 0.5) * res;
      const double rest = max_dim2 - y * y - z * z;
      if (rest <= 0.0) continue;
      // |x| < sqrt(rest) with x = (i + ½)·res.
      const double half = std::sqrt(rest) / res;
      int i_begin = static_cast<int>(std::floor(-half - 0.5));
      int i_end = static_cast<int>(std::ceil(half - 0.5));
      const double row_height = height_at_origin + up_in_camera.y() * y + up_in_camera.z() * z;
      // Above the table: row_height + up.x · (i + ½) · res >= min_height; the range is widened
      // by a voxel and the exact test is repeated per voxel.
      const double slope = up_in_camera.x() * res;
      if (std::abs(slope) > 1e-12) {
        const double bound = (min_height - row_height) / slope - 0.5;
        if (slope > 0.0) {
          i_begin = std::max(i_begin, static_cast<int>(std::floor(std::max(bound, -1e6))) - 1);
        } else {
          i_end = std::min(i_end, static_cast<int>(std::ceil(std::min(bound, 1e6))) + 1);
        }
      } else if (row_height < min_height) {
        continue;
      }
      // Along i the voxel centres run parallel to the camera's x axis at a constant depth: they
      // project onto one image row, at u = u0 + i·du.
      const float* nearest = nullptr;
      const std::uint8_t* sees_table = nullptr;
      double u0 = 0.0, du = 0.0;
      if (pz > 0.0) {
        const double v = intrinsics.fy * (origin.y() + y) / pz + intrinsics.cy;
        if (v >= -0.5 && v < intrinsics.height - 0.5) {
          nearest = carver.row(static_cast<Eigen::Index>(v + 0.5));
          sees_table = carver.table_row(static_cast<Eigen::Index>(v + 0.5));
          u0 = intrinsics.fx * (origin.x() + 0.5 * res) / pz + intrinsics.cx;
          du = intrinsics.fx * res / pz;
        }
      }
      const double limit = pz + params.depth_margin;  // carved where the reference is beyond
      // Over a pixel that sees the table: up · (voxel centre) = down_at_zero + up.x · x.
      const double down_at_zero = carver.up_in_camera().dot(origin + Eigen::Vector3d(0.0, y, z));
      for (int i = i_begin; i <= i_end; ++i) {
        const double x = (i + 0.5) * res;
        if (x * x >= rest) continue;
        if (row_height + up_in_camera.x() * x < min_height) continue;
        if (nearest != nullptr) {
          const double u = u0 + i * du;
          if (u >= -0.5 && u < width_limit) {
            const auto c = static_cast<Eigen::Index>(u + 0.5);
            const float reference = nearest[c];
            if (reference > 0.0f && static_cast<double>(reference) > limit &&
                (sees_table == nullptr || sees_table[c] == 0 ||
                 carver.table_carves(down_at_zero + carver.up_in_camera().x() * x))) {
              continue;  // empty
            }
          }
        }
        const std::uint64_t key = pack_voxel_key(i, j, k);
        if (!model.observed_.contains(key)) model.unobserved_.insert(key);
      }
    }
  }
  if (params.keep_connected) model.remove_disconnected();
  return model;
}

ViewUpdateStats ObjectModel::update(const CameraIntrinsics& intrinsics,
                                    const Eigen::Ref<const DepthImage>& depth,
                                    const MaskImage& mask, const Eigen::Isometry3d& T_world_camera,
                                    const Eigen::Isometry3d& T_world_object,
                                    const MaskImage* occluder_mask) {
  check_rigid_transform(T_world_camera, "T_world_camera");
  check_rigid_transform(T_world_object, "T_world_object");
  const Points points_camera = checked_view_points(intrinsics, depth, mask, occluder_mask);
  T_world_object_ = T_world_object;
  const Eigen::Isometry3d T_object_camera = T_world_object.inverse() * T_world_camera;
  const Points points = transform_points(T_object_camera, points_camera);

  ViewUpdateStats stats;
  stats.points = static_cast<std::size_t>(points.rows());
  const double res = params_.resolution;
  const double dc = params_.effective_correspondence_threshold();
  const double dc2 = dc * dc;
  // Centres within δc of p lie in voxels at most `reach` keys from p's own voxel.
  const int reach = static_cast<int>(std::floor(dc / res + 0.5));
  const double far2 = std::pow(params_.max_dim + dc + 2.0 * res, 2);
  for (Eigen::Index n = 0; n < points.rows(); ++n) {
    const Eigen::Vector3d p = points.row(n).transpose();
    if (p.squaredNorm() > far2) {
      ++stats.unmatched;
      continue;
    }
    const VoxelKey own = key_of(p);
    // The own voxel's centre is the nearest lattice point; most points fall into known voxels.
    if (observed_.contains(pack_voxel_key(own)) && (centre_of(own) - p).squaredNorm() < dc2) {
      ++stats.already_observed;
      continue;
    }
    double best_observed = std::numeric_limits<double>::infinity();
    double best_unobserved = std::numeric_limits<double>::infinity();
    std::uint64_t nearest_unobserved = 0;
    for (int di = -reach; di <= reach; ++di) {
      for (int dj = -reach; dj <= reach; ++dj) {
        for (int dk = -reach; dk <= reach; ++dk) {
          const VoxelKey key = own + VoxelKey(di, dj, dk);
          const double d2 = (centre_of(key) - p).squaredNorm();
          if (d2 >= dc2) continue;
          const std::uint64_t packed = pack_voxel_key(key);
          if (d2 < best_observed && observed_.contains(packed)) best_observed = d2;
          if (d2 < best_unobserved && unobserved_.contains(packed)) {
            best_unobserved = d2;
            nearest_unobserved = packed;
          }
        }
      }
    }
    if (best_observed < dc2) {
      ++stats.already_observed;
    } else if (best_unobserved < dc2) {
      unobserved_.erase(nearest_unobserved);
      observed_.insert(nearest_unobserved);
      ++stats.newly_observed;
    } else {
      ++stats.unmatched;
    }
  }

  const Eigen::Isometry3d T_camera_object = T_object_camera.inverse();
  const Carver carver(intrinsics, depth, mask, occluder_mask, params_);
  std::vector<std::uint64_t> carved;
  for (const std::uint64_t packed : unobserved_) {
    if (carver.shown_empty(T_camera_object * centre_of(unpack_voxel_key(packed)))) {
      carved.push_back(packed);
    }
  }
  for (const std::uint64_t packed : carved) unobserved_.erase(packed);
  stats.carved = carved.size();
  if (params_.keep_connected) stats.disconnected = remove_disconnected();
  return stats;
}

std::size_t ObjectModel::remove_disconnected() {
  // A dense grid over the cube around the ball of radius max_dim (every voxel of the model lies
  // in it): 0 empty, 1 in S ∪ U, 2 reached from S. A breadth-first search over its 26-neighbours.
  const int radius = static_cast<int>(std::ceil(params_.max_dim / params_.resolution)) + 2;
  const std::int64_t side = 2 * radius + 1;
  std::vector<std::uint8_t> grid(static_cast<std::size_t>(side * side * side), 0);
  auto index = [&](const VoxelKey& key) {
    return ((key.x() + radius) * side + (key.y() + radius)) * side + (key.z() + radius);
  };
  std::vector<std::int64_t> frontier;
  frontier.reserve(observed_.size() + unobserved_.size());
  for (const std::uint64_t packed : unobserved_) grid[index(unpack_voxel_key(packed))] = 1;
  for (const std::uint64_t packed : observed_) {
    const std::int64_t n = index(unpack_voxel_key(packed));
    grid[n] = 2;
    frontier.push_back(n);
  }
  std::vector<std::int64_t> offsets;
  for (int di = -1; di <= 1; ++di) {
    for (int dj = -1; dj <= 1; ++dj) {
      for (int dk = -1; dk <= 1; ++dk) {
        if (di != 0 || dj != 0 || dk != 0) offsets.push_back((di * side + dj) * side + dk);
      }
    }
  }
  // Voxels lie at least two cells inside the grid, so a neighbour's index never leaves it.
  for (std::size_t head = 0; head < frontier.size(); ++head) {
    for (const std::int64_t offset : offsets) {
      const std::int64_t n = frontier[head] + offset;
      if (grid[n] == 1) {
        grid[n] = 2;
        frontier.push_back(n);
      }
    }
  }
  std::vector<std::uint64_t> islands;
  for (const std::uint64_t packed : unobserved_) {
    if (grid[index(unpack_voxel_key(packed))] != 2) islands.push_back(packed);
  }
  for (const std::uint64_t packed : islands) unobserved_.erase(packed);
  return islands.size();
}

void ObjectModel::set_T_world_object(const Eigen::Isometry3d& T_world_object) {
  check_rigid_transform(T_world_object, "T_world_object");
  T_world_object_ = T_world_object;
}

VoxelKey ObjectModel::key_of(const Eigen::Vector3d& point_object) const {
  const Eigen::Vector3d scaled = point_object / params_.resolution;
  const double limit = kVoxelKeyLimit - 1;
  if (!(scaled.allFinite() && scaled.cwiseAbs().maxCoeff() < limit)) {
    throw std::invalid_argument("point: outside the range of voxel keys");
  }
  return scaled.array().floor().cast<int>().matrix();
}

Points ObjectModel::centres(const std::vector<const VoxelSet*>& sets, Frame frame) const {
  std::size_t count = 0;
  for (const VoxelSet* set : sets) count += set->size();
  Points points(static_cast<Eigen::Index>(count), 3);
  Eigen::Index n = 0;
  for (const VoxelSet* set : sets) {
    for (const std::uint64_t packed : *set) {
      points.row(n++) = centre_of(unpack_voxel_key(packed)).transpose();
    }
  }
  return frame == Frame::kWorld ? transform_points(T_world_object_, points) : points;
}

Points ObjectModel::observed_points(Frame frame) const { return centres({&observed_}, frame); }

Points ObjectModel::unobserved_points(Frame frame) const { return centres({&unobserved_}, frame); }

Points ObjectModel::conservative_points(Frame frame) const {
  return centres({&observed_, &unobserved_}, frame);
}

Points ObjectModel::surface_points(Frame frame) const {
  static const VoxelKey kFaces[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                     {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  std::vector<Eigen::Vector3d> boundary;
  for (const VoxelSet* set : {&observed_, &unobserved_}) {
    for (const std::uint64_t packed : *set) {
      const VoxelKey key = unpack_voxel_key(packed);
      for (const VoxelKey& face : kFaces) {
        const std::uint64_t neighbour = pack_voxel_key(key + face);
        if (!observed_.contains(neighbour) && !unobserved_.contains(neighbour)) {
          boundary.push_back(centre_of(key));
          break;
        }
      }
    }
  }
  Points points(static_cast<Eigen::Index>(boundary.size()), 3);
  for (std::size_t n = 0; n < boundary.size(); ++n) {
    points.row(static_cast<Eigen::Index>(n)) = boundary[n].transpose();
  }
  return frame == Frame::kWorld ? transform_points(T_world_object_, points) : points;
}

OrientedBox ObjectModel::enclosing_box(bool conservative, Frame frame) const {
  // S ∪ U: the voxels' whole cubes (it must contain the object). S, the optimistic estimate:
  // the voxel centres, each within half a voxel of an observed surface point; whole cubes would
  // add up to a voxel and a half per dimension at the turn between voxel grid and object, and
  // "no placement fits S" must not be said of an object that fits.
  const double half_edge = conservative ? 0.5 * params_.resolution : 0.0;
  OrientedBox box = minimum_volume_box(hull_candidates(conservative), half_edge);
  if (frame == Frame::kWorld) box.pose = T_world_object_ * box.pose;
  return box;
}

OrientedBox ObjectModel::upright_box(bool conservative, Frame frame) const {
  const double half_edge = conservative ? 0.5 * params_.resolution : 0.0;
  OrientedBox box = box_about_axis(hull_candidates(conservative), half_edge, support_normal_);
  if (frame == Frame::kWorld) box.pose = T_world_object_ * box.pose;
  return box;
}

Points ObjectModel::hull_candidates(bool conservative) const {
  std::vector<const VoxelSet*> sets = {&observed_};
  if (conservative) sets.push_back(&unobserved_);
  std::size_t count = 0;
  for (const VoxelSet* set : sets) count += set->size();
  require(count > 0, std::string("conservative: the ") +
                         (conservative ? "conservative estimate S ∪ U" : "observed set S") +
                         " is empty");

  // Only voxels extreme in their column along each of the three axes can be vertices of the
  // convex hull of the centres; the box is fitted to those.
  const int radius = static_cast<int>(std::ceil(params_.max_dim / params_.resolution)) + 2;
  const int side = 2 * radius + 1;
  std::vector<int> low(3 * side * side, std::numeric_limits<int>::max());
  std::vector<int> high(3 * side * side, std::numeric_limits<int>::min());
  auto column = [&](const VoxelKey& key, int axis) {
    const int a = key((axis + 1) % 3) + radius;
    const int b = key((axis + 2) % 3) + radius;
    return (axis * side + a) * side + b;
  };
  for (const VoxelSet* set : sets) {
    for (const std::uint64_t packed : *set) {
      const VoxelKey key = unpack_voxel_key(packed);
      for (int axis = 0; axis < 3; ++axis) {
        const int c = column(key, axis);
        low[c] = std::min(low[c], key(axis));
        high[c] = std::max(high[c], key(axis));
      }
    }
  }
  std::vector<Eigen::Vector3d> candidates;
  for (const VoxelSet* set : sets) {
    for (const std::uint64_t packed : *set) {
      const VoxelKey key = unpack_voxel_key(packed);
      bool extreme = true;
      for (int axis = 0; axis < 3 && extreme; ++axis) {
        const int c = column(key, axis);
        extreme = key(axis) == low[c] || key(axis) == high[c];
      }
      if (extreme) candidates.push_back(centre_of(key));
    }
  }
  Points centres(static_cast<Eigen::Index>(candidates.size()), 3);
  for (std::size_t n = 0; n < candidates.size(); ++n) {
    centres.row(static_cast<Eigen::Index>(n)) = candidates[n].transpose();
  }
  return centres;
}

std::shared_ptr<fcl::CollisionGeometry<double>> ObjectModel::collision_geometry(
    bool conservative) const {
  auto tree = std::make_shared<octomap::OcTree>(params_.resolution);
  const float occupied = tree->getClampingThresMaxLog();
  std::vector<const VoxelSet*> sets = {&observed_};
  if (conservative) sets.push_back(&unobserved_);
  for (const VoxelSet* set : sets) {
    for (const std::uint64_t packed : *set) {
      // OctoMap's voxel k spans [k, k + 1) · resolution as ours does, so centres map one to one.
      const Eigen::Vector3d c = centre_of(unpack_voxel_key(packed));
      tree->updateNode(octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                        static_cast<float>(c.z())),
                       occupied, /*lazy_eval=*/true);
    }
  }
  tree->updateInnerOccupancy();
  return std::make_shared<fcl::OcTree<double>>(
      std::shared_ptr<const octomap::OcTree>(std::move(tree)));
}

}  // namespace cplace
