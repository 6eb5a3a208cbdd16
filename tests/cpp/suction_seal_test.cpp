#include "cplace/suction_seal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cplace {
namespace {

/// A height field z = f(x, y) under the cup, sampled on a grid of `spacing` out to `reach` (1.3 lip
/// radii; points where f is NaN are holes).
Points sample(const std::function<double(double, double)>& f, double spacing = 0.001,
              double reach = 0.013) {
  std::vector<Eigen::Vector3d> points;
  for (double x = -reach; x <= reach + 1e-12; x += spacing) {
    for (double y = -reach; y <= reach + 1e-12; y += spacing) {
      const double z = f(x, y);
      if (std::isfinite(z)) points.emplace_back(x, y, z);
    }
  }
  Points out(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = points[i];
  return out;
}

const SuctionSealParams kParams;

TEST(SuctionSeal, APlaneSealsAndItsTiltIsMeasured) {
  const double slope = std::tan(10.0 * M_PI / 180.0);
  const SealAssessment a =
      assess_seal(sample([&](double x, double) { return slope * x; }), kParams);
  EXPECT_TRUE(a.seals()) << to_string(a.verdict);
  EXPECT_NEAR(a.tilt, 10.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(a.warp, 0.0, 1e-9);
  EXPECT_NEAR(a.roughness, 0.0, 1e-9);
  // The outward normal points back towards the cup, tilted towards the rising side.
  EXPECT_NEAR(a.normal.z(), -std::cos(10.0 * M_PI / 180.0), 1e-9);
  EXPECT_NEAR(a.normal.x(), std::sin(10.0 * M_PI / 180.0), 1e-9);
}

TEST(SuctionSeal, TooSteepASurfaceIsTilted) {
  const double slope = std::tan(20.0 * M_PI / 180.0);
  EXPECT_EQ(assess_seal(sample([&](double, double y) { return slope * y; }), kParams).verdict,
            SealVerdict::kTilted);
}

TEST(SuctionSeal, ACylinderWarpsTheRimByRSquaredOverTwoR) {
  // A cylinder of radius R along y, its top under the cup: z = R - sqrt(R² - x²).
  // (At R = 15 mm the circle departs from the fit's parabola under the lip: warped all the same.)
  for (const double R : {0.015, 0.02, 0.0375, 0.1}) {
    const auto f = [&](double x, double) {
      return std::abs(x) < R ? R - std::sqrt(R * R - x * x) : NAN;
    };
    const SealAssessment a = assess_seal(sample(f), kParams);
    const double expected = kParams.cup_radius * kParams.cup_radius / (2 * R);
    EXPECT_NEAR(a.warp, expected, (R < 0.02 ? 0.25 : 0.1) * expected) << "R = " << R;
    EXPECT_EQ(a.seals(), expected <= kParams.lip_compliance)
        << "R = " << R << ": " << to_string(a.verdict);
  }
}

TEST(SuctionSeal, ASphereDoesNotWarpButBulges) {
  for (const double R : {0.01, 0.02, 0.05}) {
    const auto f = [&](double x, double y) {
      const double rho2 = x * x + y * y;
      return rho2 < R * R ? R - std::sqrt(R * R - rho2) : NAN;
    };
    const SealAssessment a = assess_seal(sample(f), kParams);
    EXPECT_LT(a.warp, 2e-4) << "R = " << R;
    const double expected = kParams.cup_radius * kParams.cup_radius / (2 * R);
    if (R > 0.015) {
      EXPECT_NEAR(a.bulge, expected, 0.2 * expected) << "R = " << R;
      EXPECT_TRUE(a.seals()) << "R = " << R << ": " << to_string(a.verdict);
    } else {
      // A sphere the size of the cup: its surface ends under the lip, or fills the cup.
      EXPECT_FALSE(a.seals()) << "R = " << R;
    }
  }
}

TEST(SuctionSeal, AnEdgeUnderTheLipIsUnsupportedAndAStepIsRough) {
  // A box's edge at x = 4 mm: no surface beyond it.
  const SealAssessment edge =
      assess_seal(sample([](double x, double) { return x < 0.004 ? 0.0 : NAN; }), kParams);
  EXPECT_EQ(edge.verdict, SealVerdict::kUnsupported);
  EXPECT_LT(edge.supported_sectors, kParams.sectors);
  // A 3 mm step across the face.
  const SealAssessment step =
      assess_seal(sample([](double x, double) { return x < 0.002 ? 0.0 : 0.003; }), kParams);
  EXPECT_EQ(step.verdict, SealVerdict::kRough);
  // ... which noise of the same size excuses.
  EXPECT_TRUE(
      assess_seal(sample([](double x, double) { return x < 0.002 ? 0.0 : 0.003; }), kParams, 0.0015)
          .seals());
}

TEST(SuctionSeal, ASupportMarginKeepsTheLipClearOfAnEdgeThePointsMayOverstate) {
  // A plane that ends 9 mm from the axis: every sector of the rim band (7.5 to 10 mm) holds some
  // of it.
  const auto ends_at = [](double edge) {
    return [edge](double x, double) { return x <= edge ? 0.0 : NAN; };
  };
  EXPECT_TRUE(assess_seal(sample(ends_at(0.009), 0.001, 0.02), kParams).seals());
  // With the band 6 mm further out (the sampler on S, whose edges a voxel blurs), the two sectors
  // over the edge are unsupported; the plane out to 20 mm supports every sector.
  const SealAssessment near_edge =
      assess_seal(sample(ends_at(0.009), 0.001, 0.02), kParams, 0.0, 0.0, 0.0, 0.006);
  EXPECT_EQ(near_edge.verdict, SealVerdict::kUnsupported);
  EXPECT_EQ(near_edge.supported_sectors, kParams.sectors - 2);
  const SealAssessment clear =
      assess_seal(sample(ends_at(1.0), 0.001, 0.02), kParams, 0.0, 0.0, 0.0, 0.006);
  EXPECT_TRUE(clear.seals());
  // The points beyond the fit's disc count for the support, not the fit: a surface that bends
  // away past 15.5 mm (inside the moved band, outside a 15 mm fit) is judged as flat as it is under
  // the lip.
  const SealAssessment bent =
      assess_seal(sample([](double x, double y) { return std::hypot(x, y) > 0.0155 ? 0.004 : 0.0; },
                         0.001, 0.02),
                  kParams, 0.0, 0.0, 0.015, 0.006);
  EXPECT_TRUE(bent.seals()) << to_string(bent.verdict);
  EXPECT_NEAR(bent.warp, 0.0, 1e-9);
}

TEST(SuctionSeal, BadInputIsNamed) {
  Points bad = sample([](double, double) { return 0.0; });
  bad(3, 2) = NAN;
  const auto expect_invalid = [](const std::function<void()>& call, const std::string& name) {
    try {
      call();
      FAIL() << "no exception for " << name;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(name), std::string::npos) << error.what();
    }
  };
  expect_invalid([&] { assess_seal(bad, kParams); }, "surface");
  expect_invalid([&] { assess_seal(sample([](double, double) { return 0.0; }), kParams, -1); },
                 "noise");
  expect_invalid(
      [&] { assess_seal(sample([](double, double) { return 0.0; }), kParams, 0, 0, 0, -0.001); },
      "support_margin");
  SuctionSealParams params;
  params.sectors = 2;
  expect_invalid([&] { assess_seal(bad, params); }, "sectors");
  params = SuctionSealParams();
  params.max_tilt = 2.0;
  expect_invalid([&] { params.validate(); }, "max_tilt");
  // Too few points to span the face: unsupported, not a throw.
  EXPECT_EQ(assess_seal(Points(0, 3), kParams).verdict, SealVerdict::kUnsupported);
}

}  // namespace
}  // namespace cplace
