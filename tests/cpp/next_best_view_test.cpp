#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "cplace/object_model.h"
#include "support/raycast_scene.h"

namespace cplace {
namespace {

using testing::orbit_camera;
using testing::Scene;
using testing::Shape;

constexpr double kTable = 0.75;

// The next-best view of Sec. IV: the viewpoint that exposes the most U. A box seen once from one
// side: seen again from there, almost nothing new shows; from any other side much does, and the
// best viewpoint shows far less once its view has updated the model.
TEST(NextBestView, OnlyANewViewpointExposesUnobservedSpaceAndItsUpdateUsesItUp) {
  const CameraIntrinsics k = CameraIntrinsics::from_vertical_fov(320, 240, 40.0);
  const Shape box = Shape::standing(Shape::box({0.06, 0.158, 0.21}), kTable, 0.0, 0.0, 0.4);
  const Scene scene{kTable, {box}};
  const Eigen::Vector3d centre(0, 0, kTable + 0.1);
  const Eigen::Isometry3d first = orbit_camera(centre, 0.7, 0.3, 0.6);
  const auto view = scene.render(k, first);
  ObjectModel model =
      ObjectModel::from_view(k, view.depth, view.mask, first, scene.table_height, {});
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
  const auto seen = scene.render(k, cameras[best]);
  model.update(k, seen.depth, seen.mask, cameras[best], model.T_world_object());
  candidates[best] = cameras[best].inverse() * model.T_world_object();
  const std::vector<double> again = next_best_view_scores(model, candidates, k);
  EXPECT_LT(again[best], 0.2 * scores[best]);
  EXPECT_THROW(next_best_view(model, {}, k), std::invalid_argument);
}

}  // namespace
}  // namespace cplace
