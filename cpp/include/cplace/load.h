#pragma once
/// What a grasp carries (issue 18): the static load of the held object's weight on the left arm's
/// suction seal and on the right arm's finger grip, against what each can bear. The planner checks
/// it at every carried configuration it plans (ManipulationPlanner), with the object's load as the
/// pipeline knows it (ObjectLoad: a bound before the lift, the wrist's measurement after it).

#include <Eigen/Geometry>

namespace cplace {

class ObjectModel;

/// Standard gravity, m/s².
inline constexpr double kGravity = 9.81;

/// What the suction seal bears (the cup's data sheet): a pull along the cup's axis, a shear across
/// it and a moment about the cup's face. The three combine linearly (an interaction rule that is
/// exact at each pure load and conservative between them).
struct SealCapacity {
  double holding_force = 30.0;     ///< pull-off force along the cup's axis, N
  double shear_coefficient = 0.8;  ///< shear capacity = this × holding_force
  double moment_capacity = 1.0;    ///< bending and twisting moment about the cup's face, N m
  /// The static load is multiplied by this before it is compared: the carry's accelerations,
  /// an uncertain weight and an uncertain centre of mass.
  double safety_factor = 1.5;

  void validate() const;
};

/// What the two-finger grip bears: the weight's force in the pads' plane against their friction,
/// its twist about the closing axis against the pads' torsional friction, and its moment about
/// the axes in the pads' plane against the squeeze's pressure, which can shift at most to a
/// pad's edge.
/// The defaults are the simulated Panda hand's, measured (third_party_notes.md): every grip that
/// slipped was at more than 1.1 of this model's capacity, before the safety factor.
struct GripCapacity {
  double grip_force = 70.0;  ///< each finger's squeeze, N (the Panda hand's continuous force)
  /// Friction coefficient of the pads on the object (a design value for unknown objects).
  double friction = 0.5;
  /// Half the size of a pad's contact patch, m (effective): one pad's torsional friction is
  /// friction × grip_force × this, and the moment its pressure bears about an axis in its plane
  /// grip_force × this.
  double pad_radius = 0.018;
  double safety_factor = 1.5;  ///< as SealCapacity::safety_factor

  void validate() const;
};

/// The held object's weight as the planner knows it. A mass of 0 means unknown: loads are not
/// checked.
struct ObjectLoad {
  double mass = 0.0;                                         ///< kg
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  ///< object frame, m

  void validate() const;
};

/// A bound on a model's load before anything has weighed it: `density` (kg/m³) filling all of
/// S ∪ U, the centre of mass at S ∪ U's centroid (object frame). The mass is an upper bound when
/// the density is; the centre is a guess that the safety factors must cover.
ObjectLoad load_bound(const ObjectModel& model, double density);

/// The static load of the object's weight on a grasp, at the tool frame's origin (the cup's face;
/// the hand's TCP between the pads), in the tool frame.
struct GraspLoad {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< on the tool, N
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  ///< about the tool origin, N m

  /// Along the tool's +z (for the cup, the axis into the object: a pull off the seal), N; 0 when
  /// the weight presses the object on.
  double pull() const { return force.z() > 0.0 ? force.z() : 0.0; }
  /// Across the tool's z, N.
  double shear() const { return force.head<2>().norm(); }
};

/// The load of `mass` kilograms whose centre of mass is at `com_world` on a tool at `T_world_tool`.
GraspLoad grasp_load(const Eigen::Isometry3d& T_world_tool, const Eigen::Vector3d& com_world,
                     double mass);
/// The share of the seal's capacity `load` uses, the safety factor included: the seal holds at
/// ≤ 1. pull / F + shear / (shear_coefficient F) + |moment| / moment_capacity, times the factor.
double seal_utilization(const GraspLoad& load, const SealCapacity& capacity);
/// The share of the grip's capacity `load` uses (≤ 1: holds): the force in the pads' plane (the
/// tool's x–z plane; the fingers close along y) over both pads' friction, plus the twist about y
/// over their torsional friction, plus the moment about x and z over what both pads' pressure
/// bears, times the factor. The force along the closing axis is borne by the pads' pressure and
/// not limited here.
double grip_utilization(const GraspLoad& load, const GripCapacity& capacity);

}  // namespace cplace
