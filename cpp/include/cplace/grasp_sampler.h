#pragma once
/// Grasp sets over the voxel model (Sec. V, "Grasp computation"): large and diverse, every grasp
/// making stable contact with the observed surface S and collision-free with both S and U.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "cplace/grasp.h"
#include "cplace/object_model.h"
#include "cplace/suction_seal.h"
#include "cplace/types.h"

namespace cplace {

/// Settings of the vacuum (left arm) grasp sampler. Tool dimensions default to the suction tool of
/// the robot description (python/cplace/data/dual_panda.urdf.in); lengths in metres.
struct VacuumGraspParams {
  /// Contact points drawn (uniformly, without replacement) from the voxels of S.
  int num_samples = 400;
  /// What the cup needs to seal (suction_seal.h): judged on the voxels of S under the cup, as the
  /// simulated cup judges the true surface.
  SuctionSealParams seal;
  /// The RMS error of S's voxel centres besides their quantization (resolution / √12, always
  /// allowed): what the fusion leaves of the sensor's noise.
  double surface_noise = 0.0005;
  /// On S the warp and the bulge must stay this far within the cup's tolerances (seal's
  /// lip_compliance and cup_depth): their estimate from voxels of 4 mm under a 2 cm cup is
  /// uncertain by about a millimetre (measured against the true surface: issue 19's note).
  double seal_margin = 0.001;
  /// S is fitted this far from the cup's axis (at least the lip's radius): a wider fit estimates
  /// the curvature under the lip from more voxels.
  double seal_fit_radius = 0.015;
  /// On S the rim band where the lip must rest on the surface lies this much further out
  /// (assess_seal's support_margin): a voxel of S centred in the band holds the true surface
  /// only somewhere within half a voxel of its centre, and the fusion smears S's edges, so that a
  /// cup placed by S near an edge overhangs the true one. (1 - 0.75) x the lip's radius + one
  /// voxel (6.5 mm at 4 mm voxels) puts the band's inner edge half a voxel beyond the lip.
  double seal_edge_margin = 0.006;
  /// Radius of the neighbourhood of S used to estimate the surface normal (PCA).
  double normal_radius = 0.012;
  /// The tool as three coaxial cylinders behind the contact (tool frame: +z into the surface):
  /// the cup, the shaft and the flange, each a radius and the z range it spans (z <= 0).
  double cup_collision_radius = 0.011;
  double cup_length = 0.01;
  double shaft_radius = 0.01;
  double shaft_length = 0.12;
  double flange_radius = 0.03;
  double flange_length = 0.01;
  /// Behind the cup, S ∪ U must clear the shaft and the flange by a cone of this half-angle about
  /// the cup's face (radians): the object may turn this far about its seal, on the bellows while
  /// it is held or as it settles once released, without touching the tool. A blob held in a hollow
  /// 7 mm from the shaft tipped 4° as it landed and touched the shaft 9 cm up.
  double tool_clearance_angle = 0.17453292519943295;  // 10°
  /// At most this many grasps per face of the enclosing box of S ∪ U (0: no cap), so that the set
  /// spreads over the object.
  int max_per_face = 80;

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
};

/// Settings of the finger (right arm) grasp sampler, in the manner of GPD (Gualtieri et al. 2017).
/// Hand dimensions default to the Panda hand; tool frame: origin at the fingertips' centre (TCP),
/// +z the approach direction, fingers closing along ±y. Lengths in metres.
struct FingerGraspParams {
  /// Points drawn from the voxels of S around which hands are generated.
  int num_samples = 40;
  /// Approach directions per sample: rotations of -normal about the hand axis, spread over
  /// ±max_approach_angle (GPD's: ±90°, where the approach runs along the surface and the fingers
  /// close along its normal, the sampled face under one pad). With ±60° no hand closed across a
  /// thin box (the cracker box's 6 cm, the sugar box's 3.8 cm) unless a sample fell on its
  /// narrow sides: the demonstrations' flips found no grasp from the hand after sensing.
  int num_rotations = 7;
  double max_approach_angle = 1.5707963267948966;  // 90°
  /// Finger placements per rotation: offsets of the hand centre along the closing direction,
  /// spread over ±0.4 of max_opening (GPD tries 10 across the hand). A hand closing across a box
  /// from a sample on one face sits half the box's thickness inward: with 3 over ±2 cm none
  /// cleared the cracker box's 6 cm.
  int num_offsets = 7;
  /// Radius of the neighbourhood used for the local frame (normal and principal curvature axis).
  double frame_radius = 0.02;
  /// Largest opening of the hand (the Panda hand: 8 cm).
  double max_opening = 0.08;
  /// A finger: `finger_width` along x, `finger_thickness` along y outward of the opening,
  /// `finger_length` along z behind the fingertips.
  double finger_width = 0.02;
  double finger_thickness = 0.012;
  double finger_length = 0.054;
  /// How far the fingertips reach beyond the TCP along z (the Panda hand: its finger mesh ends
  /// 8.8 mm beyond the TCP). The fingers span z in [tip_offset - finger_length, tip_offset] and
  /// the palm lies behind them.
  double tip_offset = 0.009;
  /// The palm behind the fingers: extents along x and y, and its depth along z.
  double palm_width_x = 0.06;
  double palm_width_y = 0.21;
  double palm_depth = 0.06;
  /// Clearance kept between the pushed hand and the first voxel it would touch. It covers the
  /// error of the object's pose and of S ∪ U's voxels: at the bleach bottle's handoffs up to 6 mm
  /// of the true surface lay outside S ∪ U at the tracked pose, and with 2 mm the fingertips ran
  /// into it (benchmark of 24 trials: the handoff baseline placed 5 with 2 mm, 7 with 6 mm).
  double push_margin = 0.006;
  /// The grasp's width must leave this much of the opening unused. It covers the planner's
  /// padding of the fingers (PlannerParams::world, 4 mm a side): the open hand must clear S ∪ U
  /// at the grasp and along its approach (the planner checks it; with 5 mm, 38 of 48 exchanges
  /// tried at a handoff of the bleach bottle had the open fingers in S ∪ U, 0 with 10 mm and
  /// finger_clearance).
  double width_margin = 0.01;
  /// The open fingers keep this clearance from S ∪ U beside them and in front of their inner
  /// faces: the planner checks the open hand's approach against S ∪ U with the hand's meshes
  /// padded (PlannerParams::world, 4 mm), and a grasp it refuses is a grasp wasted. At most
  /// half of width_margin; along the approach push_margin covers it.
  double finger_clearance = 0.004;
  /// The observed surface the fingers close on must reach at least this far into the fingers
  /// behind their tips: a surface within a voxel of the tips may really lie beyond them (voxel
  /// centres sit up to half a voxel off the surface), and the hand would close in front of it.
  double min_contact_depth = 0.01;
  /// Over S ∪ U (the grasps a hand closes on), each pad's contact patch (the pad's cells where
  /// the surface of S ∪ U lies within a voxel of it when it closes) must cover at least this
  /// area, m²; 0: any. A pad on an edge holds by a line. Off by default: measured, the patches
  /// of good grasps of small curved parts are as small as an edge's (the ring's tube, 2.8 cm
  /// thick: 1-2 cm², its best grasps refused at 2 cm²; a box face: ~5 cm²); the grasps across an
  /// edge that dropped objects are refused by the antipodal test (max_contact_angle). Over S (the
  /// optimistic set of a plan that decides the pick, whose hand closes only after sensing) it is
  /// not applied.
  double min_contact_area = 0.0;
  /// Antipodal test over S ∪ U (GPD's, Gualtieri et al. 2017, on the pads' contact surfaces): a
  /// plane fitted to each pad's contact surface (the outermost voxel of S ∪ U in each pad cell,
  /// within three voxels of the contact) must lie within this angle of the pad's face, radians:
  /// the pads' friction cone (friction 0.5: 26.6°) and a voxel plane's error. A hand that closes
  /// across an edge presses on two faces at 45°, and the squeeze pushes the object out: the
  /// demonstrations' flips at seeds 0 and 2 dropped the box so at the handoff. π/2: off. Over S
  /// it is not applied (as min_contact_area).
  double max_contact_angle = 0.5235987755982988;  // 30°

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
};

/// What a sampling run evaluated, for benchmarks and logs.
struct GraspSamplingStats {
  std::size_t samples = 0;     ///< contact points or sample points drawn
  std::size_t candidates = 0;  ///< grasp candidates evaluated
  std::size_t accepted = 0;    ///< candidates that passed every check (before per-face caps)
  /// Finger candidates rejected for a contact patch under FingerGraspParams::min_contact_area.
  std::size_t small_contact = 0;
  /// Finger candidates rejected by the antipodal test (FingerGraspParams::max_contact_angle).
  std::size_t off_cone = 0;
  /// Finger candidates over S whose pad would press S from inside (from U behind it, where the
  /// object is): a hand closed across S's own surface layer.
  std::size_t from_inside = 0;
};

/// The grasps of a sampling run, best first, and what the run evaluated.
struct GraspSamplingResult {
  std::vector<Grasp> grasps;
  GraspSamplingStats stats;
};

/// Vacuum grasps: contacts sampled uniformly over S, normals from S's neighbourhood, oriented
/// away from the interior of S ∪ U; a grasp is kept when the seal model (assess_seal) says the cup
/// seals on the voxels of S under it and the tool's volume is free of every voxel of S ∪ U (or of S
/// when not conservative). Ranked by the distance from the contact to the centroid of S ∪ U, closer
/// first (score = −distance).
class VacuumGraspSampler {
 public:
  explicit VacuumGraspSampler(const VacuumGraspParams& params = {});
  const VacuumGraspParams& params() const { return params_; }

  /// Grasps in descending score. `conservative`: the tool must be free of S ∪ U (true) or of S
  /// only (false, the optimistic estimate). Same model, seed and settings give the same set.
  std::vector<Grasp> sample(const ObjectModel& model, bool conservative = true,
                            std::uint64_t seed = 0, GraspSamplingStats* stats = nullptr) const;

  /// Points sampled on the tool's volume in the object frame for `grasp`, spaced by `spacing`: the
  /// obstacle a vacuum tool that holds the object is for the other hand (handoff grasps).
  Points tool_points(const Grasp& grasp, double spacing) const;

 private:
  VacuumGraspParams params_;
};

/// Finger grasps: at sample points on S, a local frame from the normal and the principal curvature
/// axis; hand candidates over rotations about that axis and finger placements; each pushed along
/// its approach until a finger or the palm would touch S ∪ U (or S), keeping the last free pose.
/// A candidate is kept when the closing region holds S on both sides and, closing from either
/// side, the fingers meet S within a voxel of the first occupied voxel (they never close across
/// unobserved space), the width fits the opening, and the fingers and palm are free of S ∪ U and
/// of the obstacle points. Ranked by antipodal quality, the alignment between each finger and its
/// contact region on S: the share of the pad whose observed surface is flush with the contact,
/// the smaller of the two fingers (1: both pads lie flat on faces square to the closing).
class FingerGraspSampler {
 public:
  explicit FingerGraspSampler(const FingerGraspParams& params = {});
  const FingerGraspParams& params() const { return params_; }

  /// Grasps in descending score. `obstacles`: extra geometry (points in the object frame, e.g.
  /// VacuumGraspSampler::tool_points of the tool that holds the object) the hand must avoid.
  std::vector<Grasp> sample(const ObjectModel& model, bool conservative = true,
                            std::uint64_t seed = 0, const Points* obstacles = nullptr,
                            GraspSamplingStats* stats = nullptr) const;

 private:
  FingerGraspParams params_;
};

}  // namespace cplace
