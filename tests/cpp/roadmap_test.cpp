#include "cplace/roadmap.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <queue>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "cplace/manipulation_planner.h"
#include "task_search_fixture.h"

namespace cplace {
namespace {

using detail::kLeft;

/// The stage tests' scene and its cached 300-node roadmaps (roadmaps_), plus small roadmaps grown
/// here and the checks the tests share.
class RoadmapTest : public testing::TaskSearchTest {
 protected:
  void TearDown() override {
    if (!scratch_.empty()) std::filesystem::remove_all(scratch_);
  }

  /// A folder of this test alone (removed after it), for roadmaps that must be grown afresh.
  std::string scratch_dir() {
    if (scratch_.empty()) {
      const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
      scratch_ =
          (std::filesystem::temp_directory_path() /
           ("cplace_roadmap_test_" + std::string(info->name()) + "_" + std::to_string(::getpid())))
              .string();
      std::filesystem::remove_all(scratch_);
    }
    return scratch_;
  }

  static RoadmapParams small_params(int nodes, std::uint64_t seed, const std::string& cache_dir) {
    RoadmapParams params;
    params.nodes = nodes;
    params.seed = seed;
    params.cache_dir = cache_dir;
    return params;
  }

  /// A 20-node roadmap of `arm`, cached across the test processes like the fixture's.
  Roadmap small_roadmap(int arm) const {
    const std::string cache =
        (std::filesystem::temp_directory_path() / "cplace_roadmap_test_roadmaps").string();
    return Roadmap::build_or_load(*world_, arm, small_params(20, 7, cache));
  }

  /// Whether `arm` at `q` collides, the other arm at home (what the roadmap is grown against).
  /// `moving_only`: only the pairs with a body that `arm` moves (the rest is the collision-free
  /// home scene).
  bool state_in_collision(int arm, const Eigen::VectorXd& q, const ObjectState& object = {},
                          bool moving_only = false) const {
    std::vector<Eigen::VectorXd> scene = q_home_;
    scene[arm] = q;
    return world_->in_collision(scene, object, moving_only ? arm : -1);
  }

  /// A solid cube standing in the world with its centre at `centre`.
  static ObjectState cube_at(const Eigen::Vector3d& centre, double side) {
    ObjectState object;
    object.geometry = box_geometry(Eigen::Vector3d::Constant(side));
    object.pose = testing::translation(centre.x(), centre.y(), centre.z());
    return object;
  }

  /// Pairs (i, j) of nodes of `roadmap` whose straight motion collides at the default query
  /// density, so that a query between them must go through the roadmap.
  std::vector<std::pair<int, int>> pairs_blocked_directly(const Roadmap& roadmap,
                                                          std::size_t count) const {
    std::vector<std::pair<int, int>> pairs;
    const int n = static_cast<int>(roadmap.num_nodes());
    for (int i = 0; i < n && pairs.size() < count; i += 7) {
      for (int j = n - 1; j > i && pairs.size() < count; j -= 13) {
        if (motion_in_collision(*world_, roadmap.arm(), roadmap.nodes()[i], roadmap.nodes()[j],
                                q_home_, {})) {
          pairs.emplace_back(i, j);
        }
      }
    }
    return pairs;
  }

  std::string scratch_;
};

double path_length(const std::vector<Eigen::VectorXd>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

/// Index of the node equal to `q`, -1 when none is.
int node_index(const Roadmap& roadmap, const Eigen::VectorXd& q) {
  for (std::size_t i = 0; i < roadmap.num_nodes(); ++i) {
    if (roadmap.nodes()[i] == q) return static_cast<int>(i);
  }
  return -1;
}

/// The `k` nodes nearest `q`, nearest first (ties by index), as a query connects its ends.
std::vector<int> nearest_nodes(const Roadmap& roadmap, const Eigen::VectorXd& q, int k) {
  std::vector<std::pair<double, int>> near;
  for (std::size_t i = 0; i < roadmap.num_nodes(); ++i) {
    near.emplace_back((roadmap.nodes()[i] - q).norm(), static_cast<int>(i));
  }
  std::sort(near.begin(), near.end());
  std::vector<int> out;
  for (int i = 0; i < k && i < static_cast<int>(near.size()); ++i) out.push_back(near[i].second);
  return out;
}

/// Length of the shortest path from `start` to `goal` over the roadmap's edges, the start and the
/// goal each joined to its `k` nearest nodes, without the direct start–goal segment (Dijkstra,
/// written independently of Roadmap::query).
double shortest_through_roadmap(const Roadmap& roadmap, const Eigen::VectorXd& start,
                                const Eigen::VectorXd& goal, int k) {
  const int n = static_cast<int>(roadmap.num_nodes());
  const int s = n, g = n + 1;
  std::vector<std::vector<std::pair<int, double>>> adjacency(n + 2);
  auto link = [&](int a, int b, double w) {
    adjacency[a].emplace_back(b, w);
    adjacency[b].emplace_back(a, w);
  };
  for (const auto& [i, j] : roadmap.edges()) {
    link(i, j, (roadmap.nodes()[i] - roadmap.nodes()[j]).norm());
  }
  for (int i : nearest_nodes(roadmap, start, k)) link(s, i, (roadmap.nodes()[i] - start).norm());
  for (int i : nearest_nodes(roadmap, goal, k)) link(g, i, (roadmap.nodes()[i] - goal).norm());
  std::vector<double> cost(n + 2, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  cost[s] = 0.0;
  open.emplace(0.0, s);
  while (!open.empty()) {
    const auto [c, v] = open.top();
    open.pop();
    if (c > cost[v]) continue;
    for (const auto& [u, w] : adjacency[v]) {
      if (c + w < cost[u]) {
        cost[u] = c + w;
        open.emplace(cost[u], u);
      }
    }
  }
  return cost[g];
}

/// Expects `what` to throw std::invalid_argument whose message mentions `name`.
void expect_invalid(const std::function<void()>& what, const std::string& name) {
  try {
    what();
    ADD_FAILURE() << "no exception for " << name;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos)
        << "message '" << e.what() << "' does not name " << name;
  }
}

TEST_F(RoadmapTest, NodesAreCollisionFreeAndWithinJointLimits) {
  for (int arm = 0; arm < 2; ++arm) {
    const Roadmap& roadmap = roadmaps_[arm];
    EXPECT_EQ(roadmap.arm(), arm);
    // Only the few milestones that got no edge are dropped.
    EXPECT_LE(roadmap.num_nodes(), static_cast<std::size_t>(params_.roadmap_nodes));
    EXPECT_GE(roadmap.num_nodes(), static_cast<std::size_t>(0.9 * params_.roadmap_nodes));
    for (const Eigen::VectorXd& q : roadmap.nodes()) {
      ASSERT_EQ(q.size(), robot_->arm(arm).dof());
      EXPECT_TRUE(robot_->within_limits(arm, q)) << q.transpose();
      EXPECT_FALSE(state_in_collision(arm, q)) << q.transpose();
    }
  }
}

TEST_F(RoadmapTest, EdgesAreSortedDistinctPairsAndEveryNodeHasOne) {
  for (int arm = 0; arm < 2; ++arm) {
    const Roadmap& roadmap = roadmaps_[arm];
    const auto edges = roadmap.edges();
    EXPECT_EQ(edges.size(), roadmap.num_edges());
    EXPECT_TRUE(std::is_sorted(edges.begin(), edges.end()));
    EXPECT_EQ(std::adjacent_find(edges.begin(), edges.end()), edges.end()) << "a repeated edge";
    std::vector<int> degree(roadmap.num_nodes(), 0);
    for (const auto& [i, j] : edges) {
      ASSERT_LT(i, j);
      ASSERT_GE(i, 0);
      ASSERT_LT(j, static_cast<int>(roadmap.num_nodes()));
      ++degree[i];
      ++degree[j];
    }
    EXPECT_EQ(std::count(degree.begin(), degree.end(), 0), 0) << "a node without an edge";
  }
}

/// The edge check of one arm per test (each some 10,000 collision checks).
class RoadmapEdgeTest : public RoadmapTest, public ::testing::WithParamInterface<int> {};

TEST_P(RoadmapEdgeTest, EveryEdgeIsCollisionFreeAtTheBuildResolution) {
  const int arm = GetParam();
  const double resolution = RoadmapParams().build_resolution;
  ASSERT_FALSE(world_->in_collision(q_home_));  // so the checks below need only the moving arm
  const Roadmap roadmap = small_roadmap(arm);
  ASSERT_GT(roadmap.num_edges(), roadmap.num_nodes());
  std::size_t checked = 0;
  for (const auto& [i, j] : roadmap.edges()) {
    const Eigen::VectorXd& a = roadmap.nodes()[i];
    const Eigen::VectorXd& b = roadmap.nodes()[j];
    // States no more than `resolution` apart (Euclidean over the joints), endpoints included.
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / resolution)));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::VectorXd q = a + (b - a) * (static_cast<double>(k) / steps);
      ++checked;
      ASSERT_FALSE(state_in_collision(arm, q, {}, true))
          << "edge " << i << "-" << j << " collides at " << k << "/" << steps;
    }
  }
  EXPECT_GT(checked, 2 * roadmap.num_edges());
}

INSTANTIATE_TEST_SUITE_P(BothArms, RoadmapEdgeTest, ::testing::Values(0, 1),
                         [](const auto& info) { return info.param == 0 ? "left" : "right"; });

TEST_F(RoadmapTest, QueryFollowsRoadmapEdgesAndReturnsTheShortestFreePath) {
  const Roadmap& roadmap = roadmaps_[kLeft];
  const RoadmapQueryParams query;
  const auto pairs = pairs_blocked_directly(roadmap, 4);
  ASSERT_EQ(pairs.size(), 4u);
  const auto edges = roadmap.edges();
  const std::set<std::pair<int, int>> edge_set(edges.begin(), edges.end());
  int shortest_checked = 0;
  for (const auto& [i, j] : pairs) {
    SCOPED_TRACE("nodes " + std::to_string(i) + " to " + std::to_string(j));
    const Eigen::VectorXd& start = roadmap.nodes()[i];
    const Eigen::VectorXd& goal = roadmap.nodes()[j];
    const RoadmapQueryResult result = roadmap.query(*world_, start, goal, q_home_, {}, query);
    ASSERT_TRUE(result.found);
    ASSERT_GE(result.path.size(), 3u);  // the direct motion collides: through a node at least
    EXPECT_EQ(result.path.front(), start);
    EXPECT_EQ(result.path.back(), goal);
    // Each failed search dropped one colliding edge, the direct motion first.
    EXPECT_GE(result.edges_invalidated, 1);
    EXPECT_EQ(result.searches, result.edges_invalidated + 1);
    EXPECT_GT(result.states_checked, 2u);
    // Between the ends: nodes of the roadmap, consecutive ones joined by an edge; the first and
    // the last among the k nodes nearest the start and the goal.
    std::vector<int> via;
    for (std::size_t k = 1; k + 1 < result.path.size(); ++k) {
      via.push_back(node_index(roadmap, result.path[k]));
      ASSERT_GE(via.back(), 0) << "waypoint " << k << " is not a roadmap node";
    }
    for (std::size_t k = 1; k < via.size(); ++k) {
      EXPECT_TRUE(edge_set.count(std::minmax(via[k - 1], via[k])))
          << via[k - 1] << "-" << via[k] << " is not an edge";
    }
    const auto near_start = nearest_nodes(roadmap, start, query.connect_k);
    const auto near_goal = nearest_nodes(roadmap, goal, query.connect_k);
    EXPECT_NE(std::find(near_start.begin(), near_start.end(), via.front()), near_start.end());
    EXPECT_NE(std::find(near_goal.begin(), near_goal.end(), via.back()), near_goal.end());
    // Every segment is free at the query's density.
    for (std::size_t k = 1; k < result.path.size(); ++k) {
      EXPECT_FALSE(motion_in_collision(*world_, kLeft, result.path[k - 1], result.path[k], q_home_,
                                       {}, query.check))
          << "segment " << k;
    }
    // Its cost, the sum of its segment lengths, is the shortest over the roadmap's edges, and
    // equal to it when the direct motion was the only edge dropped.
    const double shortest = shortest_through_roadmap(roadmap, start, goal, query.connect_k);
    const double length = path_length(result.path);
    EXPECT_GE(length, shortest - 1e-9);
    if (result.edges_invalidated == 1) {
      EXPECT_NEAR(length, shortest, 1e-9 * shortest);
      ++shortest_checked;
    }
  }
  EXPECT_GE(shortest_checked, 1);
}

TEST_F(RoadmapTest, QueryTakesTheDirectMotionWhenItIsFree) {
  const Roadmap& roadmap = roadmaps_[kLeft];
  const Eigen::VectorXd& start = roadmap.nodes()[0];
  const auto edges = roadmap.edges();
  // The first edge of node 0: free at the build resolution; the query re-checks it densely.
  const auto edge = std::find_if(edges.begin(), edges.end(), [&](const auto& e) {
    return e.first == 0 &&
           !motion_in_collision(*world_, kLeft, start, roadmap.nodes()[e.second], q_home_, {});
  });
  ASSERT_NE(edge, edges.end());
  const Eigen::VectorXd& goal = roadmap.nodes()[edge->second];
  const RoadmapQueryResult result = roadmap.query(*world_, start, goal, q_home_, {});
  ASSERT_TRUE(result.found);
  ASSERT_EQ(result.path.size(), 2u);
  EXPECT_EQ(result.path[0], start);
  EXPECT_EQ(result.path[1], goal);
  EXPECT_EQ(result.searches, 1);
  EXPECT_EQ(result.edges_invalidated, 0);
}

TEST_F(RoadmapTest, QueryDropsEdgesThroughAnObjectAndGoesAround) {
  const Roadmap& roadmap = roadmaps_[kLeft];
  const auto pairs = pairs_blocked_directly(roadmap, 1);
  ASSERT_EQ(pairs.size(), 1u);
  const Eigen::VectorXd& start = roadmap.nodes()[pairs[0].first];
  const Eigen::VectorXd& goal = roadmap.nodes()[pairs[0].second];
  const RoadmapQueryResult free_space = roadmap.query(*world_, start, goal, q_home_, {});
  ASSERT_TRUE(free_space.found);
  ASSERT_GE(free_space.path.size(), 3u);
  // A 10 cm cube where the tool passes on the way through the first roadmap node.
  const Eigen::Vector3d tool = robot_->tip_pose(kLeft, free_space.path[1]).translation();
  const ObjectState cube = cube_at(tool, 0.10);
  ASSERT_FALSE(state_in_collision(kLeft, start, cube));
  ASSERT_FALSE(state_in_collision(kLeft, goal, cube));
  ASSERT_TRUE(state_in_collision(kLeft, free_space.path[1], cube));

  const RoadmapQueryResult around = roadmap.query(*world_, start, goal, q_home_, cube);
  EXPECT_GE(around.edges_invalidated, free_space.edges_invalidated);
  // The milestone in the cube is found colliding itself (Lazy PRM checks a path's milestones
  // before its edges), and each failed search dropped a milestone or an edge at least.
  EXPECT_GE(around.nodes_invalidated, 1);
  EXPECT_LE(around.searches, around.edges_invalidated + around.nodes_invalidated + 1);
  ASSERT_TRUE(around.found);
  EXPECT_GE(path_length(around.path), path_length(free_space.path) - 1e-9);
  for (std::size_t k = 1; k < around.path.size(); ++k) {
    EXPECT_FALSE(state_in_collision(kLeft, around.path[k], cube)) << "waypoint " << k;
    EXPECT_FALSE(
        motion_in_collision(*world_, kLeft, around.path[k - 1], around.path[k], q_home_, cube))
        << "segment " << k;
  }
}

TEST_F(RoadmapTest, QueriesOfOneSceneShareAMemoAndFindThePathsFoundWithoutIt) {
  const Roadmap& roadmap = roadmaps_[kLeft];
  const auto pairs = pairs_blocked_directly(roadmap, 3);
  ASSERT_EQ(pairs.size(), 3u);
  const Eigen::VectorXd& start = roadmap.nodes()[pairs[0].first];
  const RoadmapQueryResult free_space =
      roadmap.query(*world_, start, roadmap.nodes()[pairs[0].second], q_home_, {});
  ASSERT_TRUE(free_space.found);
  ASSERT_GE(free_space.path.size(), 3u);
  // A cube on the free path, so that the queries below drop milestones and edges.
  const ObjectState cube = cube_at(robot_->tip_pose(kLeft, free_space.path[1]).translation(), 0.10);
  ASSERT_FALSE(state_in_collision(kLeft, start, cube));

  RoadmapQueryMemo memo;
  EXPECT_FALSE(memo.bound());
  std::uint64_t with_memo = 0, without = 0;
  int queries_found = 0;
  for (const auto& [i, j] : pairs) {
    SCOPED_TRACE("to node " + std::to_string(j));
    const Eigen::VectorXd& goal = roadmap.nodes()[j];
    if (state_in_collision(kLeft, goal, cube)) continue;
    const RoadmapQueryResult alone = roadmap.query(*world_, start, goal, q_home_, cube);
    const RoadmapQueryResult shared = roadmap.query(*world_, start, goal, q_home_, cube, {}, &memo);
    ASSERT_EQ(shared.found, alone.found);
    EXPECT_EQ(shared.path, alone.path);
    EXPECT_LE(shared.states_checked, alone.states_checked);
    with_memo += shared.states_checked;
    without += alone.states_checked;
    queries_found += alone.found;
    // The same query again learns nothing new: it checks its two ends and searches once.
    const RoadmapQueryResult again = roadmap.query(*world_, start, goal, q_home_, cube, {}, &memo);
    EXPECT_EQ(again.path, alone.path);
    EXPECT_EQ(again.states_checked, 2u);
    EXPECT_EQ(again.edges_invalidated + again.nodes_invalidated, 0);
    EXPECT_EQ(again.searches, 1);
  }
  EXPECT_GE(queries_found, 1);
  EXPECT_TRUE(memo.bound());
  EXPECT_GE(memo.nodes_known(), 1u);
  EXPECT_GE(memo.edges_known(), 1u);
  // The start's neighbourhood is shared by the three queries: later ones check less.
  EXPECT_LT(with_memo, without);

  // A memo belongs to one roadmap, scene, object and density.
  const ObjectState elsewhere =
      cube_at(cube.pose.translation() + Eigen::Vector3d(0, 0, 0.01), 0.10);
  const Eigen::VectorXd& goal = roadmap.nodes()[pairs[0].second];
  EXPECT_TRUE(memo.matches(roadmap, q_home_, cube, RoadmapQueryParams().check));
  EXPECT_FALSE(memo.matches(roadmap, q_home_, elsewhere, RoadmapQueryParams().check));
  expect_invalid([&] { roadmap.query(*world_, start, goal, q_home_, elsewhere, {}, &memo); },
                 "memo");
  std::vector<Eigen::VectorXd> other_arm_moved = q_home_;
  other_arm_moved[1 - kLeft] = roadmaps_[1 - kLeft].nodes()[0];
  expect_invalid([&] { roadmap.query(*world_, start, goal, other_arm_moved, cube, {}, &memo); },
                 "memo");
  RoadmapQueryParams finer;
  finer.check.max_cartesian_step = 0.005;
  expect_invalid([&] { roadmap.query(*world_, start, goal, q_home_, cube, finer, &memo); }, "memo");
  const Roadmap& right = roadmaps_[1 - kLeft];
  EXPECT_FALSE(memo.matches(right, q_home_, cube, RoadmapQueryParams().check));
  // This arm's own entry of the scene is not part of it.
  std::vector<Eigen::VectorXd> own_arm_moved = q_home_;
  own_arm_moved[kLeft] = roadmap.nodes()[1];
  EXPECT_TRUE(memo.matches(roadmap, own_arm_moved, cube, RoadmapQueryParams().check));
}

TEST_F(RoadmapTest, QueryFromAStateInCollisionFailsWithoutSearching) {
  const Roadmap& roadmap = roadmaps_[kLeft];
  const Eigen::VectorXd& start = roadmap.nodes()[0];
  const Eigen::VectorXd& goal = roadmap.nodes()[1];
  const ObjectState on_tool = cube_at(robot_->tip_pose(kLeft, start).translation(), 0.05);
  ASSERT_TRUE(state_in_collision(kLeft, start, on_tool));
  const RoadmapQueryResult result = roadmap.query(*world_, start, goal, q_home_, on_tool);
  EXPECT_FALSE(result.found);
  EXPECT_TRUE(result.path.empty());
  EXPECT_EQ(result.searches, 0);
  EXPECT_EQ(result.states_checked, 1u);
}

TEST_F(RoadmapTest, MotionCheckStepsNoFurtherThanItsLimits) {
  const Roadmap& roadmap = roadmaps_[kLeft];
  const Eigen::VectorXd& a = roadmap.nodes()[0];
  std::uint64_t states = 0;
  EXPECT_FALSE(motion_in_collision(*world_, kLeft, a, a, q_home_, {}, {}, &states));
  EXPECT_EQ(states, 2u);  // the two endpoints

  const Eigen::VectorXd& b = roadmap.nodes()[roadmap.edges().front().second];
  MotionCheckParams check;
  check.max_joint_step = 0.05;
  check.max_cartesian_step = 0.02;
  states = 0;
  const bool collides = motion_in_collision(*world_, kLeft, a, b, q_home_, {}, check, &states);
  ASSERT_FALSE(collides);  // every state was checked
  const double joint_steps = (b - a).cwiseAbs().maxCoeff() / check.max_joint_step;
  const double tool_steps =
      (robot_->tip_pose(kLeft, b).translation() - robot_->tip_pose(kLeft, a).translation()).norm() /
      check.max_cartesian_step;
  EXPECT_GE(static_cast<double>(states - 1), std::max(joint_steps, tool_steps) - 1e-9);

  // An object on the tool at the end of the motion is found.
  const ObjectState at_end = cube_at(robot_->tip_pose(kLeft, b).translation(), 0.05);
  EXPECT_TRUE(motion_in_collision(*world_, kLeft, a, b, q_home_, at_end, check));
}

TEST_F(RoadmapTest, SameSeedGrowsTheSameRoadmapAndAnotherSeedAnother) {
  const Roadmap first = Roadmap::build_or_load(*world_, kLeft, small_params(12, 3, ""));
  const Roadmap again = Roadmap::build_or_load(*world_, kLeft, small_params(12, 3, ""));
  const Roadmap other = Roadmap::build_or_load(*world_, kLeft, small_params(12, 4, ""));
  EXPECT_FALSE(first.loaded_from_cache());
  EXPECT_TRUE(first.cache_file().empty());
  ASSERT_GE(first.num_nodes(), 10u);
  EXPECT_EQ(first.nodes(), again.nodes());
  EXPECT_EQ(first.edges(), again.edges());
  EXPECT_EQ(first.key(), again.key());
  EXPECT_NE(first.key(), other.key());
  EXPECT_NE(first.nodes(), other.nodes());
}

TEST_F(RoadmapTest, CacheStoresTheRoadmapAndLoadsItBackUnchanged) {
  const std::string cache = scratch_dir();
  const RoadmapParams params = small_params(12, 5, cache);
  const Roadmap grown = Roadmap::build_or_load(*world_, kLeft, params);
  EXPECT_FALSE(grown.loaded_from_cache());
  ASSERT_FALSE(grown.cache_file().empty());
  EXPECT_TRUE(std::filesystem::exists(grown.cache_file()));
  EXPECT_EQ(std::filesystem::path(grown.cache_file()).parent_path(), std::filesystem::path(cache));
  const std::string file_name = std::filesystem::path(grown.cache_file()).filename().string();
  EXPECT_NE(file_name.find(grown.key()), std::string::npos) << file_name;
  EXPECT_NE(file_name.find(robot_->arm(kLeft).spec.name), std::string::npos) << file_name;

  const Roadmap loaded = Roadmap::build_or_load(*world_, kLeft, params);
  EXPECT_TRUE(loaded.loaded_from_cache());
  EXPECT_EQ(loaded.cache_file(), grown.cache_file());
  EXPECT_EQ(loaded.nodes(), grown.nodes());  // bit for bit
  EXPECT_EQ(loaded.edges(), grown.edges());

  // Other parameters are another roadmap, in another file of the same folder.
  const Roadmap other = Roadmap::build_or_load(*world_, kLeft, small_params(10, 5, cache));
  EXPECT_FALSE(other.loaded_from_cache());
  EXPECT_NE(other.cache_file(), grown.cache_file());
  EXPECT_TRUE(std::filesystem::exists(grown.cache_file()));
}

TEST_F(RoadmapTest, TwoBuildsOfOneRoadmapIntoOneCacheAtOnceBothSucceed) {
  // Two workers starting on a fresh cache (a benchmark's first two trials) grow the same roadmap
  // and store it at the same moment: each gets it, the cache holds it once, and no scratch file
  // is left behind.
  const std::string cache = scratch_dir();
  const RoadmapParams params = small_params(120, 9, cache);
  std::vector<Roadmap> built;
  std::mutex mutex;
  std::vector<std::string> errors;
  std::vector<std::thread> workers;
  for (int k = 0; k < 2; ++k) {
    workers.emplace_back([&] {
      try {
        Roadmap r = Roadmap::build_or_load(*world_, kLeft, params);
        const std::lock_guard<std::mutex> lock(mutex);
        built.push_back(std::move(r));
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mutex);
        errors.emplace_back(e.what());
      }
    });
  }
  for (auto& w : workers) w.join();
  ASSERT_TRUE(errors.empty()) << errors.front();
  ASSERT_EQ(built.size(), 2u);
  EXPECT_EQ(built[0].nodes(), built[1].nodes());
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(cache)) {
    files.push_back(entry.path().filename().string());
  }
  EXPECT_EQ(files, std::vector<std::string>{
                       std::filesystem::path(built[0].cache_file()).filename().string()});
  const Roadmap loaded = Roadmap::build_or_load(*world_, kLeft, params);
  EXPECT_TRUE(loaded.loaded_from_cache());
  EXPECT_EQ(loaded.nodes(), built[0].nodes());
}

TEST_F(RoadmapTest, ProgressIsReportedAndACancelledBuildCachesNothing) {
  std::vector<RoadmapProgress> reports;
  RoadmapParams params = small_params(12, 5, "");
  params.progress = [&](const RoadmapProgress& p) {
    reports.push_back(p);
    return true;
  };
  const Roadmap grown = Roadmap::build_or_load(*world_, kLeft, params);
  ASSERT_FALSE(reports.empty());
  EXPECT_TRUE(reports.back().done);
  EXPECT_FALSE(reports.back().loaded);
  EXPECT_EQ(reports.back().arm, kLeft);
  EXPECT_EQ(reports.back().target, 12u);
  EXPECT_EQ(reports.back().milestones, grown.num_nodes());
  for (std::size_t i = 0; i + 1 < reports.size(); ++i) EXPECT_FALSE(reports[i].done);

  // A build far too long to finish, cancelled at its first report: it throws and stores no file.
  const std::string cache = scratch_dir();
  RoadmapParams long_build = small_params(1000000, 5, cache);
  int calls = 0;
  long_build.progress = [&](const RoadmapProgress& p) {
    ++calls;
    EXPECT_FALSE(p.done);
    EXPECT_LT(p.milestones, p.target);
    return false;
  };
  EXPECT_THROW(Roadmap::build_or_load(*world_, kLeft, long_build), std::runtime_error);
  EXPECT_EQ(calls, 1);
  EXPECT_FALSE(std::filesystem::exists(cache) && !std::filesystem::is_empty(cache));
}

TEST_F(RoadmapTest, ThePlannerBuildsBothArmsAtOnceAsIfOneAfterTheOther) {
  PlannerParams params = params_;
  params.roadmap_nodes = 40;
  params.seed = 11;
  std::mutex mutex;
  std::set<int> done;
  const ManipulationPlanner planner(*robot_, environment_, params, nullptr,
                                    [&](const RoadmapProgress& p) {
                                      const std::lock_guard<std::mutex> lock(mutex);
                                      if (p.done) done.insert(p.arm);
                                      return true;
                                    });
  EXPECT_EQ(done, (std::set<int>{0, 1}));
  for (int arm = 0; arm < 2; ++arm) {
    const Roadmap alone = Roadmap::build_or_load(*world_, arm, small_params(40, 11, ""));
    EXPECT_EQ(planner.roadmap(arm).nodes(), alone.nodes()) << "arm " << arm;
    EXPECT_EQ(planner.roadmap(arm).edges(), alone.edges()) << "arm " << arm;
  }
}

TEST_F(RoadmapTest, RejectsBadParametersAndQueries) {
  const auto bad_build = [&](auto change, const std::string& name) {
    RoadmapParams params = small_params(30, 0, "");
    change(params);
    expect_invalid([&] { params.validate(); }, name);
    expect_invalid([&] { Roadmap::build_or_load(*world_, kLeft, params); }, name);
  };
  bad_build([](RoadmapParams& p) { p.nodes = 0; }, "nodes");
  bad_build([](RoadmapParams& p) { p.nodes = 1; }, "nodes");
  bad_build([](RoadmapParams& p) { p.build_resolution = 0.0; }, "build_resolution");
  bad_build([](RoadmapParams& p) { p.build_resolution = std::nan(""); }, "build_resolution");
  bad_build([](RoadmapParams& p) { p.build_time_limit = -1.0; }, "build_time_limit");
  bad_build([](RoadmapParams& p) { p.build_time_limit = INFINITY; }, "build_time_limit");
  expect_invalid([&] { Roadmap::build_or_load(*world_, 2, small_params(30, 0, "")); }, "arm");

  const auto bad_query = [](auto change, const std::string& name) {
    RoadmapQueryParams query;
    change(query);
    expect_invalid([&] { query.validate(); }, name);
  };
  EXPECT_NO_THROW(RoadmapQueryParams().validate());
  bad_query([](RoadmapQueryParams& q) { q.connect_k = 0; }, "connect_k");
  bad_query([](RoadmapQueryParams& q) { q.max_searches = 0; }, "max_searches");
  bad_query([](RoadmapQueryParams& q) { q.time_limit = std::nan(""); }, "time_limit");
  bad_query([](RoadmapQueryParams& q) { q.check.max_joint_step = 0.0; }, "max_joint_step");
  bad_query([](RoadmapQueryParams& q) { q.check.max_cartesian_step = -0.01; },
            "max_cartesian_step");

  const Roadmap& roadmap = roadmaps_[kLeft];
  const Eigen::VectorXd q = roadmap.nodes()[0];
  const Eigen::VectorXd short_q = q.head(6);
  Eigen::VectorXd not_finite = q;
  not_finite[3] = std::nan("");
  Eigen::VectorXd beyond = q;
  beyond[0] = robot_->arm(kLeft).upper[0] + 0.1;
  expect_invalid([&] { roadmap.query(*world_, short_q, q, q_home_, {}); }, "start");
  expect_invalid([&] { roadmap.query(*world_, q, not_finite, q_home_, {}); }, "goal");
  expect_invalid([&] { roadmap.query(*world_, q, beyond, q_home_, {}); }, "goal");
  expect_invalid([&] { roadmap.query(*world_, q, q, {q_home_[0]}, {}); }, "scene");
  // The query and the motion check validate their settings: a zero step would check the end
  // points of a motion only and let a colliding one through.
  RoadmapQueryParams zero_steps;
  zero_steps.check.max_joint_step = 0.0;
  expect_invalid([&] { roadmap.query(*world_, q, q, q_home_, {}, zero_steps); }, "max_joint_step");
  expect_invalid([&] { motion_in_collision(*world_, kLeft, q, q, q_home_, {}, zero_steps.check); },
                 "max_joint_step");
}

}  // namespace
}  // namespace cplace
