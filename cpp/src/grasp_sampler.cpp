#include "cplace/grasp_sampler.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace cplace {
namespace {

/// The finger placements' reach along the closing direction, a share of the opening a side: from
/// a sample on one face of a part, the hand closing across it sits half the part's thickness
/// inward (3 cm for the cracker box's 6 cm). With ±0.25 of the opening (2 cm), 3 placements, a
/// hand closing along the sample's normal never cleared a box 6 cm thick: its inner finger met
/// the box's side.
constexpr double kOffsetReach = 0.4;

void require(bool ok, const char* name, const char* expected) {
  if (!ok) throw std::invalid_argument(std::string(name) + ": expected " + expected);
}
bool positive(double v) { return std::isfinite(v) && v > 0.0; }

/// Read access to the voxel sets that a sampler plans against: S ∪ U when conservative, else S.
struct Occupancy {
  const ObjectModel& model;
  bool conservative;

  bool occupied(const VoxelKey& key) const {
    const std::uint64_t packed = pack_voxel_key(key);
    return model.observed().contains(packed) ||
           (conservative && model.unobserved().contains(packed));
  }
  bool observed(const VoxelKey& key) const {
    return model.observed().contains(pack_voxel_key(key));
  }
  /// Occupied with an empty face neighbour: on the boundary, where a tool from outside touches.
  bool on_surface(const VoxelKey& key) const {
    static const std::array<VoxelKey, 6> kFaces = {VoxelKey(1, 0, 0), VoxelKey(-1, 0, 0),
                                                   VoxelKey(0, 1, 0), VoxelKey(0, -1, 0),
                                                   VoxelKey(0, 0, 1), VoxelKey(0, 0, -1)};
    if (!occupied(key)) return false;
    for (const VoxelKey& face : kFaces) {
      if (!occupied(key + face)) return true;
    }
    return false;
  }
};

/// Centres of the occupied voxels on the surface (Occupancy::on_surface: a tool that comes from
/// outside touches them before anything inside), as structure-of-arrays for fast scans.
struct Boundary {
  std::vector<double> x, y, z;

  Boundary(const Occupancy& occupancy, const Points* obstacles) {
    auto add_set = [&](const VoxelSet& set) {
      for (const std::uint64_t packed : set) {
        const VoxelKey key = unpack_voxel_key(packed);
        if (occupancy.on_surface(key)) add(occupancy.model.centre_of(key));
      }
    };
    add_set(occupancy.model.observed());
    if (occupancy.conservative) add_set(occupancy.model.unobserved());
    if (obstacles != nullptr) {
      for (Eigen::Index i = 0; i < obstacles->rows(); ++i) {
        add(obstacles->row(i).transpose());  // obstacles block like unobserved space
      }
    }
  }
  void add(const Eigen::Vector3d& p) {
    x.push_back(p.x());
    y.push_back(p.y());
    z.push_back(p.z());
  }
  std::size_t size() const { return x.size(); }
};

/// Every occupied voxel centre (and obstacle point), bucketed in coarse cubic cells, for gathering
/// the solid around a point: what a closing finger sweeps need not be on the boundary.
struct Solid {
  double cell;
  std::vector<Eigen::Vector3d> points;
  std::vector<char> observed;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;

  Solid(const Occupancy& occupancy, const Points* obstacles, double cell_size) : cell(cell_size) {
    auto add = [&](const Eigen::Vector3d& p, bool is_observed) {
      cells[pack_voxel_key(cell_of(p))].push_back(static_cast<std::uint32_t>(points.size()));
      points.push_back(p);
      observed.push_back(is_observed ? 1 : 0);
    };
    for (const std::uint64_t k : occupancy.model.observed()) {
      add(occupancy.model.centre_of(unpack_voxel_key(k)), true);
    }
    if (occupancy.conservative) {
      for (const std::uint64_t k : occupancy.model.unobserved()) {
        add(occupancy.model.centre_of(unpack_voxel_key(k)), false);
      }
    }
    if (obstacles != nullptr) {
      for (Eigen::Index i = 0; i < obstacles->rows(); ++i)
        add(obstacles->row(i).transpose(), false);
    }
  }
  VoxelKey cell_of(const Eigen::Vector3d& p) const {
    return (p / cell).array().floor().cast<int>().matrix();
  }
  /// Indices of the points within `radius` of `centre`.
  void near(const Eigen::Vector3d& centre, double radius, std::vector<std::uint32_t>& out) const {
    out.clear();
    const VoxelKey low = cell_of(centre.array() - radius), high = cell_of(centre.array() + radius);
    for (int i = low.x(); i <= high.x(); ++i) {
      for (int j = low.y(); j <= high.y(); ++j) {
        for (int k = low.z(); k <= high.z(); ++k) {
          const auto it = cells.find(pack_voxel_key(i, j, k));
          if (it == cells.end()) continue;
          for (const std::uint32_t index : it->second) {
            if ((points[index] - centre).squaredNorm() <= radius * radius) out.push_back(index);
          }
        }
      }
    }
  }
};

/// Seeded draw of up to `count` keys of `set` without replacement (Fisher–Yates on the set's
/// deterministic iteration order, with a portable index draw).
std::vector<VoxelKey> draw_keys(const VoxelSet& set, int count, std::uint64_t seed) {
  std::vector<std::uint64_t> keys = set.keys();
  std::mt19937_64 rng(seed);
  const std::size_t n = std::min<std::size_t>(keys.size(), static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(rng() % (keys.size() - i));
    std::swap(keys[i], keys[j]);
  }
  std::vector<VoxelKey> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(unpack_voxel_key(keys[i]));
  return out;
}

/// Principal axes of the observed voxel centres within `radius` of voxel `key`: columns in order
/// of decreasing spread (the last is the surface normal, unoriented). False with fewer than 3.
template <typename Member>
bool local_axes_of(const ObjectModel& model, const VoxelKey& key, double radius, Member member,
                   Eigen::Matrix3d& axes) {
  const double res = model.resolution();
  const int k = static_cast<int>(std::ceil(radius / res));
  const Eigen::Vector3d centre = model.centre_of(key);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int count = 0;
  for (int i = -k; i <= k; ++i) {
    for (int j = -k; j <= k; ++j) {
      for (int l = -k; l <= k; ++l) {
        if ((i * i + j * j + l * l) * res * res > radius * radius) continue;
        const VoxelKey neighbour = key + VoxelKey(i, j, l);
        if (!member(neighbour)) continue;
        const Eigen::Vector3d d = model.centre_of(neighbour) - centre;
        sum += d;
        outer += d * d.transpose();
        ++count;
      }
    }
  }
  if (count < 3) return false;
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Matrix3d covariance = outer / count - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  // Eigen sorts eigenvalues ascending: reverse into decreasing spread.
  axes << solver.eigenvectors().col(2), solver.eigenvectors().col(1), solver.eigenvectors().col(0);
  return true;
}

bool local_axes(const ObjectModel& model, const VoxelKey& key, double radius,
                Eigen::Matrix3d& axes) {
  return local_axes_of(
      model, key, radius, [&](const VoxelKey& k) { return model.is_observed(k); }, axes);
}

/// Turns `normal` to point away from the occupied voxels around `key` (outward): the side along
/// which more of the next three voxel steps are empty.
Eigen::Vector3d outward(const Occupancy& occupancy, const VoxelKey& key,
                        const Eigen::Vector3d& normal) {
  const double res = occupancy.model.resolution();
  const Eigen::Vector3d centre = occupancy.model.centre_of(key);
  int balance = 0;
  for (int step = 1; step <= 3; ++step) {
    const Eigen::Vector3d offset = normal * (step * res);
    balance += occupancy.occupied(occupancy.model.key_of(centre + offset)) ? -1 : 1;
    balance -= occupancy.occupied(occupancy.model.key_of(centre - offset)) ? -1 : 1;
  }
  return balance >= 0 ? normal : Eigen::Vector3d(-normal);
}

/// A rotation whose z column is `z` (unit); x is chosen deterministically.
Eigen::Matrix3d frame_with_z(const Eigen::Vector3d& z) {
  const Eigen::Vector3d helper =
      std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = helper.cross(z).normalized();
  Eigen::Matrix3d r;
  r << x, z.cross(x), z;
  return r;
}

/// Index 0..5 of the box face whose outward normal is closest to `normal` (2·axis + (sign < 0)).
int face_of(const Eigen::Matrix3d& box_axes, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d along = box_axes.transpose() * normal;
  Eigen::Index axis = 0;
  along.cwiseAbs().maxCoeff(&axis);
  return 2 * static_cast<int>(axis) + (along[axis] < 0.0 ? 1 : 0);
}

/// The tilt (radians) of a pad's contact surface from the pad's face: a plane fitted by least
/// squares to each pad cell's outermost voxel (`grid`: nx cells a row along x, one row per step
/// along z, the value its coordinate along the closing axis), over the cells within three voxels
/// of the contact. `side` +1 for the pad at +y (its outermost voxel the largest y), -1 for the one
/// at -y. π/2 when fewer than three cells count.
double contact_tilt(const std::vector<double>& grid, int nx, double res, double side) {
  double extreme = -std::numeric_limits<double>::infinity();
  for (const double v : grid) {
    if (std::isfinite(v)) extreme = std::max(extreme, side * v);
  }
  const double band = 3.0 * res;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();  // x, z, y
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int n = 0;
  for (std::size_t c = 0; c < grid.size(); ++c) {
    if (!std::isfinite(grid[c]) || side * grid[c] < extreme - band) continue;
    const Eigen::Vector3d q(static_cast<double>(c % nx) * res, static_cast<double>(c / nx) * res,
                            side * grid[c]);
    sum += q;
    outer += q * q.transpose();
    ++n;
  }
  if (n < 3) return M_PI / 2;
  const Eigen::Matrix3d cov = outer / n - (sum / n) * (sum / n).transpose();
  // y = a x + b z + c about the cells' mean; a direction the cells do not span (a pad one cell
  // wide) gets no slope.
  const Eigen::Vector2d slope =
      cov.topLeftCorner<2, 2>().completeOrthogonalDecomposition().solve(cov.block<2, 1>(0, 2));
  return std::atan(slope.norm());
}

}  // namespace

void VacuumGraspParams::validate() const {
  require(num_samples > 0, "num_samples", "> 0");
  seal.validate();
  require(std::isfinite(surface_noise) && surface_noise >= 0, "surface_noise", ">= 0");
  require(std::isfinite(seal_fit_radius) && seal_fit_radius >= seal.cup_radius, "seal_fit_radius",
          ">= seal.cup_radius");
  require(std::isfinite(seal_margin) && seal_margin >= 0 &&
              seal_margin < std::min(seal.lip_compliance, seal.cup_depth),
          "seal_margin", ">= 0 and below seal.lip_compliance and seal.cup_depth");
  require(std::isfinite(seal_edge_margin) && seal_edge_margin >= 0, "seal_edge_margin", ">= 0");
  require(positive(normal_radius), "normal_radius", "> 0");
  require(positive(cup_collision_radius), "cup_collision_radius", "> 0");
  require(positive(cup_length), "cup_length", "> 0");
  require(positive(shaft_radius), "shaft_radius", "> 0");
  require(positive(shaft_length), "shaft_length", "> 0");
  require(positive(flange_radius), "flange_radius", "> 0");
  require(positive(flange_length), "flange_length", "> 0");
  require(tool_clearance_angle >= 0.0 && tool_clearance_angle < 1.5, "tool_clearance_angle",
          "in [0, 1.5) radians");
  require(max_per_face >= 0, "max_per_face", ">= 0");
}

void FingerGraspParams::validate() const {
  require(num_samples > 0, "num_samples", "> 0");
  require(num_rotations > 0, "num_rotations", "> 0");
  require(std::isfinite(max_approach_angle) && max_approach_angle >= 0 &&
              max_approach_angle <= M_PI / 2 + 1e-12,
          "max_approach_angle", "an angle in [0, pi/2] radians");
  require(num_offsets > 0, "num_offsets", "> 0");
  require(positive(frame_radius), "frame_radius", "> 0");
  require(positive(max_opening), "max_opening", "> 0");
  require(positive(finger_width), "finger_width", "> 0");
  require(positive(finger_thickness), "finger_thickness", "> 0");
  require(positive(finger_length), "finger_length", "> 0");
  require(std::isfinite(tip_offset) && std::abs(tip_offset) < finger_length, "tip_offset",
          "in (-finger_length, finger_length)");
  require(positive(palm_width_x), "palm_width_x", "> 0");
  require(positive(palm_width_y) && palm_width_y >= max_opening + 2 * finger_thickness,
          "palm_width_y", "> 0 and at least max_opening + 2 finger_thickness");
  require(positive(palm_depth), "palm_depth", "> 0");
  require(std::isfinite(push_margin) && push_margin >= 0, "push_margin", ">= 0");
  require(std::isfinite(width_margin) && width_margin >= 0 && width_margin < max_opening,
          "width_margin", "in [0, max_opening)");
  require(std::isfinite(finger_clearance) && finger_clearance >= 0 &&
              2 * finger_clearance <= width_margin,
          "finger_clearance", "in [0, width_margin / 2]");
  require(std::isfinite(min_contact_depth) && min_contact_depth >= 0 &&
              min_contact_depth < finger_length,
          "min_contact_depth", "in [0, finger_length)");
  require(std::isfinite(min_contact_area) && min_contact_area >= 0, "min_contact_area", ">= 0");
  require(std::isfinite(max_contact_angle) && max_contact_angle > 0 &&
              max_contact_angle <= M_PI / 2 + 1e-12,
          "max_contact_angle", "an angle in (0, pi/2] radians");
}

VacuumGraspSampler::VacuumGraspSampler(const VacuumGraspParams& params) : params_(params) {
  params_.validate();
}

Points VacuumGraspSampler::tool_points(const Grasp& grasp, double spacing) const {
  require(positive(spacing), "spacing", "> 0");
  const VacuumGraspParams& p = params_;
  struct Segment {
    double radius, z_low, z_high;
  };
  const std::array<Segment, 3> segments = {
      Segment{p.cup_collision_radius, -p.cup_length, 0.0},
      Segment{p.shaft_radius, -p.cup_length - p.shaft_length, -p.cup_length},
      Segment{p.flange_radius, -p.cup_length - p.shaft_length - p.flange_length,
              -p.cup_length - p.shaft_length}};
  std::vector<Eigen::Vector3d> local;
  for (const Segment& s : segments) {
    for (double z = s.z_low; z <= s.z_high + 1e-12; z += spacing) {
      for (double x = -s.radius; x <= s.radius + 1e-12; x += spacing) {
        for (double y = -s.radius; y <= s.radius + 1e-12; y += spacing) {
          if (x * x + y * y <= s.radius * s.radius) local.emplace_back(x, y, z);
        }
      }
    }
  }
  Points out(static_cast<Eigen::Index>(local.size()), 3);
  for (std::size_t i = 0; i < local.size(); ++i) {
    out.row(static_cast<Eigen::Index>(i)) = (grasp.T_object_tool * local[i]).transpose();
  }
  return out;
}

std::vector<Grasp> VacuumGraspSampler::sample(const ObjectModel& model, bool conservative,
                                              std::uint64_t seed, GraspSamplingStats* stats) const {
  const VacuumGraspParams& p = params_;
  const double res = model.resolution();
  if (model.num_observed() == 0) return {};
  const Occupancy occupancy{model, conservative};
  const Occupancy orientation{model, true};  // normals point away from S ∪ U in either mode
  const Boundary boundary(occupancy, nullptr);
  // Ranking and faces always refer to S ∪ U, so that the optimistic set is a superset.
  const Eigen::Vector3d centroid = model.conservative_points().colwise().mean().transpose();
  const Eigen::Matrix3d box_axes = model.enclosing_box(true).pose.linear();

  // The tool in its frame: coaxial cylinders behind the cup face (z <= 0), which rests on the
  // outer faces of the patch's voxels. A voxel blocks it when its centre lies within a cylinder
  // grown by half a voxel and more than half a voxel behind the cup face; behind the cup, the
  // cylinders grow further by the clearance cone (tool_clearance_angle).
  const double h = 0.5 * res;
  const double cup_end = -p.cup_length, shaft_end = cup_end - p.shaft_length;
  const double tool_end = shaft_end - p.flange_length;
  const double cone = std::tan(p.tool_clearance_angle);
  const double reach = -tool_end * (1.0 + cone) + p.flange_radius + res;
  auto blocked = [&](double qx, double qy, double qz) {
    if (qz > -h || qz < tool_end - h) return false;
    const double r2 = qx * qx + qy * qy;
    const double radius = qz >= cup_end     ? p.cup_collision_radius
                          : qz >= shaft_end ? p.shaft_radius + cone * -qz
                                            : p.flange_radius + cone * -qz;
    return r2 <= (radius + h) * (radius + h);
  };

  // The voxel centres' error: their quantization (uniform over a voxel: resolution / √12) and
  // what the fusion leaves of the sensor's noise.
  const double noise = res / std::sqrt(12.0) + p.surface_noise;
  SuctionSealParams on_s = p.seal;  // the cup's tolerances less the estimate's uncertainty
  on_s.lip_compliance -= p.seal_margin;
  on_s.cup_depth -= p.seal_margin;
  GraspSamplingStats local_stats;
  std::vector<std::pair<int, Grasp>> accepted;
  std::vector<Eigen::Vector3d> patch;   // observed voxels under the cup, relative to the contact
  std::vector<Eigen::Vector3d> beyond;  // ... and around it, for the support (seal_edge_margin)
  std::map<std::uint64_t, Eigen::Vector3d> outer;  // the outermost of them per column (ordered)
  std::map<std::uint64_t, Eigen::Vector3d> outer_beyond;  // ... of `beyond`
  const std::vector<VoxelKey> samples = draw_keys(model.observed(), p.num_samples, seed);
  local_stats.samples = samples.size();
  for (const VoxelKey& key : samples) {
    ++local_stats.candidates;
    Eigen::Matrix3d axes;
    if (!local_axes(model, key, p.normal_radius, axes)) continue;
    const Eigen::Vector3d normal = outward(orientation, key, axes.col(2));
    const Eigen::Vector3d contact = model.centre_of(key);

    // The cup on S: the observed voxels around the contact (within a layer or two of its
    // tangent plane) orient the cup along their best plane's normal, and the seal model judges
    // them under the cup, with the voxels' quantization as their noise.
    // The voxels beyond the fit's disc out to the rim band moved out by the edge margin
    // (`beyond`) count for the support alone.
    const double fit_radius = p.seal_fit_radius;
    const double band = std::max(fit_radius, p.seal.cup_radius + p.seal_edge_margin + 0.5 * res);
    const int k = static_cast<int>(std::ceil((band + res) / res));
    patch.clear();
    beyond.clear();
    for (int i = -k; i <= k; ++i) {
      for (int j = -k; j <= k; ++j) {
        for (int l = -k; l <= k; ++l) {
          const VoxelKey neighbour = key + VoxelKey(i, j, l);
          if (!occupancy.observed(neighbour)) continue;
          const Eigen::Vector3d d = model.centre_of(neighbour) - contact;
          const double along = d.dot(normal);
          if (std::abs(along) > 2.0 * res) continue;
          const double lateral = (d - along * normal).norm();
          if (lateral <= fit_radius) {
            patch.push_back(d);
          } else if (lateral <= band) {
            beyond.push_back(d);
          }
        }
      }
    }
    if (patch.size() < 6) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& d : patch) mean += d;
    mean /= static_cast<double>(patch.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& d : patch) covariance += (d - mean) * (d - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> plane(covariance);
    Eigen::Vector3d surface = plane.eigenvectors().col(0);
    if (surface.dot(normal) < 0.0) surface = -surface;
    const Eigen::Matrix3d R = frame_with_z(-surface);  // tool z into the surface
    double top = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& d : patch) top = std::max(top, -(R.transpose() * (d - mean)).z());
    // The cup face rests on the outermost voxels of the patch (their outer faces), over the
    // contact. (`mean` and `top` are relative to the contact and to the fitted plane.)
    const Eigen::Vector3d origin = contact + surface * (mean.dot(surface) + top + h);
    // The surface the cup meets: the outermost voxel of each column along the cup's axis (S is
    // a shell a voxel or two thick; the inner layers would flatten the fit).
    // The voxels beyond the fit's disc only fill columns the patch leaves empty, outside the disc.
    outer.clear();
    const auto keep_outermost = [&](const std::vector<Eigen::Vector3d>& voxels,
                                    std::map<std::uint64_t, Eigen::Vector3d>& columns) {
      for (const Eigen::Vector3d& d : voxels) {
        const Eigen::Vector3d q = R.transpose() * (contact + d - origin);
        const std::uint64_t column = pack_voxel_key(static_cast<int>(std::lround(q.x() / res)),
                                                    static_cast<int>(std::lround(q.y() / res)), 0);
        const auto [it, inserted] = columns.try_emplace(column, q);
        if (!inserted && q.z() < it->second.z()) it->second = q;
      }
    };
    keep_outermost(patch, outer);
    outer_beyond.clear();
    keep_outermost(beyond, outer_beyond);
    for (const auto& [column, q] : outer_beyond) {  // (for the support alone: outside the fit)
      if (std::hypot(q.x(), q.y()) > fit_radius) outer.try_emplace(column, q);
    }
    Points under(static_cast<Eigen::Index>(outer.size()), 3);
    Eigen::Index row = 0;
    for (const auto& [column, q] : outer) under.row(row++) = q.transpose();
    if (!assess_seal(under, on_s, noise, res, fit_radius, p.seal_edge_margin).seals()) continue;

    // The tool's volume must be free of S ∪ U (or S): scan the boundary voxels in reach.
    bool free = true;
    for (std::size_t i = 0; i < boundary.size() && free; ++i) {
      const double dx = boundary.x[i] - origin.x(), dy = boundary.y[i] - origin.y(),
                   dz = boundary.z[i] - origin.z();
      if (dx * dx + dy * dy + dz * dz > reach * reach) continue;
      const Eigen::Vector3d q = R.transpose() * Eigen::Vector3d(dx, dy, dz);
      free = !blocked(q.x(), q.y(), q.z());
    }
    if (!free) continue;

    Grasp grasp;
    grasp.gripper = GripperKind::kVacuum;
    grasp.T_object_tool.linear() = R;
    grasp.T_object_tool.translation() = origin;
    grasp.contact = contact;
    grasp.score = -(contact - centroid).norm();
    accepted.emplace_back(face_of(box_axes, surface), grasp);
  }
  local_stats.accepted = accepted.size();
  if (stats != nullptr) *stats = local_stats;

  std::stable_sort(accepted.begin(), accepted.end(),
                   [](const auto& a, const auto& b) { return a.second.score > b.second.score; });
  std::array<int, 6> per_face{};
  std::vector<Grasp> out;
  for (const auto& [face, grasp] : accepted) {
    if (p.max_per_face > 0 && per_face[static_cast<std::size_t>(face)]++ >= p.max_per_face) {
      continue;
    }
    out.push_back(grasp);
  }
  return out;
}

FingerGraspSampler::FingerGraspSampler(const FingerGraspParams& params) : params_(params) {
  params_.validate();
}

std::vector<Grasp> FingerGraspSampler::sample(const ObjectModel& model, bool conservative,
                                              std::uint64_t seed, const Points* obstacles,
                                              GraspSamplingStats* stats) const {
  const FingerGraspParams& p = params_;
  if (obstacles != nullptr && !obstacles->allFinite()) {
    throw std::invalid_argument("obstacles: expected finite points");
  }
  if (model.num_observed() == 0) return {};
  const double res = model.resolution();
  const double h = 0.5 * res;
  const Occupancy occupancy{model, conservative};
  const Occupancy orientation{model, true};  // normals point away from S ∪ U in either mode
  const Boundary boundary(occupancy, obstacles);
  const Solid solid(occupancy, obstacles, 0.04);
  const double half_open = 0.5 * p.max_opening;
  // The fingers span z in [base, tip] of the hand's frame (the TCP at z = 0); the palm lies
  // behind base.
  const double tip = p.tip_offset;
  const double base = p.tip_offset - p.finger_length;
  // The closing region can lie at most this far from the sample (the push advances at most half
  // a finger length beyond it; re-centring moves the hand by at most half the opening).
  const double close_reach =
      std::sqrt(std::pow(p.max_opening, 2) + std::pow(0.5 * p.finger_width + res, 2) +
                std::pow(1.5 * p.finger_length + res, 2));
  const double half_finger_x = 0.5 * p.finger_width + h;
  const double half_palm_x = 0.5 * p.palm_width_x + h;
  const double half_palm_y = 0.5 * p.palm_width_y + h;

  GraspSamplingStats local_stats;
  std::vector<Grasp> out;
  // Boundary points in the slab the hand sweeps (|x| within the palm), relative to the sample.
  std::vector<Eigen::Vector3d> slab;
  std::vector<double> slab_x;
  std::vector<double> slab_y, slab_z;  // hand coordinates of the slab for one approach
  std::vector<std::uint32_t> nearby;   // solid voxels near the sample
  std::vector<Eigen::Vector3d> fill;   // those within the fingers' x-range, relative to the sample
  std::vector<double> fill_x;
  std::vector<char> fill_observed;
  std::vector<double> fill_y, fill_z;
  std::vector<double> pad_max, pad_min;  // outermost observed voxel per pad cell, each finger
  std::vector<std::size_t> pad_max_at, pad_min_at;  // ... its index in fill
  std::vector<double> occupied_max, occupied_min;   // ... and outermost voxel of S ∪ U
  // The contact-patch test (min_contact_area) and the antipodal test (max_contact_angle), over
  // S ∪ U only (over S, the optimistic set of a plan whose hand closes only after sensing, the
  // surface a pad meets is unknown); with both off, no grid of S ∪ U is filled.
  const bool patch_test = conservative && p.min_contact_area > 0.0;
  const bool antipodal_test = conservative && p.max_contact_angle < M_PI / 2;
  const bool surface_grid = patch_test || antipodal_test;
  const std::vector<VoxelKey> samples =
      draw_keys(model.observed(), p.num_samples, seed ^ 0x9e37ull);
  local_stats.samples = samples.size();
  for (const VoxelKey& key : samples) {
    Eigen::Matrix3d axes;
    if (!local_axes(model, key, p.frame_radius, axes)) continue;
    const Eigen::Vector3d normal = outward(orientation, key, axes.col(2));
    const Eigen::Vector3d sample = model.centre_of(key);
    solid.near(sample, close_reach, nearby);
    // The hand axis is the direction of least curvature (largest spread) or, for diversity on
    // flat patches, the one across it; fingers close across the hand axis.
    for (int axis_choice = 0; axis_choice < 2; ++axis_choice) {
      const Eigen::Vector3d hand_axis = axes.col(axis_choice);
      fill.clear();
      fill_x.clear();
      fill_observed.clear();
      for (const std::uint32_t index : nearby) {
        const Eigen::Vector3d d = solid.points[index] - sample;
        const double x = hand_axis.dot(d);
        if (std::abs(x) > half_finger_x) continue;
        fill.push_back(d);
        fill_x.push_back(x);
        fill_observed.push_back(solid.observed[index]);
      }
      slab.clear();
      slab_x.clear();
      for (std::size_t i = 0; i < boundary.size(); ++i) {
        const Eigen::Vector3d d(boundary.x[i] - sample.x(), boundary.y[i] - sample.y(),
                                boundary.z[i] - sample.z());
        const double x = hand_axis.dot(d);
        if (std::abs(x) > half_palm_x) continue;
        slab.push_back(d);
        slab_x.push_back(x);
      }
      for (int r = 0; r < p.num_rotations; ++r) {
        const double angle =
            p.num_rotations == 1
                ? 0.0
                : -p.max_approach_angle + 2.0 * p.max_approach_angle * r / (p.num_rotations - 1);
        const Eigen::Vector3d approach =
            Eigen::AngleAxisd(angle, hand_axis) * Eigen::Vector3d(-normal);
        const Eigen::Vector3d closing = approach.cross(hand_axis).normalized();
        slab_y.resize(slab.size());
        slab_z.resize(slab.size());
        for (std::size_t j = 0; j < slab.size(); ++j) {
          slab_y[j] = closing.dot(slab[j]);
          slab_z[j] = approach.dot(slab[j]);
        }
        fill_y.resize(fill.size());
        fill_z.resize(fill.size());
        for (std::size_t j = 0; j < fill.size(); ++j) {
          fill_y[j] = closing.dot(fill[j]);
          fill_z[j] = approach.dot(fill[j]);
        }
        for (int o = 0; o < p.num_offsets; ++o) {
          double offset = p.num_offsets == 1
                              ? 0.0
                              : -kOffsetReach * p.max_opening +
                                    2.0 * kOffsetReach * p.max_opening * o / (p.num_offsets - 1);
          ++local_stats.candidates;
          // Two passes: push, find the contacts, re-centre the hand between them, push again.
          std::optional<Grasp> grasp;
          for (int pass = 0; pass < 2; ++pass) {
            // Analytic push from far behind: s is the advance of the TCP along the approach
            // beyond sample + offset · closing. A boundary point at hand coordinates q first meets
            // a finger at s = q.z − tip − h and the palm at s = q.z − base − h.
            double s = -0.5 * (tip + base);  // at most: the sample halfway along the fingers
            for (std::size_t j = 0; j < slab.size(); ++j) {
              const double ay = std::abs(slab_y[j] - offset);
              if (ay > half_palm_y) continue;
              const double qz = slab_z[j];
              const bool in_finger = std::abs(slab_x[j]) <= half_finger_x + p.finger_clearance &&
                                     ay >= half_open - h - p.finger_clearance &&
                                     ay <= half_open + p.finger_thickness + h + p.finger_clearance;
              if (in_finger) s = std::min(s, qz - tip - h - p.push_margin);
              s = std::min(s, qz - base - h - p.push_margin);  // the palm
            }
            // The closing region at the pushed pose: between the fingers. Closing from either
            // side, the fingers must meet S within a voxel of the first occupied voxel: they never
            // close across unobserved space.
            const double inf = std::numeric_limits<double>::infinity();
            // Occupied voxels count where their cube reaches into the region (grown by half a
            // voxel); observed ones count as contacts only inside the fingers' own extent, at
            // least min_contact_depth behind the tips.
            double y_max = -inf, y_min = inf, s_max = -inf, s_min = inf;
            for (std::size_t j = 0; j < fill.size(); ++j) {
              const double qy = fill_y[j] - offset;
              if (std::abs(qy) >= half_open) continue;
              const double z = fill_z[j] - s;
              if (z > tip + h || z < base - h) continue;
              y_max = std::max(y_max, qy);
              y_min = std::min(y_min, qy);
              const bool strict = std::abs(fill_x[j]) <= 0.5 * p.finger_width &&
                                  z <= tip - p.min_contact_depth && z >= base;
              if (fill_observed[j] == 0 || !strict) continue;
              s_max = std::max(s_max, qy);
              s_min = std::min(s_min, qy);
            }
            if (!std::isfinite(s_max) || s_max < y_max - res - 1e-9 || s_min > y_min + res + 1e-9 ||
                s_max - s_min < res) {
              break;
            }
            const double width = y_max - y_min + res;
            if (width > p.max_opening - p.width_margin) break;
            if (pass == 0) {
              offset += 0.5 * (y_max + y_min);
              continue;
            }
            // Antipodal quality: how well each finger's pad lies on the contact region of S.
            // Over the pad (a grid of voxel cells in x and z), the share of cells whose outermost
            // observed voxel is within a voxel of the contact: 1 for a face square to the
            // closing direction, less for slanted or curved ones; the smaller of the two fingers.
            const int nx = std::max(1, static_cast<int>(std::ceil(p.finger_width / res)));
            const int nz = std::max(1, static_cast<int>(std::ceil(p.finger_length / res)));
            pad_max.assign(static_cast<std::size_t>(nx * nz), -inf);
            pad_min.assign(static_cast<std::size_t>(nx * nz), inf);
            pad_max_at.assign(pad_max.size(), 0);
            pad_min_at.assign(pad_min.size(), 0);
            if (surface_grid) {
              occupied_max.assign(static_cast<std::size_t>(nx * nz), -inf);
              occupied_min.assign(static_cast<std::size_t>(nx * nz), inf);
            }
            for (std::size_t j = 0; j < fill.size(); ++j) {
              const double qy = fill_y[j] - offset;
              const double z = fill_z[j] - s;
              if (std::abs(qy) >= half_open || std::abs(fill_x[j]) > 0.5 * p.finger_width ||
                  z > tip || z < base) {
                continue;
              }
              const int ix =
                  std::min(nx - 1, static_cast<int>((fill_x[j] + 0.5 * p.finger_width) / res));
              const int iz = std::min(nz - 1, static_cast<int>((tip - z) / res));
              const auto cell = static_cast<std::size_t>(iz * nx + ix);
              if (surface_grid) {
                occupied_max[cell] = std::max(occupied_max[cell], qy);
                occupied_min[cell] = std::min(occupied_min[cell], qy);
              }
              if (fill_observed[j] == 0) continue;
              if (qy > pad_max[cell]) {
                pad_max[cell] = qy;
                pad_max_at[cell] = j;
              }
              if (qy < pad_min[cell]) {
                pad_min[cell] = qy;
                pad_min_at[cell] = j;
              }
            }
            // The contact patch of each pad: the cells where the surface of S ∪ U (a face seen
            // edge-on has only its silhouette in S; the carved U bounds the rest) lies within a
            // voxel of the pad when it closes.
            if (patch_test) {
              int patch_max = 0, patch_min = 0;
              for (std::size_t c = 0; c < occupied_max.size(); ++c) {
                patch_max += occupied_max[c] >= y_max - res - 1e-9 ? 1 : 0;
                patch_min += occupied_min[c] <= y_min + res + 1e-9 ? 1 : 0;
              }
              if (std::min(patch_max, patch_min) * res * res < p.min_contact_area) {
                ++local_stats.small_contact;
                break;
              }
            }
            // The antipodal test: each pad's contact surface, fitted as a plane to the cells'
            // outermost voxels of S ∪ U near the contact, is within the cone of the closing axis.
            if (antipodal_test &&
                (contact_tilt(occupied_max, nx, res, 1.0) > p.max_contact_angle ||
                 contact_tilt(occupied_min, nx, res, -1.0) > p.max_contact_angle)) {
              ++local_stats.off_cone;
              break;
            }
            // Over S, a pad may press the observed surface only from the side it was seen from:
            // behind S, in U, lies the object. A flush cell's contact is pressed from inside
            // when the two voxels beyond it towards its pad are both in U (one is not enough: the
            // carving keeps a ring of U a voxel wide around the silhouette).
            auto from_inside = [&](std::size_t j, double side) {
              const Eigen::Vector3d q = sample + fill[j];
              for (int step = 1; step <= 2; ++step) {
                const VoxelKey beyond = model.key_of(q + closing * (side * step * res));
                if (!model.unobserved().contains(pack_voxel_key(beyond))) return false;
              }
              return true;
            };
            int touched_max = 0, flush_max = 0, touched_min = 0, flush_min = 0;
            int inside_max = 0, inside_min = 0;
            for (std::size_t c = 0; c < pad_max.size(); ++c) {
              if (std::isfinite(pad_max[c])) {
                ++touched_max;
                if (pad_max[c] >= s_max - res - 1e-9) {
                  ++flush_max;
                  if (!conservative && from_inside(pad_max_at[c], 1.0)) ++inside_max;
                }
              }
              if (std::isfinite(pad_min[c])) {
                ++touched_min;
                if (pad_min[c] <= s_min + res + 1e-9) {
                  ++flush_min;
                  if (!conservative && from_inside(pad_min_at[c], -1.0)) ++inside_min;
                }
              }
            }
            // Most of a pad's flush cells pressed from inside: the pad is inside the object.
            if (2 * inside_max > flush_max || 2 * inside_min > flush_min) {
              ++local_stats.from_inside;
              break;
            }
            const double quality =
                std::min(static_cast<double>(flush_max) / std::max(1, touched_max),
                         static_cast<double>(flush_min) / std::max(1, touched_min));
            const Eigen::Vector3d tcp = sample + closing * offset + approach * s;
            Grasp g;
            g.gripper = GripperKind::kFingers;
            g.T_object_tool.linear() << hand_axis, closing, approach;
            g.T_object_tool.translation() = tcp;
            g.width = width;
            g.score = quality;
            g.contact = tcp + closing * (0.5 * (y_max + y_min));
            grasp = g;
          }
          if (grasp) out.push_back(*grasp);
        }
      }
    }
  }
  local_stats.accepted = out.size();
  if (stats != nullptr) *stats = local_stats;
  std::stable_sort(out.begin(), out.end(),
                   [](const Grasp& a, const Grasp& b) { return a.score > b.score; });
  return out;
}

}  // namespace cplace
