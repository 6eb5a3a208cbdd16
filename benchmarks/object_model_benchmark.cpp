// Object-model benchmark (issues 4, 16): for each of the five YCB-sized objects, 0.7 m from the
// sensor, build the model from a 640x480 and a 1280x720 view and update it with a second view;
// insert the same masked cloud into an octomap::OcTree (insertPointCloud, same resolution and
// sensor origin) for comparison; score 12 next-best-view candidates; and compare the two collision
// geometries the planner could use (an fcl::OcTree from OctoMap versus a BVH over the boundary
// faces of the voxels). Single-threaded. Targets: build and update <= 10 ms each at 640x480, <= 20
// ms at 1280x720; 12 NBV candidates
// <= 20 ms.
//
// Run: build/release/object_model_benchmark   (or `make bench`)

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cplace/camera.h"
#include "cplace/object_model.h"
#include "support/raycast_scene.h"

namespace {

using cplace::testing::orbit_camera;
using cplace::testing::Scene;
using cplace::testing::Shape;

constexpr double kTable = 0.75;

// CPU time of this thread, in milliseconds: on a shared machine the honest "one core" figure
// (wall time also counts the time other processes hold the core).
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Median thread CPU time of `repeats` runs of `work`.
double median_ms(int repeats, const std::function<void()>& work) {
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const double start = thread_cpu_ms();
    work();
    times.push_back(thread_cpu_ms() - start);
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  return times[times.size() / 2];
}

// The boundary faces of the voxel cubes (faces between a model voxel and an empty one), as
// triangles in a BVH: the alternative to the octree.
std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> boundary_bvh(const cplace::ObjectModel& model) {
  const double h = 0.5 * model.resolution();
  auto in_model = [&](const cplace::VoxelKey& key) {
    return model.is_observed(key) || model.is_unobserved(key);
  };
  std::vector<fcl::Vector3d> vertices;
  std::vector<fcl::Triangle> triangles;
  for (const cplace::VoxelSet* set : {&model.observed(), &model.unobserved()}) {
    for (const std::uint64_t packed : *set) {
      const cplace::VoxelKey key = cplace::unpack_voxel_key(packed);
      const Eigen::Vector3d c = model.centre_of(key);
      for (int axis = 0; axis < 3; ++axis) {
        for (int side = -1; side <= 1; side += 2) {
          cplace::VoxelKey neighbour = key;
          neighbour(axis) += side;
          if (in_model(neighbour)) continue;
          const Eigen::Vector3d n = Eigen::Vector3d::Unit(axis) * side;
          const Eigen::Vector3d a = Eigen::Vector3d::Unit((axis + 1) % 3);
          const Eigen::Vector3d b = Eigen::Vector3d::Unit((axis + 2) % 3);
          const int base = static_cast<int>(vertices.size());
          static const int kCorners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
          for (const auto& corner : kCorners) {
            vertices.push_back(c + h * (n + corner[0] * a + corner[1] * b));
          }
          triangles.emplace_back(base, base + 1, base + 2);
          triangles.emplace_back(base, base + 2, base + 3);
        }
      }
    }
  }
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  bvh->addSubModel(vertices, triangles);
  bvh->endModel();
  return bvh;
}

struct ObjectCase {
  std::string name;
  Shape shape;
};

// The simulated sensor's 90° horizontal field of view at `width` x `height`.
cplace::CameraIntrinsics sensor(int width, int height) {
  const double vertical = 2.0 * std::atan(std::tan(M_PI / 4.0) * height / width) * 180.0 / M_PI;
  return cplace::CameraIntrinsics::from_vertical_fov(width, height, vertical);
}

void run(const cplace::CameraIntrinsics& k) {
  const std::vector<ObjectCase> objects = {
      {"chips can (cyl 75x250)", Shape::cylinder(0.075, 0.25)},
      {"cracker box (60x158x210)", Shape::box({0.06, 0.158, 0.21})},
      {"sugar box (38x89x175)", Shape::box({0.038, 0.089, 0.175})},
      {"mustard bottle (50x85x175)", Shape::box({0.05, 0.085, 0.175})},
      {"bleach cleanser (98x65x250)", Shape::box({0.098, 0.065, 0.25})},
  };
  constexpr int kRepeats = 15;
  const cplace::ObjectModelParams params;
  std::printf(
      "\nobject model, %dx%d views (90 deg horizontal), resolution %.0f mm, max_dim %.2f m, one "
      "thread; median thread CPU time\n",
      k.width, k.height, 1000 * params.resolution, params.max_dim);
  std::printf("%-28s %8s %8s %9s %8s %7s %7s %9s %9s\n", "object", "build", "update", "build+upd",
              "octomap", "ratio", "|S|", "|U| 1st", "|U| 2nd");
  std::vector<double> nbv_times;
  for (const ObjectCase& object : objects) {
    const Shape shape = Shape::standing(object.shape, kTable, 0.0, 0.0, 0.4);
    const Scene scene{kTable, {shape}};
    const Eigen::Vector3d centre = shape.T_world_shape.translation();
    const Eigen::Isometry3d first = orbit_camera(centre, 0.7, 0.0, 0.6);
    const Eigen::Isometry3d second = orbit_camera(centre, 0.7, 2.6, 0.45);
    const auto view1 = scene.render(k, first);
    const auto view2 = scene.render(k, second);

    std::optional<cplace::ObjectModel> model;
    const double build = median_ms(kRepeats, [&] {
      model = cplace::ObjectModel::from_view(k, view1.depth, view1.mask, first, kTable);
    });
    const std::size_t first_u = model->num_unobserved();
    cplace::ObjectModel updated = *model;
    const double update = median_ms(kRepeats, [&] {
      updated = *model;  // copying is excluded below
      updated.update(k, view2.depth, view2.mask, second, updated.T_world_object());
    });
    const double copy = median_ms(kRepeats, [&] { updated = *model; });
    updated = *model;
    updated.update(k, view2.depth, view2.mask, second, updated.T_world_object());

    // OctoMap: the same masked cloud, world frame, sensor at the camera centre.
    const cplace::Points cloud = cplace::back_project(k, view1.depth, &view1.mask, first);
    octomap::Pointcloud scan;
    for (Eigen::Index i = 0; i < cloud.rows(); ++i) {
      scan.push_back(static_cast<float>(cloud(i, 0)), static_cast<float>(cloud(i, 1)),
                     static_cast<float>(cloud(i, 2)));
    }
    const Eigen::Vector3d eye = first.translation();
    const octomap::point3d origin(static_cast<float>(eye.x()), static_cast<float>(eye.y()),
                                  static_cast<float>(eye.z()));
    const double octomap_ms = median_ms(kRepeats, [&] {
      octomap::OcTree tree(model->resolution());
      tree.insertPointCloud(scan, origin);
    });
    std::printf("%-28s %6.2fms %6.2fms %7.2fms %6.2fms %6.2fx %7zu %9zu %9zu\n",
                object.name.c_str(), build, update - copy, build + update - copy, octomap_ms,
                octomap_ms / build, updated.num_observed(), first_u, updated.num_unobserved());

    // Next-best view: the object turned about the world vertical in 30-degree steps.
    std::vector<Eigen::Isometry3d> candidates;
    for (int step = 0; step < 12; ++step) {
      const Eigen::Isometry3d turn = Eigen::Translation3d(centre) *
                                     Eigen::AngleAxisd(step * M_PI / 6, Eigen::Vector3d::UnitZ()) *
                                     Eigen::Translation3d(-centre);
      candidates.push_back(first.inverse() * turn * model->T_world_object());
    }
    nbv_times.push_back(
        median_ms(kRepeats, [&] { cplace::next_best_view_scores(*model, candidates, k); }));
  }
  std::printf(
      "(ratio = OctoMap insertPointCloud time / our build time; update excludes copying)\n");
  std::printf("\nnext-best view, 12 candidates at %dx%d (first-view models):", k.width, k.height);
  for (const double t : nbv_times) std::printf(" %.2fms", t);
  std::printf("\n");

  // Collision geometry for the planner: octree (volumetric) or BVH of boundary faces (hollow).
  {
    const Shape shape = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.4);
    const Scene scene{kTable, {shape}};
    const Eigen::Isometry3d first = orbit_camera(shape.T_world_shape.translation(), 0.8, 0.0, 0.6);
    const auto view = scene.render(k, first);
    const auto model = cplace::ObjectModel::from_view(k, view.depth, view.mask, first, kTable);
    std::shared_ptr<fcl::CollisionGeometryd> octree;
    std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> bvh;
    const double octree_ms = median_ms(5, [&] { octree = model.collision_geometry(true); });
    const double bvh_ms = median_ms(5, [&] { bvh = boundary_bvh(model); });
    // Finger-sized boxes at random poses around the object; the same poses for both.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> offset(-0.15, 0.15);
    std::vector<fcl::Transform3d> poses;
    for (int i = 0; i < 2000; ++i) {
      fcl::Transform3d T = fcl::Transform3d::Identity();
      T.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
      T.translation() << offset(rng), offset(rng), offset(rng);
      poses.push_back(T);
    }
    auto finger = std::make_shared<fcl::Boxd>(0.02, 0.02, 0.05);
    auto query = [&](const std::shared_ptr<fcl::CollisionGeometryd>& geometry, int& hits) {
      fcl::CollisionObjectd object(geometry);
      hits = 0;
      for (const fcl::Transform3d& T : poses) {
        fcl::CollisionObjectd tool(finger, T);
        fcl::CollisionRequestd request;
        fcl::CollisionResultd result;
        fcl::collide(&object, &tool, request, result);
        hits += result.isCollision() ? 1 : 0;
      }
    };
    int octree_hits = 0, bvh_hits = 0;
    const double octree_query = median_ms(3, [&] { query(octree, octree_hits); });
    const double bvh_query = median_ms(3, [&] { query(bvh, bvh_hits); });
    std::printf(
        "\ncollision geometry of S u U (cracker box, first view, %zu voxels, %d BVH triangles):\n"
        "  fcl::OcTree via OctoMap: build %.1f ms, 2000 finger-box queries %.1f ms (%d hits)\n"
        "  BVH of boundary faces:   build %.1f ms, 2000 finger-box queries %.1f ms (%d hits; a\n"
        "                           box wholly inside the hollow mesh is missed)\n",
        model.num_conservative(), bvh->num_tris, octree_ms, octree_query, octree_hits, bvh_ms,
        bvh_query, bvh_hits);
  }
}

}  // namespace

int main() {
  for (const auto& [width, height] : {std::pair{640, 480}, std::pair{1280, 720}}) {
    run(sensor(width, height));
  }
  return 0;
}
