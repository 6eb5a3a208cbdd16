#pragma once
// A small ray-caster for tests and benchmarks: noise-free depth and target masks of boxes and
// cylinders standing on a table plane, with exact inside tests and signed distances for checking
// geometric properties. Header-only; independent of the simulation.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "cplace/camera.h"
#include "cplace/types.h"

namespace cplace::testing {

/// A solid box or a solid cylinder (axis along its frame's z), placed by T_world_shape.
struct Shape {
  enum class Kind { kBox, kCylinder };
  Kind kind = Kind::kBox;
  Eigen::Isometry3d T_world_shape = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.05);  ///< box: half sides
  double radius = 0.05;                                            ///< cylinder
  double half_height = 0.05;                                       ///< cylinder

  static Shape box(const Eigen::Vector3d& size,
                   const Eigen::Isometry3d& T_world_shape = Eigen::Isometry3d::Identity()) {
    Shape s;
    s.kind = Kind::kBox;
    s.half_extents = 0.5 * size;
    s.T_world_shape = T_world_shape;
    return s;
  }
  static Shape cylinder(double diameter, double height,
                        const Eigen::Isometry3d& T_world_shape = Eigen::Isometry3d::Identity()) {
    Shape s;
    s.kind = Kind::kCylinder;
    s.radius = 0.5 * diameter;
    s.half_height = 0.5 * height;
    s.T_world_shape = T_world_shape;
    return s;
  }
  /// A shape of the given size resting on the table at (x, y), rotated by `yaw` about world z.
  static Shape standing(Shape shape, double table_height, double x, double y, double yaw) {
    const double half = shape.kind == Kind::kBox ? shape.half_extents.z() : shape.half_height;
    shape.T_world_shape = Eigen::Translation3d(x, y, table_height + half) *
                          Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    return shape;
  }

  /// Half sides of the shape's own bounding box.
  Eigen::Vector3d local_half_box() const {
    return kind == Kind::kBox ? half_extents : Eigen::Vector3d(radius, radius, half_height);
  }

  /// Signed distance (negative inside) of a world point.
  double signed_distance(const Eigen::Vector3d& world) const {
    const Eigen::Vector3d p = T_world_shape.inverse() * world;
    Eigen::Vector2d q;
    Eigen::Vector3d d;
    switch (kind) {
      case Kind::kBox:
        d = p.cwiseAbs() - half_extents;
        return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
      case Kind::kCylinder:
        q = Eigen::Vector2d(p.head<2>().norm() - radius, std::abs(p.z()) - half_height);
        return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    return 0.0;
  }
  bool contains(const Eigen::Vector3d& world) const { return signed_distance(world) <= 0.0; }

  /// Distance along the ray origin + t·direction (world) to the first hit with t > 0, or +inf.
  double intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
    const Eigen::Isometry3d inverse = T_world_shape.inverse();
    const Eigen::Vector3d o = inverse * origin;
    const Eigen::Vector3d v = inverse.linear() * direction;
    const double inf = std::numeric_limits<double>::infinity();
    double t_near = -inf;
    double t_far = inf;
    auto slab = [&](double oi, double vi, double half) {
      if (std::abs(vi) < 1e-15) return std::abs(oi) <= half;
      double a = (-half - oi) / vi;
      double b = (half - oi) / vi;
      if (a > b) std::swap(a, b);
      t_near = std::max(t_near, a);
      t_far = std::min(t_far, b);
      return true;
    };
    if (kind == Kind::kBox) {
      for (int i = 0; i < 3; ++i) {
        if (!slab(o(i), v(i), half_extents(i))) return inf;
      }
    } else {
      if (!slab(o.z(), v.z(), half_height)) return inf;
      const double a = v.x() * v.x() + v.y() * v.y();
      const double b = o.x() * v.x() + o.y() * v.y();
      const double c = o.x() * o.x() + o.y() * o.y() - radius * radius;
      if (a < 1e-15) {
        if (c > 0.0) return inf;
      } else {
        const double disc = b * b - a * c;
        if (disc < 0.0) return inf;
        const double root = std::sqrt(disc);
        t_near = std::max(t_near, (-b - root) / a);
        t_far = std::min(t_far, (-b + root) / a);
      }
    }
    if (t_near > t_far || t_far <= 0.0) return inf;
    return t_near > 0.0 ? t_near : inf;  // origins inside the shape see nothing of it
  }
};

/// What a camera sees of a scene: depth (0 = no return) and the target's mask.
struct RenderedView {
  DepthImage depth;
  MaskImage mask;
};

/// Shapes on an infinite table plane z = table_height; shape 0 is the target.
struct Scene {
  double table_height = 0.0;
  std::vector<Shape> shapes;

  RenderedView render(const CameraIntrinsics& k, const Eigen::Isometry3d& T_world_camera) const {
    RenderedView view{DepthImage::Zero(k.height, k.width), MaskImage::Zero(k.height, k.width)};
    const Eigen::Vector3d origin = T_world_camera.translation();
    for (int r = 0; r < k.height; ++r) {
      for (int c = 0; c < k.width; ++c) {
        const Eigen::Vector3d ray_camera = k.ray(c, r);  // z = 1: t is the depth
        const Eigen::Vector3d direction = T_world_camera.linear() * ray_camera;
        double best = std::numeric_limits<double>::infinity();
        int hit = -1;
        if (direction.z() < -1e-12 && origin.z() > table_height) {
          best = (table_height - origin.z()) / direction.z();
        }
        for (std::size_t s = 0; s < shapes.size(); ++s) {
          const double t = shapes[s].intersect(origin, direction);
          if (t < best) {
            best = t;
            hit = static_cast<int>(s);
          }
        }
        if (std::isfinite(best)) view.depth(r, c) = static_cast<float>(best);
        view.mask(r, c) = hit == 0 ? 1 : 0;
      }
    }
    return view;
  }
};

/// A camera at `eye` looking at `target`, with world z up (OpenCV axes: x right, y down).
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = (target - eye).normalized();
  Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
  if (right.norm() < 1e-9) right = Eigen::Vector3d::UnitX();
  right.normalize();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = right;
  T.linear().col(1) = down;
  T.linear().col(2) = forward;
  T.translation() = eye;
  return T;
}

/// A camera `distance` from `target`, at azimuth `azimuth` about world z and `elevation` above the
/// horizontal (radians), looking at the target.
inline Eigen::Isometry3d orbit_camera(const Eigen::Vector3d& target, double distance,
                                      double azimuth, double elevation) {
  const Eigen::Vector3d eye =
      target + distance * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                          std::cos(elevation) * std::sin(azimuth),
                                          std::sin(elevation));
  return look_at(eye, target);
}

/// Points of the shape: `count` uniform samples of its interior (rejection in its bounding box).
inline std::vector<Eigen::Vector3d> interior_samples(const Shape& shape, int count,
                                                     std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Vector3d half = shape.local_half_box();
  std::vector<Eigen::Vector3d> samples;
  while (static_cast<int>(samples.size()) < count) {
    const Eigen::Vector3d local(unit(rng) * half.x(), unit(rng) * half.y(), unit(rng) * half.z());
    const Eigen::Vector3d world = shape.T_world_shape * local;
    if (shape.contains(world)) samples.push_back(world);
  }
  return samples;
}

/// Points on the shape's surface: hits of rays from random directions aimed at random points of
/// its interior.
inline std::vector<Eigen::Vector3d> surface_samples(const Shape& shape, int count,
                                                    std::mt19937& rng) {
  std::normal_distribution<double> normal;
  const std::vector<Eigen::Vector3d> aims = interior_samples(shape, count, rng);
  std::vector<Eigen::Vector3d> samples;
  for (const Eigen::Vector3d& aim : aims) {
    const Eigen::Vector3d direction =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d origin = aim - direction;  // 1 m away: outside any test shape
    const double t = shape.intersect(origin, direction);
    if (std::isfinite(t)) samples.push_back(origin + t * direction);
  }
  return samples;
}

}  // namespace cplace::testing
