#pragma once
// One bind_<area>() per file of bindings/, called in a fixed order from module.cpp.

#include <pybind11/pybind11.h>

namespace cplace::bindings {

void bind_info(pybind11::module_& m);
void bind_camera(pybind11::module_& m);
void bind_rasterizer(pybind11::module_& m);

}  // namespace cplace::bindings
