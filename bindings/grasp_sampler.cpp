#include "cplace/grasp_sampler.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>
#include <string>

#include "bindings.h"
#include "conversions.h"
#include "params.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace cplace::bindings {

void bind_grasp_sampler(py::module_& m) {
  using S = SuctionSealParams;
  bind_params<S>(
      m, "SuctionSealParams",
      "What the bellows suction cup needs to seal on a surface (metres, radians): the one model "
      "of the grasp sampler (on S) and the simulated cup (on the true surface).",
      {param("cup_radius", &S::cup_radius, "the lip's radius"),
       param("lip_compliance", &S::lip_compliance,
             "largest peak-to-peak warp of the rim off a plane that the lip follows"),
       param("cup_depth", &S::cup_depth, "largest bulge of the surface into the cup"),
       param("max_tilt", &S::max_tilt, "surface normal against the cup's axis, radians"),
       param("roughness", &S::roughness, "largest RMS departure from a smooth patch"),
       param("sectors", &S::sectors, "rim sectors that must each rest on the surface")});
  py::class_<SealAssessment>(
      m, "SealAssessment", "A surface judged under the suction cup: the verdict and its measures.")
      .def_property_readonly(
          "verdict", [](const SealAssessment& a) { return std::string(to_string(a.verdict)); },
          "'seals', or the first criterion that fails: 'unsupported', "
          "'tilted', 'warped', 'bulging', 'rough'")
      .def_property_readonly("seals", &SealAssessment::seals)
      .def_readonly("supported_sectors", &SealAssessment::supported_sectors)
      .def_readonly("tilt", &SealAssessment::tilt, "radians")
      .def_readonly("warp", &SealAssessment::warp, "metres, peak to peak around the rim")
      .def_readonly("bulge", &SealAssessment::bulge, "metres into the cup")
      .def_readonly("roughness", &SealAssessment::roughness, "metres, RMS residual of the fit")
      .def_readonly("height", &SealAssessment::height, "the surface on the axis (cup frame z)")
      .def_readonly("normal", &SealAssessment::normal, "outward surface normal (cup frame)")
      .def("__repr__", [](const SealAssessment& a) {
        std::ostringstream out;
        out << "SealAssessment(verdict='" << to_string(a.verdict)
            << "', sectors=" << a.supported_sectors << ", tilt=" << a.tilt << ", warp=" << a.warp
            << ", bulge=" << a.bulge << ", roughness=" << a.roughness << ")";
        return out.str();
      });
  m.def(
      "assess_seal",
      [](const py::handle& surface, const SuctionSealParams& params, double noise, double spacing,
         double fit_radius, double support_margin) {
        const Points points = points_from_array(surface, "surface");
        params.validate();
        if (!(std::isfinite(noise) && noise >= 0.0)) {
          throw py::value_error("noise: expected a finite length >= 0 metres");
        }
        if (!(std::isfinite(spacing) && spacing >= 0.0)) {
          throw py::value_error("spacing: expected a finite length >= 0 metres");
        }
        if (!(std::isfinite(fit_radius) && fit_radius >= 0.0)) {
          throw py::value_error("fit_radius: expected a finite length >= 0 metres");
        }
        if (!(std::isfinite(support_margin) && support_margin >= 0.0)) {
          throw py::value_error("support_margin: expected a finite length >= 0 metres");
        }
        return assess_seal(points, params, noise, spacing, fit_radius, support_margin);
      },
      "surface"_a, "params"_a = SuctionSealParams{}, "noise"_a = 0.0, "spacing"_a = 0.0,
      "fit_radius"_a = 0.0, "support_margin"_a = 0.0,
      "Judges the surface sampled by `surface` (Nx3 points in the cup's frame: origin at the "
      "face's centre, +z the axis into the surface) under the cup; `noise` is the points' RMS "
      "error, allowed on top of the roughness; `spacing` how far apart they lie (0: dense); "
      "`fit_radius` how far from the axis they are fitted (0: the lip's radius); `support_margin` "
      "how far out the rim band that must hold points moves.");

  using V = VacuumGraspParams;
  bind_params<V>(
      m, "VacuumGraspParams", "Settings of the vacuum grasp sampler (metres).",
      {param("num_samples", &V::num_samples, "contact points drawn from S"),
       param("seal", &V::seal, "what the cup needs to seal, judged on S"),
       param("surface_noise", &V::surface_noise,
             "RMS error of S's voxel centres besides their quantization"),
       param("seal_margin", &V::seal_margin,
             "how far within the cup's warp and bulge tolerances S must stay"),
       param("seal_fit_radius", &V::seal_fit_radius, "how far from the cup's axis S is fitted"),
       param("seal_edge_margin", &V::seal_edge_margin,
             "how much further out than on the true surface the rim band finds S"),
       param("normal_radius", &V::normal_radius, "neighbourhood for the normal (PCA)"),
       param("cup_collision_radius", &V::cup_collision_radius, "cup radius"),
       param("cup_length", &V::cup_length, "cup length"),
       param("shaft_radius", &V::shaft_radius, "shaft radius"),
       param("shaft_length", &V::shaft_length, "shaft length"),
       param("flange_radius", &V::flange_radius, "flange radius"),
       param("flange_length", &V::flange_length, "flange length"),
       param("tool_clearance_angle", &V::tool_clearance_angle,
             "half-angle of the cone by which S u U clears the shaft and flange (radians)"),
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
                  param("finger_clearance", &F::finger_clearance,
                        "the open fingers' clearance from S | U beside them"),
                  param("min_contact_depth", &F::min_contact_depth,
                        "the grasped surface's least depth behind the fingertips"),
                  param("min_contact_area", &F::min_contact_area,
                        "each pad's least contact patch over S | U (m^2)"),
                  param("max_contact_angle", &F::max_contact_angle,
                        "antipodal test over S | U: the pads' contact surfaces' largest "
                        "tilt (pi/2: off)")});

  py::class_<GraspSamplingStats>(m, "GraspSamplingStats", "What a sampling run evaluated.")
      .def_readonly("samples", &GraspSamplingStats::samples)
      .def_readonly("candidates", &GraspSamplingStats::candidates)
      .def_readonly("accepted", &GraspSamplingStats::accepted)
      .def_readonly("small_contact", &GraspSamplingStats::small_contact)
      .def_readonly("off_cone", &GraspSamplingStats::off_cone)
      .def_readonly("from_inside", &GraspSamplingStats::from_inside)
      .def("__repr__", [](const GraspSamplingStats& s) {
        return "GraspSamplingStats(samples=" + std::to_string(s.samples) +
               ", candidates=" + std::to_string(s.candidates) +
               ", accepted=" + std::to_string(s.accepted) +
               ", small_contact=" + std::to_string(s.small_contact) +
               ", off_cone=" + std::to_string(s.off_cone) +
               ", from_inside=" + std::to_string(s.from_inside) + ")";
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
