#include "cplace/load.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cplace/object_model.h"

namespace cplace {

namespace {

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(name) + ": expected a positive finite value, got " +
                                std::to_string(value));
  }
}

void require_factor(double value, const char* name) {
  if (!(value >= 1.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(name) + ": expected a finite value >= 1, got " +
                                std::to_string(value));
  }
}

}  // namespace

void SealCapacity::validate() const {
  require_positive(holding_force, "seal.holding_force");
  require_positive(shear_coefficient, "seal.shear_coefficient");
  require_positive(moment_capacity, "seal.moment_capacity");
  require_factor(safety_factor, "seal.safety_factor");
}

void GripCapacity::validate() const {
  require_positive(grip_force, "grip.grip_force");
  require_positive(friction, "grip.friction");
  require_positive(pad_radius, "grip.pad_radius");
  require_factor(safety_factor, "grip.safety_factor");
}

void ObjectLoad::validate() const {
  if (!(mass >= 0.0) || !std::isfinite(mass)) {
    throw std::invalid_argument("load.mass: expected a finite mass >= 0 kg, got " +
                                std::to_string(mass));
  }
  if (!center_of_mass.allFinite()) {
    throw std::invalid_argument("load.center_of_mass: expected 3 finite numbers");
  }
}

ObjectLoad load_bound(const ObjectModel& model, double density) {
  if (!(density > 0.0) || !std::isfinite(density)) {
    throw std::invalid_argument("density: expected a positive finite density in kg/m^3, got " +
                                std::to_string(density));
  }
  ObjectLoad load;
  const Points points = model.conservative_points();
  if (points.rows() == 0) return load;
  load.center_of_mass = points.colwise().mean().transpose();
  load.mass = density * static_cast<double>(points.rows()) * std::pow(model.resolution(), 3);
  return load;
}

GraspLoad grasp_load(const Eigen::Isometry3d& T_world_tool, const Eigen::Vector3d& com_world,
                     double mass) {
  const Eigen::Vector3d weight(0.0, 0.0, -mass * kGravity);
  const Eigen::Vector3d lever = com_world - T_world_tool.translation();
  const Eigen::Matrix3d R_tool_world = T_world_tool.linear().transpose();
  GraspLoad load;
  load.force = R_tool_world * weight;
  load.moment = R_tool_world * lever.cross(weight);
  return load;
}

double seal_utilization(const GraspLoad& load, const SealCapacity& c) {
  return c.safety_factor *
         (load.pull() / c.holding_force + load.shear() / (c.shear_coefficient * c.holding_force) +
          load.moment.norm() / c.moment_capacity);
}

double grip_utilization(const GraspLoad& load, const GripCapacity& c) {
  const double friction = 2.0 * c.friction * c.grip_force;
  const double in_plane = std::hypot(load.force.x(), load.force.z());
  const double tilt = std::hypot(load.moment.x(), load.moment.z());
  return c.safety_factor *
         (in_plane / friction + std::abs(load.moment.y()) / (friction * c.pad_radius) +
          tilt / (2.0 * c.grip_force * c.pad_radius));
}

}  // namespace cplace
