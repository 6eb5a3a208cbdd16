#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bindings.h"
#include "conversions.h"
#include "cplace/manipulation_planner.h"
#include "cplace/object_model.h"
#include "params.h"
#include "robot_conversions.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

namespace {

/// Builds the planner on a worker thread while this (the Python) thread delivers the roadmaps'
/// progress reports to `progress` and watches for signals (Ctrl-C): a report answered with False,
/// a callback that raises or an interrupt cancels the build, and the Python error is re-raised.
ManipulationPlanner* planner_with_progress(const RobotModel& robot, const Environment& environment,
                                           const PlannerParams& params,
                                           const Environment* roadmap_environment,
                                           const py::object& progress) {
  std::mutex mutex;
  std::vector<RoadmapProgress> reports;
  std::atomic<bool> cancel{false};
  const RoadmapProgressCallback queue = [&](const RoadmapProgress& report) {
    const std::lock_guard<std::mutex> lock(mutex);
    reports.push_back(report);
    return !cancel.load();
  };
  auto built = std::async(std::launch::async, [&] {
    return std::make_unique<ManipulationPlanner>(robot, environment, params, roadmap_environment,
                                                 queue);
  });
  std::optional<py::error_already_set> error;
  for (bool ready = false; !ready;) {
    {
      py::gil_scoped_release release;
      ready = built.wait_for(std::chrono::milliseconds(100)) == std::future_status::ready;
    }
    std::vector<RoadmapProgress> batch;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      batch.swap(reports);
    }
    for (const RoadmapProgress& report : batch) {
      if (error) break;
      try {
        const py::object answer = progress(report);
        if (!answer.is_none() && !py::bool_(answer)) cancel = true;
      } catch (py::error_already_set& e) {
        error = std::move(e);
        cancel = true;
      }
    }
    if (!error && PyErr_CheckSignals() != 0) {
      error = py::error_already_set();
      cancel = true;
    }
  }
  std::unique_ptr<ManipulationPlanner> planner;
  try {
    planner = built.get();
  } catch (...) {
    if (error) throw *error;
    throw;
  }
  if (error) throw *error;
  return planner.release();
}

PlanningObject planning_object(const py::object& model) {
  if (py::isinstance<PlanningObject>(model)) return model.cast<PlanningObject>();
  if (py::isinstance<ObjectModel>(model)) {
    return PlanningObject::from_model(model.cast<const ObjectModel&>());
  }
  throw py::value_error("model: expected an ObjectModel or a PlanningObject");
}

/// (q_left, q_right) checked against the planner's robot.
std::vector<Eigen::VectorXd> arm_configurations(const ManipulationPlanner& p,
                                                const py::object& q_left,
                                                const py::object& q_right) {
  const RobotModel& robot = p.world().robot();
  return {arm_configuration(robot, 0, q_left, "q_left"),
          arm_configuration(robot, 1, q_right, "q_right")};
}

}  // namespace

void bind_planning(py::module_& m) {
  using M = MotionCheckParams;
  bind_params<M>(m, "MotionCheckParams", "Density of the collision checks along a motion.",
                 {param("max_joint_step", &M::max_joint_step,
                        "no joint moves more than this between checked states, radians"),
                  param("max_cartesian_step", &M::max_cartesian_step,
                        "no point of the tool or the carried object moves more than this, m")});
  using Q = RoadmapQueryParams;
  bind_params<Q>(m, "RoadmapQueryParams", "Limits of one roadmap query.",
                 {param("connect_k", &Q::connect_k, "roadmap nodes the start and goal connect to"),
                  param("max_searches", &Q::max_searches,
                        "shortest-path searches, each after invalidating a colliding edge"),
                  param("time_limit", &Q::time_limit, "seconds before giving up"),
                  param("check", &Q::check, "density of the edge checks")});
  using S = SealCapacity;
  bind_params<S>(
      m, "SealCapacity",
      "What the suction seal bears: pull, shear and moment, combined linearly (newtons, N m).",
      {param("holding_force", &S::holding_force, "pull-off force along the cup's axis, N"),
       param("shear_coefficient", &S::shear_coefficient, "shear capacity = this x holding_force"),
       param("moment_capacity", &S::moment_capacity, "moment about the cup's face, N m"),
       param("safety_factor", &S::safety_factor,
             "the static load is multiplied by this (>= 1) before it is compared")});
  using G = GripCapacity;
  bind_params<G>(
      m, "GripCapacity",
      "What the two-finger grip bears: the pads' friction against the weight in their plane and "
      "their torsional friction against its twist about the closing axis.",
      {param("grip_force", &G::grip_force,
             "each finger's squeeze, N (the Panda hand's continuous grasping force)"),
       param("friction", &G::friction,
             "friction coefficient of the pads on the object (a design value for unknown "
             "objects)"),
       param("pad_radius", &G::pad_radius,
             "half a pad's contact patch (effective): its torsional friction is friction x "
             "grip_force x this, the moment its pressure bears grip_force x this, m"),
       param("safety_factor", &G::safety_factor,
             "the static load is multiplied by this (>= 1) before it is compared")});
  using L = ObjectLoad;
  bind_params<L>(m, "ObjectLoad",
                 "The object's weight as the planner knows it (mass 0: unknown, not checked).",
                 {param("mass", &L::mass, "kilograms"),
                  param("center_of_mass", &L::center_of_mass, "object frame, metres")});
  m.def(
      "load_bound",
      [](const ObjectModel& model, double density) { return load_bound(model, density); },
      "model"_a, "density"_a,
      "A bound on the model's load before anything weighed it: `density` (kg/m^3) filling all "
      "of S u U, the centre of mass at its centroid (object frame).");
  py::class_<GraspLoad>(m, "GraspLoad",
                        "The static load of the object's weight on a grasp, at the tool frame's "
                        "origin, in the tool frame (newtons, N m).")
      .def(py::init([](const Eigen::Vector3d& force, const Eigen::Vector3d& moment) {
             if (!force.allFinite()) throw py::value_error("force: expected 3 finite numbers");
             if (!moment.allFinite()) throw py::value_error("moment: expected 3 finite numbers");
             GraspLoad load;
             load.force = force;
             load.moment = moment;
             return load;
           }),
           "force"_a, "moment"_a,
           "A load as measured (a wrist's reading less the gripper's own weight): the force on "
           "the tool and the moment about its origin, in the tool frame.")
      .def_readonly("force", &GraspLoad::force)
      .def_readonly("moment", &GraspLoad::moment)
      .def_property_readonly("pull", &GraspLoad::pull,
                             "along the tool's +z (a pull off the seal), N; 0 when pressed on")
      .def_property_readonly("shear", &GraspLoad::shear, "across the tool's z, N")
      .def("__repr__", [](const GraspLoad& l) {
        std::ostringstream out;
        out << "GraspLoad(pull=" << l.pull() << ", shear=" << l.shear()
            << ", moment=" << l.moment.norm() << ")";
        return out.str();
      });
  m.def(
      "grasp_load",
      [](const py::object& T_world_tool, const Eigen::Vector3d& com_world, double mass) {
        if (!(mass >= 0.0) || !std::isfinite(mass)) {
          throw py::value_error("mass: expected a finite mass >= 0 kg");
        }
        if (!com_world.allFinite()) throw py::value_error("com_world: expected 3 finite numbers");
        return grasp_load(pose_from_array(T_world_tool, "T_world_tool"), com_world, mass);
      },
      "T_world_tool"_a, "com_world"_a, "mass"_a,
      "The load of `mass` kg, centre of mass at `com_world`, on a tool at `T_world_tool`.");
  m.def(
      "seal_utilization",
      [](const GraspLoad& load, const SealCapacity& capacity) {
        capacity.validate();
        return seal_utilization(load, capacity);
      },
      "load"_a, "capacity"_a = SealCapacity(),
      "The share of the seal's capacity the load uses, safety factor included (<= 1: holds).");
  m.def(
      "grip_utilization",
      [](const GraspLoad& load, const GripCapacity& capacity) {
        capacity.validate();
        return grip_utilization(load, capacity);
      },
      "load"_a, "capacity"_a = GripCapacity(),
      "The share of the grip's capacity the load uses, safety factor included (<= 1: holds).");

  using P = PlannerParams;
  bind_params<P>(
      m, "PlannerParams", "Settings of the manipulation planner (metres, seconds).",
      {param("roadmap_nodes", &P::roadmap_nodes, "milestones of each arm's PRM* roadmap"),
       param("cache_dir", &P::cache_dir, "roadmap cache folder ('' = build every time)"),
       param("seed", &P::seed, "seed of roadmaps, IK restarts and handoff samples"),
       param("time_limit", &P::time_limit, "the search gives up after this long"),
       param("approach_distance", &P::approach_distance,
             "straight approach to a grasp and retreat from it, along the tool's z"),
       param("lift_height", &P::lift_height, "straight-up lift after a pick"),
       param("support_clearance", &P::support_clearance,
             "contact with the support is ignored this close above it during the lift"),
       param("release_height", &P::release_height,
             "height above the target pose at which the object is released"),
       param("preplace_clearance", &P::preplace_clearance,
             "clearance above the table top where the straight-down insertion starts"),
       param("insertion_depth", &P::insertion_depth,
             "a shortened insertion must bring the object's lowest point this far below the top"),
       param("insertion_clearance", &P::insertion_clearance,
             "a shortened insertion ends this far above the first colliding pose"),
       param("max_release_height", &P::max_release_height,
             "the release sought: the object at most this far above its placement when let go "
             "(higher solutions are kept while none meets it; inf: the first solution)"),
       param("release_search_placements", &P::release_search_placements,
             "with a higher solution in hand, the search tries this many more placements"),
       param("max_grasps", &P::max_grasps, "vacuum grasps tried, best first"),
       param("max_finger_grasps", &P::max_finger_grasps, "finger grasps tried per handoff pose"),
       param("handoff_samples", &P::handoff_samples,
             "object poses sampled for handoffs per vacuum grasp"),
       param("hand_picks", &P::hand_picks,
             "with no vacuum plan over S u U, the right hand picks and places ('hand-place')"),
       param("handoff_centre", &P::handoff_centre, "centre of the box of handoff positions"),
       param("handoff_half_extent", &P::handoff_half_extent,
             "half-extents of the box of handoff positions"),
       param("cartesian_step", &P::cartesian_step, "step of the straight-line motions"),
       param("ik", &P::ik, "inverse kinematics"),
       param("query", &P::query, "limits of each roadmap query"),
       param("world", &P::world, "the collision world (mesh padding, allowed collisions)"),
       param("roadmap_build_resolution", &P::roadmap_build_resolution,
             "joint-space step of the edge checks while a roadmap is grown, radians"),
       param("seal", &P::seal, "what the suction seal bears (every carried configuration)"),
       param("grip", &P::grip, "what the finger grip bears (every carried configuration)"),
       param("load_check_step", &P::load_check_step,
             "largest joint step between the states where a carried path's load is checked, "
             "rad")});

  py::class_<PlanningObject>(m, "PlanningObject",
                             "The object for the planner: geometry of S ∪ U and of S, and pose.")
      .def_static(
          "box",
          [](const Eigen::Vector3d& size, const py::object& T_world_object) {
            return PlanningObject::box(size, pose_from_array(T_world_object, "T_world_object"));
          },
          "size"_a, "T_world_object"_a, "A box of full sides `size`, completely known.")
      .def_static("from_model", &PlanningObject::from_model, "model"_a, "conservative"_a = true,
                  "The model's geometry: S u U and S; conservative=False: S stands for the whole\n"
                  "object (no U).")
      .def_property_readonly(
          "T_world_object", [](const PlanningObject& o) { return pose_to_array(o.T_world_object); })
      .def_property(
          "load", [](const PlanningObject& o) { return o.load; },
          [](PlanningObject& o, const ObjectLoad& load) {
            load.validate();
            o.load = load;
          },
          "the object's weight and centre of mass as known (mass 0: loads not checked)");

  py::class_<Action>(m, "Action", "One step of a plan.")
      .def_property_readonly("type", [](const Action& a) { return to_string(a.type); })
      .def_property_readonly("arm", [](const Action& a) { return a.arm == 0 ? "left" : "right"; })
      .def_readonly("label", &Action::label)
      .def_property_readonly("path",
                             [](const Action& a) {
                               Eigen::MatrixXd out(a.path.size(),
                                                   a.path.empty() ? 0 : a.path[0].size());
                               for (std::size_t i = 0; i < a.path.size(); ++i)
                                 out.row(i) = a.path[i];
                               return out;
                             })
      .def_readonly("grasp", &Action::grasp)
      .def_readonly("carrying", &Action::carrying)
      .def("__repr__", [](const Action& a) {
        return "Action(" + to_string(a.type) + ", arm=" + (a.arm == 0 ? "left" : "right") + ", '" +
               a.label + "', " + std::to_string(a.path.size()) + " waypoints)";
      });

  py::class_<Plan>(m, "Plan", "A pick-place or pick-handoff-place plan.")
      .def_readonly("mode", &Plan::mode)
      .def_readonly("actions", &Plan::actions)
      .def_readonly("placement", &Plan::placement)
      .def_readonly("vacuum_grasp", &Plan::vacuum_grasp)
      .def_readonly("finger_grasp", &Plan::finger_grasp)
      .def_property_readonly(
          "T_left_tool_object", [](const Plan& p) { return pose_to_array(p.T_left_tool_object); },
          "the object in the left tip's frame while the left arm carries it")
      .def_property_readonly(
          "T_right_tool_object", [](const Plan& p) { return pose_to_array(p.T_right_tool_object); },
          "the object in the right tip's frame after the handoff (hoff-place)")
      .def_readonly("release_height", &Plan::release_height,
                    "the object's lowest point above its placement when let go, metres")
      .def("__repr__", [](const Plan& p) {
        std::ostringstream t;
        t << "Plan(mode='" << p.mode << "', " << p.actions.size()
          << " actions, release_height=" << p.release_height << ")";
        return t.str();
      });

  py::class_<PlanStats>(m, "PlanStats", "Statistics of a plan call.")
      .def_readonly("planning_time", &PlanStats::planning_time)
      .def_readonly("ik_calls", &PlanStats::ik_calls)
      .def_readonly("collision_checks", &PlanStats::collision_checks)
      .def_readonly("edges_invalidated", &PlanStats::edges_invalidated)
      .def_readonly("nodes_invalidated", &PlanStats::nodes_invalidated)
      .def_readonly("roadmap_queries", &PlanStats::roadmap_queries)
      .def_readonly("grasps_tried", &PlanStats::grasps_tried)
      .def_readonly("handoffs_tried", &PlanStats::handoffs_tried)
      .def_readonly("placements_tried", &PlanStats::placements_tried, "calls of the place stage")
      .def_readonly("high_releases", &PlanStats::high_releases,
                    "solutions found that released above max_release_height")
      .def_readonly("rejections", &PlanStats::rejections,
                    "Candidates given up, by the stage that rejected them.")
      .def("__repr__", [](const PlanStats& s) {
        std::ostringstream t;
        t << "PlanStats(planning_time=" << s.planning_time << ", ik_calls=" << s.ik_calls
          << ", collision_checks=" << s.collision_checks
          << ", edges_invalidated=" << s.edges_invalidated
          << ", nodes_invalidated=" << s.nodes_invalidated
          << ", roadmap_queries=" << s.roadmap_queries << ", grasps_tried=" << s.grasps_tried
          << ", handoffs_tried=" << s.handoffs_tried << ", high_releases=" << s.high_releases
          << ")";
        return t.str();
      });

  py::enum_<PlanStatus>(m, "PlanStatus", "How a planning call ended; str() gives its name.")
      .value("SOLVED", PlanStatus::kSolved, "a plan was found")
      .value("NO_SOLUTION", PlanStatus::kNoSolution, "the time limit or the candidates ran out")
      .value("NOT_SOLVABLE", PlanStatus::kNotSolvable,
             "nothing to plan for (no placement fits the object's estimate)")
      .def("__str__", [](PlanStatus s) { return std::string(to_string(s)); });

  py::class_<PlanResult>(m, "PlanResult", "How a planning call ended, the plan and the statistics.")
      .def_readonly("status", &PlanResult::status)
      .def_property_readonly("solved", &PlanResult::solved, "status is PlanStatus.SOLVED")
      .def_readonly("plan", &PlanResult::plan)
      .def_readonly("stats", &PlanResult::stats)
      .def("__repr__", [](const PlanResult& r) {
        return std::string("PlanResult(status=") + to_string(r.status) + ", mode='" + r.plan.mode +
               "')";
      });

  py::class_<RoadmapProgress>(m, "RoadmapProgress", "How far the build of one arm's roadmap is.")
      .def_readonly("arm", &RoadmapProgress::arm, "arm index (0 left, 1 right)")
      .def_readonly("milestones", &RoadmapProgress::milestones, "grown so far")
      .def_readonly("target", &RoadmapProgress::target, "milestones to grow")
      .def_readonly("seconds", &RoadmapProgress::seconds, "since the build or load started")
      .def_readonly("loaded", &RoadmapProgress::loaded, "read from the cache, not grown")
      .def_readonly("done", &RoadmapProgress::done, "the last report of this build")
      .def("__repr__", [](const RoadmapProgress& p) {
        std::ostringstream out;
        out << "RoadmapProgress(arm=" << p.arm << ", milestones=" << p.milestones << "/" << p.target
            << ", seconds=" << p.seconds << (p.loaded ? ", loaded" : "") << (p.done ? ", done" : "")
            << ")";
        return out.str();
      });

  py::class_<ManipulationPlanner>(m, "ManipulationPlanner",
                                  "Pick-place and pick-handoff-place search on PRM* roadmaps.")
      .def(py::init([](const RobotModel& robot, const Environment& environment,
                       const PlannerParams& params, const Environment* roadmap_environment,
                       const py::object& progress) {
             params.validate();
             if (!progress.is_none()) {
               if (!PyCallable_Check(progress.ptr())) {
                 throw py::type_error("progress: expected a callable taking a RoadmapProgress");
               }
               return planner_with_progress(robot, environment, params, roadmap_environment,
                                            progress);
             }
             py::gil_scoped_release release;
             return new ManipulationPlanner(robot, environment, params, roadmap_environment);
           }),
           "robot"_a, "environment"_a, "params"_a = PlannerParams(),
           "roadmap_environment"_a = nullptr, "progress"_a = py::none(),
           "Builds (or loads) both arms' roadmaps at the same time. roadmap_environment: the "
           "environment the roadmaps are built in (default: environment), e.g. the cell without "
           "the opening so that one cached roadmap serves every opening; queries check every edge "
           "against `environment` itself. progress: called on this thread with each "
           "RoadmapProgress (about 4 a second per arm while growing, and once per arm when done); "
           "returning False, raising, or Ctrl-C cancels the build, which then caches nothing.")
      .def(
          "plan",
          [](const ManipulationPlanner& p, const py::object& model,
             const std::vector<Grasp>& vacuum_grasps, const std::vector<Grasp>& finger_grasps,
             const std::vector<Placement>& placements, const py::object& q_left,
             const py::object& q_right, bool conservative,
             const std::optional<std::vector<Grasp>>& hand_pick_grasps) {
            const PlanningObject object = planning_object(model);
            const auto q = arm_configurations(p, q_left, q_right);
            py::gil_scoped_release release;
            return p.plan(object, vacuum_grasps, finger_grasps, placements, q[0], q[1],
                          conservative, hand_pick_grasps ? &*hand_pick_grasps : nullptr);
          },
          "model"_a, "vacuum_grasps"_a, "finger_grasps"_a, "placements"_a, "q_left"_a, "q_right"_a,
          "conservative"_a = true, "hand_pick_grasps"_a = py::none())
      .def(
          "plan_holding",
          [](const ManipulationPlanner& p, const py::object& model, const Grasp& held,
             const std::vector<Grasp>& finger_grasps, const std::vector<Placement>& placements,
             const py::object& q_left, const py::object& q_right, bool conservative) {
            const PlanningObject object = planning_object(model);
            const auto q = arm_configurations(p, q_left, q_right);
            py::gil_scoped_release release;
            return p.plan_holding(object, held, finger_grasps, placements, q[0], q[1],
                                  conservative);
          },
          "model"_a, "held"_a, "finger_grasps"_a, "placements"_a, "q_left"_a, "q_right"_a,
          "conservative"_a = true,
          "Plans the rest of the task with the object held with `held` (a vacuum grasp: the left "
          "arm places or hands off; a finger grasp: the right arm places); the model's pose is "
          "the object's pose in the hand now.")
      .def(
          "plan_pick",
          [](const ManipulationPlanner& p, const py::object& model,
             const std::vector<Grasp>& vacuum_grasps, const py::object& q_left,
             const py::object& q_right) {
            const PlanningObject object = planning_object(model);
            const auto q = arm_configurations(p, q_left, q_right);
            py::gil_scoped_release release;
            return p.plan_pick(object, vacuum_grasps, q[0], q[1]);
          },
          "model"_a, "vacuum_grasps"_a, "q_left"_a, "q_right"_a,
          "A task-agnostic pick: the first vacuum grasp (best first) the left arm can reach, "
          "approach, attach and lift, with no regard for the placement (mode 'pick').")
      .def(
          "plan_move_holding",
          [](const ManipulationPlanner& p, const py::object& model, const Grasp& held,
             const py::object& T_world_object_goal, const py::object& q_left,
             const py::object& q_right) {
            const PlanningObject object = planning_object(model);
            const Eigen::Isometry3d goal =
                pose_from_array(T_world_object_goal, "T_world_object_goal");
            const auto q = arm_configurations(p, q_left, q_right);
            py::gil_scoped_release release;
            return p.plan_move_holding(object, held, goal, q[0], q[1]);
          },
          "model"_a, "held"_a, "T_world_object_goal"_a, "q_left"_a, "q_right"_a,
          "A roadmap motion of the arm holding the object with `held` that brings it to "
          "`T_world_object_goal` (a sensing viewpoint), checked over S | U.")
      .def(
          "verify",
          [](const ManipulationPlanner& p, const Plan& plan, const py::object& model,
             const py::object& q_left, const py::object& q_right, bool conservative,
             double max_joint_step, double max_cartesian_step, const py::object& held_by) {
            const PlanningObject object = planning_object(model);
            const auto q = arm_configurations(p, q_left, q_right);
            MotionCheckParams check;
            check.max_joint_step = max_joint_step;
            check.max_cartesian_step = max_cartesian_step;
            const bool held = !held_by.is_none();
            const int held_arm = held ? arm_from(p.world().robot(), held_by, "held_by") : 0;
            py::gil_scoped_release release;
            return p.verify(plan, object, q[0], q[1], conservative, check, held, held_arm);
          },
          "plan"_a, "model"_a, "q_left"_a, "q_right"_a, "conservative"_a = true,
          "max_joint_step"_a = MotionCheckParams().max_joint_step,
          "max_cartesian_step"_a = MotionCheckParams().max_cartesian_step, "held_by"_a = py::none(),
          "Re-checks every path densely with the object attached; '' when collision-free. "
          "held_by: the arm holding the object at the start (plans of plan_holding).")
      .def(
          "colliding_pairs",
          [](const ManipulationPlanner& p, const py::object& q_left, const py::object& q_right,
             const py::object& model, const py::object& attached_to, bool conservative,
             bool check_environment) {
            const RobotModel& robot = p.world().robot();
            const auto q = arm_configurations(p, q_left, q_right);
            ObjectState state;
            if (!model.is_none()) {
              const PlanningObject object = planning_object(model);
              state.geometry = conservative ? object.conservative : object.optimistic;
              state.pose = object.T_world_object;
              state.check_environment = check_environment;
              if (!attached_to.is_none()) {
                state.attached_arm = arm_from(robot, attached_to, "attached_to");
                state.pose = robot.tip_pose(state.attached_arm, q[state.attached_arm]).inverse() *
                             object.T_world_object;
              }
            }
            py::gil_scoped_release release;
            return p.world().colliding_pairs(q, state);
          },
          "q_left"_a, "q_right"_a, "model"_a = py::none(), "attached_to"_a = py::none(),
          "conservative"_a = true, "check_environment"_a = true,
          "The checked pairs in collision at (q_left, q_right), with the object (S | U, or S) "
          "standing at its pose or carried by `attached_to` (where it is now): why a candidate "
          "was rejected.")
      .def(
          "roadmap_nodes",
          [](const ManipulationPlanner& p, const py::object& arm) {
            const Roadmap& r = p.roadmap(arm_from(p.world().robot(), arm, "arm"));
            Eigen::MatrixXd out(r.num_nodes(), r.nodes().empty() ? 0 : r.nodes()[0].size());
            for (std::size_t i = 0; i < r.num_nodes(); ++i) out.row(i) = r.nodes()[i];
            return out;
          },
          "arm"_a)
      .def(
          "roadmap_edges",
          [](const ManipulationPlanner& p, const py::object& arm) {
            return p.roadmap(arm_from(p.world().robot(), arm, "arm")).edges();
          },
          "arm"_a)
      .def(
          "roadmap_loaded",
          [](const ManipulationPlanner& p, const py::object& arm) {
            return p.roadmap(arm_from(p.world().robot(), arm, "arm")).loaded_from_cache();
          },
          "arm"_a)
      .def(
          "roadmap_cache_file",
          [](const ManipulationPlanner& p, const py::object& arm) {
            return p.roadmap(arm_from(p.world().robot(), arm, "arm")).cache_file();
          },
          "arm"_a, "The roadmap's file in the cache ('' without a cache directory).")
      .def(
          "roadmap_seconds",
          [](const ManipulationPlanner& p, const py::object& arm) {
            return p.roadmap(arm_from(p.world().robot(), arm, "arm")).seconds();
          },
          "arm"_a)
      .def_property_readonly("params", &ManipulationPlanner::params);
}

}  // namespace cplace::bindings
