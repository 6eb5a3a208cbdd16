#include <pybind11/pybind11.h>

#include "bindings.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "cplace's C++ core: geometry, perception and planning (private; import cplace).";
  cplace::bindings::bind_info(m);
  cplace::bindings::bind_camera(m);
  cplace::bindings::bind_object_model(m);
  cplace::bindings::bind_rasterizer(m);
  cplace::bindings::bind_tracker(m);
  cplace::bindings::bind_grasp(m);
  cplace::bindings::bind_placement(m);
  cplace::bindings::bind_grasp_sampler(m);
  cplace::bindings::bind_placement_generator(m);
  cplace::bindings::bind_robot(m);
  cplace::bindings::bind_collision(m);
  cplace::bindings::bind_planning(m);
}
