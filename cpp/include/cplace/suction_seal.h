#pragma once
/// What a suction cup needs to seal on a surface (issue 19): one model, used by the vacuum grasp
/// sampler on the observed surface S (with its noise) and by the simulated cup on the object's
/// true surface, so that a grasp the sampler promises is a grasp the cup can make.
///
/// The cup is a bellows cup: its lip is a circle of `cup_radius` on the cup's face. Pressed on a
/// surface, the bellows tilt the lip onto the surface's best plane, and the lip itself flexes to
/// follow what the surface does around the circle beyond that plane. The surface near the cup is
/// fitted with a quadratic height field over the cup's face (the cup's frame: origin at the face's
/// centre, +z the cup's axis into the surface); from the fit:
///  - tilt: the surface normal at the axis against the axis (the bellows take up to max_tilt);
///  - warp: how far the rim's heights depart from a plane, peak to peak (a cylinder of radius R
///    warps the rim by cup_radius² / 2R; a sphere not at all): at most lip_compliance;
///  - bulge: how far a convex surface stands into the cup at its centre above the rim (a sphere of
///    radius R: cup_radius² / 2R): at most cup_depth, or the surface closes the cup's throat;
///  - roughness: the RMS distance of the points from the fit (an edge, a step, a groove under the
///    lip; a step of height s across the face leaves about s / 4): at most `roughness` plus the
///    points' own noise;
///  - support: the lip rests on the surface in every one of `sectors` sectors of the rim (no edge,
///    hole or end of the surface under it): points from 0.75 to 1 lip radius off the axis.

#include <Eigen/Core>
#include <string>

#include "cplace/types.h"

namespace cplace {

/// The cup's tolerances (lengths in metres, angles in radians). The defaults are the simulated
/// left tool's 20 mm bellows cup (python/cplace/data/dual_panda.urdf.in).
struct SuctionSealParams {
  double cup_radius = 0.01;       ///< the lip's radius
  double lip_compliance = 0.002;  ///< largest peak-to-peak warp of the rim the lip follows
  double cup_depth = 0.004;       ///< largest bulge of the surface into the cup inside the lip
  double max_tilt = 0.2617993877991494;  ///< 15°: surface normal against the cup's axis
  double roughness = 0.0005;  ///< largest RMS departure of the surface from a smooth patch
  int sectors = 8;            ///< rim sectors that must each rest on the surface

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
};

/// Why a cup does not seal (the first criterion that fails, in this order), or kSeals.
enum class SealVerdict { kSeals, kUnsupported, kTilted, kWarped, kBulging, kRough };

/// The name of a verdict ("seals", "unsupported", "tilted", "warped", "bulging", "rough").
const char* to_string(SealVerdict verdict);

/// A surface judged under the cup: the verdict and every measure it was taken from.
struct SealAssessment {
  SealVerdict verdict = SealVerdict::kUnsupported;
  int supported_sectors = 0;  ///< rim sectors that hold a point of the surface
  double tilt = 0.0;          ///< rad
  double warp = 0.0;          ///< m, peak to peak around the rim
  double bulge = 0.0;         ///< m, into the cup (0 for a flat or concave surface)
  double roughness = 0.0;     ///< m, RMS residual of the fit
  double height = 0.0;        ///< the surface's height on the axis (cup frame z), m
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitZ();  ///< outward surface normal at the axis

  bool seals() const { return verdict == SealVerdict::kSeals; }
};

/// Judges the surface sampled by `surface` (points in the cup's frame) under the cup. `noise` is
/// the RMS error of the points' positions (0 on a true surface; the voxels' quantization and the
/// sensor's noise on S), allowed on top of the roughness. `spacing` is how far apart the points
/// lie on the surface (0 for a dense sampling; a voxel's size on S): the rim band reaches half of
/// it further each way, so that a lattice of that spacing over a surface that covers the rim
/// supports every sector. `fit_radius` is how far from the axis the points are fitted (at least
/// the lip's radius plus half the spacing, the default): a wider fit averages a coarse sampling's
/// curvature over more of the surface. `support_margin` moves the rim band out by that much: the
/// points must reach further than the lip in every sector where they may reach beyond the true
/// surface's edge (the sampler on S: a voxel centred in the band holds the surface somewhere
/// within half a voxel of its centre, and S's edges are smeared by the fusion); points beyond the
/// fit's disc then count for the support alone. Throws std::invalid_argument on non-finite points
/// or a negative or non-finite noise, spacing, fit radius or support margin.
SealAssessment assess_seal(const Points& surface, const SuctionSealParams& params,
                           double noise = 0.0, double spacing = 0.0, double fit_radius = 0.0,
                           double support_margin = 0.0);

}  // namespace cplace
