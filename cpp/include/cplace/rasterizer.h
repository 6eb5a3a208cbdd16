#pragma once
/// Depth and instance-id rendering of triangle meshes with a z-buffer, on the CPU.
/// Used by the simulated RGB-D camera (depth + segmentation at camera rate) and wherever the core
/// needs to know what a camera would see of known geometry.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "cplace/camera.h"
#include "cplace/types.h"

namespace cplace {

/// One mesh placed in the world for a rendering.
struct MeshInstance {
  int mesh = 0;                                                    ///< handle from add_mesh
  Eigen::Isometry3d T_world_mesh = Eigen::Isometry3d::Identity();  ///< mesh frame to world
  std::int32_t id = 0;  ///< written into the id image where this instance is nearest
};

/// Depth (camera-frame z in metres) and the id of the nearest instance, per pixel.
struct RenderedImage {
  DepthImage depth;  ///< 0 where nothing was drawn
  IdImage ids;       ///< -1 where nothing was drawn
};

/// Renders registered triangle meshes as a pinhole camera sees them. A pixel is covered by a
/// triangle when its centre, (u, v) = (column, row), lies inside the triangle's projection; depth
/// is interpolated perspective-correctly. Geometry nearer than `near_clip` is clipped away.
class MeshRasterizer {
 public:
  /// `near_clip`: distance in front of the camera (metres, > 0) below which geometry is clipped.
  explicit MeshRasterizer(double near_clip = 0.01);

  /// Registers a mesh given in its own frame and returns its handle. Throws
  /// std::invalid_argument when a vertex is not finite or an index is out of range.
  int add_mesh(const Eigen::Ref<const Points>& vertices,
               const Eigen::Ref<const Triangles>& triangles);

  int num_meshes() const { return static_cast<int>(meshes_.size()); }
  double near_clip() const { return near_clip_; }
  /// Vertex and triangle counts of a registered mesh.
  Eigen::Index num_vertices(int mesh) const;
  Eigen::Index num_triangles(int mesh) const;

  /// Renders `instances` seen from a camera at `T_world_camera`. Throws std::invalid_argument on
  /// an unknown mesh handle or a pose that is not a rigid transform.
  RenderedImage render(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& T_world_camera,
                       const std::vector<MeshInstance>& instances) const;

 private:
  struct Mesh {
    Points vertices;
    Triangles triangles;
  };
  const Mesh& mesh_at(int handle) const;

  double near_clip_;
  std::vector<Mesh> meshes_;
};

}  // namespace cplace
