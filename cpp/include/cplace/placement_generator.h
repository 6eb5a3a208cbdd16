#pragma once
/// Candidate target poses of the object in the task's region (Sec. V, "Placement computation").

#include <vector>

#include "cplace/object_model.h"
#include "cplace/placement.h"

namespace cplace {

/// Settings of the placement generator.
struct PlacementParams {
  /// Extra room required on every side of the object's box inside the receptacle, metres.
  double min_clearance = 0.0;

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
};

/// The 24 axis-aligned rotations (proper rotations whose entries are 0 or ±1), in a fixed order.
const std::vector<Eigen::Matrix3d>& axis_aligned_rotations();

/// B_place is the maximum-volume box inside the placement region (the receptacle under the opening:
/// the opening's footprint times its depth); B_O the minimum-volume box enclosing S ∪ U (or S).
/// B_O is put at the centre of B_place in each of the 24 axis-aligned rotations, and those that
/// fit with `min_clearance` on every side are the candidate target poses.
class PlacementGenerator {
 public:
  explicit PlacementGenerator(const PlacementParams& params = {});
  const PlacementParams& params() const { return params_; }

  /// Candidates in the fixed order of axis_aligned_rotations(), for B_O the minimum-volume box and
  /// then, where it is smaller along some side, for the box upright on the first view's table
  /// (ObjectModel::upright_box): both enclose the same voxels, so either is as safe. Throws
  /// std::invalid_argument on an invalid opening or an empty model.
  std::vector<Placement> generate(const ObjectModel& model, const Opening& opening,
                                  bool conservative = true) const;

  /// The same for a given enclosing box (`box.pose` maps box to object coordinates).
  std::vector<Placement> generate(const OrientedBox& box, const Opening& opening) const;

  /// Candidates for any task. For an opening, those of the opening (above). For a region of the
  /// table top or a slot, B_place is the box over the footprint up to the region's height: B_O
  /// rests on the table at the footprint's centre, in each rotation that fits. With an orientation
  /// constraint, only rotations that meet it, among the 24 and the constraint's own (its rotation,
  /// or with a free yaw its turns that align the box with the region), where those stand the box
  /// on a face; the upright box's candidates are always added then. Throws
  /// std::invalid_argument on an invalid task or an empty model.
  std::vector<Placement> generate(const ObjectModel& model, const PlacementTask& task,
                                  bool conservative = true) const;
  std::vector<Placement> generate(const OrientedBox& box, const PlacementTask& task) const;

 private:
  PlacementParams params_;
};

}  // namespace cplace
