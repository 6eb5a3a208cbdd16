#pragma once
// Test helpers for the planning tests: the dual-arm URDF resolved against pybullet_data's meshes.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace cplace::testing {

/// Writes python/cplace/data/dual_panda.urdf.in with its mesh folder filled in, and the robot
/// description dual_panda.arms beside it (in a temporary directory of the process), and returns
/// the URDF's path, or "" when the Panda meshes of pybullet_data (installed in .venv by make)
/// are missing.
inline std::string dual_panda_urdf() {
  const std::string meshes = CPLACE_TEST_PANDA_MESHES;
  if (meshes.empty() || !std::filesystem::exists(meshes)) return "";
  std::ifstream in(std::string(CPLACE_TEST_SOURCE_DIR) + "/python/cplace/data/dual_panda.urdf.in");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  const std::string key = "@PANDA_MESHES@";
  for (auto pos = text.find(key); pos != std::string::npos; pos = text.find(key, pos)) {
    text.replace(pos, key.size(), meshes);
  }
  // One directory per test process: ctest -j runs them side by side, and one that rewrote a
  // shared file made another read it half written.
  const auto dir =
      std::filesystem::temp_directory_path() / ("cplace_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "dual_panda.urdf";
  std::ofstream(path) << text;
  std::filesystem::copy_file(
      std::string(CPLACE_TEST_SOURCE_DIR) + "/python/cplace/data/dual_panda.arms",
      std::filesystem::path(path).replace_extension(".arms"),
      std::filesystem::copy_options::overwrite_existing);
  return path.string();
}

}  // namespace cplace::testing
