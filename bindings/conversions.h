#pragma once
// Conversions between numpy arrays and the core's types, with the checks of the binding boundary:
// every failure raises ValueError naming the argument and saying what was expected.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "cplace/types.h"

namespace cplace::bindings {

/// H×W float32 depth image in metres (any real dtype is converted).
DepthImage depth_from_array(const pybind11::handle& array, const std::string& name);

/// H×W mask of bool or integer dtype; non-zero entries are in the mask.
MaskImage mask_from_array(const pybind11::handle& array, const std::string& name);

/// 4×4 rigid transform with finite entries.
Eigen::Isometry3d pose_from_array(const pybind11::handle& array, const std::string& name);

/// A 3x3 array of finite numbers (whether it is a rotation is the caller's to check).
Eigen::Matrix3d matrix3_from_array(const pybind11::handle& array, const std::string& name);

/// As pose_from_array, or nullopt for None.
std::optional<Eigen::Isometry3d> optional_pose_from_array(const pybind11::handle& array,
                                                          const std::string& name);

/// N×3 array of finite points (N may be 0).
Points points_from_array(const pybind11::handle& array, const std::string& name);

/// An N×3 float64 view of a numpy array, without a copy when it is already C-contiguous float64.
/// Finiteness is left to the core (which checks it and names the argument).
struct PointsView {
  pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast> array;
  Eigen::Map<const Points> points() const { return {array.data(), array.shape(0), 3}; }
};
PointsView points_view(const pybind11::handle& array, const std::string& name);

/// M×3 array of integer vertex indices (N may be 0).
Triangles triangles_from_array(const pybind11::handle& array, const std::string& name);

/// K×4×4 array of rigid transforms (K may be 0).
std::vector<Eigen::Isometry3d> poses_from_array(const pybind11::handle& array,
                                                const std::string& name);

/// A 4×4 numpy array holding `pose`.
pybind11::array_t<double> pose_to_array(const Eigen::Isometry3d& pose);

}  // namespace cplace::bindings
