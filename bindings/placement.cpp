#include "cplace/placement.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <sstream>

#include "bindings.h"
#include "conversions.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

namespace {

/// Per point of `points_world` (Nx3): whether `region` contains it, grown by `tolerance`.
template <typename Region>
Eigen::Array<bool, Eigen::Dynamic, 1> contains_each(const Region& region,
                                                    const py::object& points_world,
                                                    double tolerance) {
  if (!std::isfinite(tolerance)) throw py::value_error("tolerance: expected a number");
  const Points p = points_from_array(points_world, "points_world");
  Eigen::Array<bool, Eigen::Dynamic, 1> inside(p.rows());
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    inside(i) = region.contains(p.row(i).transpose(), tolerance);
  }
  return inside;
}

/// `region`'s four corners on the table top as a 4x3 array (world).
template <typename Region>
Points corners_of(const Region& region) {
  Points out(4, 3);
  const auto corners = region.corners_world();
  for (int i = 0; i < 4; ++i) out.row(i) = corners[i].transpose();
  return out;
}

}  // namespace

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
      .def("corners_world", &corners_of<Opening>,
           "The four corners on the table top (4x3, world), counter-clockwise from +x+y.")
      .def("contains", &contains_each<Opening>, "points_world"_a, "tolerance"_a = 0.0,
           "Per point (Nx3, world): inside the receptacle's volume (footprint, table top down to "
           "the floor), grown by tolerance.")
      .def("__repr__", [](const Opening& o) {
        std::ostringstream t;
        t << "Opening(size=(" << o.size.x() << ", " << o.size.y() << "), depth=" << o.depth << ")";
        return t.str();
      });

  py::class_<OrientationConstraint>(
      m, "OrientationConstraint",
      "The object's orientation at its placement: the object frame's world rotation within\n"
      "`tolerance` (radians) of R_world_object, or with free_yaw any turn of it about the world\n"
      "vertical (only which way of the object points up is fixed).")
      .def(py::init([](const py::object& R_world_object, bool free_yaw, double tolerance) {
             OrientationConstraint c;
             c.R_world_object = matrix3_from_array(R_world_object, "R_world_object");
             c.free_yaw = free_yaw;
             c.tolerance = tolerance;
             c.validate();
             return c;
           }),
           "R_world_object"_a, "free_yaw"_a = false,
           "tolerance"_a = OrientationConstraint{}.tolerance)
      .def_static(
          "relative",
          [](const py::object& R_world_object_initial, const py::object& R_world_turn,
             bool free_yaw, double tolerance) {
            return OrientationConstraint::relative(
                matrix3_from_array(R_world_object_initial, "R_world_object_initial"),
                matrix3_from_array(R_world_turn, "R_world_turn"), free_yaw, tolerance);
          },
          "R_world_object_initial"_a, "R_world_turn"_a, "free_yaw"_a = false,
          "tolerance"_a = OrientationConstraint{}.tolerance,
          "R_world_turn (a world-frame turn) applied to the object's initial orientation: upside\n"
          "down is a half turn about a horizontal axis with free_yaw.")
      .def_property_readonly("R_world_object",
                             [](const OrientationConstraint& c) { return c.R_world_object; })
      .def_readonly("free_yaw", &OrientationConstraint::free_yaw)
      .def_readonly("tolerance", &OrientationConstraint::tolerance, "radians")
      .def(
          "error",
          [](const OrientationConstraint& c, const py::object& R) {
            return c.error(matrix3_from_array(R, "R_world_object"));
          },
          "R_world_object"_a, "Radians from this rotation to the nearest allowed one.")
      .def(
          "satisfied",
          [](const OrientationConstraint& c, const py::object& R) {
            return c.satisfied(matrix3_from_array(R, "R_world_object"));
          },
          "R_world_object"_a)
      .def("__repr__", [](const OrientationConstraint& c) {
        std::ostringstream t;
        t << "OrientationConstraint(free_yaw=" << (c.free_yaw ? "True" : "False")
          << ", tolerance=" << c.tolerance << ")";
        return t.str();
      });

  py::class_<PlacementTask>(
      m, "PlacementTask",
      "Where the object must end and how it must be turned: an opening (kind 'opening', the\n"
      "paper's task), a region of the table top ('table') or a slot between two walls on it\n"
      "('slot'), each entered from above; with an optional OrientationConstraint.")
      .def_static("into_opening", &PlacementTask::into_opening, "opening"_a)
      .def_static(
          "on_table",
          [](const py::object& T_world_region, const Eigen::Vector2d& size) {
            return PlacementTask::on_table(pose_from_array(T_world_region, "T_world_region"), size);
          },
          "T_world_region"_a, "size"_a,
          "A rectangle of the table top: T_world_region at its centre in the table's top\n"
          "surface (z up), size its sides (x, y) in metres.")
      .def_static(
          "in_slot",
          [](const py::object& T_world_region, const Eigen::Vector2d& size, double height) {
            return PlacementTask::in_slot(pose_from_array(T_world_region, "T_world_region"), size,
                                          height);
          },
          "T_world_region"_a, "size"_a, "height"_a,
          "A slot on the table top between two walls `height` tall along its y sides.")
      .def(
          "with_orientation",
          [](const PlacementTask& task, const std::optional<OrientationConstraint>& c) {
            PlacementTask out = task;
            out.orientation = c;
            out.validate();
            return out;
          },
          "orientation"_a, "A copy with this orientation constraint (None: none).")
      .def_property_readonly("kind", [](const PlacementTask& t) { return to_string(t.kind); })
      .def_property_readonly("opening",
                             [](const PlacementTask& t) -> py::object {
                               if (t.kind != RegionKind::kOpening) return py::none();
                               return py::cast(t.opening);
                             })
      .def_property_readonly(
          "T_world_region", [](const PlacementTask& t) { return pose_to_array(t.T_world_frame()); },
          "The region's frame (the opening's for an opening).")
      .def_property_readonly(
          "region_size",
          [](const PlacementTask& t) -> Eigen::Vector3d {
            if (t.kind == RegionKind::kOpening) {
              return {t.opening.size.x(), t.opening.size.y(), t.opening.depth};
            }
            return t.region_size;
          },
          "Footprint (x, y) and height (z; an opening's: its depth), metres.")
      .def_readonly("orientation", &PlacementTask::orientation)
      .def("corners_world", &corners_of<PlacementTask>,
           "The footprint's four corners on the table top (4x3, world), counter-clockwise from "
           "+x+y (an opening's: its own).")
      .def("contains", &contains_each<PlacementTask>, "points_world"_a, "tolerance"_a = 0.0,
           "Per point (Nx3, world): inside the region's volume grown by tolerance.")
      .def("__repr__", [](const PlacementTask& t) {
        std::ostringstream s;
        s << "PlacementTask(kind='" << to_string(t.kind) << "'"
          << (t.orientation ? ", orientation constrained" : "") << ")";
        return s.str();
      });

  py::class_<Placement>(m, "Placement", "A candidate target pose of the object in the receptacle.")
      .def(py::init([](const py::object& T_world_object, int down_axis,
                       const Eigen::Vector3d& clearance, double floor_clearance) {
             if (down_axis < 0 || down_axis > 5) {
               throw py::value_error("down_axis: expected 0..5 (+x, -x, +y, -y, +z, -z)");
             }
             if (!clearance.allFinite()) throw py::value_error("clearance: must be finite");
             if (!std::isfinite(floor_clearance) || floor_clearance < 0.0) {
               throw py::value_error("floor_clearance: expected a finite distance >= 0 (metres)");
             }
             Placement p;
             p.T_world_object = pose_from_array(T_world_object, "T_world_object");
             p.down_axis = down_axis;
             p.clearance = clearance;
             p.floor_clearance = floor_clearance;
             return p;
           }),
           "T_world_object"_a, "down_axis"_a = 0, "clearance"_a = Eigen::Vector3d::Zero(),
           "floor_clearance"_a = 0.0)
      .def_property_readonly("T_world_object",
                             [](const Placement& p) { return pose_to_array(p.T_world_object); })
      .def_readonly("down_axis", &Placement::down_axis)
      .def_readonly("clearance", &Placement::clearance)
      .def_readonly("floor_clearance", &Placement::floor_clearance,
                    "how far below T_world_object the object rests (an opening's floor), metres")
      .def("__repr__", [](const Placement& p) {
        const Eigen::Vector3d t = p.T_world_object.translation();
        std::ostringstream s;
        s << "Placement(position=(" << t.x() << ", " << t.y() << ", " << t.z()
          << "), down_axis=" << p.down_axis << ")";
        return s.str();
      });
}

}  // namespace cplace::bindings
