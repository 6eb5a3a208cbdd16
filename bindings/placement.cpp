#include "cplace/placement.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <sstream>

#include "bindings.h"
#include "conversions.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

void bind_placement(py::module_& m) {
  py::class_<Opening>(m, "Opening",
                      "The opening in the table: origin at its centre in the table's top "
                      "surface, z up, sides along x and y.")
      .def(py::init(
               [](const py::object& T_world_opening, const Eigen::Vector2d& size, double depth) {
                 Opening o;
                 o.T_world_opening = pose_from_array(T_world_opening, "T_world_opening");
                 o.size = size;
                 o.depth = depth;
                 o.validate();
                 return o;
               }),
           "T_world_opening"_a, "size"_a, "depth"_a)
      .def_property_readonly("T_world_opening",
                             [](const Opening& o) { return pose_to_array(o.T_world_opening); })
      .def_readonly("size", &Opening::size, "side lengths along x and y, metres")
      .def_readonly("depth", &Opening::depth, "receptacle depth below the table top, metres")
      .def(
          "corners_world",
          [](const Opening& o) {
            Points out(4, 3);
            const auto corners = o.corners_world();
            for (int i = 0; i < 4; ++i) out.row(i) = corners[i].transpose();
            return out;
          },
          "The four corners on the table top (4x3, world), counter-clockwise from +x+y.")
      .def(
          "contains",
          [](const Opening& o, const py::object& points_world, double tolerance) {
            if (!std::isfinite(tolerance)) throw py::value_error("tolerance: expected a number");
            const Points p = points_from_array(points_world, "points_world");
            Eigen::Array<bool, Eigen::Dynamic, 1> inside(p.rows());
            for (Eigen::Index i = 0; i < p.rows(); ++i) {
              inside(i) = o.contains(p.row(i).transpose(), tolerance);
            }
            return inside;
          },
          "points_world"_a, "tolerance"_a = 0.0,
          "Per point (Nx3, world): inside the receptacle's volume (footprint, table top down to "
          "the floor), grown by tolerance.")
      .def("__repr__", [](const Opening& o) {
        std::ostringstream t;
        t << "Opening(size=(" << o.size.x() << ", " << o.size.y() << "), depth=" << o.depth << ")";
        return t.str();
      });

  py::class_<Placement>(m, "Placement", "A candidate target pose of the object in the receptacle.")
      .def(py::init([](const py::object& T_world_object, int down_axis,
                       const Eigen::Vector3d& clearance) {
             if (down_axis < 0 || down_axis > 5) {
               throw py::value_error("down_axis: expected 0..5 (+x, -x, +y, -y, +z, -z)");
             }
             if (!clearance.allFinite()) throw py::value_error("clearance: must be finite");
             Placement p;
             p.T_world_object = pose_from_array(T_world_object, "T_world_object");
             p.down_axis = down_axis;
             p.clearance = clearance;
             return p;
           }),
           "T_world_object"_a, "down_axis"_a = 0, "clearance"_a = Eigen::Vector3d::Zero())
      .def_property_readonly("T_world_object",
                             [](const Placement& p) { return pose_to_array(p.T_world_object); })
      .def_readonly("down_axis", &Placement::down_axis)
      .def_readonly("clearance", &Placement::clearance)
      .def("__repr__", [](const Placement& p) {
        const Eigen::Vector3d t = p.T_world_object.translation();
        std::ostringstream s;
        s << "Placement(position=(" << t.x() << ", " << t.y() << ", " << t.z()
          << "), down_axis=" << p.down_axis << ")";
        return s.str();
      });
}

}  // namespace cplace::bindings
