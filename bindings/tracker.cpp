#include "cplace/tracker.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sstream>

#include "bindings.h"
#include "conversions.h"
#include "params.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {
namespace {

std::optional<Points> optional_points(const py::object& object, const char* name) {
  if (object.is_none()) return std::nullopt;
  return points_from_array(object, name);
}

}  // namespace

void bind_tracker(py::module_& m) {
  using P = TrackerParams;
  bind_params<P>(
      m, "TrackerParams", "Settings of the in-hand tracker (lengths in metres, angles in radians).",
      {param("roi_min", &P::roi_min, "region of interest: box corner in the holding tool's frame"),
       param("roi_max", &P::roi_max, "region of interest: box corner in the holding tool's frame"),
       param("robot_clearance", &P::robot_clearance,
             "scene points this close to the robot's own geometry are not the object"),
       param("downsample_leaf", &P::downsample_leaf,
             "voxel-grid leaf applied to segments before registration (0: none)"),
       param("frame_icp_max_distance", &P::frame_icp_max_distance,
             "step 2: correspondence distance of the frame-to-frame ICP"),
       param("refine_icp_max_distance", &P::refine_icp_max_distance,
             "step 3: strict correspondence distance of the model-to-segment refinement"),
       param("icp_max_iterations", &P::icp_max_iterations, "iteration cap of each ICP run"),
       param("icp_damping", &P::icp_damping,
             "point-to-plane ICP's prior on each run's motion, per correspondence (0: none)"),
       param("point_to_plane", &P::point_to_plane,
             "point-to-plane (True) or point-to-point (False) ICP"),
       param("min_segment_points", &P::min_segment_points,
             "fewer segment points and the frame cannot be tracked"),
       param("min_fitness", &P::min_fitness,
             "share of segment points near the model below which the object is lost"),
       param("max_inlier_rmse", &P::max_inlier_rmse, "inlier RMSE above which it is lost"),
       param("max_jump_translation", &P::max_jump_translation,
             "a fit this far from the gripper's prediction in one frame is implausible"),
       param("max_jump_rotation", &P::max_jump_rotation,
             "a fit turned this far from the gripper's prediction in one frame is implausible")});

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
      .def(
          "evaluate",
          [](const Tracker& self, const py::object& scene_points, const py::object& T_world_tool,
             const py::object& T_world_object, const py::object& robot_points) {
            const PointsView scene = points_view(scene_points, "scene_points");
            const Eigen::Isometry3d tool = pose_from_array(T_world_tool, "T_world_tool");
            const Eigen::Isometry3d object = pose_from_array(T_world_object, "T_world_object");
            const auto robot = optional_points(robot_points, "robot_points");
            py::gil_scoped_release release;
            return self.evaluate(scene.points(), tool, object, robot ? &*robot : nullptr);
          },
          "scene_points"_a, "T_world_tool"_a, "T_world_object"_a, "robot_points"_a = py::none(),
          "The fit of the frame's segment to the model with the object at T_world_object (a\n"
          "hypothesis such as the gripper's prediction), by track's measure and without\n"
          "registration; the tracker's state is unchanged. Returns a TrackingResult.")
      .def_property_readonly("params", &Tracker::params)
      .def_property_readonly("T_world_object", [](const Tracker& self) {
        return pose_to_array(self.T_world_object());
      });
}

}  // namespace cplace::bindings
