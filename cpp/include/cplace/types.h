#pragma once
/// Array types shared by the whole core. Images are row-major so that a numpy H×W array maps onto
/// them without a transpose; point sets are N×3 with one point per row.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace cplace {

/// Depth image in metres, H×W; 0 or NaN marks a pixel with no return.
using DepthImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Per-pixel mask, H×W; non-zero marks a pixel that belongs to the mask.
using MaskImage = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Per-pixel integer labels, H×W (instance ids of a rendering; -1 where nothing was drawn).
using IdImage = Eigen::Matrix<std::int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// N points, one per row (x, y, z).
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// N pixel coordinates, one per row (u, v).
using Pixels = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
/// M triangles, one per row: three indices into a vertex array.
using Triangles = Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;

}  // namespace cplace
