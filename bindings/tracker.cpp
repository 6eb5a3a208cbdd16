#include "cplace/tracker.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sstream>

#include "bindings.h"
#include "conversions.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {
namespace {

Eigen::Vector3d vector3_from(const py::handle& object, const char* name) {
  const py::array array = py::array::ensure(object);
  if (!array || array.size() != 3) {
    throw py::value_error(std::string(name) + ": expected 3 coordinates (x, y, z)");
  }
  const Points p = points_from_array(array.attr("reshape")(1, 3), name);
  return p.row(0).transpose();
}

std::optional<Points> optional_points(const py::object& object, const char* name) {
  if (object.is_none()) return std::nullopt;
  return points_from_array(object, name);
}

}  // namespace

void bind_tracker(py::module_& m) {
  const TrackerParams d;
  py::class_<TrackerParams>(m, "TrackerParams",
                            "Settings of the in-hand tracker (lengths in metres).")
      .def(py::init([](const py::object& roi_min, const py::object& roi_max, double robot_clearance,
                       double downsample_leaf, double frame_icp_max_distance,
                       double refine_icp_max_distance, int icp_max_iterations, bool point_to_plane,
                       int min_segment_points, double min_fitness, double max_inlier_rmse,
                       double max_jump_translation, double max_jump_rotation) {
             TrackerParams p;
             p.roi_min = vector3_from(roi_min, "roi_min");
             p.roi_max = vector3_from(roi_max, "roi_max");
             p.robot_clearance = robot_clearance;
             p.downsample_leaf = downsample_leaf;
             p.frame_icp_max_distance = frame_icp_max_distance;
             p.refine_icp_max_distance = refine_icp_max_distance;
             p.icp_max_iterations = icp_max_iterations;
             p.point_to_plane = point_to_plane;
             p.min_segment_points = min_segment_points;
             p.min_fitness = min_fitness;
             p.max_inlier_rmse = max_inlier_rmse;
             p.max_jump_translation = max_jump_translation;
             p.max_jump_rotation = max_jump_rotation;
             p.validate();
             return p;
           }),
           "roi_min"_a = d.roi_min, "roi_max"_a = d.roi_max,
           "robot_clearance"_a = d.robot_clearance, "downsample_leaf"_a = d.downsample_leaf,
           "frame_icp_max_distance"_a = d.frame_icp_max_distance,
           "refine_icp_max_distance"_a = d.refine_icp_max_distance,
           "icp_max_iterations"_a = d.icp_max_iterations, "point_to_plane"_a = d.point_to_plane,
           "min_segment_points"_a = d.min_segment_points, "min_fitness"_a = d.min_fitness,
           "max_inlier_rmse"_a = d.max_inlier_rmse,
           "max_jump_translation"_a = d.max_jump_translation,
           "max_jump_rotation"_a = d.max_jump_rotation)
      .def_readonly("roi_min", &TrackerParams::roi_min, "ROI box corner in the tool frame")
      .def_readonly("roi_max", &TrackerParams::roi_max, "ROI box corner in the tool frame")
      .def_readonly("robot_clearance", &TrackerParams::robot_clearance)
      .def_readonly("downsample_leaf", &TrackerParams::downsample_leaf)
      .def_readonly("frame_icp_max_distance", &TrackerParams::frame_icp_max_distance)
      .def_readonly("refine_icp_max_distance", &TrackerParams::refine_icp_max_distance)
      .def_readonly("icp_max_iterations", &TrackerParams::icp_max_iterations)
      .def_readonly("point_to_plane", &TrackerParams::point_to_plane)
      .def_readonly("min_segment_points", &TrackerParams::min_segment_points)
      .def_readonly("min_fitness", &TrackerParams::min_fitness)
      .def_readonly("max_inlier_rmse", &TrackerParams::max_inlier_rmse)
      .def_readonly("max_jump_translation", &TrackerParams::max_jump_translation)
      .def_readonly("max_jump_rotation", &TrackerParams::max_jump_rotation)
      .def("__repr__", [](const TrackerParams& p) {
        std::ostringstream s;
        s << "TrackerParams(downsample_leaf=" << p.downsample_leaf
          << ", frame_icp_max_distance=" << p.frame_icp_max_distance
          << ", refine_icp_max_distance=" << p.refine_icp_max_distance
          << ", icp_max_iterations=" << p.icp_max_iterations
          << ", point_to_plane=" << (p.point_to_plane ? "True" : "False")
          << ", min_fitness=" << p.min_fitness << ", max_inlier_rmse=" << p.max_inlier_rmse << ")";
        return s.str();
      });

  py::class_<TrackingResult>(m, "TrackingResult", "The tracker's outcome for one frame.")
      .def_property_readonly(
          "T_world_object", [](const TrackingResult& r) { return pose_to_array(r.T_world_object); },
          "tracked pose (the rigid-grasp prediction when lost)")
      .def_readonly("fitness", &TrackingResult::fitness)
      .def_readonly("inlier_rmse", &TrackingResult::inlier_rmse)
      .def_readonly("segment_points", &TrackingResult::segment_points)
      .def_readonly("lost", &TrackingResult::lost)
      .def("__repr__", [](const TrackingResult& r) {
        std::ostringstream s;
        s << "TrackingResult(fitness=" << r.fitness << ", inlier_rmse=" << r.inlier_rmse
          << ", segment_points=" << r.segment_points << ", lost=" << (r.lost ? "True" : "False")
          << ")";
        return s.str();
      });

  py::class_<Tracker>(m, "Tracker",
                      "In-hand pose tracking of a held object with PCL ICP (paper Sec. V).")
      .def(py::init([](const TrackerParams& params, const py::object& model_points,
                       const py::object& T_world_object, const py::object& T_world_tool) {
             return Tracker(params, points_from_array(model_points, "model_points"),
                            pose_from_array(T_world_object, "T_world_object"),
                            pose_from_array(T_world_tool, "T_world_tool"));
           }),
           "params"_a, "model_points"_a, "T_world_object"_a, "T_world_tool"_a)
      .def(
          "set_model_points",
          [](Tracker& self, const py::object& points) {
            self.set_model_points(points_from_array(points, "model_points"));
          },
          "model_points"_a)
      .def(
          "reset",
          [](Tracker& self, const py::object& T_world_object, const py::object& T_world_tool) {
            self.reset(pose_from_array(T_world_object, "T_world_object"),
                       pose_from_array(T_world_tool, "T_world_tool"));
          },
          "T_world_object"_a, "T_world_tool"_a)
      .def(
          "segment",
          [](const Tracker& self, const py::object& scene_points, const py::object& T_world_tool,
             const py::object& robot_points) {
            const PointsView scene = points_view(scene_points, "scene_points");
            const Eigen::Isometry3d tool = pose_from_array(T_world_tool, "T_world_tool");
            const auto robot = optional_points(robot_points, "robot_points");
            py::gil_scoped_release release;
            return self.segment(scene.points(), tool, robot ? &*robot : nullptr);
          },
          "scene_points"_a, "T_world_tool"_a, "robot_points"_a = py::none())
      .def(
          "track",
          [](Tracker& self, const py::object& scene_points, const py::object& T_world_tool,
             const py::object& robot_points) {
            // A whole frame (307,200 points at 640x480) is read in place, not copied.
            const PointsView scene = points_view(scene_points, "scene_points");
            const Eigen::Isometry3d tool = pose_from_array(T_world_tool, "T_world_tool");
            const auto robot = optional_points(robot_points, "robot_points");
            py::gil_scoped_release release;
            return self.track(scene.points(), tool, robot ? &*robot : nullptr);
          },
          "scene_points"_a, "T_world_tool"_a, "robot_points"_a = py::none(),
          "Processes one frame: world-frame scene points (e.g. the target mask's), the tool pose,\n"
          "and optionally robot geometry points to exclude. Returns a TrackingResult.")
      .def_property_readonly("params", &Tracker::params)
      .def_property_readonly("T_world_object", [](const Tracker& self) {
        return pose_to_array(self.T_world_object());
      });
}

}  // namespace cplace::bindings
