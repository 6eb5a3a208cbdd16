#include "cplace/grasp_sampler.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "conversions.h"
#include "params.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

void bind_grasp_sampler(py::module_& m) {
  using V = VacuumGraspParams;
  bind_params<V>(m, "VacuumGraspParams", "Settings of the vacuum grasp sampler (metres).",
                 {param("num_samples", &V::num_samples, "contact points drawn from S"),
                  param("cup_radius", &V::cup_radius, "radius of the disc that must lie flat on S"),
                  param("planarity_tolerance", &V::planarity_tolerance, "flatness of that patch"),
                  param("normal_radius", &V::normal_radius, "neighbourhood for the normal (PCA)"),
                  param("cup_collision_radius", &V::cup_collision_radius, "cup radius"),
                  param("cup_length", &V::cup_length, "cup length"),
                  param("shaft_radius", &V::shaft_radius, "shaft radius"),
                  param("shaft_length", &V::shaft_length, "shaft length"),
                  param("flange_radius", &V::flange_radius, "flange radius"),
                  param("flange_length", &V::flange_length, "flange length"),
                  param("max_per_face", &V::max_per_face, "cap per face of the enclosing box")});
  using F = FingerGraspParams;
  bind_params<F>(m, "FingerGraspParams",
                 "Settings of the GPD-style finger grasp sampler (metres, radians).",
                 {param("num_samples", &F::num_samples, "sample points drawn from S"),
                  param("num_rotations", &F::num_rotations, "approach directions per sample"),
                  param("max_approach_angle", &F::max_approach_angle, "largest tilt from -normal"),
                  param("num_offsets", &F::num_offsets, "finger placements per approach"),
                  param("frame_radius", &F::frame_radius, "neighbourhood of the local frame"),
                  param("max_opening", &F::max_opening, "largest opening of the hand"),
                  param("finger_width", &F::finger_width, "finger extent along x"),
                  param("finger_thickness", &F::finger_thickness, "finger extent along y"),
                  param("finger_length", &F::finger_length, "finger extent along z"),
                  param("tip_offset", &F::tip_offset, "fingertips' reach beyond the TCP"),
                  param("palm_width_x", &F::palm_width_x, "palm extent along x"),
                  param("palm_width_y", &F::palm_width_y, "palm extent along y"),
                  param("palm_depth", &F::palm_depth, "palm extent along z"),
                  param("push_margin", &F::push_margin, "clearance kept by the push"),
                  param("width_margin", &F::width_margin, "opening left unused by a grasp"),
                  param("min_contact_depth", &F::min_contact_depth,
                        "the grasped surface's least depth behind the fingertips")});

  py::class_<GraspSamplingStats>(m, "GraspSamplingStats", "What a sampling run evaluated.")
      .def_readonly("samples", &GraspSamplingStats::samples)
      .def_readonly("candidates", &GraspSamplingStats::candidates)
      .def_readonly("accepted", &GraspSamplingStats::accepted)
      .def("__repr__", [](const GraspSamplingStats& s) {
        return "GraspSamplingStats(samples=" + std::to_string(s.samples) +
               ", candidates=" + std::to_string(s.candidates) +
               ", accepted=" + std::to_string(s.accepted) + ")";
      });

  py::class_<GraspSamplingResult>(m, "GraspSamplingResult",
                                  "The grasps of a sampling run, best first, and its statistics.")
      .def_readonly("grasps", &GraspSamplingResult::grasps)
      .def_readonly("stats", &GraspSamplingResult::stats)
      .def("__repr__", [](const GraspSamplingResult& r) {
        return "GraspSamplingResult(" + std::to_string(r.grasps.size()) + " grasps)";
      });

  // Both samplers: sample() returns the grasps, sample_with_stats() a GraspSamplingResult.
  const auto vacuum_sample = [](const VacuumGraspSampler& self, const ObjectModel& model,
                                bool conservative, std::uint64_t seed) {
    GraspSamplingResult result;
    py::gil_scoped_release release;
    result.grasps = self.sample(model, conservative, seed, &result.stats);
    return result;
  };
  py::class_<VacuumGraspSampler>(m, "VacuumGraspSampler",
                                 "Vacuum grasps over S, free of S u U (paper Sec. V).")
      .def(py::init<const VacuumGraspParams&>(), "params"_a = VacuumGraspParams{})
      .def_property_readonly("params", &VacuumGraspSampler::params)
      .def(
          "sample",
          [vacuum_sample](const VacuumGraspSampler& self, const ObjectModel& model,
                          bool conservative, std::uint64_t seed) {
            return vacuum_sample(self, model, conservative, seed).grasps;
          },
          "model"_a, "conservative"_a = true, "seed"_a = 0,
          "Grasps in descending score (score = -distance from the contact to the centroid).")
      .def("sample_with_stats", vacuum_sample, "model"_a, "conservative"_a = true, "seed"_a = 0)
      .def(
          "tool_points",
          [](const VacuumGraspSampler& self, const Grasp& grasp, double spacing) {
            return self.tool_points(grasp, spacing);
          },
          "grasp"_a, "spacing"_a = 0.004,
          "Points on the tool's volume (object frame): obstacles for a handoff grasp.");

  const auto finger_sample = [](const FingerGraspSampler& self, const ObjectModel& model,
                                bool conservative, std::uint64_t seed,
                                const py::object& obstacles) {
    std::optional<Points> extra;
    if (!obstacles.is_none()) extra = points_from_array(obstacles, "obstacles");
    GraspSamplingResult result;
    py::gil_scoped_release release;
    result.grasps =
        self.sample(model, conservative, seed, extra ? &*extra : nullptr, &result.stats);
    return result;
  };
  py::class_<FingerGraspSampler>(m, "FingerGraspSampler",
                                 "GPD-style finger grasps, free of S u U (paper Sec. V).")
      .def(py::init<const FingerGraspParams&>(), "params"_a = FingerGraspParams{})
      .def_property_readonly("params", &FingerGraspSampler::params)
      .def(
          "sample",
          [finger_sample](const FingerGraspSampler& self, const ObjectModel& model,
                          bool conservative, std::uint64_t seed, const py::object& obstacles) {
            return finger_sample(self, model, conservative, seed, obstacles).grasps;
          },
          "model"_a, "conservative"_a = true, "seed"_a = 0, "obstacles"_a = py::none(),
          "Grasps in descending antipodal score; obstacles: Nx3 points (object frame) to avoid.")
      .def("sample_with_stats", finger_sample, "model"_a, "conservative"_a = true, "seed"_a = 0,
           "obstacles"_a = py::none());
}

}  // namespace cplace::bindings
