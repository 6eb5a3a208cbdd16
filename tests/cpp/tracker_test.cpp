#include "cplace/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "cplace/pose.h"

namespace cplace {
namespace {

const Eigen::Vector3d kHalf(0.03, 0.079, 0.105);  // the cracker box
const Eigen::Vector3d kCamera(0.0, -0.6, 1.2);

/// Points on the faces of the box (object frame) on a grid of `step`, with their outward normals.
void box_surface(double step, Points& points, Points& normals) {
  std::vector<Eigen::Vector3d> p, n;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (double sign : {-1.0, 1.0}) {
      for (double a = -kHalf[u]; a <= kHalf[u] + 1e-9; a += step) {
        for (double b = -kHalf[v]; b <= kHalf[v] + 1e-9; b += step) {
          Eigen::Vector3d q;
          q[axis] = sign * kHalf[axis];
          q[u] = a;
          q[v] = b;
          p.push_back(q);
          n.push_back(sign * Eigen::Vector3d::Unit(axis));
        }
      }
    }
  }
  points.resize(static_cast<Eigen::Index>(p.size()), 3);
  normals.resize(points.rows(), 3);
  for (std::size_t i = 0; i < p.size(); ++i) {
    points.row(static_cast<Eigen::Index>(i)) = p[i].transpose();
    normals.row(static_cast<Eigen::Index>(i)) = n[i].transpose();
  }
}

/// What a camera at kCamera sees of the box at `T_world_object`: the faces turned towards it,
/// sampled on a finer grid than the model, with a little noise.
Points observe(const Eigen::Isometry3d& T_world_object, std::mt19937& rng) {
  Points p, n;
  box_surface(0.003, p, n);
  std::normal_distribution<double> noise(0.0, 0.0005);
  std::vector<Eigen::Vector3d> seen;
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    const Eigen::Vector3d w = T_world_object * Eigen::Vector3d(p.row(i).transpose());
    const Eigen::Vector3d normal = T_world_object.linear() * n.row(i).transpose();
    if (normal.dot(kCamera - w) > 0.0) {
      seen.push_back(w + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
  }
  Points out(static_cast<Eigen::Index>(seen.size()), 3);
  for (std::size_t i = 0; i < seen.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = seen[i];
  return out;
}

Eigen::Isometry3d tool_pose(double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.8 * t, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI + 0.3 * t, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() << 0.3 * t, 0.1 * std::sin(2 * t), 0.35 + 0.1 * t;
  return T;
}

double angle_between(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

class TrackerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Points normals;
    box_surface(0.005, model_, normals);
    // The object hangs below the tool: the tool's +z points into the box's top face.
    T_tool_object_.translation() << 0.0, 0.0, kHalf.z();
  }
  Points model_;
  Eigen::Isometry3d T_tool_object_ = Eigen::Isometry3d::Identity();
};

TEST_F(TrackerTest, FollowsARigidGraspThroughAMotion) {
  std::mt19937 rng(3);
  Tracker tracker(TrackerParams{}, model_, tool_pose(0) * T_tool_object_, tool_pose(0));
  for (int frame = 1; frame <= 60; ++frame) {
    const Eigen::Isometry3d tool = tool_pose(frame / 60.0);
    const Eigen::Isometry3d truth = tool * T_tool_object_;
    const TrackingResult r = tracker.track(observe(truth, rng), tool);
    ASSERT_FALSE(r.lost) << "frame " << frame << " fitness " << r.fitness;
    EXPECT_LT((r.T_world_object.translation() - truth.translation()).norm(), 0.003) << frame;
    EXPECT_LT(angle_between(r.T_world_object, truth), 2.0 * M_PI / 180.0) << frame;
  }
}

TEST_F(TrackerTest, RecoversInHandSlipThatTheToolPoseMisses) {
  std::mt19937 rng(5);
  Tracker tracker(TrackerParams{}, model_, tool_pose(0) * T_tool_object_, tool_pose(0));
  Eigen::Isometry3d slip = Eigen::Isometry3d::Identity();
  double fk_error = 0.0;
  for (int frame = 1; frame <= 60; ++frame) {
    // From frame 20 on the object slides along the tool's y and turns about the contact normal,
    // 0.5 mm and 0.2° per frame: 20 mm and 8° in all.
    if (frame >= 20) {
      slip = slip * Eigen::Translation3d(0.0, 0.0005, 0.0) *
             Eigen::AngleAxisd(0.2 * M_PI / 180.0, Eigen::Vector3d::UnitZ());
    }
    const Eigen::Isometry3d tool = tool_pose(frame / 60.0);
    const Eigen::Isometry3d truth = tool * slip * T_tool_object_;
    const TrackingResult r = tracker.track(observe(truth, rng), tool);
    ASSERT_FALSE(r.lost) << frame;
    fk_error = ((tool * T_tool_object_).translation() - truth.translation()).norm();
    if (frame == 60) {
      EXPECT_LT((r.T_world_object.translation() - truth.translation()).norm(), 0.005);
      EXPECT_LT(angle_between(r.T_world_object, truth), 3.0 * M_PI / 180.0);
    }
  }
  EXPECT_GT(fk_error, 0.015);  // the rigid-grasp assumption alone is off by the slip
}

TEST_F(TrackerTest, AnOccludedFrameKeepsThePoseAndReportsLost) {
  std::mt19937 rng(9);
  const Eigen::Isometry3d tool = tool_pose(0.2);
  Tracker tracker(TrackerParams{}, model_, tool * T_tool_object_, tool);
  tracker.track(observe(tool * T_tool_object_, rng), tool);
  const Eigen::Isometry3d before = tracker.T_world_object();
  const TrackingResult r = tracker.track(Points(0, 3), tool);
  EXPECT_TRUE(r.lost);
  EXPECT_EQ(r.fitness, 0.0);
  EXPECT_TRUE(r.T_world_object.isApprox(before, 1e-12));
}

TEST_F(TrackerTest, SegmentKeepsTheRegionOfInterestAndDropsRobotPoints) {
  const Eigen::Isometry3d tool = tool_pose(0.0);
  Tracker tracker(TrackerParams{}, model_, tool * T_tool_object_, tool);
  Points scene(3, 3);
  scene.row(0) = (tool * Eigen::Vector3d(0.0, 0.0, 0.1)).transpose();   // inside the ROI
  scene.row(1) = (tool * Eigen::Vector3d(0.0, 0.0, 1.0)).transpose();   // far beyond it
  scene.row(2) = (tool * Eigen::Vector3d(0.0, 0.0, 0.02)).transpose();  // on the tool
  Points robot(1, 3);
  robot.row(0) = (tool * Eigen::Vector3d(0.0, 0.0, 0.021)).transpose();
  const Points segment = tracker.segment(scene, tool, &robot);
  ASSERT_EQ(segment.rows(), 1);
  EXPECT_TRUE(segment.row(0).isApprox(scene.row(0)));
}

TEST_F(TrackerTest, DegenerateSegmentsLeaveThePoseFiniteInsteadOfAborting) {
  // Segments that leave point-to-plane ICP singular: points on one line, then a thin strip of a
  // single plane. The frame may be lost; the pose stays finite and a rigid transform.
  Tracker tracker(TrackerParams{}, model_, tool_pose(0) * T_tool_object_, tool_pose(0));
  const Eigen::Isometry3d truth = tool_pose(0) * T_tool_object_;
  for (int frame = 0; frame < 6; ++frame) {
    Points segment(60, 3);
    for (Eigen::Index i = 0; i < segment.rows(); ++i) {
      const double a = -0.05 + 0.1 * static_cast<double>(i) / 59.0;
      const Eigen::Vector3d local =
          frame < 3 ? Eigen::Vector3d(a, 0.0, -kHalf.z())
                    : Eigen::Vector3d(a, 0.002 * static_cast<double>(i % 2), -kHalf.z());
      segment.row(i) = (truth * local).transpose();
    }
    const TrackingResult r = tracker.track(segment, tool_pose(0));
    EXPECT_TRUE(r.T_world_object.matrix().allFinite()) << frame;
    EXPECT_NEAR(r.T_world_object.linear().determinant(), 1.0, 1e-6) << frame;
  }
}

TEST_F(TrackerTest, APatchOfOneFaceIsFollowedAlongItsNormalAndHeldAlongTheFace) {
  // A 60 x 60 mm patch in the middle of the box's large face (158 x 210 mm), the object moved
  // 4 mm along the face's normal: the patch fits anywhere on the face, so only the normal motion
  // is observable. The damped step follows it and keeps the prediction along the face, frame
  // after frame (undamped, the noise alone decides the slide).
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.0005);
  const Eigen::Isometry3d tool = tool_pose(0.2);
  const Eigen::Isometry3d start = tool * T_tool_object_;
  const Eigen::Isometry3d truth = start * Eigen::Translation3d(0.004, 0.0, 0.0);
  Tracker tracker(TrackerParams{}, model_, start, tool);
  for (int frame = 0; frame < 20; ++frame) {
    std::vector<Eigen::Vector3d> patch;
    for (double y = -0.03; y <= 0.03; y += 0.003) {
      for (double z = -0.03; z <= 0.03; z += 0.003) {
        patch.push_back(truth * Eigen::Vector3d(kHalf.x(), y, z) +
                        Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
      }
    }
    Points segment(static_cast<Eigen::Index>(patch.size()), 3);
    for (std::size_t i = 0; i < patch.size(); ++i) {
      segment.row(static_cast<Eigen::Index>(i)) = patch[i].transpose();
    }
    const TrackingResult r = tracker.track(segment, tool);
    // The motion in the object frame of the start: x is the face's normal.
    const Eigen::Vector3d moved = start.inverse() * r.T_world_object.translation();
    EXPECT_NEAR(moved.x(), 0.004, 0.001) << frame;
    EXPECT_LT(moved.tail<2>().norm(), 0.001) << frame;
    EXPECT_LT(angle_between(r.T_world_object, truth), 1.0 * M_PI / 180.0) << frame;
  }
}

TEST_F(TrackerTest, EvaluateScoresAPoseHypothesisByTracksMeasureAndLeavesTheTrack) {
  std::mt19937 rng(13);
  const Eigen::Isometry3d tool = tool_pose(0.4);
  const Eigen::Isometry3d truth = tool * T_tool_object_;
  Tracker tracker(TrackerParams{}, model_, truth, tool);
  const Points frame = observe(truth, rng);
  const TrackingResult tracked = tracker.track(frame, tool);
  ASSERT_FALSE(tracked.lost);
  const Eigen::Isometry3d after_track = tracker.T_world_object();

  // At the tracked pose the hypothesis scores what the track scored.
  const TrackingResult here = tracker.evaluate(frame, tool, tracked.T_world_object);
  EXPECT_FALSE(here.lost);
  EXPECT_NEAR(here.fitness, tracked.fitness, 1e-9);
  EXPECT_NEAR(here.inlier_rmse, tracked.inlier_rmse, 1e-9);
  EXPECT_EQ(here.segment_points, tracked.segment_points);
  EXPECT_TRUE(here.T_world_object.isApprox(tracked.T_world_object, 1e-12));

  // The object 8 mm off along each of its axes: every seen face moves off its points by more
  // than the strict threshold (6 mm), a slip the frame shows.
  const Eigen::Isometry3d slipped = truth * Eigen::Translation3d(0.008, 0.008, 0.008);
  const TrackingResult off = tracker.evaluate(frame, tool, slipped);
  EXPECT_LT(off.fitness, tracked.fitness - 0.2);

  // A 1 mm error stays within the strict threshold: nearly the same fitness.
  const TrackingResult near =
      tracker.evaluate(frame, tool, truth * Eigen::Translation3d(0.001, 0.0, 0.0));
  EXPECT_GT(near.fitness, tracked.fitness - 0.05);

  // Nothing to evaluate: lost, with the hypothesis returned as it was.
  const TrackingResult empty = tracker.evaluate(Points(0, 3), tool, slipped);
  EXPECT_TRUE(empty.lost);
  EXPECT_EQ(empty.fitness, 0.0);
  EXPECT_TRUE(empty.T_world_object.isApprox(slipped, 1e-12));

  // The track is where track left it.
  EXPECT_TRUE(tracker.T_world_object().isApprox(after_track, 1e-12));
  Eigen::Isometry3d sheared = truth;
  sheared.matrix()(0, 1) += 0.5;
  EXPECT_THROW(tracker.evaluate(frame, tool, sheared), std::invalid_argument);
}

TEST(TrackerParams, RejectsBadValues) {
  TrackerParams p;
  p.roi_min.x() = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = TrackerParams{};
  p.min_fitness = 1.5;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = TrackerParams{};
  p.refine_icp_max_distance = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = TrackerParams{};
  p.icp_damping = -0.1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  EXPECT_THROW(Tracker(TrackerParams{}, Points(2, 3), Eigen::Isometry3d::Identity(),
                       Eigen::Isometry3d::Identity()),
               std::invalid_argument);
}

}  // namespace
}  // namespace cplace
