// Minimum-volume enclosing box of a set of voxel cubes (the B_O of the placements, Sec. V).
//
// The box's orientation is searched: for a candidate "height" direction d, the points are
// projected onto the plane normal to d and the minimum-area rectangle of that projection (one of
// its sides is flush with an edge of the 2-D convex hull) gives the other two axes. Directions
// come from the principal axes, the coordinate axes and a spherical Fibonacci set, and the best is
// refined by hill climbing. The box is finally fitted to every cube, so it always contains them.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "cplace/object_model.h"

namespace cplace {
namespace {

struct Point2 {
  double x, y;
};

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Andrew's monotone chain; returns the hull counter-clockwise without repeating the first point.
std::vector<Point2> convex_hull(std::vector<Point2> points) {
  std::sort(points.begin(), points.end(), [](const Point2& a, const Point2& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  if (points.size() < 3) return points;
  std::vector<Point2> hull(2 * points.size());
  std::size_t k = 0;
  for (const Point2& p : points) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

// Support of an axis-aligned cube of half-edge h along unit direction a: h·‖a‖₁.
double cube_support(const Eigen::Vector3d& a, double half_edge) {
  return half_edge * a.cwiseAbs().sum();
}

struct Candidate {
  Eigen::Matrix3d axes;  // columns: box axes
  double volume = std::numeric_limits<double>::infinity();
};

// The best box whose third axis is `d` (unit), over the points `centres`.
Candidate box_with_height_axis(const std::vector<Eigen::Vector3d>& centres, Eigen::Vector3d d,
                               double half_edge) {
  d.normalize();
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  std::vector<Point2> projected;
  projected.reserve(centres.size());
  double low = std::numeric_limits<double>::infinity();
  double high = -low;
  for (const Eigen::Vector3d& c : centres) {
    projected.push_back({c.dot(e1), c.dot(e2)});
    const double h = c.dot(d);
    low = std::min(low, h);
    high = std::max(high, h);
  }
  const double height = high - low + 2.0 * cube_support(d, half_edge);
  const std::vector<Point2> hull = convex_hull(std::move(projected));
  Candidate best;
  const std::size_t n = hull.size();
  for (std::size_t i = 0; i < std::max<std::size_t>(n, 1); ++i) {
    double ex = 1.0;
    double ey = 0.0;
    if (n >= 2) {
      ex = hull[(i + 1) % n].x - hull[i].x;
      ey = hull[(i + 1) % n].y - hull[i].y;
      const double length = std::hypot(ex, ey);
      if (length <= 0.0) continue;
      ex /= length;
      ey /= length;
    }
    double a_low = std::numeric_limits<double>::infinity(), a_high = -a_low;
    double b_low = a_low, b_high = -a_low;
    for (const Point2& p : hull) {
      const double a = p.x * ex + p.y * ey;
      const double b = -p.x * ey + p.y * ex;
      a_low = std::min(a_low, a);
      a_high = std::max(a_high, a);
      b_low = std::min(b_low, b);
      b_high = std::max(b_high, b);
    }
    const Eigen::Vector3d axis_a = ex * e1 + ey * e2;
    const Eigen::Vector3d axis_b = d.cross(axis_a);
    const double volume = (a_high - a_low + 2.0 * cube_support(axis_a, half_edge)) *
                          (b_high - b_low + 2.0 * cube_support(axis_b, half_edge)) * height;
    if (volume < best.volume) {
      best.volume = volume;
      best.axes.col(0) = axis_a;
      best.axes.col(1) = axis_b;
      best.axes.col(2) = d;
    }
  }
  return best;
}

// The box of the given axes (columns) fitted to every point; axes ordered by decreasing extent,
// right-handed.
OrientedBox fit_box(const Eigen::Ref<const Points>& centres, const Eigen::Matrix3d& axes,
                    double half_edge) {
  std::array<double, 3> low{}, high{}, extent{};
  for (int a = 0; a < 3; ++a) {
    const Eigen::VectorXd along = centres * axes.col(a);
    low[a] = along.minCoeff();
    high[a] = along.maxCoeff();
    extent[a] = high[a] - low[a] + 2.0 * cube_support(axes.col(a), half_edge);
  }
  std::array<int, 3> order = {0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return extent[a] > extent[b]; });
  OrientedBox box;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation;
  for (int i = 0; i < 3; ++i) {
    const int a = order[i];
    rotation.col(i) = axes.col(a);
    box.extents(i) = extent[a];
    centre += 0.5 * (low[a] + high[a]) * axes.col(a);
  }
  if (rotation.determinant() < 0.0) rotation.col(2) = -rotation.col(2);
  box.pose.linear() = rotation;
  box.pose.translation() = centre;
  return box;
}

void check_box_input(const Eigen::Ref<const Points>& centres, double half_edge) {
  if (centres.rows() == 0) throw std::invalid_argument("centres: expected at least one point");
  if (!centres.allFinite()) throw std::invalid_argument("centres: expected finite coordinates");
  if (!std::isfinite(half_edge) || half_edge < 0.0) {
    throw std::invalid_argument("half_edge: expected a finite value >= 0");
  }
}

}  // namespace

OrientedBox box_about_axis(const Eigen::Ref<const Points>& centres, double half_edge,
                           const Eigen::Vector3d& axis) {
  check_box_input(centres, half_edge);
  if (!axis.allFinite() || axis.norm() < 1e-9) {
    throw std::invalid_argument("axis: expected a finite non-zero direction");
  }
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<std::size_t>(centres.rows()));
  for (Eigen::Index n = 0; n < centres.rows(); ++n) points.push_back(centres.row(n).transpose());
  return fit_box(centres, box_with_height_axis(points, axis, half_edge).axes, half_edge);
}

OrientedBox minimum_volume_box(const Eigen::Ref<const Points>& centres, double half_edge) {
  check_box_input(centres, half_edge);
  // The orientation search runs on at most kSearchPoints of the points (an even subsample); the
  // final fit uses all of them.
  constexpr Eigen::Index kSearchPoints = 1500;
  const Eigen::Index stride = std::max<Eigen::Index>(1, centres.rows() / kSearchPoints);
  std::vector<Eigen::Vector3d> search;
  for (Eigen::Index n = 0; n < centres.rows(); n += stride) {
    search.push_back(centres.row(n).transpose());
  }

  std::vector<Eigen::Vector3d> directions = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ()};
  if (centres.rows() >= 3) {
    const Eigen::RowVector3d mean = centres.colwise().mean();
    const Eigen::MatrixXd centred = centres.rowwise() - mean;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(centred.transpose() * centred);
    for (int i = 0; i < 3; ++i) directions.push_back(pca.eigenvectors().col(i));
  }
  // A Fibonacci set over the upper hemisphere (d and -d give the same boxes).
  constexpr int kSphere = 128;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kSphere; ++i) {
    const double z = 1.0 - (i + 0.5) / kSphere;
    const double r = std::sqrt(1.0 - z * z);
    directions.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }

  Candidate best;
  for (const Eigen::Vector3d& d : directions) {
    Candidate c = box_with_height_axis(search, d, half_edge);
    if (c.volume < best.volume) best = c;
  }
  // Hill climbing on the height axis (and, through the candidates' own axes, on the other two).
  for (double step = 0.08; step > 0.002; step *= 0.5) {
    bool improved = true;
    for (int round = 0; improved && round < 20; ++round) {
      improved = false;
      const Eigen::Matrix3d axes = best.axes;
      for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Vector3d d = axes.col(axis);
        const Eigen::Vector3d p = axes.col((axis + 1) % 3);
        const Eigen::Vector3d q = axes.col((axis + 2) % 3);
        for (const Eigen::Vector3d& tilt : std::array<Eigen::Vector3d, 4>{p, -p, q, -q}) {
          Candidate c = box_with_height_axis(search, d + step * tilt, half_edge);
          if (c.volume < best.volume * (1.0 - 1e-9)) {
            best = c;
            improved = true;
          }
        }
      }
    }
  }

  return fit_box(centres, best.axes, half_edge);
}

}  // namespace cplace
