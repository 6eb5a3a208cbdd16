#include "cplace/rasterizer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cplace/pose.h"

namespace cplace {
namespace {

/// A vertex after projection: pixel coordinates and the reciprocal of its camera-frame depth.
struct ScreenVertex {
  double u, v, inv_z;
};

/// Writes one triangle, already in front of the near plane, into the buffers.
void draw_triangle(const CameraIntrinsics& k, const std::array<Eigen::Vector3d, 3>& p,
                   std::int32_t id, RenderedImage& out) {
  std::array<ScreenVertex, 3> s;
  for (int i = 0; i < 3; ++i) {
    const double inv_z = 1.0 / p[i].z();
    s[i] = {k.fx * p[i].x() * inv_z + k.cx, k.fy * p[i].y() * inv_z + k.cy, inv_z};
  }
  const double area = (s[1].u - s[0].u) * (s[2].v - s[0].v) - (s[2].u - s[0].u) * (s[1].v - s[0].v);
  if (area == 0.0 || !std::isfinite(area)) return;
  const double inv_area = 1.0 / area;

  const double u_min = std::min({s[0].u, s[1].u, s[2].u});
  const double u_max = std::max({s[0].u, s[1].u, s[2].u});
  const double v_min = std::min({s[0].v, s[1].v, s[2].v});
  const double v_max = std::max({s[0].v, s[1].v, s[2].v});
  const int c0 = std::max(0, static_cast<int>(std::ceil(u_min)));
  const int c1 = std::min(k.width - 1, static_cast<int>(std::floor(u_max)));
  const int r0 = std::max(0, static_cast<int>(std::ceil(v_min)));
  const int r1 = std::min(k.height - 1, static_cast<int>(std::floor(v_max)));
  if (c0 > c1 || r0 > r1) return;

  // Edge functions e_i(u, v) = a_i u + b_i v + c_i, normalised so that they are the barycentric
  // weights of the vertex opposite each edge; a pixel centre is inside when all are >= 0.
  std::array<double, 3> a, b, c;
  for (int i = 0; i < 3; ++i) {
    const ScreenVertex& p1 = s[(i + 1) % 3];
    const ScreenVertex& p2 = s[(i + 2) % 3];
    a[i] = (p1.v - p2.v) * inv_area;
    b[i] = (p2.u - p1.u) * inv_area;
    c[i] = (p1.u * p2.v - p2.u * p1.v) * inv_area;
  }
  for (int r = r0; r <= r1; ++r) {
    float* depth_row = out.depth.data() + static_cast<Eigen::Index>(r) * k.width;
    std::int32_t* id_row = out.ids.data() + static_cast<Eigen::Index>(r) * k.width;
    const double v = r;
    double w0 = a[0] * c0 + b[0] * v + c[0];
    double w1 = a[1] * c0 + b[1] * v + c[1];
    double w2 = a[2] * c0 + b[2] * v + c[2];
    for (int col = c0; col <= c1; ++col, w0 += a[0], w1 += a[1], w2 += a[2]) {
      if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
      const double inv_z = w0 * s[0].inv_z + w1 * s[1].inv_z + w2 * s[2].inv_z;
      if (inv_z <= 0.0) continue;
      const float z = static_cast<float>(1.0 / inv_z);
      float& current = depth_row[col];
      if (current == 0.0f || z < current) {
        current = z;
        id_row[col] = id;
      }
    }
  }
}

/// Clips a camera-frame triangle against the plane z = near (Sutherland–Hodgman) and draws the
/// one or two triangles that remain.
void clip_and_draw(const CameraIntrinsics& k, double near, const std::array<Eigen::Vector3d, 3>& p,
                   std::int32_t id, RenderedImage& out) {
  const int in_front = (p[0].z() >= near) + (p[1].z() >= near) + (p[2].z() >= near);
  if (in_front == 3) {
    draw_triangle(k, p, id, out);
    return;
  }
  if (in_front == 0) return;
  std::array<Eigen::Vector3d, 4> polygon;
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& a = p[i];
    const Eigen::Vector3d& b = p[(i + 1) % 3];
    const bool a_in = a.z() >= near;
    const bool b_in = b.z() >= near;
    if (a_in) polygon[n++] = a;
    if (a_in != b_in) {
      const double t = (near - a.z()) / (b.z() - a.z());
      polygon[n++] = a + t * (b - a);
    }
  }
  for (int i = 1; i + 1 < n; ++i)
    draw_triangle(k, {polygon[0], polygon[i], polygon[i + 1]}, id, out);
}

}  // namespace

MeshRasterizer::MeshRasterizer(double near_clip) : near_clip_(near_clip) {
  if (!std::isfinite(near_clip) || near_clip <= 0.0) {
    throw std::invalid_argument("near_clip: expected a positive finite distance in metres, got " +
                                std::to_string(near_clip));
  }
}

int MeshRasterizer::add_mesh(const Eigen::Ref<const Points>& vertices,
                             const Eigen::Ref<const Triangles>& triangles) {
  if (!vertices.allFinite()) throw std::invalid_argument("vertices: expected finite coordinates");
  if (triangles.size() > 0 &&
      (triangles.minCoeff() < 0 || triangles.maxCoeff() >= vertices.rows())) {
    throw std::invalid_argument("triangles: expected vertex indices in [0, " +
                                std::to_string(vertices.rows()) + ")");
  }
  meshes_.push_back({vertices, triangles});
  return static_cast<int>(meshes_.size()) - 1;
}

const MeshRasterizer::Mesh& MeshRasterizer::mesh_at(int handle) const {
  if (handle < 0 || handle >= num_meshes()) {
    throw std::invalid_argument("mesh: unknown mesh handle " + std::to_string(handle) + " (" +
                                std::to_string(num_meshes()) + " meshes registered)");
  }
  return meshes_[static_cast<std::size_t>(handle)];
}

Eigen::Index MeshRasterizer::num_vertices(int mesh) const { return mesh_at(mesh).vertices.rows(); }
Eigen::Index MeshRasterizer::num_triangles(int mesh) const {
  return mesh_at(mesh).triangles.rows();
}

RenderedImage MeshRasterizer::render(const CameraIntrinsics& intrinsics,
                                     const Eigen::Isometry3d& T_world_camera,
                                     const std::vector<MeshInstance>& instances) const {
  check_rigid_transform(T_world_camera, "T_world_camera");
  for (const MeshInstance& instance : instances) {
    mesh_at(instance.mesh);
    check_rigid_transform(instance.T_world_mesh, "T_world_mesh");
  }
  RenderedImage out{DepthImage::Zero(intrinsics.height, intrinsics.width),
                    IdImage::Constant(intrinsics.height, intrinsics.width, -1)};
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  Points in_camera;
  for (const MeshInstance& instance : instances) {
    const Mesh& mesh = mesh_at(instance.mesh);
    in_camera = transform_points(T_camera_world * instance.T_world_mesh, mesh.vertices);
    for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) {
      const std::array<Eigen::Vector3d, 3> p = {in_camera.row(mesh.triangles(t, 0)).transpose(),
                                                in_camera.row(mesh.triangles(t, 1)).transpose(),
                                                in_camera.row(mesh.triangles(t, 2)).transpose()};
      clip_and_draw(intrinsics, near_clip_, p, instance.id, out);
    }
  }
  return out;
}

}  // namespace cplace
