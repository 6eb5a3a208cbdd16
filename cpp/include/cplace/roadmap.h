#pragma once
/// One PRM* roadmap per arm (Sec. V; Karaman & Frazzoli 2011), grown with OMPL against the static
/// environment with the other arm at home, cached on disk with OMPL's PlannerDataStorage, and
/// searched lazily: edges are validated against what moves (object, carried object, other arm)
/// only when a shortest path uses them, and dropped for that query when they collide.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "cplace/collision_world.h"

namespace cplace {

/// How far the build of one arm's roadmap is.
struct RoadmapProgress {
  int arm = 0;
  std::size_t milestones = 0;  ///< grown so far (the target when loaded)
  std::size_t target = 0;      ///< RoadmapParams::nodes
  double seconds = 0.0;        ///< since the build (or load) started
  bool loaded = false;         ///< read from the cache, not grown
  bool done = false;           ///< the last report of this build
};

/// Receives RoadmapProgress reports (about 4 a second while growing, and one when done) on the
/// thread that builds the roadmap; returning false cancels the build, which then throws
/// std::runtime_error and caches nothing.
using RoadmapProgressCallback = std::function<bool(const RoadmapProgress&)>;

/// Settings of a roadmap.
struct RoadmapParams {
  /// Milestones of the roadmap (the paper: 5,000 per arm).
  int nodes = 5000;
  /// Largest joint-space step (radians, Euclidean over the arm's joints) between the states
  /// checked along an edge while the roadmap is grown; queries re-check edges densely.
  double build_resolution = 0.05;
  /// Seed of the sampling (same seed and world, same roadmap).
  std::uint64_t seed = 0;
  /// Where roadmaps are cached ("" = no cache).
  std::string cache_dir;
  /// Growing stops after this many seconds even with fewer nodes.
  double build_time_limit = 600.0;
  /// Progress reports (none when empty).
  RoadmapProgressCallback progress;

  void validate() const;
};

/// Density of the checks along a motion: no joint moves more than `max_joint_step` and no point of
/// the tool or of a carried object more than `max_cartesian_step` between two checked states.
struct MotionCheckParams {
  double max_joint_step = 0.017453292519943295;  ///< 1 degree
  double max_cartesian_step = 0.01;              ///< 1 cm

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
};

/// Readies `object` for the motion checks of `arm`: when `arm` carries it, its pairs with the
/// bodies rigid with the tip (CollisionWorld::collides_with_carrier) are checked now, once for
/// every state of the motions to come, and marked free (ObjectState::carrier_pairs_free). False
/// when they collide: then every state collides. Counts the check in `*states_checked`.
bool carried_pairs_checked(const CollisionWorld& world, int arm, ObjectState& object,
                           std::uint64_t* states_checked = nullptr);

/// True when some state of the straight joint-space motion of `arm` from `from` to `to` collides,
/// with the other arms at `scene[other]` and the object in `object`; checked at the density of
/// `check` (endpoints included). Counts the states checked in `*states_checked` when given.
bool motion_in_collision(const CollisionWorld& world, int arm, const Eigen::VectorXd& from,
                         const Eigen::VectorXd& to, const std::vector<Eigen::VectorXd>& scene,
                         const ObjectState& object, const MotionCheckParams& check = {},
                         std::uint64_t* states_checked = nullptr);

/// Limits of one roadmap query.
struct RoadmapQueryParams {
  /// Roadmap nodes that the start and the goal are each connected to.
  int connect_k = 10;
  /// Shortest-path searches before giving up (each after invalidating a colliding edge).
  int max_searches = 200;
  /// Seconds before giving up.
  double time_limit = 5.0;
  /// Density of the edge checks.
  MotionCheckParams check;

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
};

/// The outcome of a query.
struct RoadmapQueryResult {
  bool found = false;
  std::vector<Eigen::VectorXd> path;  ///< start, roadmap nodes..., goal
  int searches = 0;                   ///< shortest-path searches run
  int edges_invalidated = 0;          ///< edges found in collision in this query
  int nodes_invalidated = 0;          ///< milestones found in collision in this query
  std::uint64_t states_checked = 0;   ///< states collision-checked (milestones and along edges)
};

class Roadmap;

/// What queries have found out about one roadmap in one scene: which milestones and edges collide
/// and which are free, with the other arms and the object as they were. A planning call queries one
/// scene many times (one carry, a query per placement tried); with a memo each milestone and edge
/// is checked once over all of them, and a query learns nothing twice. The first query given an
/// empty memo binds it to its roadmap, scene, object and check density; `Roadmap::query` refuses a
/// memo bound to any other. The memo holds the object's geometry, so it cannot outlive it.
class RoadmapQueryMemo {
 public:
  /// Whether a query of `roadmap` in this scene may use the memo (true for an empty memo).
  bool matches(const Roadmap& roadmap, const std::vector<Eigen::VectorXd>& scene,
               const ObjectState& object, const MotionCheckParams& check) const;
  /// Whether a query has bound the memo.
  bool bound() const { return roadmap_ != nullptr; }
  /// Milestones and roadmap edges whose verdict is known (the queries' own edges, from their
  /// start and goal, are kept too).
  std::size_t nodes_known() const;
  std::size_t edges_known() const;

 private:
  friend class Roadmap;
  const void* roadmap_ = nullptr;  // the roadmap's milestones (their storage outlives moves)
  int arm_ = -1;
  std::vector<Eigen::VectorXd> scene_;  // the other arms' configurations (the arm's own empty)
  ObjectState object_;
  MotionCheckParams check_;
  std::vector<std::int8_t> nodes_;  // per milestone: 0 unknown, 1 free, -1 collides
  std::vector<std::int8_t> edges_;  // per edge (Roadmap::edge_id_): the same
  // A query's start or goal and the verdicts of its edges: to milestone i under key i, to the
  // end ends_[j] (j < this one's index) under key -(j + 1).
  struct End {
    Eigen::VectorXd q;
    std::unordered_map<int, std::int8_t> edges;
  };
  std::vector<End> ends_;
  int end_index(const Eigen::VectorXd& q);  // adds q when it is new
};

/// A PRM* roadmap of one arm.
class Roadmap {
 public:
  /// Loads the roadmap of `arm` from params.cache_dir when one with the same key exists, else grows
  /// it with OMPL's PRMstar and stores it there. The key hashes the world's digest (URDF text,
  /// environment, home configurations), the arm and the parameters.
  static Roadmap build_or_load(const CollisionWorld& world, int arm, const RoadmapParams& params);

  int arm() const { return arm_; }
  /// Milestones with at least one edge (OMPL's PRM exports a roadmap through its edges, so the
  /// few isolated milestones of the `nodes` grown are not kept).
  std::size_t num_nodes() const { return nodes_.size(); }
  std::size_t num_edges() const;
  const std::vector<Eigen::VectorXd>& nodes() const { return nodes_; }
  /// Edges as (i, j) with i < j, sorted.
  std::vector<std::pair<int, int>> edges() const;
  /// Whether the roadmap was read from the cache, and the seconds it took to build or load.
  bool loaded_from_cache() const { return loaded_; }
  double seconds() const { return seconds_; }
  /// The cache key and file ("" when there is no cache directory).
  const std::string& key() const { return key_; }
  const std::string& cache_file() const { return cache_file_; }

  /// A collision-free joint path of this roadmap's arm from `start` to `goal` with the scene at
  /// `scene` (one configuration per arm; this arm's entry is ignored) and the object in `object`.
  /// Every returned segment has been checked at query.check density.
  ///
  /// A lazy search (Bohlin & Kavraki's Lazy PRM): the shortest path over the milestones and edges
  /// not known to collide is checked, its milestones first, then its edges in order; what
  /// collides is dropped and the search repeats. With `memo` (see RoadmapQueryMemo) the verdicts
  /// of earlier queries in the same scene are used and this query's are kept; the path found is
  /// the one found without it, but for ties and the query's limits. Throws
  /// std::invalid_argument when `memo` was bound to another roadmap, scene, object or density.
  RoadmapQueryResult query(const CollisionWorld& world, const Eigen::VectorXd& start,
                           const Eigen::VectorXd& goal, const std::vector<Eigen::VectorXd>& scene,
                           const ObjectState& object, const RoadmapQueryParams& query = {},
                           RoadmapQueryMemo* memo = nullptr) const;

 private:
  int arm_ = 0;
  std::vector<Eigen::VectorXd> nodes_;
  std::vector<std::vector<std::pair<int, double>>> adjacency_;
  std::vector<std::vector<int>> edge_id_;  // edge_id_[v][k]: the edge of adjacency_[v][k]
  int edge_count_ = 0;
  bool loaded_ = false;
  double seconds_ = 0.0;
  std::string key_;
  std::string cache_file_;
};

}  // namespace cplace
