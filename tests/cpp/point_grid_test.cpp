#include "point_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace cplace {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

float squared_distance(const pcl::PointXYZ& p, const Eigen::Vector3f& q) {
  return (p.getVector3fMap() - q).squaredNorm();
}

/// The squared distances of the finite points of `cloud` to `q`, smallest first.
std::vector<float> sorted_distances(const Cloud& cloud, const Eigen::Vector3f& q) {
  std::vector<float> d;
  for (const auto& p : cloud) {
    if (p.getVector3fMap().allFinite()) d.push_back(squared_distance(p, q));
  }
  std::sort(d.begin(), d.end());
  return d;
}

/// Clouds of different shapes: a solid box, the faces of a box (the tracker's clouds), a plane, a
/// line, one point repeated, and a sparse cloud with two far clusters and a non-finite point.
std::vector<std::pair<std::string, Cloud>> clouds() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0F, 1.0F);
  std::vector<std::pair<std::string, Cloud>> out;
  Cloud solid, faces, plane, line, repeated, sparse;
  for (int i = 0; i < 2000; ++i) {
    solid.push_back(pcl::PointXYZ(0.1F * u(rng), 0.2F * u(rng), 0.05F * u(rng)));
    Eigen::Vector3f f(0.03F * u(rng), 0.08F * u(rng), 0.1F * u(rng));
    const int axis = i % 3;
    f[axis] = (u(rng) < 0 ? -1.0F : 1.0F) * Eigen::Vector3f(0.03F, 0.08F, 0.1F)[axis];
    faces.push_back(pcl::PointXYZ(f.x(), f.y(), f.z()));
    plane.push_back(pcl::PointXYZ(0.3F * u(rng), 0.3F * u(rng), 0.5F));
    line.push_back(pcl::PointXYZ(u(rng), 0.0F, 0.0F));
    repeated.push_back(pcl::PointXYZ(0.2F, -0.1F, 0.3F));
  }
  sparse.push_back(pcl::PointXYZ(0.0F, 0.0F, 0.0F));
  sparse.push_back(pcl::PointXYZ(0.001F, 0.0F, 0.0F));
  sparse.push_back(pcl::PointXYZ(std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F));
  sparse.push_back(pcl::PointXYZ(2.0F, 1.0F, -1.0F));
  sparse.push_back(pcl::PointXYZ(2.0F, 1.002F, -1.0F));
  out.emplace_back("solid", solid);
  out.emplace_back("faces", faces);
  out.emplace_back("plane", plane);
  out.emplace_back("line", line);
  out.emplace_back("repeated", repeated);
  out.emplace_back("sparse", sparse);
  return out;
}

/// Queries near and far from the cloud: jittered cloud points and points of a box twice its size.
std::vector<Eigen::Vector3f> queries(const Cloud& cloud, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0F, 1.0F);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9F), hi = -lo;
  for (const auto& p : cloud) {
    if (!p.getVector3fMap().allFinite()) continue;
    lo = lo.cwiseMin(p.getVector3fMap());
    hi = hi.cwiseMax(p.getVector3fMap());
  }
  const Eigen::Vector3f center = 0.5F * (lo + hi);
  const Eigen::Vector3f half = (0.5F * (hi - lo)).cwiseMax(0.01F);
  std::vector<Eigen::Vector3f> out;
  for (int i = 0; i < 300; ++i) {
    const auto& p = cloud[static_cast<std::size_t>(i * 7) % cloud.size()];
    if (p.getVector3fMap().allFinite()) {
      out.push_back(p.getVector3fMap() + 0.004F * Eigen::Vector3f(u(rng), u(rng), u(rng)));
    }
    out.push_back(center + 2.0F * half.cwiseProduct(Eigen::Vector3f(u(rng), u(rng), u(rng))));
  }
  return out;
}

TEST(PointGridTest, NearestWithinARadiusIsTheBruteForceNearest) {
  std::mt19937 rng(3);
  for (const auto& [name, cloud] : clouds()) {
    const PointGrid grid(cloud);
    for (const double radius : {0.001, 0.006, 0.02, 0.3, 10.0}) {
      for (const Eigen::Vector3f& q : queries(cloud, rng)) {
        const std::vector<float> all = sorted_distances(cloud, q);
        const auto limit = static_cast<float>(radius * radius);
        float squared = 0.0F;
        const int j = grid.nearest(q, radius, squared);
        SCOPED_TRACE(name + " radius " + std::to_string(radius));
        if (all.front() > limit * (1.0F + 1e-5F)) {
          EXPECT_EQ(j, -1);
        } else if (all.front() < limit * (1.0F - 1e-5F)) {
          ASSERT_GE(j, 0);
          EXPECT_FLOAT_EQ(squared, all.front());
          EXPECT_FLOAT_EQ(squared_distance(cloud[static_cast<std::size_t>(j)], q), squared);
        }
      }
    }
  }
}

TEST(PointGridTest, KNearestAreTheBruteForceKNearestInOrder) {
  std::mt19937 rng(5);
  for (const auto& [name, cloud] : clouds()) {
    const PointGrid grid(cloud);
    std::vector<int> indices;
    std::vector<float> squared;
    for (const std::size_t k : {1U, 3U, 10U, 50U}) {
      for (const Eigen::Vector3f& q : queries(cloud, rng)) {
        const std::vector<float> all = sorted_distances(cloud, q);
        grid.nearest_k(q, k, indices, squared);
        SCOPED_TRACE(name + " k " + std::to_string(k));
        ASSERT_EQ(squared.size(), std::min(k, all.size()));
        ASSERT_EQ(indices.size(), squared.size());
        for (std::size_t i = 0; i < squared.size(); ++i) {
          EXPECT_FLOAT_EQ(squared[i], all[i]);
          EXPECT_FLOAT_EQ(squared_distance(cloud[static_cast<std::size_t>(indices[i])], q),
                          squared[i]);
        }
        std::vector<int> distinct = indices;
        std::sort(distinct.begin(), distinct.end());
        EXPECT_EQ(std::unique(distinct.begin(), distinct.end()), distinct.end());
      }
    }
  }
}

TEST(PointGridTest, AnEmptyOrNonFiniteCloudAndNonFiniteQueriesFindNothing) {
  Cloud empty, nan;
  nan.push_back(pcl::PointXYZ(std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F));
  std::vector<int> indices;
  std::vector<float> squared;
  for (const Cloud* cloud : {&empty, &nan}) {
    const PointGrid grid(*cloud);
    float d = 0.0F;
    EXPECT_EQ(grid.nearest(Eigen::Vector3f::Zero(), 1.0, d), -1);
    grid.nearest_k(Eigen::Vector3f::Zero(), 5, indices, squared);
    EXPECT_TRUE(indices.empty());
  }
  Cloud one;
  one.push_back(pcl::PointXYZ(0.0F, 0.0F, 0.0F));
  const PointGrid grid(one);
  float d = 0.0F;
  const Eigen::Vector3f bad(std::numeric_limits<float>::infinity(), 0.0F, 0.0F);
  EXPECT_EQ(grid.nearest(bad, 1.0, d), -1);
  grid.nearest_k(bad, 1, indices, squared);
  EXPECT_TRUE(indices.empty());
  EXPECT_EQ(grid.nearest(Eigen::Vector3f(0.5F, 0.0F, 0.0F), 1.0, d), 0);
  EXPECT_FLOAT_EQ(d, 0.25F);
}

}  // namespace
}  // namespace cplace
