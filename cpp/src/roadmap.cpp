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

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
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
  std::vector<Eigen::VectorXd> q = scene;
  for (std::size_t i : order) {
    q[arm] = from + ts[i] * delta;
    if (states_checked) ++*states_checked;
    if (world.in_collision(q, object, arm)) return true;
  }
  return false;
}

std::size_t Roadmap::num_edges() const {
  std::size_t twice = 0;
  for (const auto& a : adjacency_) twice += a.size();
  return twice / 2;
}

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
  roadmap.seconds_ = seconds_since(start);
  if (params.progress) {
    const std::size_t grown = roadmap.loaded_ ? static_cast<std::size_t>(params.nodes) : n;
    params.progress({arm, grown, static_cast<std::size_t>(params.nodes), roadmap.seconds_,
                     roadmap.loaded_, true});
  }
  return roadmap;
}

RoadmapQueryResult Roadmap::query(const CollisionWorld& world, const Eigen::VectorXd& start,
                                  const Eigen::VectorXd& goal,
                                  const std::vector<Eigen::VectorXd>& scene,
                                  const ObjectState& object,
                                  const RoadmapQueryParams& query) const {
  const auto t0 = Clock::now();
  query.validate();
  RoadmapQueryResult result;
  const RobotModel& robot = world.robot();
  robot.check_configuration(arm_, start, "start");
  robot.check_configuration(arm_, goal, "goal");
  if (static_cast<int>(scene.size()) != robot.num_arms()) {
    throw std::invalid_argument("scene: expected one configuration per arm");
  }
  std::vector<Eigen::VectorXd> q = scene;
  for (const Eigen::VectorXd* end : {&start, &goal}) {
    q[arm_] = *end;
    ++result.states_checked;
    if (world.in_collision(q, object, arm_)) return result;
  }
  const int n = static_cast<int>(nodes_.size());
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
  const auto neighbours = [&](int v, std::vector<std::pair<int, double>>& out) {
    out.clear();
    if (v >= n) {
      out = extra[v - n];
      return;
    }
    out = adjacency_[v];
    for (int e = 0; e < 2; ++e) {
      for (const auto& [u, w] : extra[e]) {
        if (u == v) out.emplace_back(n + e, w);
      }
    }
  };
  std::unordered_map<std::uint64_t, bool> valid;  // edge -> collision-free
  std::vector<std::pair<int, double>> next;
  while (result.searches < query.max_searches && seconds_since(t0) < query.time_limit) {
    ++result.searches;
    // A* from start to goal over edges not known to collide.
    std::vector<double> cost(n + 2, std::numeric_limits<double>::infinity());
    std::vector<int> parent(n + 2, -1);
    std::vector<bool> closed(n + 2, false);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    cost[s] = 0;
    open.emplace((start - goal).norm(), s);
    while (!open.empty()) {
      const int v = open.top().second;
      open.pop();
      if (closed[v]) continue;
      closed[v] = true;
      if (v == g) break;
      neighbours(v, next);
      for (const auto& [u, w] : next) {
        auto known = valid.find(edge_key(v, u));
        if (known != valid.end() && !known->second) continue;
        if (cost[v] + w < cost[u]) {
          cost[u] = cost[v] + w;
          parent[u] = v;
          open.emplace(cost[u] + (state(u) - goal).norm(), u);
        }
      }
    }
    if (!closed[g]) return result;  // no path over the remaining edges
    std::vector<int> path;
    for (int v = g; v != -1; v = parent[v]) path.push_back(v);
    std::reverse(path.begin(), path.end());
    bool all_valid = true;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const std::uint64_t key = edge_key(path[i], path[i + 1]);
      auto known = valid.find(key);
      if (known != valid.end()) continue;
      const bool ok = !motion_in_collision(world, arm_, state(path[i]), state(path[i + 1]), scene,
                                           object, query.check, &result.states_checked);
      valid[key] = ok;
      if (!ok) {
        ++result.edges_invalidated;
        all_valid = false;
        break;
      }
    }
    if (all_valid) {
      result.found = true;
      for (int v : path) result.path.push_back(state(v));
      return result;
    }
  }
  return result;
}

}  // namespace cplace
