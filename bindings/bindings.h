#pragma once
// One bind_<area>() per file of bindings/, called in a fixed order from module.cpp.

#include <pybind11/pybind11.h>

namespace cplace::bindings {

void bind_info(pybind11::module_& m);
void bind_camera(pybind11::module_& m);
void bind_object_model(pybind11::module_& m);
void bind_rasterizer(pybind11::module_& m);
void bind_tracker(pybind11::module_& m);
void bind_grasp(pybind11::module_& m);
void bind_placement(pybind11::module_& m);
void bind_grasp_sampler(pybind11::module_& m);
void bind_placement_generator(pybind11::module_& m);
void bind_robot(pybind11::module_& m);
void bind_collision(pybind11::module_& m);
void bind_planning(pybind11::module_& m);

}  // namespace cplace::bindings
