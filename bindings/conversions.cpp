#include "conversions.h"

#include <pybind11/eigen.h>

#include <cstdint>
#include <limits>
#include <stdexcept>

#include "cplace/pose.h"

namespace py = pybind11;

namespace cplace::bindings {
namespace {

std::string shape_of(const py::array& array) {
  std::string text = "(";
  for (py::ssize_t i = 0; i < array.ndim(); ++i) {
    text += (i ? ", " : "") + std::to_string(array.shape(i));
  }
  return text + (array.ndim() == 1 ? ",)" : ")");
}

py::array as_array(const py::handle& object, const std::string& name, const char* expected) {
  if (object.is_none()) throw py::value_error(name + ": expected " + expected + ", got None");
  py::array array = py::array::ensure(object);
  if (!array) throw py::value_error(name + ": expected " + expected + ", got a non-array value");
  return array;
}

template <typename Scalar>
py::array_t<Scalar, py::array::c_style> as_typed(const py::array& array, const std::string& name,
                                                 const char* expected) {
  const char kind = array.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b') {
    throw py::value_error(name + ": expected " + expected + " of a real dtype, got dtype " +
                          std::string(py::str(array.dtype())));
  }
  return py::array_t<Scalar, py::array::c_style | py::array::forcecast>::ensure(array);
}

}  // namespace

DepthImage depth_from_array(const py::handle& object, const std::string& name) {
  const char* expected = "an HxW float32 depth image in metres";
  const py::array array = as_array(object, name, expected);
  if (array.ndim() != 2) {
    throw py::value_error(name + ": expected " + expected + ", got shape " + shape_of(array));
  }
  const auto typed = as_typed<float>(array, name, expected);
  return Eigen::Map<const DepthImage>(typed.data(), typed.shape(0), typed.shape(1));
}

MaskImage mask_from_array(const py::handle& object, const std::string& name) {
  const char* expected = "an HxW mask of bool or integer dtype";
  const py::array array = as_array(object, name, expected);
  const char kind = array.dtype().kind();
  if (kind != 'b' && kind != 'i' && kind != 'u') {
    throw py::value_error(name + ": expected " + expected + ", got dtype " +
                          std::string(py::str(array.dtype())));
  }
  if (array.ndim() != 2) {
    throw py::value_error(name + ": expected " + expected + ", got shape " + shape_of(array));
  }
  // Compare with zero in numpy, so that integer labels larger than 255 are not truncated.
  const auto nonzero =
      py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(array.attr("__ne__")(0));
  MaskImage mask(nonzero.shape(0), nonzero.shape(1));
  const bool* data = nonzero.data();
  for (Eigen::Index i = 0; i < mask.size(); ++i) mask.data()[i] = data[i] ? 1 : 0;
  return mask;
}

Eigen::Isometry3d pose_from_array(const py::handle& object, const std::string& name) {
  const char* expected = "a 4x4 rigid transform";
  const py::array array = as_array(object, name, expected);
  if (array.ndim() != 2 || array.shape(0) != 4 || array.shape(1) != 4) {
    throw py::value_error(name + ": expected " + expected + ", got shape " + shape_of(array));
  }
  const auto typed = as_typed<double>(array, name, expected);
  const Eigen::Matrix4d matrix =
      Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(typed.data());
  try {
    return rigid_transform_from_matrix(matrix, name);
  } catch (const std::invalid_argument& error) {
    throw py::value_error(error.what());
  }
}

Eigen::Matrix3d matrix3_from_array(const py::handle& object, const std::string& name) {
  const char* expected = "a 3x3 rotation matrix";
  const py::array array = as_array(object, name, expected);
  if (array.ndim() != 2 || array.shape(0) != 3 || array.shape(1) != 3) {
    throw py::value_error(name + ": expected " + expected + ", got shape " + shape_of(array));
  }
  const auto typed = as_typed<double>(array, name, expected);
  const Eigen::Matrix3d matrix =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(typed.data());
  if (!matrix.allFinite()) throw py::value_error(name + ": expected finite entries");
  return matrix;
}

std::optional<Eigen::Isometry3d> optional_pose_from_array(const py::handle& object,
                                                          const std::string& name) {
  if (object.is_none()) return std::nullopt;
  return pose_from_array(object, name);
}

PointsView points_view(const py::handle& object, const std::string& name) {
  const char* expected = "an Nx3 array of points";
  const py::array array = as_array(object, name, expected);
  if (array.ndim() != 2 || array.shape(1) != 3) {
    throw py::value_error(name + ": expected " + expected + ", got shape " + shape_of(array));
  }
  return {as_typed<double>(array, name, expected)};
}

Points points_from_array(const py::handle& object, const std::string& name) {
  const char* expected = "an Nx3 array of points";
  const py::array array = as_array(object, name, expected);
  if (array.ndim() != 2 || array.shape(1) != 3) {
    throw py::value_error(name + ": expected " + expected + ", got shape " + shape_of(array));
  }
  const auto typed = as_typed<double>(array, name, expected);
  Points points = Eigen::Map<const Points>(typed.data(), typed.shape(0), 3);
  if (!points.allFinite()) throw py::value_error(name + ": expected finite coordinates");
  return points;
}

Triangles triangles_from_array(const py::handle& object, const std::string& name) {
  const char* expected = "an Mx3 array of integer vertex indices";
  const py::array array = as_array(object, name, expected);
  const char kind = array.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::value_error(name + ": expected " + expected + ", got dtype " +
                          std::string(py::str(array.dtype())));
  }
  if (array.ndim() != 2 || array.shape(1) != 3) {
    throw py::value_error(name + ": expected " + expected + ", got shape " + shape_of(array));
  }
  const auto typed =
      py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(array);
  Triangles triangles(typed.shape(0), 3);
  const std::int64_t* data = typed.data();
  for (Eigen::Index i = 0; i < triangles.size(); ++i) {
    if (data[i] < 0 || data[i] > std::numeric_limits<std::int32_t>::max()) {
      throw py::value_error(name + ": expected non-negative vertex indices below 2^31, got " +
                            std::to_string(data[i]));
    }
    triangles.data()[i] = static_cast<std::int32_t>(data[i]);
  }
  return triangles;
}

std::vector<Eigen::Isometry3d> poses_from_array(const py::handle& object, const std::string& name) {
  const char* expected = "a Kx4x4 array of rigid transforms";
  const py::array array = as_array(object, name, expected);
  if (array.ndim() != 3 || array.shape(1) != 4 || array.shape(2) != 4) {
    throw py::value_error(name + ": expected " + expected + ", got shape " + shape_of(array));
  }
  const auto typed = as_typed<double>(array, name, expected);
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(static_cast<std::size_t>(typed.shape(0)));
  for (py::ssize_t i = 0; i < typed.shape(0); ++i) {
    const Eigen::Matrix4d matrix =
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(typed.data() + 16 * i);
    try {
      poses.push_back(rigid_transform_from_matrix(matrix, name + "[" + std::to_string(i) + "]"));
    } catch (const std::invalid_argument& error) {
      throw py::value_error(error.what());
    }
  }
  return poses;
}

py::array_t<double> pose_to_array(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> matrix = pose.matrix();
  py::array_t<double> array({4, 4});
  std::copy(matrix.data(), matrix.data() + 16, array.mutable_data());
  return array;
}

}  // namespace cplace::bindings
