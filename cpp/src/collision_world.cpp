#include "cplace/collision_world.h"

#include <LinearMath/btConvexHullComputer.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <assimp/Importer.hpp>
#include <atomic>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

#include "cplace/pose.h"

namespace cplace {

namespace {

using Geometry = fcl::CollisionGeometry<double>;
using Mesh = fcl::BVHModel<fcl::OBBRSS<double>>;

void collect_vertices(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
                      const Eigen::Vector3d& scale, std::vector<double>& coords) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = T * mesh->mVertices[v];
      coords.push_back(p.x * scale.x());
      coords.push_back(p.y * scale.y());
      coords.push_back(p.z * scale.z());
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) {
    collect_vertices(scene, node->mChildren[c], T, scale, coords);
  }
}

/// The convex hull of a mesh file's vertices, grown by `padding` (each vertex moved along the mean
/// normal of its faces), as a triangle BVH.
CollisionGeometryPtr convex_hull_of_mesh(const std::string& path, const Eigen::Vector3d& scale,
                                         double padding) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_JoinIdenticalVertices);
  if (!scene || !scene->mRootNode) {
    throw std::invalid_argument("robot: cannot read collision mesh '" + path +
                                "': " + importer.GetErrorString());
  }
  std::vector<double> coords;
  collect_vertices(scene, scene->mRootNode, aiMatrix4x4(), scale, coords);
  if (coords.size() < 12) {
    throw std::invalid_argument("robot: collision mesh '" + path + "' has fewer than 4 vertices");
  }
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * sizeof(double), static_cast<int>(coords.size() / 3), 0.0, 0.0);
  std::vector<fcl::Vector3<double>> vertices;
  for (int i = 0; i < hull.vertices.size(); ++i) {
    vertices.emplace_back(hull.vertices[i].x(), hull.vertices[i].y(), hull.vertices[i].z());
  }
  std::vector<fcl::Triangle> triangles;
  for (int f = 0; f < hull.faces.size(); ++f) {
    const btConvexHullComputer::Edge* start = &hull.edges[hull.faces[f]];
    std::vector<int> face;
    const btConvexHullComputer::Edge* e = start;
    do {
      face.push_back(e->getTargetVertex());
      e = e->getNextEdgeOfFace();
    } while (e != start && face.size() < 10000);
    for (std::size_t k = 1; k + 1 < face.size(); ++k) {
      triangles.emplace_back(face[0], face[k], face[k + 1]);
    }
  }
  if (padding > 0.0) {
    std::vector<Eigen::Vector3d> normals(vertices.size(), Eigen::Vector3d::Zero());
    for (const auto& t : triangles) {
      const Eigen::Vector3d n =
          (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
      if (n.norm() < 1e-15) continue;
      for (int k = 0; k < 3; ++k) normals[t[k]] += n.normalized();
    }
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      if (normals[v].norm() > 1e-12) vertices[v] += padding * normals[v].normalized();
    }
  }
  auto model = std::make_shared<Mesh>();
  model->beginModel();
  model->addSubModel(vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

struct Part {
  CollisionGeometryPtr geometry;
  Eigen::Isometry3d T_body_part = Eigen::Isometry3d::Identity();
};

/// A rigid body: a link, a static box or the object; its parts and a bounding sphere.
struct Body {
  std::string name;
  int link = -1;  ///< robot link, -1 otherwise
  int arm = -1;   ///< arm that moves it, -1 when static
  std::vector<Part> parts;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< bounding sphere in the body frame
  double radius = 0.0;
};

void bound(Body& body) {
  // A sphere around the parts' own bounding spheres: centred at their mean centre.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : body.parts) {
    c += p.T_body_part * Eigen::Vector3d(p.geometry->aabb_center);
  }
  c /= std::max<std::size_t>(1, body.parts.size());
  double r = 0.0;
  for (const auto& p : body.parts) {
    const Eigen::Vector3d pc = p.T_body_part * Eigen::Vector3d(p.geometry->aabb_center);
    r = std::max(r, (pc - c).norm() + p.geometry->aabb_radius);
  }
  body.centre = c;
  body.radius = r;
}

bool parts_collide(const Body& a, const Eigen::Isometry3d& Ta, const Body& b,
                   const Eigen::Isometry3d& Tb) {
  fcl::CollisionRequest<double> request;
  for (const auto& pa : a.parts) {
    const fcl::Transform3<double> ta = Ta * pa.T_body_part;
    for (const auto& pb : b.parts) {
      fcl::CollisionResult<double> result;
      const fcl::Transform3<double> tb = Tb * pb.T_body_part;
      if (fcl::collide(pa.geometry.get(), ta, pb.geometry.get(), tb, request, result) > 0) {
        return true;
      }
    }
  }
  return false;
}

double parts_distance(const Body& a, const Eigen::Isometry3d& Ta, const Body& b,
                      const Eigen::Isometry3d& Tb) {
  double best = std::numeric_limits<double>::infinity();
  fcl::DistanceRequest<double> request;
  for (const auto& pa : a.parts) {
    const fcl::Transform3<double> ta = Ta * pa.T_body_part;
    for (const auto& pb : b.parts) {
      fcl::DistanceResult<double> result;
      const fcl::Transform3<double> tb = Tb * pb.T_body_part;
      fcl::distance(pa.geometry.get(), ta, pb.geometry.get(), tb, request, result);
      best = std::min(best, std::max(0.0, result.min_distance));
    }
  }
  return best;
}

}  // namespace

void Environment::add_box(const std::string& name, const Eigen::Isometry3d& pose,
                          const Eigen::Vector3d& size) {
  if (!size.allFinite() || (size.array() <= 0.0).any()) {
    throw std::invalid_argument("size: box '" + name + "' needs positive finite sides");
  }
  check_rigid_transform(pose, "pose");
  boxes.push_back({name, pose, size});
}

Environment Environment::table_with_opening(const Eigen::Isometry3d& T_world_table_top,
                                            const Eigen::Vector2d& table_size, double thickness,
                                            const Opening& opening, double wall_thickness) {
  check_rigid_transform(T_world_table_top, "T_world_table_top");
  opening.validate();
  if (!table_size.allFinite() || (table_size.array() <= 0.0).any()) {
    throw std::invalid_argument("table_size: sides must be positive and finite");
  }
  if (!(thickness > 0.0) || !std::isfinite(thickness)) {
    throw std::invalid_argument("thickness: must be positive and finite");
  }
  if (!(wall_thickness > 0.0) || !std::isfinite(wall_thickness)) {
    throw std::invalid_argument("wall_thickness: must be positive and finite");
  }
  if (!(opening.depth > 0.0)) throw std::invalid_argument("opening: depth must be positive");
  // The opening in table-top coordinates; its sides must be parallel to the table's.
  const Eigen::Isometry3d T_top_opening = T_world_table_top.inverse() * opening.T_world_opening;
  const Eigen::Matrix3d R = T_top_opening.linear();
  if (std::abs(std::abs(R(2, 2)) - 1.0) > 1e-6) {
    throw std::invalid_argument("opening: must lie in the table top (z along the table normal)");
  }
  if (std::abs(T_top_opening.translation().z()) > 1e-6) {
    throw std::invalid_argument("opening: its origin must lie on the table top surface");
  }
  // Axis-aligned extent of the hole in table-top coordinates.
  const Eigen::Vector2d c = T_top_opening.translation().head<2>();
  const Eigen::Vector2d hx = R.block<2, 1>(0, 0) * opening.size.x() / 2;
  const Eigen::Vector2d hy = R.block<2, 1>(0, 1) * opening.size.y() / 2;
  const Eigen::Vector2d half = hx.cwiseAbs() + hy.cwiseAbs();
  const Eigen::Vector2d lo = c - half, hi = c + half;
  const Eigen::Vector2d t = table_size / 2;
  if ((lo.array() <= -t.array()).any() || (hi.array() >= t.array()).any()) {
    throw std::invalid_argument("opening: must lie inside the table top");
  }
  Environment env;
  const auto add_top_box = [&](const std::string& name, const Eigen::Vector3d& lo3,
                               const Eigen::Vector3d& hi3) {
    Eigen::Isometry3d T = T_world_table_top;
    T.translate(0.5 * (lo3 + hi3));
    env.add_box(name, T, hi3 - lo3);
  };
  const double z0 = -thickness, z1 = 0.0;
  add_top_box("table_front", {hi.x(), -t.y(), z0}, {t.x(), t.y(), z1});
  add_top_box("table_back", {-t.x(), -t.y(), z0}, {lo.x(), t.y(), z1});
  add_top_box("table_left", {lo.x(), hi.y(), z0}, {hi.x(), t.y(), z1});
  add_top_box("table_right", {lo.x(), -t.y(), z0}, {hi.x(), lo.y(), z1});
  // Receptacle: walls in the opening frame, just outside the hole, from the table's underside down.
  const double d = opening.depth, w = wall_thickness;
  const Eigen::Vector2d s = opening.size / 2;
  const auto add_opening_box = [&](const std::string& name, const Eigen::Vector3d& lo3,
                                   const Eigen::Vector3d& hi3) {
    Eigen::Isometry3d T = opening.T_world_opening;
    T.translate(0.5 * (lo3 + hi3));
    env.add_box(name, T, hi3 - lo3);
  };
  if (d > thickness) {
    add_opening_box("receptacle_px", {s.x(), -s.y() - w, -d}, {s.x() + w, s.y() + w, -thickness});
    add_opening_box("receptacle_nx", {-s.x() - w, -s.y() - w, -d}, {-s.x(), s.y() + w, -thickness});
    add_opening_box("receptacle_py", {-s.x(), s.y(), -d}, {s.x(), s.y() + w, -thickness});
    add_opening_box("receptacle_ny", {-s.x(), -s.y() - w, -d}, {s.x(), -s.y(), -thickness});
  }
  add_opening_box("receptacle_floor", {-s.x() - w, -s.y() - w, -d - w}, {s.x() + w, s.y() + w, -d});
  return env;
}

Environment Environment::table(const Eigen::Isometry3d& T_world_table_top,
                               const Eigen::Vector2d& table_size, double thickness) {
  check_rigid_transform(T_world_table_top, "T_world_table_top");
  if (!table_size.allFinite() || (table_size.array() <= 0.0).any()) {
    throw std::invalid_argument("table_size: sides must be positive and finite");
  }
  if (!(thickness > 0.0) || !std::isfinite(thickness)) {
    throw std::invalid_argument("thickness: must be positive and finite");
  }
  Environment env;
  Eigen::Isometry3d T = T_world_table_top;
  T.translate(Eigen::Vector3d(0.0, 0.0, -0.5 * thickness));
  env.add_box("table", T, Eigen::Vector3d(table_size.x(), table_size.y(), thickness));
  return env;
}

std::string Environment::digest() const {
  std::ostringstream out;
  out << std::setprecision(17);
  for (const auto& b : boxes) {
    out << b.name << ' ' << b.size.transpose() << ' ';
    for (int i = 0; i < 12; ++i) out << b.pose.matrix()(i % 3, i / 3) << ' ';
    out << '\n';
  }
  return out.str();
}

CollisionGeometryPtr box_geometry(const Eigen::Vector3d& size) {
  if (!size.allFinite() || (size.array() <= 0.0).any()) {
    throw std::invalid_argument("size: box sides must be positive and finite");
  }
  auto box = std::make_shared<fcl::Box<double>>(size.x(), size.y(), size.z());
  box->computeLocalAABB();
  return box;
}

void CollisionWorldParams::validate() const {
  if (acm_samples < 0) throw std::invalid_argument("acm_samples must be non-negative");
  if (!(mesh_padding >= 0.0) || !std::isfinite(mesh_padding) || mesh_padding > 0.05) {
    throw std::invalid_argument("mesh_padding must be within [0, 0.05] metres");
  }
}

struct CollisionWorld::Impl {
  RobotModel robot;
  Environment environment;
  CollisionWorldParams params;
  std::vector<Body> robot_bodies;  ///< links with geometry
  std::vector<Body> env_bodies;
  std::vector<std::pair<int, int>> self_pairs;  ///< checked robot body pairs
  std::vector<std::pair<int, int>> allowed_pairs;
  std::vector<std::vector<bool>> gripper;  ///< [arm][robot body]: a gripper link of that arm
  /// [arm]: the robot bodies that move rigidly with the arm's tip, and their pose in the tip frame.
  std::vector<std::vector<std::pair<int, Eigen::Isometry3d>>> tip_bodies;
  std::vector<std::vector<bool>> rigid_with_tip;  // [arm][body]: one of tip_bodies[arm]
  mutable std::atomic<std::uint64_t> checks{0};

  Impl(const RobotModel& r, const Environment& e, const CollisionWorldParams& p)
      : robot(r), environment(e), params(p) {}

  struct Posed {
    const Body* body;
    Eigen::Isometry3d T;
    int arm;  ///< arm that moves it (-1 static)
  };

  bool spheres_overlap(const Body& a, const Eigen::Isometry3d& Ta, const Body& b,
                       const Eigen::Isometry3d& Tb, double margin = 0.0) const {
    const double r = a.radius + b.radius + margin;
    return ((Ta * a.centre) - (Tb * b.centre)).squaredNorm() <= r * r;
  }

  /// Whether robot body k may touch the object: a gripper link of its carrier, or of an arm about
  /// to grasp it.
  bool contact_allowed(const ObjectState& object, std::size_t k) const {
    for (int arm = 0; arm < robot.num_arms(); ++arm) {
      const bool contact = arm == object.attached_arm || (object.gripper_contact_arms >> arm) & 1u;
      if (contact && gripper[arm][k]) return true;
    }
    return false;
  }

  /// Visits every checked pair that a moving arm affects; `visit` returns true to stop.
  template <typename Visit>
  void for_each_pair(const std::vector<Eigen::Isometry3d>& links, const ObjectState& object,
                     int moving_arm, const Body* object_body, Visit visit) const {
    const auto moves = [&](int arm) { return moving_arm < 0 || arm == moving_arm; };
    for (const auto& [i, j] : self_pairs) {
      const Body& a = robot_bodies[i];
      const Body& b = robot_bodies[j];
      if (!moves(a.arm) && !moves(b.arm)) continue;
      if (visit(a, links[a.link], b, links[b.link])) return;
    }
    for (const Body& a : robot_bodies) {
      if (a.arm < 0 || !moves(a.arm)) continue;
      for (const Body& e : env_bodies) {
        if (visit(a, links[a.link], e, Eigen::Isometry3d::Identity())) return;
      }
    }
    if (!object_body) return;
    const int carrier = object.attached_arm;
    Eigen::Isometry3d T_object = object.pose;
    if (carrier >= 0) {
      const ArmInfo& info = robot.arm(carrier);
      T_object = links[robot.link_index(info.spec.tip_link)] * object.pose;
    }
    const bool object_moves = carrier >= 0 && moves(carrier);
    for (std::size_t k = 0; k < robot_bodies.size(); ++k) {
      const Body& a = robot_bodies[k];
      if (!object_moves && !(a.arm >= 0 && moves(a.arm))) continue;
      if (contact_allowed(object, k)) continue;
      if (object.carrier_pairs_free && carrier >= 0 && rigid_with_tip[carrier][k]) continue;
      if (visit(a, links[a.link], *object_body, T_object)) return;
    }
    if (object.check_environment && object_moves) {
      for (const Body& e : env_bodies) {
        if (visit(*object_body, T_object, e, Eigen::Isometry3d::Identity())) return;
      }
    }
  }
};

CollisionWorld::CollisionWorld(const RobotModel& robot, const Environment& environment,
                               const CollisionWorldParams& params)
    : impl_(std::make_unique<Impl>(robot, environment, params)) {
  params.validate();
  std::map<std::string, CollisionGeometryPtr> hulls;
  std::vector<int> body_of_link(robot.link_names().size(), -1);
  for (std::size_t l = 0; l < robot.link_names().size(); ++l) {
    const auto& shapes = robot.collision_shapes(static_cast<int>(l));
    if (shapes.empty()) continue;
    Body body;
    body.name = "link:" + robot.link_names()[l];
    body.link = static_cast<int>(l);
    body.arm = robot.arm_of_link(static_cast<int>(l));
    for (const auto& s : shapes) {
      Part part;
      part.T_body_part = s.T_link_shape;
      switch (s.type) {
        case RobotModel::CollisionShape::Type::kBox:
          part.geometry = std::make_shared<fcl::Box<double>>(s.size.x(), s.size.y(), s.size.z());
          break;
        case RobotModel::CollisionShape::Type::kCylinder:
          part.geometry = std::make_shared<fcl::Cylinder<double>>(s.size.x(), s.size.y());
          break;
        case RobotModel::CollisionShape::Type::kSphere:
          part.geometry = std::make_shared<fcl::Sphere<double>>(s.size.x());
          break;
        case RobotModel::CollisionShape::Type::kMesh: {
          std::ostringstream key;
          key << s.mesh_path << ' ' << s.scale.transpose();
          auto& hull = hulls[key.str()];
          if (!hull) hull = convex_hull_of_mesh(s.mesh_path, s.scale, params.mesh_padding);
          part.geometry = hull;
          break;
        }
      }
      part.geometry->computeLocalAABB();
      body.parts.push_back(part);
    }
    bound(body);
    body_of_link[l] = static_cast<int>(impl_->robot_bodies.size());
    impl_->robot_bodies.push_back(std::move(body));
  }
  for (const auto& box : environment.boxes) {
    Body body;
    body.name = "env:" + box.name;
    Part part;
    part.geometry = box_geometry(box.size);
    part.T_body_part = box.pose;
    body.parts.push_back(part);
    bound(body);
    impl_->env_bodies.push_back(std::move(body));
  }
  const int n = static_cast<int>(impl_->robot_bodies.size());
  impl_->gripper.assign(robot.num_arms(), std::vector<bool>(n, false));
  for (int a = 0; a < robot.num_arms(); ++a) {
    for (const auto& name : robot.arm(a).contact_links) {
      const int l = robot.link_index(name);
      if (l >= 0 && body_of_link[l] >= 0) impl_->gripper[a][body_of_link[l]] = true;
    }
  }
  // Bodies rigid with an arm's tip: the same pose in the tip frame at the arm's lower limits, its
  // upper limits and their midpoint (any joint between them moves them apart at one of these).
  impl_->tip_bodies.resize(robot.num_arms());
  impl_->rigid_with_tip.assign(robot.num_arms(), std::vector<bool>(n, false));
  {
    std::vector<std::vector<Eigen::Isometry3d>> poses(3);
    for (int k = 0; k < 3; ++k) {
      std::vector<Eigen::VectorXd> q;
      for (int a = 0; a < robot.num_arms(); ++a) {
        const ArmInfo& info = robot.arm(a);
        q.push_back(k == 0 ? info.lower : k == 1 ? info.upper : 0.5 * (info.lower + info.upper));
      }
      robot.link_poses(q, poses[k]);
    }
    for (int a = 0; a < robot.num_arms(); ++a) {
      const int tip = robot.link_index(robot.arm(a).spec.tip_link);
      for (int b = 0; b < n; ++b) {
        const Body& body = impl_->robot_bodies[b];
        if (body.arm != a) continue;
        const Eigen::Isometry3d T = poses[0][tip].inverse() * poses[0][body.link];
        bool rigid = true;
        for (int k = 1; k < 3; ++k) {
          rigid = rigid && (poses[k][tip].inverse() * poses[k][body.link]).isApprox(T, 1e-9);
        }
        if (rigid) {
          impl_->tip_bodies[a].emplace_back(b, T);
          impl_->rigid_with_tip[a][b] = true;
        }
      }
    }
  }
  // Adjacent bodies: one is the nearest ancestor with geometry of the other.
  const auto geometric_parent = [&](int link) {
    for (int p = robot.parent_link(link); p >= 0; p = robot.parent_link(p)) {
      if (body_of_link[p] >= 0) return body_of_link[p];
    }
    return -1;
  };
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const Body& a = impl_->robot_bodies[i];
      const Body& b = impl_->robot_bodies[j];
      if (a.arm < 0 && b.arm < 0) continue;  // both fixed: never move relative to each other
      if (geometric_parent(a.link) == j || geometric_parent(b.link) == i) {
        impl_->allowed_pairs.emplace_back(i, j);
        continue;
      }
      candidates.emplace_back(i, j);
    }
  }
  // Sampling: pairs never (or always) in collision over random configurations of both arms.
  std::vector<int> hits(candidates.size(), 0);
  std::mt19937_64 rng(params.seed);
  std::vector<Eigen::Isometry3d> links;
  std::vector<Eigen::VectorXd> q(robot.num_arms());
  for (int s = 0; s < params.acm_samples; ++s) {
    for (int a = 0; a < robot.num_arms(); ++a) {
      const ArmInfo& info = robot.arm(a);
      q[a].resize(info.dof());
      for (int j = 0; j < info.dof(); ++j) {
        q[a][j] = std::uniform_real_distribution<double>(info.lower[j], info.upper[j])(rng);
      }
    }
    robot.link_poses(q, links);
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const Body& a = impl_->robot_bodies[candidates[c].first];
      const Body& b = impl_->robot_bodies[candidates[c].second];
      if (!params.sample_pairs_between_arms && a.arm != b.arm) continue;
      const Eigen::Isometry3d& Ta = links[a.link];
      const Eigen::Isometry3d& Tb = links[b.link];
      if (impl_->spheres_overlap(a, Ta, b, Tb) && parts_collide(a, Ta, b, Tb)) ++hits[c];
    }
  }
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Body& a = impl_->robot_bodies[candidates[c].first];
    const Body& b = impl_->robot_bodies[candidates[c].second];
    const bool sampled =
        params.acm_samples > 0 && (params.sample_pairs_between_arms || a.arm == b.arm);
    if (sampled && (hits[c] == 0 || hits[c] == params.acm_samples)) {
      impl_->allowed_pairs.push_back(candidates[c]);
    } else {
      impl_->self_pairs.push_back(candidates[c]);
    }
  }
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

const RobotModel& CollisionWorld::robot() const { return impl_->robot; }
const Environment& CollisionWorld::environment() const { return impl_->environment; }
const CollisionWorldParams& CollisionWorld::params() const { return impl_->params; }
std::uint64_t CollisionWorld::collision_checks() const { return impl_->checks.load(); }

namespace {

Body object_body(const ObjectState& object) {
  Body body;
  body.name = "object";
  Part part;
  part.geometry = object.geometry;
  body.parts.push_back(part);
  bound(body);
  return body;
}

}  // namespace

bool CollisionWorld::in_collision(const std::vector<Eigen::VectorXd>& q, const ObjectState& object,
                                  int moving_arm) const {
  thread_local std::vector<Eigen::Isometry3d> links;
  impl_->robot.link_poses(q, links);
  Body obj;
  if (object.geometry) obj = object_body(object);
  bool hit = false;
  std::uint64_t checks = 0;
  impl_->for_each_pair(
      links, object, moving_arm, object.geometry ? &obj : nullptr,
      [&](const Body& a, const Eigen::Isometry3d& Ta, const Body& b, const Eigen::Isometry3d& Tb) {
        if (!impl_->spheres_overlap(a, Ta, b, Tb)) return false;
        ++checks;
        hit = parts_collide(a, Ta, b, Tb);
        return hit;
      });
  impl_->checks += checks;
  return hit;
}

bool CollisionWorld::tip_in_collision(int arm, const Eigen::Isometry3d& T_world_tip,
                                      const ObjectState& object) const {
  if (arm < 0 || arm >= impl_->robot.num_arms()) {
    throw std::invalid_argument("arm: index " + std::to_string(arm) + " out of range");
  }
  std::uint64_t checks = 0;
  const auto hits_environment = [&](const Body& a, const Eigen::Isometry3d& Ta) {
    for (const Body& e : impl_->env_bodies) {
      if (!impl_->spheres_overlap(a, Ta, e, Eigen::Isometry3d::Identity())) continue;
      ++checks;
      if (parts_collide(a, Ta, e, Eigen::Isometry3d::Identity())) return true;
    }
    return false;
  };
  bool hit = false;
  for (const auto& [b, T_tip_body] : impl_->tip_bodies[arm]) {
    hit = hits_environment(impl_->robot_bodies[b], T_world_tip * T_tip_body);
    if (hit) break;
  }
  if (!hit && object.geometry && object.attached_arm == arm && object.check_environment) {
    hit = hits_environment(object_body(object), T_world_tip * object.pose);
  }
  impl_->checks += checks;
  return hit;
}

bool CollisionWorld::tips_collide(int a, const Eigen::Isometry3d& T_world_tip_a, int b,
                                  const Eigen::Isometry3d& T_world_tip_b) const {
  const int arms = impl_->robot.num_arms();
  for (const auto& [arm, name] : {std::pair{a, "a"}, std::pair{b, "b"}}) {
    if (arm < 0 || arm >= arms) {
      throw std::invalid_argument(std::string("tips_collide: arm ") + name + " index " +
                                  std::to_string(arm) + " out of range");
    }
  }
  if (a == b) throw std::invalid_argument("tips_collide: arms a and b must differ");
  // Each body rigid with a tip, at its pose in the world (the others: none).
  std::vector<std::optional<Eigen::Isometry3d>> posed(impl_->robot_bodies.size());
  for (const auto& [arm, T_world_tip] :
       {std::pair{a, &T_world_tip_a}, std::pair{b, &T_world_tip_b}}) {
    for (const auto& [body, T_tip_body] : impl_->tip_bodies[arm]) {
      posed[body] = *T_world_tip * T_tip_body;
    }
  }
  std::uint64_t checks = 0;
  bool hit = false;
  for (const auto& [i, j] : impl_->self_pairs) {
    const Body& bi = impl_->robot_bodies[i];
    const Body& bj = impl_->robot_bodies[j];
    if (!posed[i] || !posed[j] || bi.arm == bj.arm) continue;
    if (!impl_->spheres_overlap(bi, *posed[i], bj, *posed[j])) continue;
    ++checks;
    if ((hit = parts_collide(bi, *posed[i], bj, *posed[j]))) break;
  }
  impl_->checks += checks;
  return hit;
}

bool CollisionWorld::collides_with_carrier(const ObjectState& object) const {
  const int carrier = object.attached_arm;
  if (!object.geometry || carrier < 0) return false;
  if (carrier >= impl_->robot.num_arms()) {
    throw std::invalid_argument("object.attached_arm: index " + std::to_string(carrier) +
                                " out of range");
  }
  const Body obj = object_body(object);
  std::uint64_t checks = 0;
  bool hit = false;
  // In the tip's frame: the bodies at their fixed offsets, the object at its grasp.
  for (const auto& [b, T_tip_body] : impl_->tip_bodies[carrier]) {
    if (impl_->contact_allowed(object, static_cast<std::size_t>(b))) continue;
    const Body& body = impl_->robot_bodies[b];
    if (!impl_->spheres_overlap(body, T_tip_body, obj, object.pose)) continue;
    ++checks;
    if ((hit = parts_collide(body, T_tip_body, obj, object.pose))) break;
  }
  impl_->checks += checks;
  return hit;
}

std::vector<BodyPair> CollisionWorld::colliding_pairs(const std::vector<Eigen::VectorXd>& q,
                                                      const ObjectState& object) const {
  std::vector<Eigen::Isometry3d> links;
  impl_->robot.link_poses(q, links);
  Body obj;
  if (object.geometry) obj = object_body(object);
  std::vector<BodyPair> pairs;
  impl_->for_each_pair(
      links, object, -1, object.geometry ? &obj : nullptr,
      [&](const Body& a, const Eigen::Isometry3d& Ta, const Body& b, const Eigen::Isometry3d& Tb) {
        if (impl_->spheres_overlap(a, Ta, b, Tb) && parts_collide(a, Ta, b, Tb)) {
          pairs.emplace_back(a.name, b.name);
        }
        return false;
      });
  return pairs;
}

double CollisionWorld::min_distance(const std::vector<Eigen::VectorXd>& q,
                                    const ObjectState& object) const {
  std::vector<Eigen::Isometry3d> links;
  impl_->robot.link_poses(q, links);
  Body obj;
  if (object.geometry) obj = object_body(object);
  double best = std::numeric_limits<double>::infinity();
  impl_->for_each_pair(
      links, object, -1, object.geometry ? &obj : nullptr,
      [&](const Body& a, const Eigen::Isometry3d& Ta, const Body& b, const Eigen::Isometry3d& Tb) {
        // Spheres farther apart than the best distance so far cannot beat it.
        const double gap = ((Ta * a.centre) - (Tb * b.centre)).norm() - a.radius - b.radius;
        if (gap >= best) return false;
        if (parts_collide(a, Ta, b, Tb)) {
          best = 0.0;
          return true;
        }
        best = std::min(best, parts_distance(a, Ta, b, Tb));
        return false;
      });
  return best;
}

std::vector<BodyPair> CollisionWorld::checked_link_pairs() const {
  std::vector<BodyPair> out;
  for (const auto& [i, j] : impl_->self_pairs) {
    out.emplace_back(impl_->robot.link_names()[impl_->robot_bodies[i].link],
                     impl_->robot.link_names()[impl_->robot_bodies[j].link]);
  }
  return out;
}

std::vector<BodyPair> CollisionWorld::allowed_link_pairs() const {
  std::vector<BodyPair> out;
  for (const auto& [i, j] : impl_->allowed_pairs) {
    out.emplace_back(impl_->robot.link_names()[impl_->robot_bodies[i].link],
                     impl_->robot.link_names()[impl_->robot_bodies[j].link]);
  }
  return out;
}

std::vector<std::string> CollisionWorld::collision_links() const {
  std::vector<std::string> out;
  for (const auto& b : impl_->robot_bodies) out.push_back(impl_->robot.link_names()[b.link]);
  return out;
}

std::string CollisionWorld::digest() const {
  std::ostringstream out;
  out << std::setprecision(17) << impl_->robot.geometry_digest() << '\n';
  for (int i = 0; i < 16; ++i) out << impl_->robot.T_world_root().matrix()(i % 4, i / 4) << ' ';
  for (int a = 0; a < impl_->robot.num_arms(); ++a) {
    const ArmInfo& info = impl_->robot.arm(a);
    out << '\n'
        << info.spec.name << ' ' << info.spec.base_link << ' ' << info.spec.tip_link << ' '
        << info.spec.home.transpose();
  }
  out << '\n' << impl_->environment.digest();
  out << impl_->params.acm_samples << ' ' << impl_->params.seed << ' '
      << impl_->params.sample_pairs_between_arms << ' ' << impl_->params.mesh_padding << '\n';
  return out.str();
}

}  // namespace cplace
