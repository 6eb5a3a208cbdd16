#include "cplace/camera.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sstream>

#include "bindings.h"
#include "conversions.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

void bind_camera(py::module_& m) {
  py::class_<CameraIntrinsics>(m, "CameraIntrinsics",
                               "Pinhole camera intrinsics (OpenCV convention: x right, y down, z "
                               "forward; pixel (u, v) = (column, row)).")
      .def(py::init<double, double, double, double, int, int>(), "fx"_a, "fy"_a, "cx"_a, "cy"_a,
           "width"_a, "height"_a)
      .def_static("from_vertical_fov", &CameraIntrinsics::from_vertical_fov, "width"_a, "height"_a,
                  "vertical_fov_deg"_a,
                  "Square pixels, principal point at the image centre, the given vertical field "
                  "of view in degrees.")
      .def_readonly("fx", &CameraIntrinsics::fx, "focal length along u, pixels")
      .def_readonly("fy", &CameraIntrinsics::fy, "focal length along v, pixels")
      .def_readonly("cx", &CameraIntrinsics::cx, "principal point u, pixels")
      .def_readonly("cy", &CameraIntrinsics::cy, "principal point v, pixels")
      .def_readonly("width", &CameraIntrinsics::width, "image width, pixels")
      .def_readonly("height", &CameraIntrinsics::height, "image height, pixels")
      .def_property_readonly("K", &CameraIntrinsics::matrix, "the 3x3 intrinsic matrix")
      .def_property_readonly(
          "shape", [](const CameraIntrinsics& k) { return py::make_tuple(k.height, k.width); },
          "(height, width) of the images this camera makes")
      .def(
          "contains",
          [](const CameraIntrinsics& k, double u, double v) { return k.contains(u, v); }, "u"_a,
          "v"_a, "True when (u, v) falls on a pixel of the image.")
      .def("__eq__",
           [](const CameraIntrinsics& a, const CameraIntrinsics& b) {
             return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy &&
                    a.width == b.width && a.height == b.height;
           })
      .def("__repr__",
           [](const CameraIntrinsics& k) {
             std::ostringstream text;
             text << "CameraIntrinsics(fx=" << k.fx << ", fy=" << k.fy << ", cx=" << k.cx
                  << ", cy=" << k.cy << ", width=" << k.width << ", height=" << k.height << ")";
             return text.str();
           })
      .def(py::pickle(
          [](const CameraIntrinsics& k) {
            return py::make_tuple(k.fx, k.fy, k.cx, k.cy, k.width, k.height);
          },
          [](const py::tuple& t) {
            return CameraIntrinsics(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(),
                                    t[3].cast<double>(), t[4].cast<int>(), t[5].cast<int>());
          }));

  m.def(
      "back_project",
      [](const CameraIntrinsics& intrinsics, const py::object& depth, const py::object& mask,
         const py::object& T_world_camera) {
        const DepthImage depth_image = depth_from_array(depth, "depth");
        std::optional<MaskImage> mask_image;
        if (!mask.is_none()) mask_image = mask_from_array(mask, "mask");
        const auto pose = optional_pose_from_array(T_world_camera, "T_world_camera");
        Points points;
        {
          py::gil_scoped_release release;
          points = back_project(intrinsics, depth_image, mask_image ? &*mask_image : nullptr, pose);
        }
        return points;
      },
      "intrinsics"_a, "depth"_a, "mask"_a = py::none(), "T_world_camera"_a = py::none(),
      "Back-projects the valid pixels of an HxW depth image (metres; 0 or NaN = no return),\n"
      "restricted to a mask when given, to an Nx3 cloud in the camera frame, or in the world\n"
      "frame when T_world_camera (4x4, camera to world) is given.");

  m.def(
      "project_points",
      [](const CameraIntrinsics& intrinsics, const py::object& points,
         const py::object& T_world_camera) {
        const Points p = points_from_array(points, "points");
        const auto pose = optional_pose_from_array(T_world_camera, "T_world_camera");
        Projection projection;
        {
          py::gil_scoped_release release;
          projection = project(intrinsics, p, pose);
        }
        return py::make_tuple(projection.pixels, projection.depth);
      },
      "intrinsics"_a, "points"_a, "T_world_camera"_a = py::none(),
      "Projects Nx3 points (world frame when T_world_camera is given, else camera frame).\n"
      "Returns (pixels Nx2 as (u, v), depth N); pixels are NaN where depth <= 0.");
}

}  // namespace cplace::bindings
