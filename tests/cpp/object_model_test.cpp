#include "cplace/object_model.h"

#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include "cplace/voxel_set.h"
#include "support/raycast_scene.h"

namespace cplace {
namespace {

using testing::orbit_camera;
using testing::Scene;
using testing::Shape;

constexpr double kTable = 0.75;

CameraIntrinsics test_camera() { return CameraIntrinsics::from_vertical_fov(320, 240, 40.0); }

// Whether `world` lies in a voxel of S ∪ U or in one of its 26 neighbours.
bool within_one_voxel_of_conservative(const ObjectModel& model, const Eigen::Vector3d& world) {
  const VoxelKey key = model.key_of(model.T_world_object().inverse() * world);
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k) {
        const VoxelKey n = key + VoxelKey(i, j, k);
        if (model.is_observed(n) || model.is_unobserved(n)) return true;
      }
  return false;
}

// Checks the invariants of Sec. IV against the true shape: S ∩ U = ∅, every true point within
// one voxel of S ∪ U (conservative), every S voxel within one voxel of the true surface
// (optimistic).
void expect_invariants(const ObjectModel& model, const Shape& truth, std::mt19937& rng) {
  for (const std::uint64_t key : model.observed()) {
    ASSERT_FALSE(model.unobserved().contains(key)) << "S and U intersect";
  }
  std::vector<Eigen::Vector3d> samples = testing::interior_samples(truth, 1500, rng);
  const std::vector<Eigen::Vector3d> surface = testing::surface_samples(truth, 1500, rng);
  samples.insert(samples.end(), surface.begin(), surface.end());
  int missed = 0;
  for (const Eigen::Vector3d& p : samples)
    missed += within_one_voxel_of_conservative(model, p) ? 0 : 1;
  EXPECT_EQ(missed, 0) << "of " << samples.size() << " true points, outside S ∪ U by > 1 voxel";
  const Points observed = model.observed_points(Frame::kWorld);
  ASSERT_GT(observed.rows(), 0);
  double worst = 0.0;
  for (Eigen::Index n = 0; n < observed.rows(); ++n) {
    worst = std::max(worst, std::abs(truth.signed_distance(observed.row(n).transpose())));
  }
  EXPECT_LE(worst, model.resolution() + 1e-9) << "an S voxel lies off the true surface";
}

ObjectModel model_from(const Scene& scene, const Eigen::Isometry3d& camera,
                       const ObjectModelParams& params = {}) {
  const auto k = test_camera();
  const auto view = scene.render(k, camera);
  return ObjectModel::from_view(k, view.depth, view.mask, camera, scene.table_height, params);
}

ViewUpdateStats update_from(ObjectModel& model, const Scene& scene,
                            const Eigen::Isometry3d& camera) {
  const auto k = test_camera();
  const auto view = scene.render(k, camera);
  return model.update(k, view.depth, view.mask, camera, model.T_world_object());  // object at rest
}

Scene scene_with(const Shape& target) { return Scene{kTable, {target}}; }

TEST(VoxelSet, MatchesAReferenceSetUnderRandomInsertAndErase) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coordinate(-40, 40);
  VoxelSet set;
  std::unordered_set<std::uint64_t> reference;
  for (int step = 0; step < 20000; ++step) {
    const std::uint64_t key = pack_voxel_key(coordinate(rng), coordinate(rng), coordinate(rng) / 8);
    if (rng() % 3 == 0) {
      EXPECT_EQ(set.erase(key), reference.erase(key) == 1);
    } else {
      EXPECT_EQ(set.insert(key), reference.insert(key).second);
    }
    if (step % 997 == 0) {
      for (const std::uint64_t k : reference) ASSERT_TRUE(set.contains(k));
    }
  }
  ASSERT_EQ(set.size(), reference.size());
  std::vector<std::uint64_t> keys = set.keys();
  std::vector<std::uint64_t> expected(reference.begin(), reference.end());
  std::sort(keys.begin(), keys.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(keys, expected);
}

TEST(VoxelSet, PackedKeysRoundTrip) {
  for (const VoxelKey& key : {VoxelKey(0, 0, 0), VoxelKey(-1, 2, -3),
                              VoxelKey(kVoxelKeyLimit - 1, -kVoxelKeyLimit + 1, 17)}) {
    EXPECT_EQ(unpack_voxel_key(pack_voxel_key(key)), key);
    EXPECT_NE(pack_voxel_key(key), 0u);
  }
}

TEST(ObjectModel, FirstViewOfABoxIsConservativeAndOptimistic) {
  std::mt19937 rng(1);
  const Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.4);
  const Scene scene = scene_with(box);
  const Eigen::Isometry3d camera = orbit_camera({0, 0, kTable + 0.1}, 0.7, 0.3, 0.6);
  const ObjectModel model = model_from(scene, camera);
  EXPECT_GT(model.num_observed(), 500u);
  EXPECT_GT(model.num_unobserved(), model.num_observed());
  expect_invariants(model, box, rng);
  // The frame: rotation of the camera, origin at the centroid of the masked points (on the box).
  EXPECT_TRUE(model.T_world_object().linear().isApprox(camera.linear()));
  EXPECT_LT(box.signed_distance(model.T_world_object().translation()), 0.01);
  // Nothing below the table, nothing beyond max_dim.
  const Points world = model.unobserved_points(Frame::kWorld);
  EXPECT_GE(world.col(2).minCoeff(), kTable + model.params().table_margin);
  EXPECT_LT(model.conservative_points().rowwise().norm().maxCoeff(), model.params().max_dim);
}

TEST(ObjectModel, UpdatesKeepTheInvariantsAndTheOppositeViewRemovesMostOfU) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 3; ++trial) {
    std::uniform_real_distribution<double> angle(-M_PI, M_PI);
    std::uniform_real_distribution<double> elevation(0.3, 0.8);
    const Shape shape =
        trial == 1
            ? Shape::standing(Shape::cylinder(0.075, 0.25), kTable, 0.02, -0.01, angle(rng))
            : Shape::standing(Shape::box({0.038, 0.089, 0.175}), kTable, 0.0, 0.01, angle(rng));
    const Scene scene = scene_with(shape);
    const Eigen::Vector3d centre = shape.T_world_shape.translation();
    const double azimuth = angle(rng);
    ObjectModel model = model_from(scene, orbit_camera(centre, 0.7, azimuth, elevation(rng)));
    const std::size_t first_u = model.num_unobserved();
    std::size_t size = model.num_conservative();
    const ViewUpdateStats stats =
        update_from(model, scene, orbit_camera(centre, 0.7, azimuth + M_PI, elevation(rng)));
    EXPECT_GT(stats.newly_observed, 0u);
    EXPECT_GT(stats.carved, 0u);
    EXPECT_LE(model.num_conservative(), size);
    EXPECT_LT(model.num_unobserved(), first_u / 2) << "trial " << trial;
    expect_invariants(model, shape, rng);
    size = model.num_conservative();
    update_from(model, scene, orbit_camera(centre, 0.7, azimuth + 0.5 * M_PI, 1.2));
    EXPECT_LE(model.num_conservative(), size);
    expect_invariants(model, shape, rng);
  }
}

TEST(ObjectModel, MovingTheObjectAndTheCameraTogetherChangesNothing) {
  // The update depends only on the object's pose relative to the camera.
  const Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.2);
  const Scene scene = scene_with(box);
  const Eigen::Vector3d centre = box.T_world_shape.translation();
  const auto k = test_camera();
  const Eigen::Isometry3d first = orbit_camera(centre, 0.7, 0.0, 0.5);
  const Eigen::Isometry3d second = orbit_camera(centre, 0.7, 2.5, 0.4);
  const auto view = scene.render(k, second);
  ObjectModel a = model_from(scene, first);
  ObjectModel b = a;
  a.update(k, view.depth, view.mask, second, a.T_world_object());
  const Eigen::Isometry3d motion = Eigen::Translation3d(0.3, -0.2, 0.1) *
                                   Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 2, 3).normalized());
  b.update(k, view.depth, view.mask, motion * second, motion * b.T_world_object());
  EXPECT_EQ(a.num_observed(), b.num_observed());
  EXPECT_EQ(a.num_unobserved(), b.num_unobserved());
  for (const std::uint64_t key : a.unobserved()) ASSERT_TRUE(b.unobserved().contains(key));
  EXPECT_TRUE(b.T_world_object().isApprox(motion * a.T_world_object()));
}

TEST(ObjectModel, OccluderPixelsNeverCarve) {
  const Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.2);
  const Scene scene = scene_with(box);
  const Eigen::Vector3d centre = box.T_world_shape.translation();
  const auto k = test_camera();
  ObjectModel model = model_from(scene, orbit_camera(centre, 0.7, 0.0, 0.5));
  const Eigen::Isometry3d second = orbit_camera(centre, 0.7, M_PI, 0.5);
  const auto view = scene.render(k, second);
  const MaskImage everything = MaskImage::Ones(k.height, k.width);
  const std::size_t before = model.num_conservative();
  const ViewUpdateStats stats =
      model.update(k, view.depth, view.mask, second, model.T_world_object(), &everything);
  EXPECT_EQ(stats.carved, 0u);
  EXPECT_EQ(model.num_conservative(), before);
  // Half the image occluded: less is carved than with no occluder.
  MaskImage left = MaskImage::Zero(k.height, k.width);
  left.leftCols(k.width / 2).setOnes();
  ObjectModel half = model_from(scene, orbit_camera(centre, 0.7, 0.0, 0.5));
  ObjectModel none = half;
  const auto half_stats =
      half.update(k, view.depth, view.mask, second, half.T_world_object(), &left);
  const auto none_stats = none.update(k, view.depth, view.mask, second, none.T_world_object());
  EXPECT_LT(half_stats.carved, none_stats.carved);
  EXPECT_GT(half_stats.carved, 0u);
}

// The U voxels whose centre's own ray from the camera meets the table, before any shape, more
// than depth_margin beyond the centre, with no target pixel within the carve footprint of the
// centre's pixel: space the view shows to be empty in front of the table.
std::size_t unobserved_in_front_of_the_table(const ObjectModel& model, const Scene& scene,
                                             const CameraIntrinsics& k,
                                             const Eigen::Isometry3d& camera,
                                             const MaskImage& mask) {
  const Points world = model.unobserved_points(Frame::kWorld);
  const Eigen::Vector3d eye = camera.translation();
  const int footprint = model.params().carve_footprint;
  std::size_t count = 0;
  for (Eigen::Index n = 0; n < world.rows(); ++n) {
    const Eigen::Vector3d p = camera.inverse() * Eigen::Vector3d(world.row(n).transpose());
    const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
    if (p.z() <= 0.0 || !k.contains(u, v)) continue;
    const int c = static_cast<int>(u + 0.5), r = static_cast<int>(v + 0.5);
    bool near_target = false;
    for (int dr = -footprint; dr <= footprint; ++dr) {
      for (int dc = -footprint; dc <= footprint; ++dc) {
        const int rr = std::clamp(r + dr, 0, k.height - 1), cc = std::clamp(c + dc, 0, k.width - 1);
        near_target = near_target || mask(rr, cc) != 0;
      }
    }
    if (near_target) continue;
    const Eigen::Vector3d direction = camera.linear() * (p / p.z());  // t along it is the depth
    if (direction.z() >= 0.0) continue;
    const double table = (scene.table_height - eye.z()) / direction.z();
    bool shape_first = false;
    for (const Shape& shape : scene.shapes) shape_first |= shape.intersect(eye, direction) < table;
    if (!shape_first && table - p.z() > model.params().depth_margin + 1e-9) ++count;
  }
  return count;
}

TEST(ObjectModel, NoUnobservedVoxelLiesWhereANoiseFreeViewShowsTheTable) {
  // Random boxes and cylinders, random cameras: every ray that reaches the table carves all of U
  // in front of it. Without the table plane (table_band 0) the pixel's depth, sampled at its
  // centre, leaves voxels that straddle the table top (the property would fail).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), side(0.04, 0.2), rise(0.35, 1.3);
  std::uniform_real_distribution<double> distance(0.55, 1.0);
  const auto k = test_camera();
  std::size_t without_plane = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Shape shape = trial % 3 == 2
                            ? Shape::standing(Shape::cylinder(side(rng), side(rng) + 0.05), kTable,
                                              0, 0, angle(rng))
                            : Shape::standing(Shape::box({side(rng), side(rng), side(rng)}), kTable,
                                              0, 0, angle(rng));
    const Scene scene = scene_with(shape);
    const Eigen::Isometry3d camera =
        orbit_camera(shape.T_world_shape.translation(), distance(rng), angle(rng), rise(rng));
    const auto view = scene.render(k, camera);
    const ObjectModel model =
        ObjectModel::from_view(k, view.depth, view.mask, camera, kTable, ObjectModelParams{});
    EXPECT_EQ(unobserved_in_front_of_the_table(model, scene, k, camera, view.mask), 0u)
        << "trial " << trial;
    expect_invariants(model, shape, rng);
    ObjectModelParams no_plane;
    no_plane.table_band = 0.0;
    const ObjectModel raw =
        ObjectModel::from_view(k, view.depth, view.mask, camera, kTable, no_plane);
    without_plane += unobserved_in_front_of_the_table(raw, scene, k, camera, view.mask);
  }
  EXPECT_GT(without_plane, 0u);
}

// Whether every U voxel is 26-connected to an S voxel through S ∪ U.
bool unobserved_connected_to_observed(const ObjectModel& model) {
  std::unordered_set<std::uint64_t> reached(model.observed().begin(), model.observed().end());
  std::vector<VoxelKey> stack;
  for (const std::uint64_t key : model.observed()) stack.push_back(unpack_voxel_key(key));
  while (!stack.empty()) {
    const VoxelKey key = stack.back();
    stack.pop_back();
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int l = -1; l <= 1; ++l) {
          const VoxelKey n = key + VoxelKey(i, j, l);
          if (model.is_unobserved(n) && reached.insert(pack_voxel_key(n)).second) {
            stack.push_back(n);
          }
        }
  }
  for (const std::uint64_t key : model.unobserved()) {
    if (reached.count(key) == 0) return false;
  }
  return true;
}

TEST(ObjectModel, UnobservedIslandsAwayFromTheObjectAreRemoved) {
  // A patch of drop-outs on the table beside the box, too wide to be filled from its neighbours:
  // each of its rays leaves a column of U above the table that cannot belong to the box.
  std::mt19937 rng(6);
  const Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.3);
  const Scene scene = scene_with(box);
  const auto k = test_camera();
  const Eigen::Isometry3d camera = orbit_camera(box.T_world_shape.translation(), 0.7, 0.4, 0.6);
  auto view = scene.render(k, camera);
  const Eigen::Vector3d beside = camera.inverse() * Eigen::Vector3d(0.0, 0.17, kTable);
  const int c = static_cast<int>(k.fx * beside.x() / beside.z() + k.cx);
  const int r = static_cast<int>(k.fy * beside.y() / beside.z() + k.cy);
  ASSERT_TRUE(k.contains(c - 6, r - 6) && k.contains(c + 6, r + 6));
  ASSERT_EQ(view.mask.block(r - 6, c - 6, 13, 13).sum(), 0);
  view.depth.block(r - 6, c - 6, 13, 13).setZero();

  ObjectModelParams keep_all;
  keep_all.keep_connected = false;
  const ObjectModel raw =
      ObjectModel::from_view(k, view.depth, view.mask, camera, kTable, keep_all);
  EXPECT_FALSE(unobserved_connected_to_observed(raw));
  const ObjectModel model = ObjectModel::from_view(k, view.depth, view.mask, camera, kTable);
  EXPECT_TRUE(unobserved_connected_to_observed(model));
  EXPECT_LT(model.num_unobserved(), raw.num_unobserved());
  expect_invariants(model, box, rng);
  for (const std::uint64_t key : model.unobserved()) ASSERT_TRUE(raw.unobserved().contains(key));

  // Views keep it so, and account for what they remove.
  ObjectModel updated = model;
  const std::size_t before = updated.num_conservative();
  const auto second = scene.render(k, orbit_camera(box.T_world_shape.translation(), 0.7, 2.4, 0.5));
  const ViewUpdateStats stats = updated.update(
      k, second.depth, second.mask, orbit_camera(box.T_world_shape.translation(), 0.7, 2.4, 0.5),
      updated.T_world_object());
  EXPECT_EQ(updated.num_conservative(), before - stats.carved - stats.disconnected);
  EXPECT_TRUE(unobserved_connected_to_observed(updated));
  expect_invariants(updated, box, rng);
}

TEST(ObjectModel, EnclosingBoxContainsTheObjectAndTightensWithViewsFromAllSides) {
  const Eigen::Vector3d size(0.06, 0.158, 0.21);
  const Shape box = Shape::standing(Shape::box(size), kTable, 0.0, 0.0, 0.7);
  const Scene scene = scene_with(box);
  const Eigen::Vector3d centre = box.T_world_shape.translation();
  // A wider, finer camera than the other tests': every voxel within max_dim must be seen by some
  // view for the estimate to close in on the object.
  const auto k = CameraIntrinsics::from_vertical_fov(480, 360, 60.0);
  auto view_from = [&](const Eigen::Isometry3d& camera) { return scene.render(k, camera); };
  const Eigen::Isometry3d first_camera = orbit_camera(centre, 0.9, 0.0, 0.5);
  const auto first_view = view_from(first_camera);
  ObjectModel model =
      ObjectModel::from_view(k, first_view.depth, first_view.mask, first_camera, kTable);
  auto update = [&](const Eigen::Isometry3d& camera) {
    const auto view = view_from(camera);
    model.update(k, view.depth, view.mask, camera, model.T_world_object());
  };
  const double res = model.resolution();
  auto contains_true_box = [&](const OrientedBox& b) {
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d local((corner & 1 ? 0.5 : -0.5) * size.x(),
                                  (corner & 2 ? 0.5 : -0.5) * size.y(),
                                  (corner & 4 ? 0.5 : -0.5) * size.z());
      if (!b.contains(box.T_world_shape * local, std::sqrt(3.0) * res)) return false;
    }
    return true;
  };
  const OrientedBox first = model.enclosing_box(true, Frame::kWorld);
  EXPECT_TRUE(contains_true_box(first));
  const double first_volume = first.volume();
  for (int view = 1; view < 8; ++view) {
    update(orbit_camera(centre, 0.9, view * M_PI / 4, view % 2 ? 0.3 : 0.7));
    EXPECT_TRUE(contains_true_box(model.enclosing_box(true, Frame::kWorld))) << "view " << view;
  }
  update(orbit_camera(centre, 0.9, 0.2, 1.45));
  const OrientedBox last = model.enclosing_box(true, Frame::kWorld);
  EXPECT_TRUE(contains_true_box(last));
  EXPECT_LT(last.volume(), first_volume);
  std::array<double, 3> truth = {size.x(), size.y(), size.z()};
  std::sort(truth.begin(), truth.end(), std::greater<>());
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(last.extents(i), truth[i] + 4.0 * res) << "axis " << i;
    EXPECT_GE(last.extents(i), truth[i] - 2.0 * res) << "axis " << i;
  }
  // The world-frame box is the object-frame box moved by the model's pose.
  const OrientedBox in_object = model.enclosing_box(true, Frame::kObject);
  EXPECT_TRUE((model.T_world_object() * in_object.pose).isApprox(last.pose));
  // The optimistic box is no larger than the conservative one (up to the orientation search's
  // approximation of the minimum).
  EXPECT_LE(model.enclosing_box(false).volume(), last.volume() * 1.02);
}

TEST(MinimumVolumeBox, FitsRotatedBoxesTightly) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> side(0.02, 0.3);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector3d half(side(rng), side(rng), side(rng));
    const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
    Points points(400, 3);
    for (int n = 0; n < points.rows(); ++n) {
      Eigen::Vector3d local(unit(rng), unit(rng), unit(rng));
      local(n % 3) = n % 2 ? 1.0 : -1.0;  // on the faces
      points.row(n) = (q * local.cwiseProduct(half)).transpose();
    }
    const OrientedBox box = minimum_volume_box(points, 0.0);
    for (int n = 0; n < points.rows(); ++n)
      ASSERT_TRUE(box.contains(points.row(n).transpose(), 1e-9));
    EXPECT_LE(box.volume(), 8.0 * half.prod() * 1.03) << "trial " << trial;
    EXPECT_GE(box.extents(0), box.extents(1));
    EXPECT_GE(box.extents(1), box.extents(2));
    EXPECT_NEAR(box.pose.linear().determinant(), 1.0, 1e-9);
  }
  // Cube padding: a single centre gives the cube itself.
  const OrientedBox cube = minimum_volume_box(Points::Zero(1, 3), 0.5);
  EXPECT_NEAR(cube.volume(), 1.0, 1e-9);
}

// The next-best view of Sec. IV: the viewpoint that exposes the most U. A box seen once from one
// side: seen again from there, almost nothing new shows; from any other side much does, and the
// best viewpoint shows far less once its view has updated the model.
TEST(NextBestView, OnlyANewViewpointExposesUnobservedSpaceAndItsUpdateUsesItUp) {
  const CameraIntrinsics k = test_camera();
  const Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.4);
  const Scene scene = scene_with(box);
  const Eigen::Vector3d centre(0, 0, kTable + 0.1);
  const Eigen::Isometry3d first = orbit_camera(centre, 0.7, 0.3, 0.6);
  ObjectModel model = model_from(scene, first);
  // Candidates: the object seen from cameras around it (the object stays, the camera moves).
  std::vector<Eigen::Isometry3d> cameras;
  for (double azimuth : {0.3, 0.3 + M_PI / 2, 0.3 + M_PI, 0.3 - M_PI / 2}) {
    cameras.push_back(orbit_camera(centre, 0.7, azimuth, 0.6));
  }
  std::vector<Eigen::Isometry3d> candidates;
  for (const auto& camera : cameras)
    candidates.push_back(camera.inverse() * model.T_world_object());
  const std::vector<double> scores = next_best_view_scores(model, candidates, k);
  ASSERT_EQ(scores.size(), candidates.size());
  // From the first viewpoint, the U behind the seen surface stays hidden behind it.
  EXPECT_LT(scores[0], 0.05 * static_cast<double>(model.num_unobserved()));
  // The best is the one with the largest score, and any other side shows far more than the first.
  const std::size_t best = next_best_view(model, candidates, k);
  EXPECT_EQ(scores[best], *std::max_element(scores.begin(), scores.end()));
  for (std::size_t i = 1; i < scores.size(); ++i) {
    EXPECT_GT(scores[i], 10.0 * std::max(1.0, scores[0])) << i;
  }
  // After that view's update, the same viewpoint exposes far less.
  update_from(model, scene, cameras[best]);
  candidates[best] = cameras[best].inverse() * model.T_world_object();
  const std::vector<double> again = next_best_view_scores(model, candidates, k);
  EXPECT_LT(again[best], 0.2 * scores[best]);
  EXPECT_THROW(next_best_view(model, {}, k), std::invalid_argument);
}

// A standing box seen once from the front (its +x face), and the model of that view.
struct BoxSeenFromTheFront {
  Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.0);
  Scene scene = scene_with(box);
  Eigen::Vector3d centre = box.T_world_shape.translation();
  Eigen::Isometry3d camera = orbit_camera(centre, 0.7, 0.0, 0.4);
  ObjectModel model = model_from(scene, camera);
};

TEST(NextBestView, TheBestViewOfABoxSeenFromTheFrontShowsItsBack) {
  const BoxSeenFromTheFront seen;
  const auto& [box, scene, centre, camera, model] = seen;
  // Candidates: the object turned about the world vertical through its centre in steps of 45
  // degrees, seen by the same camera. Turns 3, 4 and 5 show the -x face, the back.
  std::vector<Eigen::Isometry3d> candidates;
  std::vector<std::size_t> carved;
  const auto k = test_camera();
  for (int step = 0; step < 8; ++step) {
    const Eigen::Isometry3d turn = Eigen::Translation3d(centre) *
                                   Eigen::AngleAxisd(step * M_PI / 4, Eigen::Vector3d::UnitZ()) *
                                   Eigen::Translation3d(-centre);
    candidates.push_back(camera.inverse() * turn * model.T_world_object());
    // What that view would really carve: the same relative pose, made by moving the camera.
    ObjectModel copy = model;
    carved.push_back(update_from(copy, scene, turn.inverse() * camera).carved);
  }
  const std::vector<double> scores = next_best_view_scores(model, candidates, k);
  ASSERT_EQ(scores.size(), 8u);
  const std::size_t best = next_best_view(model, candidates, k);
  EXPECT_GE(best, 3u);
  EXPECT_LE(best, 5u);
  EXPECT_EQ(scores[best], *std::max_element(scores.begin(), scores.end()));
  EXPECT_LT(scores[0], 0.05 * scores[best]);  // the first view again exposes little
  // The chosen view carves nearly as much as the best of the candidates really would.
  EXPECT_GE(carved[best], 0.95 * *std::max_element(carved.begin(), carved.end()));
  // Scores count U voxels: never more than |U|, and at least what the view really carves.
  for (std::size_t i = 0; i < scores.size(); ++i) {
    EXPECT_LE(scores[i], static_cast<double>(model.num_unobserved()));
    EXPECT_GE(scores[i], static_cast<double>(carved[i])) << "candidate " << i;
  }
  EXPECT_THROW(next_best_view(model, {}, k), std::invalid_argument);
  Eigen::Isometry3d skewed = candidates[0];
  skewed.linear()(0, 1) += 0.5;
  EXPECT_THROW(next_best_view_scores(model, {skewed}, k), std::invalid_argument);
}

// Something in front of the object at a view (the robot's own arm) hides the U behind it: the
// score with it as occluder counts only the U that the view carves when its pixels are occluder
// pixels, which never carve.
TEST(NextBestView, AnOccluderInFrontHidesTheUnobservedSpaceBehindIt) {
  const BoxSeenFromTheFront seen;
  const auto& [box, scene, centre, camera, model] = seen;
  const auto k = test_camera();
  // The turn by 180 degrees shows the back; seen from there by the same camera.
  const Eigen::Isometry3d turn = Eigen::Translation3d(centre) *
                                 Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()) *
                                 Eigen::Translation3d(-centre);
  const Eigen::Isometry3d candidate = camera.inverse() * turn * model.T_world_object();
  const double open = next_best_view_scores(model, {candidate}, k)[0];
  ASSERT_GT(open, 100.0);
  const DepthImage none;
  EXPECT_EQ(next_best_view_scores(model, {candidate}, k, {none})[0], open);
  // A wall at 5 cm from the camera hides everything; one far behind the object hides nothing.
  EXPECT_EQ(next_best_view_scores(model, {candidate}, k,
                                  {DepthImage::Constant(k.height, k.width, 0.05f)})[0],
            0.0);
  EXPECT_EQ(next_best_view_scores(model, {candidate}, k,
                                  {DepthImage::Constant(k.height, k.width, 50.0f)})[0],
            open);
  // A screen over the left half of the image, 20 cm in front of the camera: part of U hides.
  DepthImage screen = DepthImage::Zero(k.height, k.width);
  screen.leftCols(k.width / 2).setConstant(0.2f);
  const double half = next_best_view_scores(model, {candidate}, k, {screen})[0];
  EXPECT_GT(half, 0.1 * open);
  EXPECT_LT(half, 0.9 * open);
  // What the view really carves with the screen's pixels as occluders is no more than the score
  // (as without an occluder, the score bounds the carving from above), and less than the open
  // view's carving.
  MaskImage occluder = MaskImage::Zero(k.height, k.width);
  occluder.leftCols(k.width / 2).setConstant(1);
  const Eigen::Isometry3d seen_from = turn.inverse() * camera;
  ObjectModel screened = model;
  ObjectModel unscreened = model;
  const auto view = scene.render(k, seen_from);
  const std::size_t carved_screened =
      screened.update(k, view.depth, view.mask, seen_from, model.T_world_object(), &occluder)
          .carved;
  const std::size_t carved_open =
      unscreened.update(k, view.depth, view.mask, seen_from, model.T_world_object()).carved;
  EXPECT_LE(static_cast<double>(carved_screened), half);
  EXPECT_LT(carved_screened, carved_open);
  // Bad occluders name the argument.
  EXPECT_THROW(next_best_view_scores(model, {candidate}, k, {screen, screen}),
               std::invalid_argument);
  EXPECT_THROW(next_best_view_scores(model, {candidate}, k, {DepthImage::Zero(4, 4)}),
               std::invalid_argument);
  EXPECT_THROW(next_best_view_scores(model, {candidate}, k,
                                     {DepthImage::Constant(k.height, k.width, -1.0f)}),
               std::invalid_argument);
}

TEST(ObjectModel, CollisionGeometryCoversTheVoxels) {
  const Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.3);
  const Scene scene = scene_with(box);
  const ObjectModel model =
      model_from(scene, orbit_camera(box.T_world_shape.translation(), 0.7, 0.0, 0.5));
  auto collides = [](const std::shared_ptr<fcl::CollisionGeometry<double>>& geometry,
                     const Eigen::Vector3d& at) {
    auto probe = std::make_shared<fcl::Boxd>(0.002, 0.002, 0.002);
    fcl::CollisionObjectd object(geometry);
    fcl::CollisionObjectd tool(probe, fcl::Transform3d(Eigen::Translation3d(at)));
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(&object, &tool, request, result);
    return result.isCollision();
  };
  const auto conservative = model.collision_geometry(true);
  const auto optimistic = model.collision_geometry(false);
  const Points unobserved = model.unobserved_points();
  const Points observed = model.observed_points();
  for (Eigen::Index n = 0; n < unobserved.rows(); n += unobserved.rows() / 50) {
    EXPECT_TRUE(collides(conservative, unobserved.row(n).transpose()));
    EXPECT_FALSE(collides(optimistic, unobserved.row(n).transpose()));
  }
  for (Eigen::Index n = 0; n < observed.rows(); n += observed.rows() / 50) {
    EXPECT_TRUE(collides(optimistic, observed.row(n).transpose()));
  }
  EXPECT_FALSE(collides(conservative, Eigen::Vector3d(0.5, 0.5, 0.5)));
}

template <typename F>
void expect_invalid(F&& f, const std::string& word) {
  try {
    f();
    FAIL() << "expected std::invalid_argument mentioning " << word;
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find(word), std::string::npos) << error.what();
  }
}

TEST(ObjectModel, RejectsBadInput) {
  const Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.3);
  const Scene scene = scene_with(box);
  const auto k = test_camera();
  const Eigen::Isometry3d camera = orbit_camera(box.T_world_shape.translation(), 0.7, 0.0, 0.5);
  const auto view = scene.render(k, camera);
  auto build = [&](const DepthImage& depth, const MaskImage& mask, const Eigen::Isometry3d& pose,
                   double table, const ObjectModelParams& params = {}) {
    return ObjectModel::from_view(k, depth, mask, pose, table, params);
  };
  expect_invalid([&] { build(view.depth, MaskImage::Zero(k.height, k.width), camera, kTable); },
                 "mask: empty");
  expect_invalid([&] { build(view.depth, MaskImage::Ones(k.height, k.width + 1), camera, kTable); },
                 "mask: shape");
  expect_invalid([&] { build(DepthImage::Zero(k.height, k.width), view.mask, camera, kTable); },
                 "depth: no valid pixel");
  DepthImage holes = view.depth;
  for (Eigen::Index i = 0; i < holes.size(); ++i) {
    if (view.mask.data()[i]) holes.data()[i] = std::numeric_limits<float>::quiet_NaN();
  }
  expect_invalid([&] { build(holes, view.mask, camera, kTable); }, "mask: none");
  Eigen::Isometry3d nan_pose = camera;
  nan_pose(0, 3) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid([&] { build(view.depth, view.mask, nan_pose, kTable); }, "T_world_camera");
  expect_invalid([&] { build(view.depth, view.mask, camera, kTable + 0.5); }, "table_height");
  expect_invalid([&] { build(view.depth, view.mask, camera, NAN); }, "table_height");
  ObjectModelParams bad;
  bad.resolution = -1.0;
  expect_invalid([&] { build(view.depth, view.mask, camera, kTable, bad); }, "resolution");
  bad = {};
  bad.max_dim = 10.0;
  expect_invalid([&] { build(view.depth, view.mask, camera, kTable, bad); }, "max_dim");
  bad = {};
  bad.depth_margin = NAN;
  expect_invalid([&] { build(view.depth, view.mask, camera, kTable, bad); }, "depth_margin");

  ObjectModel model = build(view.depth, view.mask, camera, kTable);
  const std::size_t before = model.num_conservative();
  expect_invalid([&] { model.update(k, view.depth, view.mask, camera, nan_pose); },
                 "T_world_object");
  expect_invalid(
      [&] { model.update(k, view.depth, MaskImage::Zero(k.height, k.width), camera, camera); },
      "mask: empty");
  const MaskImage small = MaskImage::Ones(2, 2);
  expect_invalid([&] { model.update(k, view.depth, view.mask, camera, camera, &small); },
                 "occluder_mask");
  EXPECT_EQ(model.num_conservative(), before);  // a rejected update changes nothing
  expect_invalid([&] { frame_from_string("camera"); }, "frame");
}

}  // namespace
}  // namespace cplace
