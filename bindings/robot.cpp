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
#include "cplace/robot_model.h"
#include "params.h"
#include "robot_conversions.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

Eigen::VectorXd joint_vector(const py::handle& value, const std::string& name) {
  if (value.is_none()) throw py::value_error(name + ": expected a 1-D array of joint values");
  py::array array = py::array::ensure(value);
  if (!array) throw py::value_error(name + ": expected a 1-D array of joint values");
  const char kind = array.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(name + ": expected joint values of a real dtype");
  }
  if (array.ndim() != 1) throw py::value_error(name + ": expected a 1-D array of joint values");
  auto typed = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(typed.data(), typed.shape(0));
  if (!q.allFinite()) throw py::value_error(name + ": joint values must be finite");
  return q;
}

Eigen::VectorXd arm_configuration(const RobotModel& robot, int arm, const py::handle& value,
                                  const std::string& name, bool check_limits) {
  Eigen::VectorXd q = joint_vector(value, name);
  robot.check_configuration(arm, q, name, check_limits);
  return q;
}

std::vector<Eigen::VectorXd> configurations(const RobotModel& robot, const py::handle& value,
                                            const std::string& name, bool check_limits) {
  if (!py::isinstance<py::sequence>(value) || py::isinstance<py::str>(value)) {
    throw py::value_error(name + ": expected one joint array per arm");
  }
  const auto sequence = py::reinterpret_borrow<py::sequence>(value);
  if (static_cast<int>(sequence.size()) != robot.num_arms()) {
    throw py::value_error(name + ": expected " + std::to_string(robot.num_arms()) +
                          " joint arrays (one per arm), got " + std::to_string(sequence.size()));
  }
  std::vector<Eigen::VectorXd> q;
  for (int a = 0; a < robot.num_arms(); ++a) {
    q.push_back(arm_configuration(robot, a, sequence[a], name + "[" + robot.arm(a).spec.name + "]",
                                  check_limits));
  }
  return q;
}

int arm_from(const RobotModel& robot, const py::handle& arm, const std::string& name) {
  if (py::isinstance<py::str>(arm)) return robot.arm_index(arm.cast<std::string>(), name);
  if (py::isinstance<py::int_>(arm)) {
    const int index = arm.cast<int>();
    if (index < 0 || index >= robot.num_arms()) {
      throw py::value_error(name + ": arm index " + std::to_string(index) + " out of range");
    }
    return index;
  }
  throw py::value_error(name + ": expected an arm name or index");
}

namespace {}  // namespace

void bind_robot(py::module_& m) {
  py::class_<ArmSpec>(m, "ArmSpec", "One arm: the URDF chain from base_link to tip_link.")
      .def(py::init([](std::string name, std::string base_link, std::string tip_link,
                       std::vector<std::string> contact_links, const py::object& home,
                       std::string gripper, std::vector<std::string> joints) {
             ArmSpec spec;
             spec.name = std::move(name);
             spec.base_link = std::move(base_link);
             spec.tip_link = std::move(tip_link);
             spec.contact_links = std::move(contact_links);
             if (!home.is_none()) spec.home = joint_vector(home, "home");
             spec.gripper = std::move(gripper);
             spec.joints = std::move(joints);
             return spec;
           }),
           "name"_a, "base_link"_a, "tip_link"_a, "contact_links"_a = std::vector<std::string>{},
           "home"_a = py::none(), "gripper"_a = "", "joints"_a = std::vector<std::string>{})
      .def_readonly("name", &ArmSpec::name)
      .def_readonly("base_link", &ArmSpec::base_link)
      .def_readonly("tip_link", &ArmSpec::tip_link, "the tool frame: grasps are its poses")
      .def_readonly("contact_links", &ArmSpec::contact_links,
                    "links that may touch the object while it is grasped")
      .def_readonly("home", &ArmSpec::home)
      .def_readonly("gripper", &ArmSpec::gripper, "'vacuum', 'fingers' or ''")
      .def_readonly("joints", &ArmSpec::joints, "the chain's moving joints (when listed)")
      .def_readonly("gripper_links", &ArmSpec::gripper_links, "every link of the gripper")
      .def("__repr__", [](const ArmSpec& s) {
        return "ArmSpec(name='" + s.name + "', base_link='" + s.base_link + "', tip_link='" +
               s.tip_link + "')";
      });

  using Ik = IkParams;
  bind_params<Ik>(
      m, "IkParams", "Inverse kinematics: damped least squares with seeded random restarts.",
      {param("max_attempts", &Ik::max_attempts,
             "solver starts (the given seed first, then random configurations)"),
       param("max_solutions", &Ik::max_solutions, "stop after this many distinct solutions"),
       param("min_solution_distance", &Ik::min_solution_distance,
             "two solutions are distinct when some joint differs by more, radians"),
       param("position_tolerance", &Ik::position_tolerance, "accepted tool position error, m"),
       param("orientation_tolerance", &Ik::orientation_tolerance,
             "accepted tool orientation error, radians"),
       param("max_iterations", &Ik::max_iterations, "iterations of one solve"),
       param("seed", &Ik::seed, "seed of the random restarts")});

  py::class_<RobotModel>(m, "RobotModel",
                         "The robot from its URDF (urdfdom), one kinematic chain per arm.")
      .def_static(
          "from_urdf",
          [](const std::string& path, const std::optional<std::vector<ArmSpec>>& arms,
             const py::object& T_world_root) {
            const auto root = optional_pose_from_array(T_world_root, "T_world_root");
            const Eigen::Isometry3d T = root ? *root : Eigen::Isometry3d::Identity();
            return arms ? RobotModel::from_urdf(path, *arms, T) : RobotModel::from_urdf(path, T);
          },
          "path"_a, "arms"_a = py::none(), "T_world_root"_a = py::none(),
          "Reads the URDF with `arms`, by default those of the robot description beside it\n"
          "(RobotModel.arms_path(path)). T_world_root places the URDF's root link (default I).")
      .def_static("arms_from_file", &RobotModel::arms_from_file, "path"_a,
                  "The arms of a robot description file (see python/cplace/data/dual_panda.arms).")
      .def_static("arms_path", &RobotModel::arms_path, "urdf_path"_a,
                  "The robot description beside a URDF: the same path with the extension .arms.")
      .def("arm_with_gripper", &RobotModel::arm_with_gripper, "gripper"_a,
           "Index of the arm that carries the gripper ('vacuum', 'fingers').")
      .def_property_readonly("urdf_path", &RobotModel::urdf_path)
      .def_property_readonly("geometry_digest", &RobotModel::geometry_digest,
                             "The URDF text with each mesh file name replaced by a hash of the "
                             "file's content (the robot, wherever its files lie): part of the "
                             "roadmap cache key.")
      .def_property_readonly("num_arms", &RobotModel::num_arms)
      .def_property_readonly("arm_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> names;
                               for (int a = 0; a < r.num_arms(); ++a) {
                                 names.push_back(r.arm(a).spec.name);
                               }
                               return names;
                             })
      .def_property_readonly("link_names", &RobotModel::link_names)
      .def_property_readonly("T_world_root",
                             [](const RobotModel& r) { return pose_to_array(r.T_world_root()); })
      .def(
          "joint_names",
          [](const RobotModel& r, const py::object& arm) {
            return r.arm(arm_from(r, arm, "arm")).joint_names;
          },
          "arm"_a)
      .def(
          "lower_limits",
          [](const RobotModel& r, const py::object& arm) {
            return Eigen::VectorXd(r.arm(arm_from(r, arm, "arm")).lower);
          },
          "arm"_a)
      .def(
          "upper_limits",
          [](const RobotModel& r, const py::object& arm) {
            return Eigen::VectorXd(r.arm(arm_from(r, arm, "arm")).upper);
          },
          "arm"_a)
      .def(
          "velocity_limits",
          [](const RobotModel& r, const py::object& arm) {
            return Eigen::VectorXd(r.arm(arm_from(r, arm, "arm")).velocity);
          },
          "arm"_a)
      .def(
          "home",
          [](const RobotModel& r, const py::object& arm) {
            return Eigen::VectorXd(r.arm(arm_from(r, arm, "arm")).spec.home);
          },
          "arm"_a)
      .def(
          "tip_link",
          [](const RobotModel& r, const py::object& arm) {
            return r.arm(arm_from(r, arm, "arm")).spec.tip_link;
          },
          "arm"_a)
      .def(
          "tip_pose",
          [](const RobotModel& r, const py::object& arm, const py::object& q) {
            const int a = arm_from(r, arm, "arm");
            return pose_to_array(r.tip_pose(a, arm_configuration(r, a, q, "q", false)));
          },
          "arm"_a, "q"_a, "World pose (4x4) of the arm's tip link at q.")
      .def(
          "link_poses",
          [](const RobotModel& r, const py::object& q) {
            const auto poses = r.link_poses(configurations(r, q, "q", false));
            py::dict out;
            for (std::size_t l = 0; l < poses.size(); ++l) {
              out[py::str(r.link_names()[l])] = pose_to_array(poses[l]);
            }
            return out;
          },
          "q"_a, "World pose of every link, {name: 4x4}, with q one joint array per arm.")
      .def(
          "within_limits",
          [](const RobotModel& r, const py::object& arm, const py::object& q) {
            const int a = arm_from(r, arm, "arm");
            return r.within_limits(a, arm_configuration(r, a, q, "q", false));
          },
          "arm"_a, "q"_a)
      .def(
          "inverse_kinematics",
          [](const RobotModel& r, const py::object& arm, const py::object& T_world_tip,
             const IkParams& params, const py::object& seed) {
            const int a = arm_from(r, arm, "arm");
            const Eigen::Isometry3d goal = pose_from_array(T_world_tip, "T_world_tip");
            params.validate();
            std::optional<Eigen::VectorXd> s;
            if (!seed.is_none()) s = arm_configuration(r, a, seed, "seed", false);
            std::vector<Eigen::VectorXd> solutions;
            {
              py::gil_scoped_release release;
              solutions = r.inverse_kinematics(a, goal, params, s ? &*s : nullptr);
            }
            return solutions;
          },
          "arm"_a, "T_world_tip"_a, "params"_a = IkParams(), "seed"_a = py::none(),
          "Distinct joint solutions (within limits) putting the tip at T_world_tip; nearest to\n"
          "seed first. Empty when none was found.")
      .def(
          "cartesian_path",
          [](const RobotModel& r, const py::object& arm, const py::object& q0,
             const py::object& T_world_tip_goal, double step, const IkParams& params,
             double max_joint_jump) {
            const int a = arm_from(r, arm, "arm");
            const Eigen::VectorXd start = arm_configuration(r, a, q0, "q0", false);
            const Eigen::Isometry3d goal = pose_from_array(T_world_tip_goal, "T_world_tip_goal");
            params.validate();
            std::vector<Eigen::VectorXd> path;
            {
              py::gil_scoped_release release;
              path = r.cartesian_path(a, start, goal, step, params, max_joint_jump);
            }
            Eigen::MatrixXd out(path.size(), start.size());
            for (std::size_t i = 0; i < path.size(); ++i) out.row(i) = path[i];
            return out;
          },
          "arm"_a, "q0"_a, "T_world_tip_goal"_a, "step"_a = 0.005, "params"_a = IkParams(),
          "max_joint_jump"_a = 0.2,
          "Joint path (K x dof, q0 first) moving the tip on a straight line to T_world_tip_goal\n"
          "(orientation by slerp), steps of at most `step` metres and 2 degrees, each by IK\n"
          "seeded with the previous configuration; 0 rows when a step fails or jumps by more\n"
          "than max_joint_jump radians.")
      .def_property_readonly("ik_solver_calls", &RobotModel::ik_solver_calls)
      .def("__repr__", [](const RobotModel& r) {
        std::ostringstream t;
        t << "RobotModel('" << r.urdf_path() << "', arms=[";
        for (int a = 0; a < r.num_arms(); ++a) {
          t << (a ? ", " : "") << "'" << r.arm(a).spec.name << "' (" << r.arm(a).dof()
            << " joints)";
        }
        t << "])";
        return t.str();
      });
}

}  // namespace cplace::bindings
