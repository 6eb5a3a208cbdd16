#include "cplace/suction_seal.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace cplace {
namespace {

void require(bool ok, const char* name, const char* expected) {
  if (!ok) throw std::invalid_argument(std::string(name) + ": expected " + expected);
}
bool positive(double v) { return std::isfinite(v) && v > 0.0; }

/// The share of the lip's radius inside which points do not count as resting under the rim.
constexpr double kRimInner = 0.75;

}  // namespace

void SuctionSealParams::validate() const {
  require(positive(cup_radius), "cup_radius", "> 0");
  require(positive(lip_compliance), "lip_compliance", "> 0");
  require(positive(cup_depth), "cup_depth", "> 0");
  require(std::isfinite(max_tilt) && max_tilt > 0 && max_tilt < M_PI / 2, "max_tilt",
          "an angle in (0, pi/2) radians");
  require(positive(roughness), "roughness", "> 0");
  require(sectors >= 3 && sectors <= 64, "sectors", "in [3, 64]");
}

const char* to_string(SealVerdict verdict) {
  switch (verdict) {
    case SealVerdict::kSeals:
      return "seals";
    case SealVerdict::kUnsupported:
      return "unsupported";
    case SealVerdict::kTilted:
      return "tilted";
    case SealVerdict::kWarped:
      return "warped";
    case SealVerdict::kBulging:
      return "bulging";
    case SealVerdict::kRough:
      return "rough";
  }
  return "unknown";
}

SealAssessment assess_seal(const Points& surface, const SuctionSealParams& params, double noise,
                           double spacing, double fit_radius, double support_margin) {
  params.validate();
  require(std::isfinite(noise) && noise >= 0.0, "noise", "a finite length >= 0");
  require(std::isfinite(spacing) && spacing >= 0.0, "spacing", "a finite length >= 0");
  require(std::isfinite(fit_radius) && fit_radius >= 0.0, "fit_radius", "a finite length >= 0");
  require(std::isfinite(support_margin) && support_margin >= 0.0, "support_margin",
          "a finite length >= 0");
  require(surface.allFinite(), "surface", "finite points");
  const double r = params.cup_radius;
  // A lattice of `spacing` supports the rim band and fills the fit's disc if both reach half a
  // spacing further (in cup radii); `support_margin` moves the band out (points beyond the fit's
  // disc then count for the support alone).
  const double widen = 0.5 * spacing / r, shift = support_margin / r;
  const double rim_inner = kRimInner - widen + shift, rim_outer = 1.0 + widen + shift;
  const double fit = std::max(fit_radius / r, 1.0 + widen);
  SealAssessment out;

  // The points under the cup, in units of the cup's radius (the fit is then well conditioned at
  // any size), and the rim sectors they support.
  std::vector<Eigen::Vector3d> near;
  near.reserve(static_cast<std::size_t>(surface.rows()));
  std::vector<bool> supported(static_cast<std::size_t>(params.sectors), false);
  for (Eigen::Index i = 0; i < surface.rows(); ++i) {
    const Eigen::Vector3d p = surface.row(i).transpose() / r;
    const double radial = std::hypot(p.x(), p.y());
    if (radial <= fit) near.push_back(p);
    if (radial < rim_inner || radial > rim_outer) continue;
    const double angle = std::atan2(p.y(), p.x()) + M_PI;  // [0, 2π]
    const auto sector = static_cast<std::size_t>(angle / (2 * M_PI) * params.sectors);
    supported[std::min(sector, supported.size() - 1)] = true;
  }
  for (const bool s : supported) out.supported_sectors += s ? 1 : 0;
  if (out.supported_sectors < params.sectors || near.size() < 6) return out;  // kUnsupported

  // z = c0 + c1 x + c2 y + c3 x² + c4 xy + c5 y², least squares (in cup radii).
  Eigen::MatrixXd A(static_cast<Eigen::Index>(near.size()), 6);
  Eigen::VectorXd b(static_cast<Eigen::Index>(near.size()));
  for (std::size_t i = 0; i < near.size(); ++i) {
    const Eigen::Vector3d& p = near[i];
    A.row(static_cast<Eigen::Index>(i)) << 1.0, p.x(), p.y(), p.x() * p.x(), p.x() * p.y(),
        p.y() * p.y();
    b(static_cast<Eigen::Index>(i)) = p.z();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 6) return out;  // the points do not span the cup's face: kUnsupported
  const Eigen::VectorXd c = qr.solve(b);
  out.roughness = r * std::sqrt((A * c - b).squaredNorm() / static_cast<double>(near.size()));
  out.height = r * c(0);
  // The surface's gradient at the axis (dimensionless) and its outward normal (towards the cup).
  out.tilt = std::atan(std::hypot(c(1), c(2)));
  out.normal = Eigen::Vector3d(c(1), c(2), -1.0).normalized();
  // On the rim (radius 1 in these units) the quadratic part is
  //   (c3 + c5)/2 + (c3 − c5)/2 cos 2θ + c4/2 sin 2θ:
  // its mean is how far the rim lies beyond the centre (the centre's bulge into the cup), the
  // rest a warp of amplitude ½ √((c3 − c5)² + c4²) that no tilt of the lip takes up.
  out.warp = r * std::hypot(c(3) - c(5), c(4));
  out.bulge = std::max(0.0, r * 0.5 * (c(3) + c(5)));

  if (out.tilt > params.max_tilt) {
    out.verdict = SealVerdict::kTilted;
  } else if (out.warp > params.lip_compliance) {
    out.verdict = SealVerdict::kWarped;
  } else if (out.bulge > params.cup_depth) {
    out.verdict = SealVerdict::kBulging;
  } else if (out.roughness > params.roughness + noise) {
    out.verdict = SealVerdict::kRough;
  } else {
    out.verdict = SealVerdict::kSeals;
  }
  return out;
}

}  // namespace cplace
