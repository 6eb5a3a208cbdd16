#include "cplace/robot_model.h"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>

#include "digest.h"

namespace cplace {

namespace {

constexpr double kLimitTolerance = 1e-9;

Eigen::Isometry3d to_eigen(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return T;
}

std::string resolve_mesh_path(const std::string& filename, const std::filesystem::path& urdf_dir) {
  std::string name = filename;
  const std::string file_prefix = "file://";
  if (name.rfind(file_prefix, 0) == 0) name = name.substr(file_prefix.size());
  if (name.rfind("package://", 0) == 0) {
    throw std::invalid_argument("urdf_path: mesh '" + filename +
                                "' uses package://, which needs ROS; give a file path instead");
  }
  std::filesystem::path p(name);
  if (p.is_relative()) p = urdf_dir / p;
  return p.lexically_normal().string();
}

}  // namespace

/// One link of the tree, with the joint that connects it to its parent.
struct LinkNode {
  std::string name;
  int parent = -1;
  Eigen::Isometry3d T_parent_joint = Eigen::Isometry3d::Identity();
  enum class Motion { kFixed, kRevolute, kPrismatic } motion = Motion::kFixed;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  int arm = -1;        ///< arm whose joint this is (moving joints of a chain only)
  int arm_joint = -1;  ///< index of the joint within the arm
  int moved_by = -1;   ///< arm whose joints move this link
  /// The value of a moving joint that belongs to no arm (a gripper's fingers): see from_urdf.
  double passive_value = 0.0;
  double passive_upper = 0.0;  ///< that joint's upper limit
  std::vector<RobotModel::CollisionShape> shapes;
};

struct ArmChain {
  ArmInfo info;
  int tip_link = -1;
  Eigen::Isometry3d T_root_base = Eigen::Isometry3d::Identity();  ///< base link in the root frame
  std::vector<bool> revolute;                                     ///< per moving joint
  std::vector<int> path;  ///< links from the base (exclusive) to the tip (inclusive)
};

struct RobotModel::Impl {
  std::string urdf_path;
  std::string urdf_text;
  std::filesystem::path urdf_dir;
  mutable std::once_flag digest_once;
  mutable std::string geometry_digest;  ///< see RobotModel::geometry_digest, made on first use
  Eigen::Isometry3d T_world_root = Eigen::Isometry3d::Identity();
  std::vector<LinkNode> links;
  std::vector<std::string> link_names;
  std::map<std::string, int> link_index;
  std::vector<ArmChain> arms;
  mutable std::atomic<std::uint64_t> ik_calls{0};
};

namespace {

/// World pose of the arm's tip and the 6×n geometric Jacobian (linear rows first) at q.
Eigen::Isometry3d tip_and_jacobian(const RobotModel::Impl& impl, const ArmChain& arm,
                                   const Eigen::VectorXd& q,
                                   Eigen::Matrix<double, 6, Eigen::Dynamic>& J) {
  const int dof = arm.info.dof();
  J.setZero(6, dof);
  std::vector<Eigen::Vector3d> axes(dof), origins(dof);
  std::vector<bool> revolute(dof, true);
  Eigen::Isometry3d T = impl.T_world_root * arm.T_root_base;
  for (int l : arm.path) {
    const LinkNode& node = impl.links[l];
    T = T * node.T_parent_joint;
    if (node.arm >= 0 && node.motion != LinkNode::Motion::kFixed &&
        static_cast<std::size_t>(node.arm) < impl.arms.size() && &impl.arms[node.arm] == &arm) {
      const int j = node.arm_joint;
      axes[j] = T.linear() * node.axis;
      origins[j] = T.translation();
      revolute[j] = node.motion == LinkNode::Motion::kRevolute;
      if (revolute[j]) {
        T.rotate(Eigen::AngleAxisd(q[j], node.axis));
      } else {
        T.translate(q[j] * node.axis);
      }
    }
  }
  for (int j = 0; j < dof; ++j) {
    if (revolute[j]) {
      J.block<3, 1>(0, j) = axes[j].cross(T.translation() - origins[j]);
      J.block<3, 1>(3, j) = axes[j];
    } else {
      J.block<3, 1>(0, j) = axes[j];
    }
  }
  return T;
}

/// Damped least squares (Levenberg–Marquardt) from q0 towards the goal, clamped to the limits.
Eigen::VectorXd solve_ik(const RobotModel::Impl& impl, const ArmChain& arm,
                         const Eigen::Isometry3d& goal, const Eigen::VectorXd& q0,
                         const IkParams& params) {
  Eigen::VectorXd q = q0;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  double lambda = 1e-2;
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < params.max_iterations; ++it) {
    const Eigen::Isometry3d T = tip_and_jacobian(impl, arm, q, J);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = goal.translation() - T.translation();
    const Eigen::AngleAxisd r(goal.linear() * T.linear().transpose());
    e.tail<3>() = r.angle() * r.axis();
    if (e.head<3>().norm() < 0.1 * params.position_tolerance &&
        e.tail<3>().norm() < 0.1 * params.orientation_tolerance) {
      break;
    }
    const double error = e.squaredNorm();
    lambda = error < previous ? std::max(1e-6, lambda * 0.5) : std::min(1.0, lambda * 4.0);
    previous = std::min(previous, error);
    const Eigen::Matrix<double, 6, 6> A =
        J * J.transpose() + lambda * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
    const double step = dq.cwiseAbs().maxCoeff();
    if (step > 0.5) dq *= 0.5 / step;
    q = (q + dq).cwiseMax(arm.info.lower).cwiseMin(arm.info.upper);
  }
  return q;
}

}  // namespace

void IkParams::validate() const {
  if (max_attempts < 1) throw std::invalid_argument("max_attempts must be at least 1");
  if (max_solutions < 1) throw std::invalid_argument("max_solutions must be at least 1");
  if (!(min_solution_distance >= 0.0) || !std::isfinite(min_solution_distance)) {
    throw std::invalid_argument("min_solution_distance must be finite and non-negative");
  }
  if (!(position_tolerance > 0.0) || !std::isfinite(position_tolerance)) {
    throw std::invalid_argument("position_tolerance must be finite and positive");
  }
  if (!(orientation_tolerance > 0.0) || !std::isfinite(orientation_tolerance)) {
    throw std::invalid_argument("orientation_tolerance must be finite and positive");
  }
  if (max_iterations < 1) throw std::invalid_argument("max_iterations must be at least 1");
}

std::string RobotModel::arms_path(const std::string& urdf_path) {
  return std::filesystem::path(urdf_path).replace_extension(".arms").string();
}

std::vector<ArmSpec> RobotModel::arms_from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("arms: cannot read the robot description '" + path + "'");
  std::vector<ArmSpec> arms;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto where = [&] { return "arms: " + path + ":" + std::to_string(number) + ": "; };
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string key;
    if (!(words >> key)) continue;
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    if (key == "arm") {
      if (values.size() != 1) throw std::invalid_argument(where() + "expected 'arm NAME'");
      arms.push_back(ArmSpec{});
      arms.back().name = values[0];
      continue;
    }
    if (arms.empty()) throw std::invalid_argument(where() + "'" + key + "' before any 'arm'");
    ArmSpec& arm = arms.back();
    const auto single = [&]() -> const std::string& {
      if (values.size() != 1) throw std::invalid_argument(where() + "expected '" + key + " NAME'");
      return values[0];
    };
    if (key == "base_link") {
      arm.base_link = single();
    } else if (key == "tip_link") {
      arm.tip_link = single();
    } else if (key == "gripper") {
      arm.gripper = single();
    } else if (key == "joints") {
      arm.joints = values;
    } else if (key == "contact_links") {
      arm.contact_links = values;
    } else if (key == "gripper_links") {
      arm.gripper_links = values;
    } else if (key == "home") {
      arm.home.resize(static_cast<Eigen::Index>(values.size()));
      for (std::size_t k = 0; k < values.size(); ++k) {
        try {
          std::size_t used = 0;
          arm.home[static_cast<Eigen::Index>(k)] = std::stod(values[k], &used);
          if (used != values[k].size()) throw std::invalid_argument(values[k]);
        } catch (const std::exception&) {
          throw std::invalid_argument(where() + "home: '" + values[k] + "' is not a number");
        }
      }
    } else {
      throw std::invalid_argument(where() + "unknown key '" + key + "'");
    }
  }
  if (arms.empty()) throw std::invalid_argument("arms: " + path + " describes no arm");
  for (const auto& arm : arms) {
    if (arm.base_link.empty() || arm.tip_link.empty()) {
      throw std::invalid_argument("arms: " + path + ": arm '" + arm.name +
                                  "' needs a base_link and a tip_link");
    }
  }
  return arms;
}

RobotModel RobotModel::from_urdf(const std::string& urdf_path,
                                 const Eigen::Isometry3d& T_world_root) {
  if (!std::ifstream(urdf_path)) {
    throw std::invalid_argument("urdf_path: cannot read '" + urdf_path + "'");
  }
  return from_urdf(urdf_path, arms_from_file(arms_path(urdf_path)), T_world_root);
}

RobotModel::RobotModel(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

RobotModel RobotModel::from_urdf(const std::string& urdf_path, const std::vector<ArmSpec>& arms,
                                 const Eigen::Isometry3d& T_world_root) {
  std::ifstream in(urdf_path);
  if (!in) throw std::invalid_argument("urdf_path: cannot read '" + urdf_path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  auto impl = std::make_shared<Impl>();
  impl->urdf_path = urdf_path;
  impl->urdf_text = buffer.str();
  if (!T_world_root.matrix().allFinite()) {
    throw std::invalid_argument("T_world_root: entries must be finite");
  }
  impl->T_world_root = T_world_root;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(impl->urdf_text);
  if (!model || !model->getRoot()) {
    throw std::invalid_argument("urdf_path: '" + urdf_path + "' is not a valid URDF");
  }
  if (arms.empty()) throw std::invalid_argument("arms: at least one arm is needed");
  const std::filesystem::path urdf_dir =
      std::filesystem::absolute(std::filesystem::path(urdf_path)).parent_path();
  impl->urdf_dir = urdf_dir;

  // Links in breadth-first order from the root, so parents come before children.
  std::vector<urdf::LinkConstSharedPtr> order{model->getRoot()};
  for (std::size_t i = 0; i < order.size(); ++i) {
    std::vector<urdf::LinkSharedPtr> children = order[i]->child_links;
    std::sort(children.begin(), children.end(),
              [](const auto& a, const auto& b) { return a->name < b->name; });
    for (const auto& child : children) order.push_back(child);
  }
  for (std::size_t i = 0; i < order.size(); ++i) {
    const auto& link = order[i];
    LinkNode node;
    node.name = link->name;
    if (link->parent_joint) {
      const auto& joint = link->parent_joint;
      node.parent = impl->link_index.at(joint->parent_link_name);
      node.T_parent_joint = to_eigen(joint->parent_to_joint_origin_transform);
      node.axis = Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z);
      if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::CONTINUOUS) {
        node.motion = LinkNode::Motion::kRevolute;
      } else if (joint->type == urdf::Joint::PRISMATIC) {
        node.motion = LinkNode::Motion::kPrismatic;
      } else if (joint->type != urdf::Joint::FIXED) {
        throw std::invalid_argument("urdf_path: joint '" + joint->name +
                                    "' is floating or planar, which is not supported");
      }
      if (node.motion != LinkNode::Motion::kFixed && node.axis.norm() > 0) {
        node.axis.normalize();
      }
      if (node.motion != LinkNode::Motion::kFixed && joint->limits) {
        // 0 unless that lies outside the limits.
        node.passive_value = std::clamp(0.0, joint->limits->lower, joint->limits->upper);
        node.passive_upper = joint->limits->upper;
      }
    }
    for (const auto& collision : link->collision_array) {
      if (!collision || !collision->geometry) continue;
      RobotModel::CollisionShape shape;
      shape.T_link_shape = to_eigen(collision->origin);
      const auto& g = collision->geometry;
      switch (g->type) {
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(*g);
          shape.type = CollisionShape::Type::kBox;
          shape.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cyl = static_cast<const urdf::Cylinder&>(*g);
          shape.type = CollisionShape::Type::kCylinder;
          shape.size = Eigen::Vector3d(cyl.radius, cyl.length, 0.0);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& sphere = static_cast<const urdf::Sphere&>(*g);
          shape.type = CollisionShape::Type::kSphere;
          shape.size = Eigen::Vector3d(sphere.radius, 0.0, 0.0);
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& mesh = static_cast<const urdf::Mesh&>(*g);
          shape.type = CollisionShape::Type::kMesh;
          shape.mesh_path = resolve_mesh_path(mesh.filename, urdf_dir);
          shape.scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
          break;
        }
      }
      node.shapes.push_back(shape);
    }
    impl->link_index[node.name] = static_cast<int>(i);
    impl->link_names.push_back(node.name);
    impl->links.push_back(std::move(node));
  }

  for (std::size_t a = 0; a < arms.size(); ++a) {
    const ArmSpec& spec = arms[a];
    const std::string arg = "arms[" + std::to_string(a) + "]";
    for (std::size_t b = 0; b < a; ++b) {
      if (arms[b].name == spec.name) throw std::invalid_argument(arg + ": duplicate arm name");
    }
    auto base_it = impl->link_index.find(spec.base_link);
    auto tip_it = impl->link_index.find(spec.tip_link);
    if (base_it == impl->link_index.end()) {
      throw std::invalid_argument(arg + ": no base link '" + spec.base_link + "' in the URDF");
    }
    if (tip_it == impl->link_index.end()) {
      throw std::invalid_argument(arg + ": no tip link '" + spec.tip_link + "' in the URDF");
    }
    // Path tip → base.
    std::vector<int> path;
    int link = tip_it->second;
    while (link != base_it->second) {
      if (link < 0) {
        throw std::invalid_argument(arg + ": tip link '" + spec.tip_link +
                                    "' is not below base link '" + spec.base_link + "'");
      }
      path.push_back(link);
      link = impl->links[link].parent;
    }
    std::reverse(path.begin(), path.end());
    ArmChain arm;
    arm.info.spec = spec;
    arm.tip_link = tip_it->second;
    arm.path = path;
    for (int l = base_it->second; impl->links[l].parent >= 0; l = impl->links[l].parent) {
      arm.T_root_base = impl->links[l].T_parent_joint * arm.T_root_base;
    }
    const auto urdf_of = [&](int l) { return model->getLink(impl->links[l].name)->parent_joint; };
    int last_moving_child = -1;
    for (int l : path) {
      LinkNode& node = impl->links[l];
      const auto joint = urdf_of(l);
      if (node.motion != LinkNode::Motion::kFixed) {
        if (node.arm >= 0) {
          throw std::invalid_argument(arg + ": joint '" + joint->name +
                                      "' already belongs to arm '" +
                                      impl->arms[node.arm].info.spec.name + "'");
        }
        node.arm = static_cast<int>(a);
        node.arm_joint = arm.info.dof();
        double lower = -M_PI, upper = M_PI, velocity = 1.0;
        if (joint->limits) {
          lower = joint->limits->lower;
          upper = joint->limits->upper;
          velocity = joint->limits->velocity;
        }
        if (joint->type == urdf::Joint::CONTINUOUS || !(upper > lower)) {
          lower = -M_PI;
          upper = M_PI;
        }
        const int n = arm.info.dof();
        arm.info.joint_names.push_back(joint->name);
        arm.info.lower.conservativeResize(n + 1);
        arm.info.upper.conservativeResize(n + 1);
        arm.info.velocity.conservativeResize(n + 1);
        arm.info.lower[n] = lower;
        arm.info.upper[n] = upper;
        arm.info.velocity[n] = velocity > 0 ? velocity : 1.0;
        arm.revolute.push_back(node.motion == LinkNode::Motion::kRevolute);
        last_moving_child = l;
      }
    }
    if (arm.info.dof() == 0) {
      throw std::invalid_argument(arg + ": the chain from '" + spec.base_link + "' to '" +
                                  spec.tip_link + "' has no moving joint");
    }
    if (!spec.joints.empty() && spec.joints != arm.info.joint_names) {
      std::string chain;
      for (const auto& name : arm.info.joint_names) chain += " " + name;
      throw std::invalid_argument(arg +
                                  ": the description lists other joints than the chain's:" + chain);
    }
    impl->arms.push_back(std::move(arm));
    ArmChain& stored = impl->arms.back();
    // Links moved by this arm: the subtree below the first moving joint's child.
    int first_moving = -1;
    for (int l : path) {
      if (impl->links[l].arm == static_cast<int>(a)) {
        first_moving = l;
        break;
      }
    }
    for (std::size_t l = 0; l < impl->links.size(); ++l) {
      int k = static_cast<int>(l);
      while (k >= 0 && k != first_moving) k = impl->links[k].parent;
      if (k == first_moving) {
        impl->links[l].moved_by = static_cast<int>(a);
        stored.info.link_names.push_back(impl->links[l].name);
      }
    }
    if (spec.contact_links.empty()) {
      for (std::size_t l = 0; l < impl->links.size(); ++l) {
        int k = impl->links[l].parent;
        while (k >= 0 && k != last_moving_child) k = impl->links[k].parent;
        if (k == last_moving_child) stored.info.contact_links.push_back(impl->links[l].name);
      }
    } else {
      for (const auto& name : spec.contact_links) {
        if (!impl->link_index.count(name)) {
          throw std::invalid_argument(arg + ": no contact link '" + name + "' in the URDF");
        }
      }
      stored.info.contact_links = spec.contact_links;
    }
    const int dof = stored.info.dof();
    if (spec.home.size() == 0) {
      stored.info.spec.home = 0.5 * (stored.info.lower + stored.info.upper);
    } else if (spec.home.size() != dof) {
      throw std::invalid_argument(arg + ": home has " + std::to_string(spec.home.size()) +
                                  " values, the arm has " + std::to_string(dof) + " joints");
    } else if (!spec.home.allFinite() ||
               (spec.home.array() < stored.info.lower.array() - kLimitTolerance).any() ||
               (spec.home.array() > stored.info.upper.array() + kLimitTolerance).any()) {
      throw std::invalid_argument(arg + ": home lies outside the joint limits");
    }
  }
  // A gripper's own joints (the fingers, moving links among the gripper links that are on no
  // arm's chain) are modelled at their upper limit, the hand fully open: the envelope it sweeps
  // when it opens to let go, and more than it takes when closed on an object.
  for (const auto& chain : impl->arms) {
    for (const auto& name : chain.info.contact_links) {
      LinkNode& node = impl->links[impl->link_index.at(name)];
      if (node.arm < 0 && node.motion == LinkNode::Motion::kPrismatic) {
        node.passive_value = node.passive_upper;
      }
    }
  }
  return RobotModel(impl);
}

const std::string& RobotModel::urdf_path() const { return impl_->urdf_path; }
const std::string& RobotModel::urdf_text() const { return impl_->urdf_text; }

const std::string& RobotModel::geometry_digest() const {
  std::call_once(impl_->digest_once, [this] {
    // Comments go (they may name folders); each filename="..." becomes the hash of the file's
    // bytes (its name where it cannot be read: a mesh that from_urdf did not need).
    std::string text;
    const std::string& urdf = impl_->urdf_text;
    for (std::size_t at = 0; at < urdf.size();) {
      const std::size_t open = urdf.find("<!--", at);
      text.append(urdf, at, open == std::string::npos ? std::string::npos : open - at);
      if (open == std::string::npos) break;
      const std::size_t close = urdf.find("-->", open);
      at = close == std::string::npos ? urdf.size() : close + 3;
    }
    const std::string attribute = "filename=\"";
    std::string out;
    std::size_t at = 0;
    for (std::size_t found; (found = text.find(attribute, at)) != std::string::npos;) {
      const std::size_t begin = found + attribute.size();
      const std::size_t end = text.find('"', begin);
      if (end == std::string::npos) break;
      const std::string filename = text.substr(begin, end - begin);
      std::string content;
      try {
        std::ifstream in(resolve_mesh_path(filename, impl_->urdf_dir), std::ios::binary);
        if (in)
          content.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      } catch (const std::invalid_argument&) {
        // package:// names: kept as written
      }
      out.append(text, at, begin - at);
      out += content.empty() ? std::filesystem::path(filename).filename().string()
                             : "fnv1a:" + detail::hex16(detail::fnv1a(content));
      at = end;
    }
    out.append(text, at, std::string::npos);
    impl_->geometry_digest = std::move(out);
  });
  return impl_->geometry_digest;
}
const Eigen::Isometry3d& RobotModel::T_world_root() const { return impl_->T_world_root; }
int RobotModel::num_arms() const { return static_cast<int>(impl_->arms.size()); }

const ArmInfo& RobotModel::arm(int index) const {
  if (index < 0 || index >= num_arms()) {
    throw std::invalid_argument("arm: index " + std::to_string(index) + " out of range");
  }
  return impl_->arms[index].info;
}

int RobotModel::arm_with_gripper(const std::string& gripper) const {
  for (int a = 0; a < num_arms(); ++a) {
    if (arm(a).spec.gripper == gripper) return a;
  }
  throw std::invalid_argument("gripper: no arm carries a '" + gripper + "' gripper");
}

int RobotModel::arm_index(const std::string& name, const std::string& argument) const {
  for (int a = 0; a < num_arms(); ++a) {
    if (impl_->arms[a].info.spec.name == name) return a;
  }
  throw std::invalid_argument(argument + ": no arm called '" + name + "'");
}

std::vector<Eigen::VectorXd> RobotModel::home() const {
  std::vector<Eigen::VectorXd> q;
  for (const auto& arm : impl_->arms) q.push_back(arm.info.spec.home);
  return q;
}

const std::vector<std::string>& RobotModel::link_names() const { return impl_->link_names; }

int RobotModel::link_index(const std::string& name) const {
  auto it = impl_->link_index.find(name);
  return it == impl_->link_index.end() ? -1 : it->second;
}

int RobotModel::parent_link(int link) const { return impl_->links.at(link).parent; }
int RobotModel::arm_of_link(int link) const { return impl_->links.at(link).moved_by; }

const std::vector<RobotModel::CollisionShape>& RobotModel::collision_shapes(int link) const {
  return impl_->links.at(link).shapes;
}

void RobotModel::check_configuration(int arm_id, const Eigen::VectorXd& q,
                                     const std::string& argument, bool check_limits) const {
  const ArmInfo& info = arm(arm_id);
  if (q.size() != info.dof()) {
    throw std::invalid_argument(argument + ": expected " + std::to_string(info.dof()) +
                                " joint values for arm '" + info.spec.name + "', got " +
                                std::to_string(q.size()));
  }
  if (!q.allFinite()) throw std::invalid_argument(argument + ": joint values must be finite");
  if (check_limits && !within_limits(arm_id, q)) {
    throw std::invalid_argument(argument + ": joint values outside the limits of arm '" +
                                info.spec.name + "'");
  }
}

bool RobotModel::within_limits(int arm_id, const Eigen::VectorXd& q) const {
  const ArmInfo& info = arm(arm_id);
  return q.size() == info.dof() && (q.array() >= info.lower.array() - kLimitTolerance).all() &&
         (q.array() <= info.upper.array() + kLimitTolerance).all();
}

Eigen::Isometry3d RobotModel::tip_pose(int arm_id, const Eigen::VectorXd& q) const {
  const ArmChain& arm = impl_->arms.at(arm_id);
  if (q.size() != arm.info.dof()) {
    throw std::invalid_argument("q: wrong number of joint values for arm '" + arm.info.spec.name +
                                "'");
  }
  // Walk the chain with the tree's own data (same result as KDL's FK; no allocation). Links
  // hanging off the chain with fixed joints are not on the path.
  Eigen::Isometry3d T = impl_->T_world_root * arm.T_root_base;
  for (int l : arm.path) {
    const LinkNode& node = impl_->links[l];
    T = T * node.T_parent_joint;
    if (node.arm == arm_id) {
      const double v = q[node.arm_joint];
      if (node.motion == LinkNode::Motion::kRevolute) {
        T.rotate(Eigen::AngleAxisd(v, node.axis));
      } else {
        T.translate(v * node.axis);
      }
    }
  }
  return T;
}

std::vector<Eigen::Isometry3d> RobotModel::link_poses(const std::vector<Eigen::VectorXd>& q) const {
  std::vector<Eigen::Isometry3d> poses;
  link_poses(q, poses);
  return poses;
}

void RobotModel::link_poses(const std::vector<Eigen::VectorXd>& q,
                            std::vector<Eigen::Isometry3d>& poses) const {
  if (static_cast<int>(q.size()) != num_arms()) {
    throw std::invalid_argument("q: expected one configuration per arm (" +
                                std::to_string(num_arms()) + ")");
  }
  for (int a = 0; a < num_arms(); ++a) {
    if (q[a].size() != impl_->arms[a].info.dof()) {
      throw std::invalid_argument("q: wrong number of joint values for arm '" +
                                  impl_->arms[a].info.spec.name + "'");
    }
  }
  poses.resize(impl_->links.size());
  for (std::size_t l = 0; l < impl_->links.size(); ++l) {
    const LinkNode& node = impl_->links[l];
    if (node.parent < 0) {
      poses[l] = impl_->T_world_root;
      continue;
    }
    Eigen::Isometry3d T = poses[node.parent] * node.T_parent_joint;
    if (node.motion != LinkNode::Motion::kFixed) {
      const double v = node.arm >= 0 ? q[node.arm][node.arm_joint] : node.passive_value;
      if (node.motion == LinkNode::Motion::kRevolute) {
        T.rotate(Eigen::AngleAxisd(v, node.axis));
      } else {
        T.translate(v * node.axis);
      }
    }
    poses[l] = T;
  }
}

std::uint64_t RobotModel::ik_solver_calls() const { return impl_->ik_calls.load(); }

std::vector<Eigen::VectorXd> RobotModel::cartesian_path(int arm_id, const Eigen::VectorXd& q0,
                                                        const Eigen::Isometry3d& T_world_tip_goal,
                                                        double step, const IkParams& params,
                                                        double max_joint_jump, bool partial) const {
  if (!(step > 0.0) || !std::isfinite(step)) {
    throw std::invalid_argument("step: expected a positive length in metres");
  }
  if (!(max_joint_jump > 0.0)) {
    throw std::invalid_argument("max_joint_jump: expected a positive angle in radians");
  }
  const Eigen::Isometry3d T0 = tip_pose(arm_id, q0);
  const Eigen::Isometry3d& T1 = T_world_tip_goal;
  const double length = (T1.translation() - T0.translation()).norm();
  const Eigen::Quaterniond r0(T0.linear()), r1(T1.linear());
  const double turn = r0.angularDistance(r1);
  const int n = std::max({1, static_cast<int>(std::ceil(length / step)),
                          static_cast<int>(std::ceil(turn / kMaxTurnStep))});
  const bool turns = !T0.linear().isApprox(T1.linear(), 0.0);
  IkParams p = params;
  p.max_attempts = 1;
  p.max_solutions = 1;
  std::vector<Eigen::VectorXd> path{q0};
  for (int i = 1; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = turns ? r0.slerp(t, r1).toRotationMatrix() : T0.linear();
    T.translation() = (1 - t) * T0.translation() + t * T1.translation();
    auto s = inverse_kinematics(arm_id, T, p, &path.back());
    if (s.empty() || (s[0] - path.back()).cwiseAbs().maxCoeff() > max_joint_jump) {
      if (partial) return path;
      return {};
    }
    path.push_back(s[0]);
  }
  return path;
}

std::vector<Eigen::VectorXd> RobotModel::inverse_kinematics(int arm_id,
                                                            const Eigen::Isometry3d& T_world_tip,
                                                            const IkParams& params,
                                                            const Eigen::VectorXd* seed) const {
  params.validate();
  if (arm_id < 0 || arm_id >= num_arms()) {
    throw std::invalid_argument("arm: index " + std::to_string(arm_id) + " out of range");
  }
  if (!T_world_tip.matrix().allFinite()) {
    throw std::invalid_argument("T_world_tip: entries must be finite");
  }
  if (seed) check_configuration(arm_id, *seed, "seed", false);
  const ArmChain& arm = impl_->arms[arm_id];
  const int dof = arm.info.dof();
  std::mt19937_64 rng(params.seed ^
                      (0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(arm_id + 1)));
  std::vector<Eigen::VectorXd> solutions;
  Eigen::VectorXd q_init(dof);
  for (int attempt = 0;
       attempt < params.max_attempts && static_cast<int>(solutions.size()) < params.max_solutions;
       ++attempt) {
    for (int j = 0; j < dof; ++j) {
      if (attempt == 0 && seed) {
        q_init[j] = (*seed)[j];
      } else {
        std::uniform_real_distribution<double> u(arm.info.lower[j], arm.info.upper[j]);
        q_init(j) = u(rng);
      }
    }
    ++impl_->ik_calls;
    const Eigen::VectorXd q_out = solve_ik(*impl_, arm, T_world_tip, q_init, params);
    Eigen::VectorXd q(dof);
    bool ok = true;
    for (int j = 0; j < dof && ok; ++j) {
      double v = q_out[j];
      if (!std::isfinite(v)) {
        ok = false;
        break;
      }
      // Bring revolute angles into the limits by whole turns where that helps.
      while (arm.revolute[j] && v > arm.info.upper[j] + kLimitTolerance &&
             v - 2 * M_PI >= arm.info.lower[j] - kLimitTolerance) {
        v -= 2 * M_PI;
      }
      while (arm.revolute[j] && v < arm.info.lower[j] - kLimitTolerance &&
             v + 2 * M_PI <= arm.info.upper[j] + kLimitTolerance) {
        v += 2 * M_PI;
      }
      q[j] = std::clamp(v, arm.info.lower[j], arm.info.upper[j]);
      if (std::abs(q[j] - v) > kLimitTolerance) ok = false;
    }
    if (!ok) continue;
    const Eigen::Isometry3d T = tip_pose(arm_id, q);
    const double position_error = (T.translation() - T_world_tip.translation()).norm();
    const double angle_error =
        Eigen::AngleAxisd(T.linear().transpose() * T_world_tip.linear()).angle();
    if (position_error > params.position_tolerance || angle_error > params.orientation_tolerance) {
      continue;
    }
    bool distinct = true;
    for (const auto& s : solutions) {
      if ((s - q).cwiseAbs().maxCoeff() <= params.min_solution_distance) {
        distinct = false;
        break;
      }
    }
    if (distinct) solutions.push_back(q);
  }
  if (seed && solutions.size() > 1) {
    std::stable_sort(solutions.begin(), solutions.end(),
                     [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
                       return (a - *seed).norm() < (b - *seed).norm();
                     });
  }
  return solutions;
}

}  // namespace cplace
