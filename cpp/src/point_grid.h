#pragma once
/// An internal helper of the tracker (cpp/src/tracker.cpp): exact nearest-neighbour queries on a
/// point cloud from a dense grid of cells. Not installed; the tests reach it from cpp/src.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

namespace cplace {

/// Exact nearest neighbours (the nearest within a radius, or the k nearest) from a dense grid of
/// cubic cells over the cloud's bounding box: each cell lists its points (counting sort, one flat
/// array), and a query visits the shells of cells around its own, nearest first, until no point of
/// the next shell can be closer than what it found. ICP asks one nearest neighbour per source
/// point per iteration, and near convergence the answer lies in the query's own cell or the 26
/// around it. Measured on benchmarks/bench_tracker.py: PCL's k-d tree (FLANN) answers each single
/// query in an OpenMP parallel region of its own, whose start-up cost more than the search (40 %
/// of a frame in libgomp and futex calls); a hash map of cells twice the radius wide spent 48 % of
/// a frame in its look-ups.
class PointGrid {
 public:
  /// The cells' side is about the spacing of the cloud's points, taken as a surface's (the
  /// bounding box's diagonal over the square root of the count); it grows when the box would
  /// need more than kMaxCells cells.
  explicit PointGrid(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector3f hi = -lo;
    std::size_t finite = 0;
    for (const auto& point : cloud) {
      const Eigen::Vector3f& p = point.getVector3fMap();
      if (!p.allFinite()) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      ++finite;
    }
    if (finite == 0) return;
    cell_ = std::max(kMinCell, static_cast<float>(kSpacingFactor * (hi - lo).norm() /
                                                  std::sqrt(static_cast<double>(finite))));
    const Eigen::Vector3f extent = (hi - lo).cwiseMax(cell_);
    const double cells = (extent / cell_).array().ceil().prod();
    if (cells > kMaxCells) cell_ *= static_cast<float>(std::cbrt(cells / kMaxCells));
    origin_ = lo;
    dims_ = ((hi - lo) / cell_).array().floor().cast<int>() + 1;
    const auto total = static_cast<std::size_t>(dims_.prod());
    begin_.assign(total + 1, 0);
    std::vector<std::uint32_t> cell_of_point(cloud.size(), kNone);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f& p = cloud[i].getVector3fMap();
      if (!p.allFinite()) continue;
      const Eigen::Vector3i c = cell_of(p).cwiseMax(0).cwiseMin(dims_ - Eigen::Vector3i::Ones());
      cell_of_point[i] = static_cast<std::uint32_t>(flat(c));
      ++begin_[cell_of_point[i] + 1];
    }
    for (std::size_t c = 0; c < total; ++c) begin_[c + 1] += begin_[c];
    points_.resize(finite);
    indices_.resize(finite);
    std::vector<std::uint32_t> next(begin_.begin(), begin_.end() - 1);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (cell_of_point[i] == kNone) continue;
      const std::uint32_t k = next[cell_of_point[i]]++;
      points_[k] = cloud[i].getVector3fMap();
      indices_[k] = static_cast<int>(i);
    }
  }

  /// The index of the point nearest `q` within `max_distance`, and its squared distance; -1 when
  /// there is none.
  int nearest(const Eigen::Vector3f& q, double max_distance, float& squared) const {
    squared = std::numeric_limits<float>::max();
    if (points_.empty() || !q.allFinite()) return -1;
    const auto r = static_cast<float>(max_distance);
    // Outside the box grown by the radius: nothing within reach.
    if (((q - origin_).array() < -r).any() ||
        ((q - origin_).array() > dims_.cast<float>().array() * cell_ + r).any()) {
      return -1;
    }
    const Eigen::Vector3i c = cell_of(q);
    const int shells = static_cast<int>(std::ceil(r / cell_));
    float best = r * r;
    int found = -1;
    for (int k = 0; k <= shells; ++k) {
      visit_shell(c, k, [&](std::uint32_t cell) {
        for (std::uint32_t j = begin_[cell]; j < begin_[cell + 1]; ++j) {
          const float d = (points_[j] - q).squaredNorm();
          if (d <= best) {
            best = d;
            found = indices_[j];
          }
        }
      });
      const float reach = beyond(q, c, k);
      if (found >= 0 && best <= reach * reach) break;
    }
    if (found >= 0) squared = best;
    return found;
  }

  /// The indices of the `k` points nearest `q` (fewer when the cloud has fewer), nearest first,
  /// in `indices` (resized), with their squared distances in `squared`.
  void nearest_k(const Eigen::Vector3f& q, std::size_t k, std::vector<int>& indices,
                 std::vector<float>& squared) const {
    indices.clear();
    squared.clear();
    if (points_.empty() || k == 0 || !q.allFinite()) return;
    k = std::min(k, points_.size());
    const Eigen::Vector3i c = cell_of(q);
    // The farthest cell of the grid from c bounds the shells.
    const int shells = c.array().abs().max((dims_.array() - 1 - c.array()).abs()).maxCoeff();
    for (int s = 0; s <= shells; ++s) {
      visit_shell(c, s, [&](std::uint32_t cell) {
        for (std::uint32_t j = begin_[cell]; j < begin_[cell + 1]; ++j) {
          const float d = (points_[j] - q).squaredNorm();
          if (squared.size() == k && d >= squared.back()) continue;
          // Insertion into the sorted list of the best k so far.
          std::size_t at = squared.size() < k ? squared.size() : k - 1;
          if (squared.size() < k) {
            squared.push_back(d);
            indices.push_back(indices_[j]);
          }
          for (; at > 0 && squared[at - 1] > d; --at) {
            squared[at] = squared[at - 1];
            indices[at] = indices[at - 1];
          }
          squared[at] = d;
          indices[at] = indices_[j];
        }
      });
      const float reach = beyond(q, c, s);
      if (squared.size() == k && squared.back() <= reach * reach) break;
    }
  }

 private:
  static constexpr double kMaxCells = 4.0e6;
  static constexpr float kMinCell = 1e-4F;
  /// The cell over the spacing estimate. On benchmarks/bench_tracker.py (best median of five
  /// runs, ms a frame): 0.7: 4.4, 1.0: 4.7, 1.5: 4.7, 2.0: 5.1; the estimate is high for a
  /// cloud of more than one face.
  static constexpr double kSpacingFactor = 0.7;
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  /// The distance from `q`, in cell `c`, to the nearest point outside the shells 0..k around c:
  /// no point of a later shell is closer.
  float beyond(const Eigen::Vector3f& q, const Eigen::Vector3i& c, int k) const {
    const Eigen::Array3f within = (q - origin_).array() / cell_ - c.cast<float>().array();
    const float margin = std::max(0.0F, within.min(1.0F - within).minCoeff());
    return (static_cast<float>(k) + margin) * cell_;
  }
  Eigen::Vector3i cell_of(const Eigen::Vector3f& p) const {
    return ((p - origin_) / cell_).array().floor().cast<int>();
  }
  std::size_t flat(const Eigen::Vector3i& c) const {
    return (static_cast<std::size_t>(c.z()) * static_cast<std::size_t>(dims_.y()) +
            static_cast<std::size_t>(c.y())) *
               static_cast<std::size_t>(dims_.x()) +
           static_cast<std::size_t>(c.x());
  }
  /// Calls `visit(cell)` for the cells of the grid at Chebyshev distance exactly `k` from `c`.
  template <typename Visit>
  void visit_shell(const Eigen::Vector3i& c, int k, Visit&& visit) const {
    const Eigen::Vector3i lo = (c.array() - k).max(0);
    const Eigen::Vector3i hi = (c.array() + k).min(dims_.array() - 1);
    for (int z = lo.z(); z <= hi.z(); ++z) {
      const bool z_face = std::abs(z - c.z()) == k;
      for (int y = lo.y(); y <= hi.y(); ++y) {
        const bool face = z_face || std::abs(y - c.y()) == k;
        const std::size_t row = flat(Eigen::Vector3i(0, y, z));
        if (face) {
          for (int x = lo.x(); x <= hi.x(); ++x) visit(static_cast<std::uint32_t>(row + x));
        } else {
          // Inside the shell's z and y range only the two x faces belong to it.
          if (c.x() - k >= 0 && c.x() - k < dims_.x())
            visit(static_cast<std::uint32_t>(row + c.x() - k));
          if (k > 0 && c.x() + k >= 0 && c.x() + k < dims_.x())
            visit(static_cast<std::uint32_t>(row + c.x() + k));
        }
      }
    }
  }

  float cell_ = 1.0F;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> begin_;     ///< cell -> its first point in points_ (one past: next's)
  std::vector<Eigen::Vector3f> points_;  ///< grouped by cell
  std::vector<int> indices_;             ///< each grouped point's index in the cloud
};

}  // namespace cplace
