#include "cplace/rasterizer.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "conversions.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {
namespace {

std::vector<std::int64_t> integers_from_array(const py::handle& object, const std::string& name,
                                              py::ssize_t expected_length) {
  const py::array array = py::array::ensure(object);
  const bool integral = array && (array.dtype().kind() == 'i' || array.dtype().kind() == 'u' ||
                                  (array.ndim() == 1 && array.shape(0) == 0));  // [] is float
  if (!integral || array.ndim() != 1 || array.shape(0) != expected_length) {
    throw py::value_error(name + ": expected a sequence of " + std::to_string(expected_length) +
                          " integers (one per pose)");
  }
  const auto typed =
      py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(array);
  return {typed.data(), typed.data() + typed.shape(0)};
}

}  // namespace

void bind_rasterizer(py::module_& m) {
  py::class_<MeshRasterizer>(m, "MeshRasterizer",
                             "Depth and instance-id rendering of triangle meshes (CPU z-buffer).\n"
                             "Register meshes once with add_mesh, then render any number of\n"
                             "posed instances of them per frame.")
      .def(py::init<double>(), "near_clip"_a = 0.01,
           "near_clip: geometry nearer than this (metres) to the camera is clipped away.")
      .def(
          "add_mesh",
          [](MeshRasterizer& self, const py::object& vertices, const py::object& triangles) {
            const Points v = points_from_array(vertices, "vertices");
            const Triangles t = triangles_from_array(triangles, "triangles");
            return self.add_mesh(v, t);
          },
          "vertices"_a, "triangles"_a,
          "Registers a mesh (Nx3 vertices in its own frame, Mx3 vertex indices); returns its "
          "handle.")
      .def_property_readonly("num_meshes", &MeshRasterizer::num_meshes)
      .def_property_readonly("near_clip", &MeshRasterizer::near_clip)
      .def(
          "render",
          [](const MeshRasterizer& self, const CameraIntrinsics& intrinsics,
             const py::object& T_world_camera, const py::object& meshes, const py::object& poses,
             const py::object& ids) {
            const Eigen::Isometry3d camera = pose_from_array(T_world_camera, "T_world_camera");
            const std::vector<Eigen::Isometry3d> T_world_mesh = poses_from_array(poses, "poses");
            const auto count = static_cast<py::ssize_t>(T_world_mesh.size());
            const std::vector<std::int64_t> handles = integers_from_array(meshes, "meshes", count);
            std::vector<std::int64_t> labels;
            if (ids.is_none()) {
              for (py::ssize_t i = 0; i < count; ++i) labels.push_back(i);
            } else {
              labels = integers_from_array(ids, "ids", count);
            }
            std::vector<MeshInstance> instances;
            for (py::ssize_t i = 0; i < count; ++i) {
              if (handles[i] < 0 || handles[i] >= self.num_meshes()) {
                throw py::value_error("meshes[" + std::to_string(i) + "]: unknown mesh handle " +
                                      std::to_string(handles[i]));
              }
              instances.push_back({static_cast<int>(handles[i]), T_world_mesh[i],
                                   static_cast<std::int32_t>(labels[i])});
            }
            RenderedImage image;
            {
              py::gil_scoped_release release;
              image = self.render(intrinsics, camera, instances);
            }
            return py::make_tuple(image.depth, image.ids);
          },
          "intrinsics"_a, "T_world_camera"_a, "meshes"_a, "poses"_a, "ids"_a = py::none(),
          "Renders instance i = (meshes[i], poses[i] (4x4, mesh to world), ids[i]) from a camera\n"
          "at T_world_camera. Returns (depth HxW float32, camera-frame z in metres, 0 = nothing;\n"
          "ids HxW int32, -1 = nothing). ids default to the instance index.");
}

}  // namespace cplace::bindings
