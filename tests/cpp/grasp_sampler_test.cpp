#include "cplace/grasp_sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/raycast_scene.h"

namespace cplace {
namespace {

using testing::orbit_camera;
using testing::Scene;
using testing::Shape;

constexpr double kTable = 0.75;
constexpr double kDegree = M_PI / 180.0;

/// A box (the cracker box's size) standing on the table, and the voxel model of one view of it.
struct BoxView {
  Shape box;
  Eigen::Vector3d size;
  std::unique_ptr<ObjectModel> model;

  /// T_box_object: object-frame coordinates to the box's own frame.
  Eigen::Isometry3d T_box_object() const {
    return box.T_world_shape.inverse() * model->T_world_object();
  }
  /// Signed distance (negative inside) of an object-frame point from the true box.
  double signed_distance(const Eigen::Vector3d& p_object) const {
    return box.signed_distance(model->T_world_object() * p_object);
  }
};

const Eigen::Vector3d kBoxSize(0.06, 0.158, 0.21);
const Eigen::Vector3d kPlateSize(0.02, 0.10, 0.10);

/// A box of `size` turned by `yaw` about the world z, seen from 0.7 m at the given azimuth and
/// elevation, then (`more_azimuths`) from further azimuths at the same elevation.
std::unique_ptr<BoxView> view_of_box(double yaw, double azimuth, double elevation,
                                     const ObjectModelParams& params,
                                     const Eigen::Vector3d& size = kBoxSize,
                                     const std::vector<double>& more_azimuths = {}) {
  auto view = std::make_unique<BoxView>();
  view->size = size;
  view->box = Shape::standing(Shape::box(size), kTable, 0.0, 0.0, yaw);
  const Scene scene{kTable, {view->box}};
  const auto k = CameraIntrinsics::from_vertical_fov(320, 240, 60.0);
  const Eigen::Vector3d centre = view->box.T_world_shape.translation();
  const Eigen::Isometry3d camera = orbit_camera(centre, 0.7, azimuth, elevation);
  const auto image = scene.render(k, camera);
  view->model = std::make_unique<ObjectModel>(
      ObjectModel::from_view(k, image.depth, image.mask, camera, kTable, params));
  for (const double a : more_azimuths) {
    const Eigen::Isometry3d other = orbit_camera(centre, 0.7, a, elevation);
    const auto more = scene.render(k, other);
    view->model->update(k, more.depth, more.mask, other, view->model->T_world_object());
  }
  return view;
}

/// Object-frame points in the frame of a grasp's tool.
std::vector<Eigen::Vector3d> in_tool_frame(const Grasp& grasp, const Points& points) {
  const Eigen::Isometry3d T_tool_object = grasp.T_object_tool.inverse();
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(points.rows()));
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    out.push_back(T_tool_object * Eigen::Vector3d(points.row(i).transpose()));
  }
  return out;
}

void expect_rotation(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  EXPECT_TRUE((R.transpose() * R).isIdentity(1e-9));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-9);
}

void expect_same_grasps(const std::vector<Grasp>& a, const std::vector<Grasp>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].gripper, b[i].gripper) << i;
    EXPECT_TRUE(a[i].T_object_tool.matrix() == b[i].T_object_tool.matrix()) << i;
    EXPECT_EQ(a[i].score, b[i].score) << i;
    EXPECT_EQ(a[i].width, b[i].width) << i;
    EXPECT_EQ(a[i].contact, b[i].contact) << i;
  }
}

/// Expects `what` to throw std::invalid_argument whose message starts with `name`.
void expect_invalid(const std::function<void()>& what, const std::string& name) {
  try {
    what();
    ADD_FAILURE() << "no exception for " << name;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(name + ":", 0), 0u)
        << "message '" << e.what() << "' does not name " << name;
  }
}

/// The face (2·axis + (sign < 0)) of the box with axes `box_axes` whose outward normal is nearest
/// `normal`: the grouping of VacuumGraspParams::max_per_face.
int face_of(const Eigen::Matrix3d& box_axes, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d along = box_axes.transpose() * normal;
  Eigen::Index axis = 0;
  along.cwiseAbs().maxCoeff(&axis);
  return 2 * static_cast<int>(axis) + (along[axis] < 0.0 ? 1 : 0);
}

/// Two views shared by the tests of a process, each made when first used: from above and the
/// side of a box turned by 0.3 rad, at the model's default resolution (vacuum grasps); from the
/// front and above, where the box's 6 cm sides are edge-on and the hand can close across them,
/// at 5 mm (finger grasps, as in tests/python/test_grasp_sampler.py).
class GraspSamplerTest : public ::testing::Test {
 protected:
  static void TearDownTestSuite() {
    corner_.reset();
    front_.reset();
    around_.reset();
  }
  static const BoxView& corner() {
    if (!corner_) corner_ = view_of_box(0.3, 200 * kDegree, 35 * kDegree, ObjectModelParams());
    return *corner_;
  }
  /// A 2 cm plate, 10 x 10 cm, standing on the table, seen from four sides: a hand closes across
  /// it square or at a slant (at 45°, 2.8 cm).
  static const BoxView& around() {
    if (!around_) {
      around_ = view_of_box(0.2, 0.0, 40 * kDegree, ObjectModelParams(), kPlateSize,
                            {90 * kDegree, 180 * kDegree, 270 * kDegree});
    }
    return *around_;
  }
  static const BoxView& front() {
    if (!front_) {
      ObjectModelParams five_mm;
      five_mm.resolution = 0.005;
      front_ = view_of_box(0.0, -90 * kDegree, 40 * kDegree, five_mm);
    }
    return *front_;
  }

 private:
  inline static std::unique_ptr<BoxView> corner_;
  inline static std::unique_ptr<BoxView> front_;
  inline static std::unique_ptr<BoxView> around_;
};

using VacuumGraspSamplerTest = GraspSamplerTest;
using FingerGraspSamplerTest = GraspSamplerTest;

/// The hand without the planner's clearance (FingerGraspParams::finger_clearance = 0). The front
/// view's S ∪ U is 7 cm across the box's 6 cm sides, 5 mm voxels: at the limit of the 8 cm opening
/// less width_margin, where the clearance leaves no grasp (FingerClearanceTest). The sampler's
/// geometry is tested on it with the bare fingers.
FingerGraspParams bare_hand() {
  FingerGraspParams p;
  p.finger_clearance = 0.0;
  return p;
}

TEST_F(VacuumGraspSamplerTest, ContactsAreObservedVoxelsAndTheCupRestsOnTheBox) {
  const ObjectModel& model = *corner().model;
  const double res = model.resolution();
  const auto grasps = VacuumGraspSampler().sample(model, true, 1);
  ASSERT_GE(grasps.size(), 40u);
  for (const Grasp& g : grasps) {
    EXPECT_EQ(g.gripper, GripperKind::kVacuum);
    EXPECT_EQ(g.width, 0.0);
    expect_rotation(g.T_object_tool);
    // The contact is the centre of a voxel of S.
    const VoxelKey key = model.key_of(g.contact);
    EXPECT_TRUE(model.is_observed(key));
    EXPECT_LT((model.centre_of(key) - g.contact).norm(), 1e-12);
    // The cup face (the tool origin) lies on the true surface, outside it by at most the voxel
    // boundary of S: within [-res/2, 1.5 res] of it.
    const double sd = corner().signed_distance(g.T_object_tool.translation());
    EXPECT_GE(sd, -0.5 * res);
    EXPECT_LE(sd, 1.5 * res);
  }
}

TEST_F(VacuumGraspSamplerTest, ToolAxisIsTheInwardNormalOfTheFaceUnderTheCup) {
  const ObjectModel& model = *corner().model;
  const double res = model.resolution();
  const VacuumGraspParams params;
  const auto grasps = VacuumGraspSampler(params).sample(model, true, 1);
  const Eigen::Isometry3d T_box_object = corner().T_box_object();
  const Eigen::Vector3d half = 0.5 * kBoxSize;
  std::set<int> faces;
  int checked = 0;
  for (const Grasp& g : grasps) {
    const Eigen::Vector3d p = T_box_object * g.contact;
    const Eigen::Vector3d z = T_box_object.linear() * g.T_object_tool.linear().col(2);
    for (int axis = 0; axis < 3; ++axis) {
      // The contact on this face, with the cup's disc (and a margin of two voxels) inside it.
      // (Not checked nearer the edges: there the flat-patch test keeps cups that straddle the
      // box's edge, tilted by up to some 40 degrees from both faces.)
      if (std::abs(half[axis] - std::abs(p[axis])) > 1.5 * res) continue;
      bool inside = true;
      for (int other = 0; other < 3; ++other) {
        if (other != axis) {
          inside = inside && half[other] - std::abs(p[other]) >= params.seal.cup_radius + 2 * res;
        }
      }
      if (!inside) continue;
      Eigen::Vector3d inward = Eigen::Vector3d::Zero();
      inward[axis] = p[axis] > 0 ? -1.0 : 1.0;
      // Voxels of 4 mm under a 1 cm disc fit the face's plane to a few degrees.
      EXPECT_GT(z.dot(inward), std::cos(10 * kDegree))
          << "contact " << p.transpose() << " (box frame), tool axis " << z.transpose();
      faces.insert(2 * axis + (p[axis] > 0 ? 0 : 1));
      ++checked;
    }
  }
  EXPECT_GE(checked, 60);       // of some 120 grasps
  EXPECT_GE(faces.size(), 2u);  // seen from above and the side: the top and a side at least
}

TEST_F(VacuumGraspSamplerTest, ToolVolumeHoldsNoVoxelOfTheConservativeEstimate) {
  const ObjectModel& model = *corner().model;
  const double res = model.resolution();
  const VacuumGraspParams p;
  const auto grasps = VacuumGraspSampler(p).sample(model, true, 1);
  ASSERT_FALSE(grasps.empty());
  const Points occupied = model.conservative_points();
  const double cup_end = -p.cup_length, shaft_end = cup_end - p.shaft_length;
  const double tool_end = shaft_end - p.flange_length;
  const double reach = std::hypot(-tool_end, p.flange_radius) + res;
  const Eigen::Isometry3d T_box_object = corner().T_box_object();
  for (const Grasp& g : grasps) {
    const Eigen::Isometry3d T_tool_object = g.T_object_tool.inverse();
    const Eigen::Vector3d origin = g.T_object_tool.translation();
    int inside = 0;
    for (Eigen::Index i = 0; i < occupied.rows(); ++i) {
      const double* row = occupied.data() + 3 * i;
      const double dx = row[0] - origin.x(), dy = row[1] - origin.y(), dz = row[2] - origin.z();
      if (dx * dx + dy * dy + dz * dz > reach * reach) continue;
      const Eigen::Vector3d c(row[0], row[1], row[2]);
      // Voxel centres more than half a voxel behind the cup face, within the tool's cylinders.
      const Eigen::Vector3d q = T_tool_object * c;
      if (q.z() >= -0.5 * res || q.z() < tool_end) continue;
      const double radius = q.z() >= cup_end     ? p.cup_collision_radius
                            : q.z() >= shaft_end ? p.shaft_radius
                                                 : p.flange_radius;
      inside += std::hypot(q.x(), q.y()) <= radius ? 1 : 0;
    }
    EXPECT_EQ(inside, 0) << "grasp at " << g.contact.transpose();
    // S ∪ U holds the true box, so the tool stays out of it (but for the voxels' rounding).
    const Points tool = VacuumGraspSampler(p).tool_points(g, res);
    double deepest = 0.0;
    for (Eigen::Index i = 0; i < tool.rows(); ++i) {
      const Eigen::Vector3d q = T_box_object * Eigen::Vector3d(tool.row(i).transpose());
      const Eigen::Vector3d d = q.cwiseAbs() - 0.5 * kBoxSize;  // the box's signed distance
      deepest = std::min(deepest, d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0));
    }
    EXPECT_GE(deepest, -0.5 * res) << "grasp at " << g.contact.transpose();
  }
}

/// A step: a low block (10 x 10 x 4 cm) against a wall block (4 x 10 x 16 cm) along +x, seen from
/// above the low block's side; both are the target (the model's mask).
std::unique_ptr<ObjectModel> view_of_step() {
  const Shape low = Shape::standing(Shape::box({0.10, 0.10, 0.04}), kTable, 0.50, 0.0, 0.0);
  const Shape wall = Shape::standing(Shape::box({0.04, 0.10, 0.16}), kTable, 0.57, 0.0, 0.0);
  const auto k = CameraIntrinsics::from_vertical_fov(320, 240, 60.0);
  const Eigen::Isometry3d camera =
      orbit_camera({0.52, 0.0, kTable + 0.05}, 0.7, M_PI, 55 * kDegree);
  const auto one = Scene{kTable, {low, wall}}.render(k, camera);
  const auto other = Scene{kTable, {wall, low}}.render(k, camera);
  const MaskImage both = (one.mask.array() + other.mask.array()).min(1).matrix();
  return std::make_unique<ObjectModel>(
      ObjectModel::from_view(k, one.depth, both, camera, kTable, ObjectModelParams()));
}

/// The deepest intrusion (metres, > 0: inside) of S ∪ U's voxel centres into the cone about the
/// shaft and flange behind the cup that `angle` opens (VacuumGraspParams::tool_clearance_angle).
double cone_intrusion(const Grasp& g, const Points& occupied, const VacuumGraspParams& p,
                      double angle) {
  const double cup_end = -p.cup_length, shaft_end = cup_end - p.shaft_length;
  const double tool_end = shaft_end - p.flange_length;
  double deepest = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& q : in_tool_frame(g, occupied)) {
    if (q.z() >= cup_end || q.z() < tool_end) continue;
    const double radius =
        (q.z() >= shaft_end ? p.shaft_radius : p.flange_radius) + std::tan(angle) * -q.z();
    deepest = std::max(deepest, radius - std::hypot(q.x(), q.y()));
  }
  return deepest;
}

TEST_F(VacuumGraspSamplerTest, BehindTheCupTheToolClearsAWallByTheClearanceCone) {
  // Beside a wall the object may turn about its seal by tool_clearance_angle (on the bellows,
  // or as it settles once released) without touching the shaft: no voxel of S ∪ U lies in the
  // cone about the shaft. Without the cone, cups right beside the wall are accepted.
  const auto model = view_of_step();
  const Points occupied = model->conservative_points();
  VacuumGraspParams p;
  p.max_per_face = 0;
  const auto kept = VacuumGraspSampler(p).sample(*model, true, 3);
  ASSERT_FALSE(kept.empty());
  for (const Grasp& g : kept) {
    EXPECT_LE(cone_intrusion(g, occupied, p, p.tool_clearance_angle), 0.0)
        << "grasp at " << g.contact.transpose();
  }
  VacuumGraspParams no_cone = p;
  no_cone.tool_clearance_angle = 0.0;
  const auto all = VacuumGraspSampler(no_cone).sample(*model, true, 3);
  const auto inside = std::count_if(all.begin(), all.end(), [&](const Grasp& g) {
    return cone_intrusion(g, occupied, p, p.tool_clearance_angle) > 0.0;
  });
  EXPECT_GT(inside, 0) << "no grasp of the step lies within the cone of its wall";
  // The same samples: the cone only takes grasps away.
  EXPECT_LE(kept.size() + static_cast<std::size_t>(inside), all.size());
}

TEST_F(VacuumGraspSamplerTest, GraspsAreRankedByDistanceToTheConservativeCentroid) {
  const ObjectModel& model = *corner().model;
  const auto grasps = VacuumGraspSampler().sample(model, true, 1);
  ASSERT_GE(grasps.size(), 2u);
  const Eigen::Vector3d centroid = model.conservative_points().colwise().mean().transpose();
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    EXPECT_NEAR(grasps[i].score, -(grasps[i].contact - centroid).norm(), 1e-12);
    if (i > 0) {
      EXPECT_GE(grasps[i - 1].score, grasps[i].score) << i;
    }
  }
}

TEST_F(VacuumGraspSamplerTest, StatisticsAccountForEverySample) {
  const ObjectModel& model = *corner().model;
  VacuumGraspParams uncapped;
  uncapped.max_per_face = 0;
  GraspSamplingStats stats;
  const auto grasps = VacuumGraspSampler(uncapped).sample(model, true, 1, &stats);
  EXPECT_EQ(stats.samples, static_cast<std::size_t>(uncapped.num_samples));
  EXPECT_EQ(stats.candidates, stats.samples);   // one candidate per contact
  EXPECT_EQ(stats.accepted, grasps.size());     // no cap: every accepted grasp is returned
  EXPECT_LT(stats.accepted, stats.candidates);  // some contacts lie on edges or far sides

  GraspSamplingStats capped_stats;
  const VacuumGraspSampler capped;  // max_per_face 80
  const auto capped_grasps = capped.sample(model, true, 1, &capped_stats);
  EXPECT_EQ(capped_stats.accepted, stats.accepted);
  EXPECT_LE(capped_grasps.size(), capped_stats.accepted);
  // Without a stats struct the same grasps.
  expect_same_grasps(capped.sample(model, true, 1), capped_grasps);

  // More samples than S has voxels: each voxel of S once (in the smaller 5 mm model).
  const ObjectModel& small = *front().model;
  VacuumGraspParams all;
  all.num_samples = static_cast<int>(small.num_observed()) + 100;
  GraspSamplingStats all_stats;
  VacuumGraspSampler(all).sample(small, true, 1, &all_stats);
  EXPECT_EQ(all_stats.samples, small.num_observed());
  EXPECT_EQ(all_stats.candidates, small.num_observed());
}

TEST_F(VacuumGraspSamplerTest, PerFaceCapKeepsTheBestGraspsOfEachFace) {
  const ObjectModel& model = *corner().model;
  VacuumGraspParams params;
  params.max_per_face = 0;
  const auto all = VacuumGraspSampler(params).sample(model, true, 1);
  params.max_per_face = 5;
  const auto capped = VacuumGraspSampler(params).sample(model, true, 1);
  // The faces of the box enclosing S ∪ U, by the cup's outward normal (−z of the tool).
  const Eigen::Matrix3d box_axes = model.enclosing_box(true).pose.linear();
  std::array<int, 6> count{};
  std::vector<Grasp> expected;
  for (const Grasp& g : all) {
    const int face = face_of(box_axes, -g.T_object_tool.linear().col(2));
    if (count[static_cast<std::size_t>(face)]++ < params.max_per_face) expected.push_back(g);
  }
  ASSERT_LT(capped.size(), all.size());
  expect_same_grasps(capped, expected);
}

TEST_F(VacuumGraspSamplerTest, SameSeedSameGraspsAnotherSeedOthers) {
  const ObjectModel& model = *corner().model;
  const VacuumGraspSampler sampler;
  const auto a = sampler.sample(model, true, 5);
  expect_same_grasps(sampler.sample(model, true, 5), a);
  const auto b = sampler.sample(model, true, 6);
  std::set<std::vector<double>> contacts_a, contacts_b;
  for (const Grasp& g : a) contacts_a.insert({g.contact.x(), g.contact.y(), g.contact.z()});
  for (const Grasp& g : b) contacts_b.insert({g.contact.x(), g.contact.y(), g.contact.z()});
  EXPECT_NE(contacts_a, contacts_b);
}

TEST_F(VacuumGraspSamplerTest, OptimisticSetContainsTheConservativeSet) {
  const ObjectModel& model = *corner().model;
  VacuumGraspParams params;
  params.max_per_face = 0;  // caps could drop a grasp that the other set keeps
  const VacuumGraspSampler sampler(params);
  const auto conservative = sampler.sample(model, true, 2);
  const auto optimistic = sampler.sample(model, false, 2);
  ASSERT_FALSE(conservative.empty());
  EXPECT_GE(optimistic.size(), conservative.size());
  for (const Grasp& g : conservative) {
    const bool found = std::any_of(optimistic.begin(), optimistic.end(), [&](const Grasp& o) {
      return o.T_object_tool.matrix() == g.T_object_tool.matrix() && o.score == g.score;
    });
    EXPECT_TRUE(found) << "grasp at " << g.contact.transpose();
  }
}

TEST_F(VacuumGraspSamplerTest, ToolPointsFillTheToolsCylinders) {
  const VacuumGraspParams p;
  const VacuumGraspSampler sampler(p);
  Grasp g;
  g.T_object_tool = Eigen::Translation3d(0.1, -0.2, 0.3) *
                    Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  const double spacing = 0.002;
  const Points points = sampler.tool_points(g, spacing);
  ASSERT_GT(points.rows(), 100);
  const double cup_end = -p.cup_length, shaft_end = cup_end - p.shaft_length;
  const double tool_end = shaft_end - p.flange_length;
  double z_min = 0.0, z_max = -1.0, widest = 0.0;
  for (const Eigen::Vector3d& q : in_tool_frame(g, points)) {
    ASSERT_LE(q.z(), 1e-9);
    ASSERT_GE(q.z(), tool_end - 1e-9);
    // The widest cylinder at this height (both at the shaft's ends).
    double radius = 0.0;
    if (q.z() >= cup_end - 1e-9) radius = std::max(radius, p.cup_collision_radius);
    if (q.z() <= cup_end + 1e-9 && q.z() >= shaft_end - 1e-9)
      radius = std::max(radius, p.shaft_radius);
    if (q.z() <= shaft_end + 1e-9) radius = std::max(radius, p.flange_radius);
    EXPECT_LE(std::hypot(q.x(), q.y()), radius + 1e-9) << "at z " << q.z();
    z_min = std::min(z_min, q.z());
    z_max = std::max(z_max, q.z());
    widest = std::max(widest, std::hypot(q.x(), q.y()));
  }
  EXPECT_NEAR(z_max, 0.0, 1e-9);                 // from the cup face ...
  EXPECT_LT(z_min, tool_end + spacing);          // ... to the flange's end
  EXPECT_GT(widest, p.flange_radius - spacing);  // the flange's full radius
  expect_invalid([&] { sampler.tool_points(g, 0.0); }, "spacing");
  expect_invalid([&] { sampler.tool_points(g, std::nan("")); }, "spacing");
}

TEST_F(FingerGraspSamplerTest, GraspsFitTheOpeningAndAreRankedByQuality) {
  const ObjectModel& model = *front().model;
  const FingerGraspParams p = bare_hand();
  const auto grasps = FingerGraspSampler(p).sample(model, true, 0);
  ASSERT_GE(grasps.size(), 5u);
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    const Grasp& g = grasps[i];
    EXPECT_EQ(g.gripper, GripperKind::kFingers);
    expect_rotation(g.T_object_tool);
    EXPECT_GE(g.width, model.resolution());
    EXPECT_LE(g.width, p.max_opening - p.width_margin + 1e-12);
    EXPECT_GE(g.score, 0.0);
    EXPECT_LE(g.score, 1.0);
    if (i > 0) {
      EXPECT_GE(grasps[i - 1].score, g.score) << i;
    }
    // The contact midpoint lies on the closing line through the fingertips' centre.
    const Eigen::Vector3d offset = g.T_object_tool.inverse() * g.contact;
    EXPECT_NEAR(offset.x(), 0.0, 1e-9);
    EXPECT_NEAR(offset.z(), 0.0, 1e-9);
  }
}

TEST_F(FingerGraspSamplerTest, BestGraspsCloseOnOppositeFacesOfTheBox) {
  const ObjectModel& model = *front().model;
  const double res = model.resolution();
  const auto grasps = FingerGraspSampler(bare_hand()).sample(model, true, 0);
  const Eigen::Isometry3d T_box_object = front().T_box_object();
  const Eigen::Vector3d half = 0.5 * kBoxSize;
  int antipodal = 0;
  for (const Grasp& g : grasps) {
    if (g.score < 0.9) continue;  // both pads flush with faces square to the closing
    ++antipodal;
    const Eigen::Vector3d closing = T_box_object.linear() * g.T_object_tool.linear().col(1);
    Eigen::Index axis = 0;
    closing.cwiseAbs().maxCoeff(&axis);
    EXPECT_GT(std::abs(closing[axis]), std::cos(5 * kDegree)) << closing.transpose();
    // The fingers touch at contact ± width/2 along the closing direction: one on each of the two
    // faces across that axis (S ∪ U reaches a voxel beyond each: the U ring that the carving
    // footprint keeps around the silhouette), never inside the box.
    const Eigen::Vector3d c = T_box_object * g.contact;
    const double a = c[axis] + 0.5 * g.width * closing[axis];
    const double b = c[axis] - 0.5 * g.width * closing[axis];
    EXPECT_LT(a * b, 0.0) << "both contacts on one side";
    for (double end : {a, b}) {
      EXPECT_GE(std::abs(end), half[axis] - 1e-9);
      EXPECT_LE(std::abs(end), half[axis] + 2 * res);
    }
    EXPECT_GE(g.width, kBoxSize[axis] - 1e-9);
  }
  EXPECT_GE(antipodal, 5);
}

TEST_F(FingerGraspSamplerTest, OpenHandHoldsNoVoxelAndMeetsObservedSurfaceFirst) {
  const ObjectModel& model = *front().model;
  const double res = model.resolution();
  const FingerGraspParams p = bare_hand();
  // The fingers span z in [base, tip] of the tool frame; the palm lies behind base.
  const double tip = p.tip_offset, base = p.tip_offset - p.finger_length;
  const auto grasps = FingerGraspSampler(p).sample(model, true, 0);
  ASSERT_FALSE(grasps.empty());
  const Points observed = model.observed_points();
  const Points unobserved = model.unobserved_points();
  const double half_open = 0.5 * p.max_opening;
  for (const Grasp& g : grasps) {
    SCOPED_TRACE("grasp at " + std::to_string(g.contact.x()) + " " + std::to_string(g.contact.y()) +
                 " " + std::to_string(g.contact.z()));
    const auto s = in_tool_frame(g, observed);
    const auto u = in_tool_frame(g, unobserved);
    int in_hand = 0;
    for (const auto* set : {&s, &u}) {
      for (const Eigen::Vector3d& q : *set) {
        const bool finger =
            std::abs(q.x()) <= 0.5 * p.finger_width && std::abs(q.y()) >= half_open &&
            std::abs(q.y()) <= half_open + p.finger_thickness && q.z() <= tip && q.z() >= base;
        const bool palm = std::abs(q.x()) <= 0.5 * p.palm_width_x &&
                          std::abs(q.y()) <= 0.5 * p.palm_width_y && q.z() <= base &&
                          q.z() >= base - p.palm_depth;
        in_hand += finger || palm ? 1 : 0;
      }
    }
    EXPECT_EQ(in_hand, 0);
    // Between the fingers, at least min_contact_depth behind their tips: S, and closing from
    // either side no voxel of U before the first of S (within a voxel).
    double s_max = -1.0, s_min = 1.0, u_max = -1.0, u_min = 1.0;
    for (const Eigen::Vector3d& q : s) {
      if (std::abs(q.x()) <= 0.5 * p.finger_width && std::abs(q.y()) < half_open &&
          q.z() <= tip - p.min_contact_depth && q.z() >= base) {
        s_max = std::max(s_max, q.y());
        s_min = std::min(s_min, q.y());
      }
    }
    for (const Eigen::Vector3d& q : u) {
      if (std::abs(q.x()) <= 0.5 * p.finger_width + 0.5 * res && std::abs(q.y()) < half_open &&
          q.z() <= tip + 0.5 * res && q.z() >= base - 0.5 * res) {
        u_max = std::max(u_max, q.y());
        u_min = std::min(u_min, q.y());
      }
    }
    ASSERT_GT(s_max, s_min) << "no observed surface between the fingers";
    if (u_max > -1.0) {
      EXPECT_LE(u_max, s_max + res + 1e-9);
      EXPECT_GE(u_min, s_min - res - 1e-9);
    }
  }
}

TEST_F(FingerGraspSamplerTest, StatisticsCountEveryHandCandidate) {
  const ObjectModel& model = *front().model;
  const FingerGraspParams p = bare_hand();
  GraspSamplingStats stats;
  const auto grasps = FingerGraspSampler(p).sample(model, true, 0, nullptr, &stats);
  EXPECT_EQ(stats.samples, static_cast<std::size_t>(p.num_samples));
  // Two hand axes per sample, each with every rotation and finger offset.
  EXPECT_EQ(stats.candidates, stats.samples * 2 * p.num_rotations * p.num_offsets);
  EXPECT_EQ(stats.accepted, grasps.size());
  EXPECT_LT(stats.accepted, stats.candidates);
}

/// The area of a pad (the finger's inner face, finger_width x finger_length, at the closing side
/// `side` = ±1 of grasp `g`) that lies within `band` of the true box's surface, sampled on a 1 mm
/// grid: the pad's true contact patch.
double true_patch(const BoxView& view, const Grasp& g, const FingerGraspParams& p, int side,
                  double band) {
  const Eigen::Matrix3d R = g.T_object_tool.linear();
  const Eigen::Vector3d middle = g.contact + side * 0.5 * g.width * R.col(1);
  const double step = 0.001;
  int touching = 0;
  for (double x = -0.5 * p.finger_width; x <= 0.5 * p.finger_width; x += step) {
    for (double z = p.tip_offset - p.finger_length; z <= p.tip_offset; z += step) {
      // The pad's point at the tool's z (the contact lies on the TCP's closing line).
      const Eigen::Vector3d q = middle + x * R.col(0) + z * R.col(2);
      touching += std::abs(view.signed_distance(q)) <= band ? 1 : 0;
    }
  }
  return touching * step * step;
}

TEST_F(FingerGraspSamplerTest, EachPadOverSUClosesOnAPatchOfTheLeastArea) {
  // Over S ∪ U each pad must rest on a patch of min_contact_area (off by default; on the front
  // view the pads of the grasps across the box's 6 cm touch 4.75-5.25 cm² of S ∪ U): the grasps
  // refused are exactly those the statistics count; on the true box both pads of every grasp
  // kept lie on its faces over at least half that area (voxels blur the edges); past a pad's own
  // area (10.8 cm²) nothing is kept. Over S (the optimistic set) the patch is not required.
  const ObjectModel& model = *front().model;
  FingerGraspParams any_contact = bare_hand();
  any_contact.min_contact_area = 0.0;
  GraspSamplingStats defaults;
  const auto all = FingerGraspSampler(any_contact).sample(model, true, 0, nullptr, &defaults);
  ASSERT_GE(all.size(), 5u);
  EXPECT_EQ(FingerGraspParams().min_contact_area, 0.0);
  EXPECT_EQ(defaults.small_contact, 0u);
  std::size_t refused = 0;
  for (double area : {2e-4, 5e-4, 11e-4}) {
    FingerGraspParams p = bare_hand();
    p.min_contact_area = area;
    GraspSamplingStats stats;
    const auto kept = FingerGraspSampler(p).sample(model, true, 0, nullptr, &stats);
    EXPECT_EQ(kept.size() + stats.small_contact, all.size()) << area;
    refused += stats.small_contact;
    for (const Grasp& g : kept) {
      for (int side : {1, -1}) {
        EXPECT_GE(true_patch(front(), g, p, side, 2 * model.resolution()), 0.5 * area)
            << "side " << side << " of the grasp at " << g.contact.transpose();
      }
    }
    if (area > p.finger_width * p.finger_length) {
      EXPECT_TRUE(kept.empty());
    }
    GraspSamplingStats optimistic;
    FingerGraspSampler(p).sample(model, false, 0, nullptr, &optimistic);
    EXPECT_EQ(optimistic.small_contact, 0u);
  }
  EXPECT_GT(refused, all.size());  // all at the largest area, and some below it
}

/// The angle between the closing force of a grasp's pad (`side` +1: the pad at +y, pressing
/// along -y) and the inward normal of the true box's face under it, where the pad's contact (on the
/// closing line, projected onto the box) lies on one face only; none at an edge or a corner
/// (within `tolerance` of two faces: a line or point contact, whose normal cone holds any
/// direction between its faces').
std::optional<double> pad_face_angle(const BoxView& view, const Grasp& g, int side,
                                     double tolerance) {
  const Eigen::Isometry3d T_box_object = view.T_box_object();
  const Eigen::Vector3d closing = T_box_object.linear() * g.T_object_tool.linear().col(1);
  const Eigen::Vector3d pad =
      T_box_object * (g.contact + g.T_object_tool.linear().col(1) * (0.5 * side * g.width));
  const Eigen::Vector3d half = 0.5 * view.size;
  const Eigen::Vector3d on_box = pad.cwiseMax(-half).cwiseMin(half);
  int faces = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(on_box[k]) >= half[k] - tolerance) {
      ++faces;
      normal[k] = on_box[k] > 0 ? 1.0 : -1.0;
    }
  }
  if (faces != 1) return std::nullopt;
  return std::acos(std::clamp(side * closing.dot(normal), -1.0, 1.0));
}

TEST_F(FingerGraspSamplerTest, APadPressingAFaceAtASlantIsRefusedByTheAntipodalTest) {
  // Over S ∪ U each pad's contact surface must lie within max_contact_angle of the pad: where a
  // pad of a kept grasp presses one face of the true box, the face is square to the closing
  // within that angle (and a voxel plane's error). With the test off, some hands close across an
  // edge with a pad on a face at a slant (the squeeze pushes the box out); the test refuses
  // exactly the grasps it counts.
  double slanted_off = 0.0, slanted_on = 0.0;
  for (const BoxView* view : {&front(), &around()}) {
    const ObjectModel& model = *view->model;
    const double tolerance = 1.5 * model.resolution();
    FingerGraspParams on = bare_hand();
    on.num_samples = 400;
    FingerGraspParams off = on;
    off.max_contact_angle = M_PI / 2;
    GraspSamplingStats off_stats, on_stats;
    const auto all = FingerGraspSampler(off).sample(model, true, 0, nullptr, &off_stats);
    const auto kept = FingerGraspSampler(on).sample(model, true, 0, nullptr, &on_stats);
    EXPECT_EQ(off_stats.off_cone, 0u);
    EXPECT_EQ(kept.size() + on_stats.off_cone, all.size());
    ASSERT_FALSE(kept.empty());
    for (int side : {1, -1}) {
      for (const Grasp& g : all) {
        slanted_off = std::max(slanted_off, pad_face_angle(*view, g, side, tolerance).value_or(0));
      }
      for (const Grasp& g : kept) {
        slanted_on = std::max(slanted_on, pad_face_angle(*view, g, side, tolerance).value_or(0));
      }
    }
    // Over S (the optimistic set) the surface a pad meets is unknown: no test.
    GraspSamplingStats optimistic;
    FingerGraspSampler(on).sample(model, false, 0, nullptr, &optimistic);
    EXPECT_EQ(optimistic.off_cone, 0u);
  }
  EXPECT_GT(slanted_off, FingerGraspParams().max_contact_angle + 10 * kDegree);
  EXPECT_LE(slanted_on, FingerGraspParams().max_contact_angle + 10 * kDegree);
}

TEST_F(FingerGraspSamplerTest, OverSNoPadPressesTheObservedSurfaceFromInside) {
  // Over S a pad may press S only from the side it was seen from. A hand that closes across S's
  // own surface layer (one or two voxels thick; the far pad in U behind it, inside the true box)
  // is refused: such hands exist on one view of the box and on one of the plate, and are counted;
  // no hand kept is that thin.
  const std::unique_ptr<const BoxView> plate =
      view_of_box(0.2, 0.0, 40 * kDegree, ObjectModelParams(), kPlateSize);
  for (const BoxView* view : {&front(), plate.get()}) {
    const ObjectModel& model = *view->model;
    GraspSamplingStats stats;
    const auto grasps = FingerGraspSampler(bare_hand()).sample(model, false, 0, nullptr, &stats);
    ASSERT_FALSE(grasps.empty());
    EXPECT_GT(stats.from_inside, 0u);
    for (const Grasp& g : grasps) {
      EXPECT_GE(g.width, 3 * model.resolution()) << "grasp at " << g.contact.transpose();
    }
    GraspSamplingStats conservative;
    FingerGraspSampler(bare_hand()).sample(model, true, 0, nullptr, &conservative);
    EXPECT_EQ(conservative.from_inside, 0u);
  }
}

TEST_F(FingerGraspSamplerTest, SameSeedSameGraspsAnotherSeedOthers) {
  const ObjectModel& model = *front().model;
  const FingerGraspSampler sampler(bare_hand());
  const auto a = sampler.sample(model, true, 3);
  ASSERT_FALSE(a.empty());
  expect_same_grasps(sampler.sample(model, true, 3), a);
  const auto b = sampler.sample(model, true, 4);
  bool differ = a.size() != b.size();
  for (std::size_t i = 0; !differ && i < a.size(); ++i) {
    differ = a[i].T_object_tool.matrix() != b[i].T_object_tool.matrix();
  }
  EXPECT_TRUE(differ);
}

TEST_F(FingerGraspSamplerTest, HandAvoidsObstaclePoints) {
  const ObjectModel& model = *front().model;
  const VacuumGraspSampler vacuum;
  // The vacuum tool holding the box by its top face (tool z down in the world).
  const Eigen::Vector3d down =
      model.T_world_object().linear().transpose() * -Eigen::Vector3d::UnitZ();
  const auto vacuum_grasps = vacuum.sample(model, true, 0);
  ASSERT_FALSE(vacuum_grasps.empty());
  // The best-ranked (nearest the centroid) of those square to the top face.
  const auto top = std::find_if(vacuum_grasps.begin(), vacuum_grasps.end(), [&](const Grasp& g) {
    return g.T_object_tool.linear().col(2).dot(down) > std::cos(10 * kDegree);
  });
  ASSERT_NE(top, vacuum_grasps.end());
  const Grasp holding = *top;
  const Points obstacle = vacuum.tool_points(holding, 0.004);
  const FingerGraspParams p = bare_hand();
  // The fingers span z in [base, tip] of the tool frame; the palm lies behind base.
  const double tip = p.tip_offset, base = p.tip_offset - p.finger_length;
  const FingerGraspSampler fingers(p);
  const auto free = fingers.sample(model, true, 0);
  const auto blocked = fingers.sample(model, true, 0, &obstacle);
  EXPECT_LT(blocked.size(), free.size());
  for (const Grasp& g : blocked) {
    int near = 0;
    for (const Eigen::Vector3d& q : in_tool_frame(g, obstacle)) {
      // Nothing of the tool in the fingers, the closing region between them or the palm.
      const bool fingers_and_gap = std::abs(q.x()) <= 0.5 * p.finger_width &&
                                   std::abs(q.y()) <= 0.5 * p.max_opening + p.finger_thickness &&
                                   q.z() <= tip && q.z() >= base;
      const bool palm = std::abs(q.x()) <= 0.5 * p.palm_width_x &&
                        std::abs(q.y()) <= 0.5 * p.palm_width_y && q.z() <= base &&
                        q.z() >= base - p.palm_depth;
      near += fingers_and_gap || palm ? 1 : 0;
    }
    EXPECT_EQ(near, 0) << "grasp at " << g.contact.transpose();
  }
  Points bad = obstacle;
  bad(0, 1) = std::nan("");
  expect_invalid([&] { fingers.sample(model, true, 0, &bad); }, "obstacles");
}

TEST_F(FingerGraspSamplerTest, TheOpenFingersKeepTheirClearanceFromEveryVoxel) {
  // With the planner's clearance, the open fingers grown by it hold no voxel of S ∪ U (the
  // planner checks the open hand against S ∪ U with its meshes padded); on the front view a
  // wider hand (9 cm) leaves room for it, and the 8 cm one at its limit none.
  const ObjectModel& model = *front().model;
  const double h = 0.5 * model.resolution();
  FingerGraspParams p;
  ASSERT_GT(p.finger_clearance, 0.0);
  EXPECT_TRUE(FingerGraspSampler(p).sample(model, true, 0).empty());
  EXPECT_FALSE(FingerGraspSampler(bare_hand()).sample(model, true, 0).empty());
  p.max_opening = 0.09;
  const auto grasps = FingerGraspSampler(p).sample(model, true, 0);
  ASSERT_FALSE(grasps.empty());
  const double c = p.finger_clearance, half_open = 0.5 * p.max_opening;
  const double tip = p.tip_offset, base = p.tip_offset - p.finger_length;
  Points voxels(model.observed_points().rows() + model.unobserved_points().rows(), 3);
  voxels << model.observed_points(), model.unobserved_points();
  for (const Grasp& g : grasps) {
    int in_finger = 0;
    for (const Eigen::Vector3d& q : in_tool_frame(g, voxels)) {
      // A voxel's cube (its centre ± h) meets a finger grown by c.
      const double ay = std::abs(q.y());
      in_finger += std::abs(q.x()) <= 0.5 * p.finger_width + c + h && ay >= half_open - c - h &&
                           ay <= half_open + p.finger_thickness + c + h && q.z() <= tip + h &&
                           q.z() >= base - h
                       ? 1
                       : 0;
    }
    EXPECT_EQ(in_finger, 0) << "grasp at " << g.contact.transpose();
  }
}

TEST(GraspSamplerParams, DefaultsAreValidAndEachBadValueIsNamed) {
  EXPECT_NO_THROW(VacuumGraspParams().validate());
  EXPECT_NO_THROW(FingerGraspParams().validate());
  const double nan = std::nan("");
  const std::vector<std::pair<std::function<void(VacuumGraspParams&)>, std::string>> vacuum = {
      {[](auto& p) { p.num_samples = 0; }, "num_samples"},
      {[](auto& p) { p.seal.cup_radius = -0.01; }, "cup_radius"},
      {[&](auto& p) { p.seal.roughness = nan; }, "roughness"},
      {[&](auto& p) { p.surface_noise = -1.0; }, "surface_noise"},
      {[](auto& p) { p.normal_radius = 0.0; }, "normal_radius"},
      {[](auto& p) { p.cup_collision_radius = INFINITY; }, "cup_collision_radius"},
      {[](auto& p) { p.cup_length = 0.0; }, "cup_length"},
      {[](auto& p) { p.shaft_radius = -1.0; }, "shaft_radius"},
      {[](auto& p) { p.shaft_length = 0.0; }, "shaft_length"},
      {[](auto& p) { p.flange_radius = 0.0; }, "flange_radius"},
      {[](auto& p) { p.flange_length = 0.0; }, "flange_length"},
      {[](auto& p) { p.max_per_face = -1; }, "max_per_face"},
      {[](auto& p) { p.tool_clearance_angle = -0.1; }, "tool_clearance_angle"},
      {[&](auto& p) { p.tool_clearance_angle = nan; }, "tool_clearance_angle"},
  };
  for (const auto& [change, name] : vacuum) {
    VacuumGraspParams params;
    change(params);
    expect_invalid([&] { params.validate(); }, name);
    expect_invalid([&] { (void)VacuumGraspSampler(params); }, name);
  }
  const std::vector<std::pair<std::function<void(FingerGraspParams&)>, std::string>> finger = {
      {[](auto& p) { p.num_samples = 0; }, "num_samples"},
      {[](auto& p) { p.num_rotations = 0; }, "num_rotations"},
      {[](auto& p) { p.max_approach_angle = M_PI / 2 + 0.01; }, "max_approach_angle"},
      {[](auto& p) { p.max_approach_angle = -0.1; }, "max_approach_angle"},
      {[](auto& p) { p.num_offsets = 0; }, "num_offsets"},
      {[&](auto& p) { p.frame_radius = nan; }, "frame_radius"},
      {[](auto& p) { p.max_opening = 0.0; }, "max_opening"},
      {[](auto& p) { p.finger_width = 0.0; }, "finger_width"},
      {[](auto& p) { p.finger_thickness = -0.01; }, "finger_thickness"},
      {[](auto& p) { p.finger_length = 0.0; }, "finger_length"},
      {[](auto& p) { p.tip_offset = p.finger_length; }, "tip_offset"},
      {[](auto& p) { p.min_contact_depth = -0.001; }, "min_contact_depth"},
      {[](auto& p) { p.min_contact_area = -1e-4; }, "min_contact_area"},
      {[&](auto& p) { p.min_contact_area = nan; }, "min_contact_area"},
      {[](auto& p) { p.max_contact_angle = 0.0; }, "max_contact_angle"},
      {[](auto& p) { p.max_contact_angle = 1.6; }, "max_contact_angle"},
      {[](auto& p) { p.palm_width_x = 0.0; }, "palm_width_x"},
      // The palm must carry the open fingers: at least max_opening + 2 finger_thickness wide.
      {[](auto& p) { p.palm_width_y = 0.1; }, "palm_width_y"},
      {[](auto& p) { p.palm_depth = 0.0; }, "palm_depth"},
      {[](auto& p) { p.push_margin = -0.001; }, "push_margin"},
      {[](auto& p) { p.width_margin = 0.08; }, "width_margin"},
      {[](auto& p) { p.finger_clearance = -0.001; }, "finger_clearance"},
      // The clearance a side comes out of the opening's unused margin.
      {[](auto& p) { p.finger_clearance = 0.6 * p.width_margin; }, "finger_clearance"},
  };
  for (const auto& [change, name] : finger) {
    FingerGraspParams params;
    change(params);
    expect_invalid([&] { params.validate(); }, name);
    expect_invalid([&] { (void)FingerGraspSampler(params); }, name);
  }
  // Boundary values that are allowed.
  FingerGraspParams edge;
  edge.max_approach_angle = 0.0;
  edge.push_margin = 0.0;
  edge.width_margin = 0.0;
  edge.finger_clearance = 0.0;
  edge.palm_width_y = edge.max_opening + 2 * edge.finger_thickness;
  EXPECT_NO_THROW(edge.validate());
  VacuumGraspParams no_cap;
  no_cap.max_per_face = 0;
  EXPECT_NO_THROW(no_cap.validate());
}

}  // namespace
}  // namespace cplace
