#include "cplace/placement_generator.h"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "conversions.h"
#include "params.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

void bind_placement_generator(py::module_& m) {
  using P = PlacementParams;
  bind_params<P>(m, "PlacementParams", "Settings of the placement generator (metres).",
                 {param("min_clearance", &P::min_clearance, "room required on every side")});
  py::class_<PlacementGenerator>(m, "PlacementGenerator",
                                 "B_O placed at the centre of B_place in the 24 axis-aligned "
                                 "rotations; those that fit (paper Sec. V).")
      .def(py::init<const PlacementParams&>(), "params"_a = PlacementParams{})
      .def_property_readonly("params", &PlacementGenerator::params)
      .def(
          "generate",
          [](const PlacementGenerator& self, const ObjectModel& model, const Opening& opening,
             bool conservative) { return self.generate(model, opening, conservative); },
          "model"_a, "opening"_a, "conservative"_a = true,
          "Candidate placements over S u U (conservative) or S.")
      .def(
          "generate",
          [](const PlacementGenerator& self, const ObjectModel& model, const PlacementTask& task,
             bool conservative) { return self.generate(model, task, conservative); },
          "model"_a, "task"_a, "conservative"_a = true,
          "Candidate placements for a task (an opening, a table region, a slot; with its\n"
          "orientation constraint) over S u U (conservative) or S.")
      .def(
          "generate_for_box",
          [](const PlacementGenerator& self, const py::object& pose, const Eigen::Vector3d& extents,
             const Opening& opening) {
            OrientedBox box;
            box.pose = pose_from_array(pose, "pose");
            box.extents = extents;
            return self.generate(box, opening);
          },
          "pose"_a, "extents"_a, "opening"_a,
          "Candidate placements for an enclosing box given by its pose (4x4, box to object) and\n"
          "side lengths.")
      .def(
          "generate_for_box",
          [](const PlacementGenerator& self, const py::object& pose, const Eigen::Vector3d& extents,
             const PlacementTask& task) {
            OrientedBox box;
            box.pose = pose_from_array(pose, "pose");
            box.extents = extents;
            return self.generate(box, task);
          },
          "pose"_a, "extents"_a, "task"_a);
}

}  // namespace cplace::bindings
