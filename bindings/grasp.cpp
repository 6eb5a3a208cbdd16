#include "cplace/grasp.h"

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

void bind_grasp(py::module_& m) {
  py::class_<Grasp>(m, "Grasp", "A grasp: the tool frame's pose in the object frame and a score.")
      .def(py::init([](const std::string& gripper, const py::object& T_object_tool, double score,
                       double width, const Eigen::Vector3d& contact) {
             if (!std::isfinite(score)) throw py::value_error("score: must be finite");
             if (!std::isfinite(width) || width < 0) {
               throw py::value_error("width: must be finite and non-negative");
             }
             if (!contact.allFinite()) throw py::value_error("contact: must be finite");
             Grasp g;
             g.gripper = gripper_kind_from_string(gripper, "gripper");
             g.T_object_tool = pose_from_array(T_object_tool, "T_object_tool");
             g.score = score;
             g.width = width;
             g.contact = contact;
             return g;
           }),
           "gripper"_a, "T_object_tool"_a, "score"_a = 0.0, "width"_a = 0.0,
           "contact"_a = Eigen::Vector3d::Zero())
      .def_property_readonly("gripper", [](const Grasp& g) { return to_string(g.gripper); })
      .def_property_readonly("T_object_tool",
                             [](const Grasp& g) { return pose_to_array(g.T_object_tool); })
      .def_readonly("score", &Grasp::score)
      .def_readonly("width", &Grasp::width)
      .def_readonly("contact", &Grasp::contact)
      .def("__repr__", [](const Grasp& g) {
        std::ostringstream t;
        t << "Grasp('" << to_string(g.gripper) << "', score=" << g.score << ", width=" << g.width
          << ")";
        return t.str();
      });
}

}  // namespace cplace::bindings
