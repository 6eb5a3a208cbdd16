#include "cplace/roadmap.h"

#include <fcl/geometry/collision_geometry.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerDataStorage.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/util/Console.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "digest.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace cplace {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// OMPL's uniform sampler with a seed of ours (OMPL's global seed can be set only once).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : RealVectorStateSampler(space) {
    rng_.setLocalSeed(static_cast<std::uint_fast32_t>(seed ^ (seed >> 32)));
  }
};

/// PRMstar with a linear nearest-neighbour structure (GNAT picks its pivots at random from OMPL's
/// global seed, which cannot be reset between roadmaps; linear search is deterministic and fast
/// enough for 5,000 nodes).
class DeterministicPRMstar : public og::PRMstar {
 public:
  using og::PRMstar::PRMstar;
  void use_linear_nearest_neighbors() {
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
    nn_->setDistanceFunction(
        [this](const Vertex a, const Vertex b) { return distanceFunction(a, b); });
  }
};

struct OmplSpace {
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
};

OmplSpace make_space(const ArmInfo& info, std::uint64_t seed) {
  OmplSpace s;
  s.space = std::make_shared<ob::RealVectorStateSpace>(info.dof());
  ob::RealVectorBounds bounds(info.dof());
  for (int j = 0; j < info.dof(); ++j) {
    bounds.setLow(j, info.lower[j]);
    bounds.setHigh(j, info.upper[j]);
  }
  s.space->setBounds(bounds);
  s.space->setStateSamplerAllocator(
      [seed](const ob::StateSpace* space) { return std::make_shared<SeededSampler>(space, seed); });
  s.si = std::make_shared<ob::SpaceInformation>(s.space);
  return s;
}

Eigen::VectorXd to_vector(const ob::State* state, int dof) {
  const auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  return Eigen::Map<const Eigen::VectorXd>(values, dof);
}

}  // namespace

void RoadmapParams::validate() const {
  if (nodes < 2) throw std::invalid_argument("roadmap_nodes must be at least 2");
  if (!(build_resolution > 0.0) || !std::isfinite(build_resolution)) {
    throw std::invalid_argument("build_resolution must be positive and finite");
  }
  if (!(build_time_limit > 0.0) || !std::isfinite(build_time_limit)) {
    throw std::invalid_argument("build_time_limit must be positive and finite");
  }
}

void MotionCheckParams::validate() const {
  if (!(max_joint_step > 0.0) || !std::isfinite(max_joint_step)) {
    throw std::invalid_argument("max_joint_step must be positive and finite");
  }
  if (!(max_cartesian_step > 0.0) || !std::isfinite(max_cartesian_step)) {
    throw std::invalid_argument("max_cartesian_step must be positive and finite");
  }
}

void RoadmapQueryParams::validate() const {
  if (connect_k < 1) throw std::invalid_argument("connect_k must be at least 1");
  if (max_searches < 1) throw std::invalid_argument("max_searches must be at least 1");
  if (!(time_limit > 0.0) || !std::isfinite(time_limit)) {
    throw std::invalid_argument("time_limit must be positive and finite");
  }
  check.validate();
}

bool carried_pairs_checked(const CollisionWorld& world, int arm, ObjectState& object,
                           std::uint64_t* states_checked) {
  if (!object.geometry || object.attached_arm != arm || object.carrier_pairs_free) return true;
  if (states_checked) ++*states_checked;
  if (world.collides_with_carrier(object)) return false;
  object.carrier_pairs_free = true;
  return true;
}

bool motion_in_collision(const CollisionWorld& world, int arm, const Eigen::VectorXd& from,
                         const Eigen::VectorXd& to, const std::vector<Eigen::VectorXd>& scene,
                         const ObjectState& object, const MotionCheckParams& check,
                         std::uint64_t* states_checked) {
  check.validate();  // a zero step would check the end points only
  const RobotModel& robot = world.robot();
  const Eigen::VectorXd delta = to - from;
  const int n = std::max(
      1, static_cast<int>(std::ceil(delta.cwiseAbs().maxCoeff() / check.max_joint_step - 1e-9)));
  // Reach of the moving end: the tool and hand (15 cm), or the carried object.
  double reach = 0.15;
  if (object.geometry && object.attached_arm == arm) {
    reach = std::max(reach, object.pose.translation().norm() + object.geometry->aabb_radius +
                                object.geometry->aabb_center.norm());
  }
  std::vector<double> ts{0.0};
  Eigen::Isometry3d previous = robot.tip_pose(arm, from);
  for (int i = 1; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const Eigen::Isometry3d T = robot.tip_pose(arm, from + t * delta);
    const double moved =
        (T.translation() - previous.translation()).norm() +
        reach * Eigen::AngleAxisd(previous.linear().transpose() * T.linear()).angle();
    const int m = std::max(1, static_cast<int>(std::ceil(moved / check.max_cartesian_step)));
    const double t0 = ts.back();
    for (int k = 1; k <= m; ++k) ts.push_back(t0 + (t - t0) * k / m);
    previous = T;
  }
  // Endpoints first, then by bisection (collisions tend to lie inside a motion).
  std::vector<std::size_t> order{ts.size() - 1, 0};
  std::vector<bool> seen(ts.size(), false);
  seen[0] = seen[ts.size() - 1] = true;
  for (std::size_t stride = ts.size(); stride > 1; stride = (stride + 1) / 2) {
    for (std::size_t i = stride / 2; i < ts.size(); i += stride) {
      if (!seen[i]) {
        seen[i] = true;
        order.push_back(i);
      }
    }
    if (stride == 2) break;
  }
  for (std::size_t i = 0; i < ts.size(); ++i) {
    if (!seen[i]) order.push_back(i);
  }
  ObjectState checked = object;
  if (!carried_pairs_checked(world, arm, checked, states_checked)) return true;
  std::vector<Eigen::VectorXd> q = scene;
  for (std::size_t i : order) {
    q[arm] = from + ts[i] * delta;
    if (states_checked) ++*states_checked;
    if (world.in_collision(q, checked, arm)) return true;
  }
  return false;
}

std::size_t Roadmap::num_edges() const { return static_cast<std::size_t>(edge_count_); }

std::vector<std::pair<int, int>> Roadmap::edges() const {
  std::vector<std::pair<int, int>> out;
  for (std::size_t i = 0; i < adjacency_.size(); ++i) {
    for (const auto& [j, w] : adjacency_[i]) {
      if (static_cast<int>(i) < j) out.emplace_back(static_cast<int>(i), j);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

Roadmap Roadmap::build_or_load(const CollisionWorld& world, int arm, const RoadmapParams& params) {
  params.validate();
  const RobotModel& robot = world.robot();
  const ArmInfo& info = robot.arm(arm);
  const int dof = info.dof();
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const auto start = Clock::now();

  Roadmap roadmap;
  roadmap.arm_ = arm;
  std::ostringstream key_text;
  key_text << std::setprecision(17) << "cplace-roadmap-v2\n"
           << world.digest() << "\narm " << info.spec.name << " nodes " << params.nodes
           << " resolution " << params.build_resolution << " seed " << params.seed;
  roadmap.key_ = detail::hex16(detail::fnv1a(key_text.str()));
  if (!params.cache_dir.empty()) {
    roadmap.cache_file_ = (std::filesystem::path(params.cache_dir) /
                           ("roadmap-" + info.spec.name + "-" + roadmap.key_ + ".ompl"))
                              .string();
  }

  OmplSpace space = make_space(info, params.seed);
  const std::vector<Eigen::VectorXd> home = robot.home();
  space.si->setStateValidityChecker([&world, arm, home, dof](const ob::State* state) {
    std::vector<Eigen::VectorXd> q = home;
    q[arm] = to_vector(state, dof);
    return !world.in_collision(q, {}, arm);
  });
  space.si->setStateValidityCheckingResolution(
      std::min(1.0, params.build_resolution / space.space->getMaximumExtent()));
  space.si->setup();

  ob::PlannerData data(space.si);
  if (!roadmap.cache_file_.empty() && std::filesystem::exists(roadmap.cache_file_)) {
    ob::PlannerDataStorage().load(roadmap.cache_file_.c_str(), data);
    roadmap.loaded_ = data.numVertices() > 0;
  }
  if (!roadmap.loaded_) {
    DeterministicPRMstar prm(space.si);
    prm.setProblemDefinition(std::make_shared<ob::ProblemDefinition>(space.si));
    prm.use_linear_nearest_neighbors();
    prm.setup();
    const std::size_t target = static_cast<std::size_t>(params.nodes);
    bool cancelled = false;
    double reported = 0.0;
    const ob::PlannerTerminationCondition ptc([&] {
      const double elapsed = seconds_since(start);
      if (params.progress && elapsed - reported >= 0.25) {
        reported = elapsed;
        cancelled = !params.progress({arm, prm.milestoneCount(), target, elapsed, false, false});
      }
      return cancelled || prm.milestoneCount() >= target || elapsed > params.build_time_limit;
    });
    prm.growRoadmap(ptc);
    if (cancelled) {
      throw std::runtime_error("roadmap of arm '" + info.spec.name + "': build cancelled");
    }
    data.clear();
    prm.getPlannerData(data);
    data.decoupleFromPlanner();  // the states belong to prm, which goes out of scope
    if (!roadmap.cache_file_.empty()) {
      std::filesystem::create_directories(params.cache_dir);
      // A scratch file of this process and thread: workers that build the same roadmap at once
      // (two trials on a fresh cache) each write their own and the last rename wins, whole.
      std::ostringstream scratch_name;
      scratch_name << roadmap.cache_file_ << '.' << ::getpid() << '.'
                   << std::hash<std::thread::id>{}(std::this_thread::get_id()) << ".tmp";
      const std::string scratch = scratch_name.str();
      ob::PlannerDataStorage().store(data, scratch.c_str());
      std::filesystem::rename(scratch, roadmap.cache_file_);
    }
  }
  const unsigned n = data.numVertices();
  roadmap.nodes_.reserve(n);
  roadmap.adjacency_.assign(n, {});
  for (unsigned i = 0; i < n; ++i)
    roadmap.nodes_.push_back(to_vector(data.getVertex(i).getState(), dof));
  for (unsigned i = 0; i < n; ++i) {
    std::vector<unsigned> out;
    data.getEdges(i, out);
    for (unsigned j : out) {
      if (j == i) continue;
      const double w = (roadmap.nodes_[i] - roadmap.nodes_[j]).norm();
      auto& list = roadmap.adjacency_[i];
      if (std::none_of(list.begin(), list.end(),
                       [&](const auto& e) { return e.first == int(j); })) {
        list.emplace_back(static_cast<int>(j), w);
        roadmap.adjacency_[j].emplace_back(static_cast<int>(i), w);
      }
    }
  }
  for (auto& list : roadmap.adjacency_) std::sort(list.begin(), list.end());
  // One id per edge, shared by its two directions.
  roadmap.edge_id_.assign(n, {});
  for (unsigned i = 0; i < n; ++i) {
    const auto& list = roadmap.adjacency_[i];
    roadmap.edge_id_[i].assign(list.size(), -1);
    for (std::size_t k = 0; k < list.size(); ++k) {
      const int j = list[k].first;
      if (j > static_cast<int>(i)) {
        roadmap.edge_id_[i][k] = roadmap.edge_count_++;
      } else {
        const auto& back = roadmap.adjacency_[j];
        const auto at =
            std::lower_bound(back.begin(), back.end(), std::make_pair(static_cast<int>(i), -1.0));
        roadmap.edge_id_[i][k] = roadmap.edge_id_[j][at - back.begin()];
      }
    }
  }
  roadmap.seconds_ = seconds_since(start);
  if (params.progress) {
    const std::size_t grown = roadmap.loaded_ ? static_cast<std::size_t>(params.nodes) : n;
    params.progress({arm, grown, static_cast<std::size_t>(params.nodes), roadmap.seconds_,
                     roadmap.loaded_, true});
  }
  return roadmap;
}

namespace {

bool same_object(const ObjectState& a, const ObjectState& b) {
  return a.geometry == b.geometry && a.attached_arm == b.attached_arm &&
         a.pose.matrix() == b.pose.matrix() && a.gripper_contact_arms == b.gripper_contact_arms &&
         a.check_environment == b.check_environment;
}

}  // namespace

bool RoadmapQueryMemo::matches(const Roadmap& roadmap, const std::vector<Eigen::VectorXd>& scene,
                               const ObjectState& object, const MotionCheckParams& check) const {
  if (!bound()) return true;
  if (roadmap_ != roadmap.nodes().data() || arm_ != roadmap.arm() ||
      scene.size() != scene_.size() || !same_object(object, object_) ||
      check.max_joint_step != check_.max_joint_step ||
      check.max_cartesian_step != check_.max_cartesian_step) {
    return false;
  }
  for (std::size_t a = 0; a < scene.size(); ++a) {
    if (static_cast<int>(a) == arm_) continue;
    if (scene[a].size() != scene_[a].size() || scene[a] != scene_[a]) return false;
  }
  return true;
}

int RoadmapQueryMemo::end_index(const Eigen::VectorXd& q) {
  for (std::size_t i = 0; i < ends_.size(); ++i) {
    if (ends_[i].q == q) return static_cast<int>(i);
  }
  ends_.push_back({q, {}});
  return static_cast<int>(ends_.size()) - 1;
}

std::size_t RoadmapQueryMemo::nodes_known() const {
  return nodes_.size() - static_cast<std::size_t>(std::count(nodes_.begin(), nodes_.end(), 0));
}

std::size_t RoadmapQueryMemo::edges_known() const {
  return edges_.size() - static_cast<std::size_t>(std::count(edges_.begin(), edges_.end(), 0));
}

RoadmapQueryResult Roadmap::query(const CollisionWorld& world, const Eigen::VectorXd& start,
                                  const Eigen::VectorXd& goal,
                                  const std::vector<Eigen::VectorXd>& scene,
                                  const ObjectState& object, const RoadmapQueryParams& query,
                                  RoadmapQueryMemo* memo) const {
  const auto t0 = Clock::now();
  query.validate();
  RoadmapQueryResult result;
  const RobotModel& robot = world.robot();
  robot.check_configuration(arm_, start, "start");
  robot.check_configuration(arm_, goal, "goal");
  if (static_cast<int>(scene.size()) != robot.num_arms()) {
    throw std::invalid_argument("scene: expected one configuration per arm");
  }
  const int n = static_cast<int>(nodes_.size());
  // Verdicts (0 unknown, 1 free, -1 collides) are kept in a memo: the caller's, or this query's.
  RoadmapQueryMemo own;
  RoadmapQueryMemo& m = memo ? *memo : own;
  if (!m.matches(*this, scene, object, query.check)) {
    throw std::invalid_argument(
        "memo: bound to another roadmap, scene, object or check density than this query's");
  }
  if (!m.bound()) {
    m.roadmap_ = nodes_.data();
    m.arm_ = arm_;
    m.scene_ = scene;
    m.scene_[arm_] = Eigen::VectorXd();
    m.object_ = object;
    m.check_ = query.check;
    m.nodes_.assign(n, 0);
    m.edges_.assign(edge_count_, 0);
  }
  std::vector<std::int8_t>& node_state = m.nodes_;
  std::vector<std::int8_t>& edge_state = m.edges_;

  std::vector<Eigen::VectorXd> q = scene;
  for (const Eigen::VectorXd* end : {&start, &goal}) {
    q[arm_] = *end;
    ++result.states_checked;
    if (world.in_collision(q, object, arm_)) return result;
  }
  // The start was checked whole: the carried object's pairs with the bodies rigid with this arm's
  // tip are free in every state (CollisionWorld::collides_with_carrier), and are not checked again.
  ObjectState checked = object;
  if (object.geometry && object.attached_arm == arm_) checked.carrier_pairs_free = true;
  const int s = n, g = n + 1;
  const auto state = [&](int v) -> const Eigen::VectorXd& {
    return v == s ? start : v == g ? goal : nodes_[v];
  };
  // Extra edges of this query: start and goal to their k nearest nodes, and to each other.
  std::vector<std::vector<std::pair<int, double>>> extra(2);
  const auto connect = [&](int v) {
    std::vector<std::pair<double, int>> near;
    for (int i = 0; i < n; ++i) near.emplace_back((nodes_[i] - state(v)).norm(), i);
    const int k = std::min<int>(query.connect_k, n);
    std::partial_sort(near.begin(), near.begin() + k, near.end());
    for (int i = 0; i < k; ++i) extra[v - n].emplace_back(near[i].second, near[i].first);
  };
  connect(s);
  connect(g);
  extra[0].emplace_back(g, (start - goal).norm());
  const int end_of[2] = {m.end_index(start), m.end_index(goal)};
  // The verdict of the edge from v to u: a roadmap edge by its id, an end's by the memo's ends.
  const auto verdict = [&](int v, int u, int id) -> std::int8_t& {
    if (id >= 0) return edge_state[id];
    if (v < u) std::swap(v, u);  // v is an end; u a milestone or the other end
    const int e = end_of[v - n];
    if (u < n) return m.ends_[e].edges[u];
    const int f = end_of[u - n];  // start to goal: kept by the later end
    return m.ends_[std::max(e, f)].edges[-(std::min(e, f) + 1)];
  };

  std::vector<double> cost(n + 2);
  std::vector<int> parent(n + 2), parent_edge(n + 2);
  std::vector<char> closed(n + 2);
  using Item = std::pair<double, int>;
  while (result.searches < query.max_searches && seconds_since(t0) < query.time_limit) {
    ++result.searches;
    // A* from start to goal over milestones and edges not known to collide.
    std::fill(cost.begin(), cost.end(), std::numeric_limits<double>::infinity());
    std::fill(parent.begin(), parent.end(), -1);
    std::fill(closed.begin(), closed.end(), 0);
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    cost[s] = 0;
    open.emplace((start - goal).norm(), s);
    const auto relax = [&](int v, int u, double w, int id) {
      if (u < n && node_state[u] < 0) return;
      if (verdict(v, u, id) < 0) return;
      if (cost[v] + w < cost[u]) {
        cost[u] = cost[v] + w;
        parent[u] = v;
        parent_edge[u] = id;
        open.emplace(cost[u] + (state(u) - goal).norm(), u);
      }
    };
    while (!open.empty()) {
      const int v = open.top().second;
      open.pop();
      if (closed[v]) continue;
      closed[v] = 1;
      if (v == g) break;
      if (v >= n) {
        for (const auto& [u, w] : extra[v - n]) relax(v, u, w, -1);
        continue;
      }
      const auto& out = adjacency_[v];
      for (std::size_t k = 0; k < out.size(); ++k)
        relax(v, out[k].first, out[k].second, edge_id_[v][k]);
      for (int e = 0; e < 2; ++e) {
        for (const auto& [u, w] : extra[e]) {
          if (u == v) relax(v, n + e, w, -1);
        }
      }
    }
    if (!closed[g]) return result;  // no path over the remaining milestones and edges
    std::vector<int> path;
    for (int v = g; v != -1; v = parent[v]) path.push_back(v);
    std::reverse(path.begin(), path.end());
    // Its milestones first (one state each), then its edges in order.
    bool free = true;
    for (int v : path) {
      if (v >= n || node_state[v] != 0) continue;
      q[arm_] = nodes_[v];
      ++result.states_checked;
      node_state[v] = world.in_collision(q, checked, arm_) ? -1 : 1;
      if (node_state[v] < 0) {
        ++result.nodes_invalidated;
        free = false;
      }
    }
    for (std::size_t i = 1; free && i < path.size(); ++i) {
      std::int8_t& known = verdict(path[i - 1], path[i], parent_edge[path[i]]);
      if (known == 0) {
        known = motion_in_collision(world, arm_, state(path[i - 1]), state(path[i]), scene, checked,
                                    query.check, &result.states_checked)
                    ? -1
                    : 1;
      }
      if (known < 0) {
        ++result.edges_invalidated;
        free = false;
      }
    }
    if (free) {
      result.found = true;
      for (int v : path) result.path.push_back(state(v));
      return result;
    }
  }
  return result;
}

}  // namespace cplace
