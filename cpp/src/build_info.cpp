#include "cplace/build_info.h"

#include <LinearMath/btScalar.h>
#include <assimp/version.h>
#include <fcl/config.h>
#include <octomap/octomap.h>
#include <ompl/config.h>
#include <pcl/pcl_config.h>

#include <Eigen/Core>

namespace cplace {
namespace {

std::string dotted(int major, int minor, int patch) {
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
}

}  // namespace

std::string version() { return CPLACE_VERSION; }

std::vector<LibraryInfo> build_libraries() {
  return {
      {"Eigen", dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION),
       "linear algebra, poses"},
      {"PCL", PCL_VERSION_PRETTY, "ICP registration for in-hand tracking"},
      {"OctoMap", CPLACE_OCTOMAP_VERSION, "octree collision geometry of voxel models"},
      {"FCL", FCL_VERSION, "collision checking"},
      {"OMPL", dotted(OMPL_MAJOR_VERSION, OMPL_MINOR_VERSION, OMPL_PATCH_VERSION),
       "PRM* roadmaps and motion queries"},
      {"Bullet", std::to_string(btGetVersion() / 100) + "." + std::to_string(btGetVersion() % 100),
       "convex hulls of the robot's collision meshes, as the simulator uses them"},
      {"urdfdom", CPLACE_URDFDOM_VERSION, "robot description parsing"},
      {"assimp",
       dotted(static_cast<int>(aiGetVersionMajor()), static_cast<int>(aiGetVersionMinor()),
              static_cast<int>(aiGetVersionPatch())),
       "collision meshes from the robot description"},
  };
}

}  // namespace cplace
