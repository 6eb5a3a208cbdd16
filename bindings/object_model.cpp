#include "cplace/object_model.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bindings.h"
#include "conversions.h"
#include "params.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {
namespace {

// A (K, 4, 4) array or a sequence of 4x4 arrays.
std::vector<Eigen::Isometry3d> poses_from_sequence(const py::object& object,
                                                   const std::string& name) {
  if (object.is_none()) throw py::value_error(name + ": expected a sequence of 4x4 poses");
  std::vector<Eigen::Isometry3d> poses;
  if (py::isinstance<py::array>(object)) {
    const py::array array = object;
    if (array.ndim() != 3 || array.shape(1) != 4 || array.shape(2) != 4) {
      throw py::value_error(name + ": expected a (K, 4, 4) array of poses");
    }
    for (py::ssize_t i = 0; i < array.shape(0); ++i) {
      poses.push_back(
          pose_from_array(py::object(object[py::int_(i)]), name + "[" + std::to_string(i) + "]"));
    }
    return poses;
  }
  if (!py::isinstance<py::sequence>(object) || py::isinstance<py::str>(object)) {
    throw py::value_error(name + ": expected a sequence of 4x4 poses");
  }
  const py::sequence sequence = object;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    poses.push_back(pose_from_array(sequence[i], name + "[" + std::to_string(i) + "]"));
  }
  return poses;
}

std::optional<MaskImage> optional_mask(const py::object& object, const std::string& name) {
  if (object.is_none()) return std::nullopt;
  return mask_from_array(object, name);
}

double finite_float(const py::object& object, const std::string& name) {
  double value = 0.0;
  try {
    value = object.cast<double>();
  } catch (const py::cast_error&) {
    throw py::value_error(name + ": expected a number");
  }
  if (!std::isfinite(value)) throw py::value_error(name + ": expected a finite number");
  return value;
}

}  // namespace

void bind_object_model(py::module_& m) {
  using P = ObjectModelParams;
  bind_params<P>(
      m, "ObjectModelParams", "Parameters of the voxel object model (lengths in metres).",
      {param("resolution", &P::resolution, "edge length of a voxel"),
       param("max_dim", &P::max_dim, "D_max: no voxel of the model lies this far from the origin"),
       param("correspondence_threshold", &P::correspondence_threshold,
             "delta_c of the update; 0 selects one voxel (resolution)"),
       param("table_margin", &P::table_margin,
             "U voxel centres lie at least this far above the table"),
       param("depth_margin", &P::depth_margin,
             "carve a voxel only this far in front of the measured depth"),
       param("carve_footprint", &P::carve_footprint,
             "carve only in front of every pixel within this many pixels (silhouette dilation)"),
       param("dropout_fill", &P::dropout_fill,
             "a pixel without a return carves in front of the nearest valid depth within this "
             "many pixels, less a voxel (0: never)"),
       param("table_band", &P::table_band,
             "a first-view pixel whose point lies within this height of the table plane sees the "
             "table and carves down to the plane (0: off)"),
       param("keep_connected", &P::keep_connected,
             "remove U voxels not connected to S through S u U after every view")});

  py::class_<OrientedBox>(m, "OrientedBox",
                          "A box: pose (4x4, box to frame) and full side lengths, largest first.")
      .def_property_readonly(
          "pose", [](const OrientedBox& b) { return pose_to_array(b.pose); }, "4x4 box pose")
      .def_property_readonly(
          "extents", [](const OrientedBox& b) { return Eigen::Vector3d(b.extents); },
          "side lengths (3,), sorted descending")
      .def_property_readonly("volume", &OrientedBox::volume)
      .def(
          "contains",
          [](const OrientedBox& b, const py::object& points, double tolerance) {
            const Points p = points_from_array(points, "points");
            Eigen::Matrix<bool, Eigen::Dynamic, 1> inside(p.rows());
            for (Eigen::Index i = 0; i < p.rows(); ++i) {
              inside(i) = b.contains(p.row(i).transpose(), tolerance);
            }
            return inside;
          },
          "points"_a, "tolerance"_a = 0.0,
          "For Nx3 points, whether each lies in the box grown by tolerance.")
      .def("__repr__", [](const OrientedBox& b) {
        std::ostringstream text;
        text << "OrientedBox(extents=[" << b.extents.x() << ", " << b.extents.y() << ", "
             << b.extents.z() << "], centre=[" << b.pose.translation().x() << ", "
             << b.pose.translation().y() << ", " << b.pose.translation().z() << "])";
        return text.str();
      });

  py::class_<ViewUpdateStats>(m, "ViewUpdate", "What ObjectModel.update did.")
      .def_readonly("points", &ViewUpdateStats::points, "masked points with a valid depth")
      .def_readonly("already_observed", &ViewUpdateStats::already_observed,
                    "points within delta_c of S")
      .def_readonly("newly_observed", &ViewUpdateStats::newly_observed, "U voxels moved to S")
      .def_readonly("unmatched", &ViewUpdateStats::unmatched, "points near neither S nor U")
      .def_readonly("carved", &ViewUpdateStats::carved, "U voxels shown to be empty")
      .def_readonly("disconnected", &ViewUpdateStats::disconnected,
                    "U voxels removed as not connected to S")
      .def("__repr__", [](const ViewUpdateStats& s) {
        std::ostringstream text;
        text << "ViewUpdate(points=" << s.points << ", already_observed=" << s.already_observed
             << ", newly_observed=" << s.newly_observed << ", unmatched=" << s.unmatched
             << ", carved=" << s.carved << ", disconnected=" << s.disconnected << ")";
        return text.str();
      });

  auto frame_of = [](const std::string& frame) { return frame_from_string(frame, "frame"); };
  auto points_method = [frame_of](Points (ObjectModel::*method)(Frame) const) {
    return [frame_of, method](const ObjectModel& model, const std::string& frame) {
      const Frame f = frame_of(frame);
      py::gil_scoped_release release;
      return (model.*method)(f);
    };
  };

  py::class_<ObjectModel>(
      m, "ObjectModel",
      "Voxel model of an unknown object (Sec. IV): observed S and unobserved U, disjoint hash\n"
      "sets of voxels in the object frame. S u U is the conservative estimate, S the optimistic.")
      .def_static(
          "from_view",
          [](const py::object& depth, const py::object& mask, const CameraIntrinsics& intrinsics,
             const py::object& T_world_camera, const py::object& table_height,
             const ObjectModelParams& params, const py::object& occluder_mask) {
            const DepthImage d = depth_from_array(depth, "depth");
            const MaskImage t = mask_from_array(mask, "mask");
            const auto occluder = optional_mask(occluder_mask, "occluder_mask");
            const Eigen::Isometry3d pose = pose_from_array(T_world_camera, "T_world_camera");
            const double table = finite_float(table_height, "table_height");
            py::gil_scoped_release release;
            return ObjectModel::from_view(intrinsics, d, t, pose, table, params,
                                          occluder ? &*occluder : nullptr);
          },
          "depth"_a, "mask"_a, "intrinsics"_a, "T_world_camera"_a, "table_height"_a,
          "params"_a = ObjectModelParams(), "occluder_mask"_a = py::none(),
          "Builds the model from a first view: HxW depth (metres), HxW target mask, the camera's\n"
          "intrinsics and pose (4x4, camera to world), the world z of the table. Pixels of\n"
          "occluder_mask (robot, gripper) never carve.")
      .def(
          "update",
          [](ObjectModel& model, const py::object& depth, const py::object& mask,
             const CameraIntrinsics& intrinsics, const py::object& T_world_camera,
             const py::object& T_world_object, const py::object& occluder_mask) {
            const DepthImage d = depth_from_array(depth, "depth");
            const MaskImage t = mask_from_array(mask, "mask");
            const auto occluder = optional_mask(occluder_mask, "occluder_mask");
            const Eigen::Isometry3d camera = pose_from_array(T_world_camera, "T_world_camera");
            const Eigen::Isometry3d object = pose_from_array(T_world_object, "T_world_object");
            py::gil_scoped_release release;
            return model.update(intrinsics, d, t, camera, object, occluder ? &*occluder : nullptr);
          },
          "depth"_a, "mask"_a, "intrinsics"_a, "T_world_camera"_a, "T_world_object"_a,
          "occluder_mask"_a = py::none(),
          "Updates S and U with a new view in which the object is at T_world_object (which\n"
          "becomes the model's pose). Returns a ViewUpdate.")
      .def_property(
          "T_world_object",
          [](const ObjectModel& model) { return pose_to_array(model.T_world_object()); },
          [](ObjectModel& model, const py::object& pose) {
            model.set_T_world_object(pose_from_array(pose, "T_world_object"));
          },
          "4x4 pose of the object frame in the world")
      .def_property_readonly("num_observed", &ObjectModel::num_observed, "|S|")
      .def_property_readonly("num_unobserved", &ObjectModel::num_unobserved, "|U|")
      .def_property_readonly("num_conservative", &ObjectModel::num_conservative, "|S u U|")
      .def_property_readonly("resolution", &ObjectModel::resolution, "voxel edge, metres")
      .def_property_readonly("params", &ObjectModel::params)
      .def("observed_points", points_method(&ObjectModel::observed_points), "frame"_a = "object",
           "Nx3 centres of the voxels of S, frame \"object\" or \"world\".")
      .def("unobserved_points", points_method(&ObjectModel::unobserved_points),
           "frame"_a = "object", "Nx3 centres of the voxels of U.")
      .def("conservative_points", points_method(&ObjectModel::conservative_points),
           "frame"_a = "object", "Nx3 centres of the voxels of S u U (S first).")
      .def("surface_points", points_method(&ObjectModel::surface_points), "frame"_a = "object",
           "Nx3 centres of the boundary voxels of S u U: the cloud to register new views to.")
      .def(
          "enclosing_box",
          [frame_of](const ObjectModel& model, bool conservative, const std::string& frame) {
            const Frame f = frame_of(frame);
            py::gil_scoped_release release;
            return model.enclosing_box(conservative, f);
          },
          "conservative"_a = true, "frame"_a = "object",
          "Minimum-volume box enclosing the voxel cubes of S u U (or of S).")
      .def(
          "upright_box",
          [frame_of](const ObjectModel& model, bool conservative, const std::string& frame) {
            const Frame f = frame_of(frame);
            py::gil_scoped_release release;
            return model.upright_box(conservative, f);
          },
          "conservative"_a = true, "frame"_a = "object",
          "The same set's smallest box with an axis along the first view's table normal.")
      .def_property_readonly(
          "support_normal",
          [](const ObjectModel& model) { return Eigen::Vector3d(model.support_normal()); },
          "the first view's table normal (world up then), object frame")
      .def("__copy__", [](const ObjectModel& model) { return ObjectModel(model); })
      .def(
          "__deepcopy__",
          [](const ObjectModel& model, const py::dict&) { return ObjectModel(model); }, "memo"_a)
      .def("__repr__", [](const ObjectModel& model) {
        std::ostringstream text;
        text << "ObjectModel(num_observed=" << model.num_observed()
             << ", num_unobserved=" << model.num_unobserved()
             << ", resolution=" << model.resolution() << ")";
        return text.str();
      });

  m.def(
      "next_best_view_scores",
      [](const ObjectModel& model, const py::object& candidates, const CameraIntrinsics& intrinsics,
         const py::object& occluder_depth) {
        const auto poses = poses_from_sequence(candidates, "candidate_T_camera_object");
        std::vector<DepthImage> occluders;
        if (!occluder_depth.is_none()) {
          if (!py::isinstance<py::sequence>(occluder_depth) ||
              py::isinstance<py::str>(occluder_depth)) {
            throw py::type_error(
                "occluder_depth: expected None or a sequence of HxW depth images (or None), one "
                "per candidate");
          }
          // (Their count and shapes are the core's to check.)
          const auto sequence = occluder_depth.cast<py::sequence>();
          occluders.reserve(sequence.size());
          for (std::size_t n = 0; n < sequence.size(); ++n) {
            const py::object item = sequence[n];
            occluders.push_back(
                item.is_none()
                    ? DepthImage()
                    : depth_from_array(item, "occluder_depth[" + std::to_string(n) + "]"));
          }
        }
        std::vector<double> scores;
        {
          py::gil_scoped_release release;
          scores = next_best_view_scores(model, poses, intrinsics, occluders);
        }
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(
            scores.data(), static_cast<Eigen::Index>(scores.size())));
      },
      "model"_a, "candidate_T_camera_object"_a, "intrinsics"_a, "occluder_depth"_a = py::none(),
      "For each candidate object pose in the camera frame ((K, 4, 4) or a list of 4x4), the\n"
      "number of U voxels visible in front of S rendered as voxel cubes. The best view has the\n"
      "largest score. occluder_depth: None, or per candidate an HxW depth image (metres; 0 where\n"
      "nothing) of what else stands in front of the object there, e.g. the robot's own body at\n"
      "the viewpoint's configuration, or None; U voxels behind it do not count.");
  m.def(
      "next_best_view",
      [](const ObjectModel& model, const py::object& candidates,
         const CameraIntrinsics& intrinsics) {
        const auto poses = poses_from_sequence(candidates, "candidate_T_camera_object");
        py::gil_scoped_release release;
        return next_best_view(model, poses, intrinsics);
      },
      "model"_a, "candidate_T_camera_object"_a, "intrinsics"_a,
      "Index of the candidate with the largest next_best_view_scores (the first of equals).");
}

}  // namespace cplace::bindings
