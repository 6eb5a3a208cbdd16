#include "cplace/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace cplace {
namespace {

TEST(RigidTransform, AcceptsRotationsAndKeepsThem) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  m.topRightCorner<3, 1>() << 1, 2, 3;
  const Eigen::Isometry3d T = rigid_transform_from_matrix(m, "T");
  EXPECT_TRUE(T.matrix().isApprox(m));
}

TEST(RigidTransform, RejectsWhatIsNotRigidNamingTheArgument) {
  Eigen::Matrix4d reflection = Eigen::Matrix4d::Identity();
  reflection(2, 2) = -1.0;
  Eigen::Matrix4d scaled = 2.0 * Eigen::Matrix4d::Identity();
  scaled(3, 3) = 1.0;
  Eigen::Matrix4d projective = Eigen::Matrix4d::Identity();
  projective(3, 0) = 0.1;
  Eigen::Matrix4d non_finite = Eigen::Matrix4d::Identity();
  non_finite(0, 3) = NAN;
  for (const Eigen::Matrix4d& m : {reflection, scaled, projective, non_finite}) {
    try {
      rigid_transform_from_matrix(m, "T_world_camera");
      FAIL() << "accepted\n" << m;
    } catch (const std::invalid_argument& error) {
      EXPECT_EQ(std::string(error.what()).rfind("T_world_camera:", 0), 0u) << error.what();
    }
  }
}

TEST(TransformPoints, MatchesPerPointProduct) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()));
  T.pretranslate(Eigen::Vector3d(0.5, -1.0, 2.0));
  Points p = Points::Random(20, 3);
  const Points q = transform_points(T, p);
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    const Eigen::Vector3d expected = T * Eigen::Vector3d(p.row(i).transpose());
    EXPECT_TRUE(q.row(i).transpose().isApprox(expected, 1e-12));
  }
}

}  // namespace
}  // namespace cplace
