// The paper's perception and planning step from C++, against an installed cplace:
// a depth image and the target's mask become the object model (S and U), the samplers give vacuum
// and finger grasps and the generator placements into the opening, and the planner looks for a
// pick-place over S ∪ U, then, when there is none, over S (the pick that keeps the task solvable,
// before the robot shows the object to the camera). It prints the plan's mode, actions and timings
// and checks the plan once more with the planner's dense `verify`.
//
//   cplace_pipeline SCENE_DIR URDF [ROADMAP_NODES] [CACHE_DIR]
//
// SCENE_DIR holds scene.txt, depth.pgm and mask.pgm (write_scene.py writes them from the
// simulator; a robot's software would fill them from its camera). URDF is the robot, with its
// description (.arms) beside it. ROADMAP_NODES: milestones of each arm's PRM* roadmap (default
// 5000, the paper's; fewer for a quick run). CACHE_DIR: where the roadmaps are cached (default:
// none, they are built every run).

#include <cplace/grasp_sampler.h>
#include <cplace/manipulation_planner.h>
#include <cplace/object_model.h>
#include <cplace/placement_generator.h>
#include <cplace/pose.h>
#include <cplace/robot_model.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// A binary PGM (P5) as a row-major matrix of its samples (8 or 16 bits, big-endian).
Eigen::Matrix<std::uint16_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> read_pgm(
    const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read '" + path + "'");
  std::string magic;
  int width = 0, height = 0, maximum = 0;
  in >> magic >> width >> height >> maximum;
  in.get();  // the one whitespace before the samples
  if (magic != "P5" || width <= 0 || height <= 0 || maximum <= 0 || maximum > 65535) {
    throw std::invalid_argument("'" + path + "' is not a binary PGM");
  }
  const int bytes = maximum > 255 ? 2 : 1;
  std::vector<unsigned char> data(static_cast<std::size_t>(width) * height * bytes);
  if (!in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size()))) {
    throw std::invalid_argument("'" + path + "' is cut short");
  }
  Eigen::Matrix<std::uint16_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> image(height,
                                                                                      width);
  for (int i = 0; i < width * height; ++i) {
    image.data()[i] =
        bytes == 2 ? static_cast<std::uint16_t>(data[2 * i] << 8 | data[2 * i + 1]) : data[i];
  }
  return image;
}

Eigen::Isometry3d read_pose(std::istream& in) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) in >> m(r, c);
  }
  return cplace::rigid_transform_from_matrix(m, "scene.txt pose");
}

/// What scene.txt says: the camera, the table, the opening and the cell's boxes.
struct Scene {
  std::optional<cplace::CameraIntrinsics> intrinsics;  // validated when read
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  double table_height = 0.0;
  cplace::Opening opening;
  cplace::Environment environment;
};

Scene read_scene(const std::string& dir) {
  std::ifstream in(dir + "/scene.txt");
  if (!in) throw std::invalid_argument("cannot read '" + dir + "/scene.txt'");
  Scene scene;
  bool camera = false, pose = false, table = false, opening = false;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string key;
    if (!(fields >> key) || key[0] == '#') continue;
    if (key == "intrinsics") {
      double fx = 0, fy = 0, cx = 0, cy = 0;
      int width = 0, height = 0;
      camera = static_cast<bool>(fields >> fx >> fy >> cx >> cy >> width >> height);
      if (camera) scene.intrinsics.emplace(fx, fy, cx, cy, width, height);
    } else if (key == "T_world_camera") {
      scene.T_world_camera = read_pose(fields);
      pose = static_cast<bool>(fields);
    } else if (key == "table_height") {
      table = static_cast<bool>(fields >> scene.table_height);
    } else if (key == "opening") {
      scene.opening.T_world_opening = read_pose(fields);
      opening = static_cast<bool>(fields >> scene.opening.size.x() >> scene.opening.size.y() >>
                                  scene.opening.depth);
    } else if (key == "box") {
      std::string name;
      fields >> name;
      const Eigen::Isometry3d T = read_pose(fields);
      Eigen::Vector3d size;
      if (!(fields >> size.x() >> size.y() >> size.z())) {
        throw std::invalid_argument("scene.txt: box '" + name + "' needs a pose and a size");
      }
      scene.environment.add_box(name, T, size);
    } else {
      throw std::invalid_argument("scene.txt: unknown line '" + line + "'");
    }
  }
  if (!(camera && pose && table && opening)) {
    throw std::invalid_argument(
        "scene.txt: expected the intrinsics, T_world_camera, table_height and opening lines");
  }
  scene.opening.validate();
  return scene;
}

void print_plan(const cplace::PlanResult& result, const std::string& belief) {
  const auto& s = result.stats;
  std::cout << "plan over " << belief << ": " << cplace::to_string(result.status) << " in "
            << std::fixed << std::setprecision(2) << s.planning_time << " s (" << s.grasps_tried
            << " grasps, " << s.placements_tried << " placements, " << s.roadmap_queries
            << " roadmap queries)\n";
  if (!result.solved()) {
    for (const auto& [why, count] : s.rejections)
      std::cout << "  rejected " << count << ": " << why << "\n";
    return;
  }
  const cplace::Plan& plan = result.plan;
  std::cout << "  mode " << plan.mode << ", release " << std::setprecision(3) << plan.release_height
            << " m above the placement\n";
  for (const cplace::Action& a : plan.actions) {
    std::cout << "  " << std::left << std::setw(8) << cplace::to_string(a.type) << std::setw(14)
              << a.label << (a.arm == 0 ? "left " : "right") << "  " << a.path.size()
              << " waypoints" << (a.carrying ? ", carrying" : "") << std::right << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 5) {
    std::cerr << "usage: cplace_pipeline SCENE_DIR URDF [ROADMAP_NODES] [CACHE_DIR]\n";
    return 2;
  }
  try {
    const std::string dir = argv[1];
    const Scene scene = read_scene(dir);
    const auto depth_mm = read_pgm(dir + "/depth.pgm");
    const auto mask = read_pgm(dir + "/mask.pgm");
    const cplace::DepthImage depth = depth_mm.cast<float>() / 1000.0f;  // 0 stays "no return"
    const cplace::MaskImage target = (mask.array() > 0).cast<std::uint8_t>();

    // Perception: S and U from the first view (Sec. IV).
    auto start = Clock::now();
    const cplace::ObjectModel model = cplace::ObjectModel::from_view(
        *scene.intrinsics, depth, target, scene.T_world_camera, scene.table_height);
    std::cout << "model: S " << model.num_observed() << " voxels, U " << model.num_unobserved()
              << " voxels (" << std::fixed << std::setprecision(3) << seconds_since(start)
              << " s)\n";

    // Grasps and placements, over S ∪ U (conservative) and over S.
    start = Clock::now();
    const cplace::VacuumGraspSampler vacuum_sampler;
    const cplace::FingerGraspSampler finger_sampler;
    const cplace::PlacementGenerator generator;
    const auto task = cplace::PlacementTask::into_opening(scene.opening);
    struct Belief {
      const char* name;
      bool conservative;
    };
    std::cout << "grasps and placements (" << std::setprecision(3);
    std::vector<std::vector<cplace::Grasp>> vacuum, fingers;
    std::vector<std::vector<cplace::Placement>> placements;
    for (const Belief b : {Belief{"S u U", true}, Belief{"S", false}}) {
      vacuum.push_back(vacuum_sampler.sample(model, b.conservative));
      fingers.push_back(finger_sampler.sample(model, b.conservative));
      placements.push_back(generator.generate(model, task, b.conservative));
    }
    std::cout << seconds_since(start) << " s): over S u U " << vacuum[0].size() << " vacuum, "
              << fingers[0].size() << " finger, " << placements[0].size() << " placements; over S "
              << vacuum[1].size() << ", " << fingers[1].size() << ", " << placements[1].size()
              << "\n";

    // The planner: the robot, the cell, its roadmaps (built or loaded).
    start = Clock::now();
    const cplace::RobotModel robot = cplace::RobotModel::from_urdf(argv[2]);
    cplace::PlannerParams params;
    if (argc > 3) params.roadmap_nodes = std::stoi(argv[3]);
    if (argc > 4) params.cache_dir = argv[4];
    const cplace::ManipulationPlanner planner(robot, scene.environment, params);
    std::cout << "roadmaps: " << params.roadmap_nodes << " milestones per arm, "
              << (planner.roadmap(0).loaded_from_cache() ? "loaded" : "built") << " in "
              << std::setprecision(1) << seconds_since(start) << " s\n";

    // Plan over S ∪ U; when there is none, over S (Sec. V).
    const std::vector<Eigen::VectorXd> home = robot.home();
    const auto object = cplace::PlanningObject::from_model(model, true);
    for (int k = 0; k < 2; ++k) {
      const bool conservative = k == 0;
      const auto result = planner.plan(object, vacuum[k], fingers[k], placements[k], home[0],
                                       home[1], conservative);
      print_plan(result, conservative ? "S u U" : "S");
      if (!result.solved()) continue;
      const std::string verdict =
          planner.verify(result.plan, object, home[0], home[1], conservative);
      std::cout << "verify: " << (verdict.empty() ? "ok, collision-free" : verdict) << "\n";
      return verdict.empty() ? 0 : 1;
    }
    std::cout << "no plan over S u U or S from this view\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "cplace_pipeline: " << e.what() << "\n";
    return 2;
  }
}
