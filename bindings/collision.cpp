#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>
#include <string>
#include <vector>

#include "bindings.h"
#include "conversions.h"
#include "cplace/collision_world.h"
#include "params.h"
#include "robot_conversions.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

void bind_collision(py::module_& m) {
  py::class_<EnvironmentBox>(m, "EnvironmentBox", "A solid box of the static environment.")
      .def_readonly("name", &EnvironmentBox::name)
      .def_property_readonly(
          "pose", [](const EnvironmentBox& b) { return pose_to_array(b.pose); },
          "4x4 pose of the box centre in the world")
      .def_readonly("size", &EnvironmentBox::size, "full side lengths, metres")
      .def("__repr__", [](const EnvironmentBox& b) {
        std::ostringstream t;
        t << "EnvironmentBox('" << b.name << "', size=(" << b.size.x() << ", " << b.size.y() << ", "
          << b.size.z() << "))";
        return t.str();
      });

  py::class_<Environment>(m, "Environment", "Static obstacles: boxes in the world.")
      .def(py::init<>())
      .def(
          "add_box",
          [](Environment& env, const std::string& name, const py::object& pose,
             const Eigen::Vector3d& size) {
            env.add_box(name, pose_from_array(pose, "pose"), size);
          },
          "name"_a, "pose"_a, "size"_a, "Adds a box (pose: 4x4 of its centre; size: full sides).")
      .def_static(
          "table_with_opening",
          [](const py::object& T_world_table_top, const Eigen::Vector2d& table_size,
             double thickness, const Opening& opening, double wall_thickness) {
            return Environment::table_with_opening(
                pose_from_array(T_world_table_top, "T_world_table_top"), table_size, thickness,
                opening, wall_thickness);
          },
          "T_world_table_top"_a, "table_size"_a, "thickness"_a, "opening"_a,
          "wall_thickness"_a = 0.01,
          "A table top (centre of its top surface at T_world_table_top) with the opening cut out\n"
          "as four slabs, and a receptacle (walls and floor) under the opening.")
      .def_static(
          "table",
          [](const py::object& T_world_table_top, const Eigen::Vector2d& table_size,
             double thickness) {
            return Environment::table(pose_from_array(T_world_table_top, "T_world_table_top"),
                                      table_size, thickness);
          },
          "T_world_table_top"_a, "table_size"_a, "thickness"_a,
          "A solid table (one box, 'table'): the cell without an opening.")
      .def_readonly("boxes", &Environment::boxes)
      .def("__len__", [](const Environment& e) { return e.boxes.size(); })
      .def("__repr__", [](const Environment& e) {
        return "Environment(" + std::to_string(e.boxes.size()) + " boxes)";
      });

  using W = CollisionWorldParams;
  bind_params<W>(
      m, "CollisionWorldParams", "Settings of the collision world.",
      {param("acm_samples", &W::acm_samples,
             "random configurations sampled to find link pairs that never collide (0: none)"),
       param("seed", &W::seed, "seed of that sampling"),
       param("sample_pairs_between_arms", &W::sample_pairs_between_arms,
             "whether the sampling may disable pairs other than two links of the same arm"),
       param("mesh_padding", &W::mesh_padding, "link meshes grow by this distance, m")});

  py::class_<CollisionWorld>(m, "CollisionWorld",
                             "FCL collision checking of both arms, the environment and the "
                             "object; link meshes as their convex hulls (as PyBullet).")
      .def(py::init([](const RobotModel& robot, const Environment& environment,
                       const CollisionWorldParams& params) {
             params.validate();
             py::gil_scoped_release release;
             return new CollisionWorld(robot, environment, params);
           }),
           "robot"_a, "environment"_a = Environment(), "params"_a = CollisionWorldParams())
      .def(
          "in_collision",
          [](const CollisionWorld& w, const py::object& q) {
            const auto configuration = configurations(w.robot(), q, "q", false);
            return w.in_collision(configuration);
          },
          "q"_a, "True when a checked pair collides; q: one joint array per arm.")
      .def(
          "colliding_pairs",
          [](const CollisionWorld& w, const py::object& q) {
            return w.colliding_pairs(configurations(w.robot(), q, "q", false));
          },
          "q"_a, "The checked pairs in collision ('link:<name>', 'env:<name>').")
      .def(
          "tip_in_collision",
          [](const CollisionWorld& w, const py::object& arm, const py::object& T_world_tip) {
            const int a = arm_from(w.robot(), arm, "arm");
            const Eigen::Isometry3d T = pose_from_array(T_world_tip, "T_world_tip");
            return w.tip_in_collision(a, T);
          },
          "arm"_a, "T_world_tip"_a,
          "True when a link that moves rigidly with the arm's tip (the gripper) collides with "
          "the environment, the tip at T_world_tip (4x4): no configuration needed; the rest of "
          "the arm is not checked.")
      .def(
          "tips_collide",
          [](const CollisionWorld& w, const py::object& a, const py::object& T_world_tip_a,
             const py::object& b, const py::object& T_world_tip_b) {
            const int ia = arm_from(w.robot(), a, "a");
            const int ib = arm_from(w.robot(), b, "b");
            if (ia == ib) throw py::value_error("b: expected the other arm than a");
            return w.tips_collide(ia, pose_from_array(T_world_tip_a, "T_world_tip_a"), ib,
                                  pose_from_array(T_world_tip_b, "T_world_tip_b"));
          },
          "a"_a, "T_world_tip_a"_a, "b"_a, "T_world_tip_b"_a,
          "True when the two arms' grippers (the links rigid with each tip) meet, the tips at "
          "T_world_tip_a and T_world_tip_b (4x4): no configuration needed (a handoff's cup and "
          "hand, both holding the object, meet wherever the exchange is made).")
      .def(
          "min_distance",
          [](const CollisionWorld& w, const py::object& q) {
            return w.min_distance(configurations(w.robot(), q, "q", false));
          },
          "q"_a, "Smallest distance over the checked pairs, metres (0 in collision).")
      .def("checked_link_pairs", &CollisionWorld::checked_link_pairs)
      .def("allowed_link_pairs", &CollisionWorld::allowed_link_pairs)
      .def("collision_links", &CollisionWorld::collision_links)
      .def_property_readonly("collision_checks", &CollisionWorld::collision_checks)
      .def("__repr__", [](const CollisionWorld& w) {
        return "CollisionWorld(" + std::to_string(w.collision_links().size()) + " links, " +
               std::to_string(w.checked_link_pairs().size()) + " checked pairs, " +
               std::to_string(w.environment().boxes.size()) + " environment boxes)";
      });
}

}  // namespace cplace::bindings
