"""Typed configuration of the perception-planning loop (YAML via `cplace.config`)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from .. import _core
from .adaptation import AdaptationThresholds
from .segmentation import SegmentationConfig


def default_roadmap_cache() -> Path:
    """$CPLACE_CACHE/roadmaps, else ~/.cache/cplace/roadmaps: roadmaps are built once per robot
    and cell and reloaded by every later trial."""
    root = os.environ.get("CPLACE_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "cplace"
    return base / "roadmaps"


def default_planner_params() -> _core.PlannerParams:
    """The core's planner defaults, with roadmaps cached in `default_roadmap_cache()` (the core's
    own default, "", builds them every time: a library does not choose a user's folders)."""
    return _core.PlannerParams(cache_dir=str(default_roadmap_cache()))


# GraspConfig.dense_sampling at most: 64 x the default 400 vacuum samples is more than S has
# voxels on most objects, and a larger factor overflows the core's sample counts.
MAX_DENSE_SAMPLING = 64


@dataclass(frozen=True)
class GraspConfig:
    """Grasp sampling over the object model (Sec. V): the core's samplers, and the ranking of
    vacuum grasps for gravity."""

    vacuum: _core.VacuumGraspParams = field(default_factory=_core.VacuumGraspParams)
    fingers: _core.FingerGraspParams = field(default_factory=_core.FingerGraspParams)
    # Vacuum grasps are ranked by their distance to the model's centroid (Sec. V) plus this
    # many metres per unit of (1 - cos tilt), the tilt of the cup's axis from straight down at
    # the object's pose: a seal holds weight best as a pull along its axis (0: the paper's rank).
    vacuum_tilt_penalty: float = 0.4
    # Before a run ends for want of a plan (no plan over S from the first view, which says "not
    # solvable"; none from the hand after the last view), the grasps are sampled this many times
    # as densely (both samplers' num_samples times it) and planned once more: the default sets
    # are sized for speed, and the picks a task needs can lie between their samples (an upright
    # mug seen from its far side: 49 vacuum grasps, none reachable; 4x: placed). 1: never.
    dense_sampling: int = 4

    def __post_init__(self) -> None:
        d = self.dense_sampling
        if isinstance(d, bool) or not isinstance(d, int) or not 1 <= d <= MAX_DENSE_SAMPLING:
            raise ValueError(
                f"grasps.dense_sampling: expected an integer in [1, {MAX_DENSE_SAMPLING}], "
                f"got {self.dense_sampling!r}"
            )
        if not self.vacuum_tilt_penalty >= 0:
            raise ValueError(
                f"grasps.vacuum_tilt_penalty: expected >= 0 metres, got {self.vacuum_tilt_penalty}"
            )


@dataclass(frozen=True)
class SensingConfig:
    """Sensing actions: the holding arm shows the object to the camera from the next-best view
    among pre-defined viewpoints (Sec. IV)."""

    max_actions: int = 3  # sensing actions per trial before giving up ("no_solution")
    # Where the object's centre is shown, world frame (in front of the camera, within the left
    # arm's reach).
    positions: tuple[tuple[float, float, float], ...] = (
        (0.55, 0.20, 1.00),
        (0.50, 0.05, 1.05),
    )
    # The object's orientation at a viewpoint: its current one turned by these rotation vectors
    # (world frame, degrees).
    rotations_deg: tuple[tuple[float, float, float], ...] = (
        (0.0, 0.0, 90.0),
        (0.0, 0.0, -90.0),
        (0.0, 0.0, 180.0),
        (90.0, 0.0, 0.0),
        (-90.0, 0.0, 0.0),
        (0.0, 90.0, 0.0),
        (0.0, -90.0, 0.0),
    )
    min_score: float = 1.0  # a viewpoint must expose at least this many U voxels
    # Score each reachable viewpoint again with the robot's own body in front of the object at
    # the viewpoint's configuration, and take the best (ProposedPipeline._next_view); off, the
    # first reachable one in the order of the scores over S (the paper's). Measured on the full
    # benchmark's 120 proposed trials (with the grip-point check of ExecutionConfig): 112 placed
    # with it against 115 before either (2 sensing trials saved, 5 lost), so it stays off.
    robot_occlusion: bool = False
    # With robot_occlusion, viewpoints planned for per sensing action from the first reachable
    # one on.
    max_planned_views: int = 4
    # A heavy load on the vacuum (ExecutionConfig.heavy_load) is shown only at viewpoints where
    # the cup's axis is within this angle of straight down, or no more tilted than now: a tilted
    # seal carries the weight as peel and shear.
    heavy_max_cup_tilt_deg: float = 30.0

    def __post_init__(self) -> None:
        if self.max_actions < 0:
            raise ValueError(f"sensing.max_actions: expected >= 0, got {self.max_actions}")
        if self.max_planned_views < 1:
            raise ValueError(
                f"sensing.max_planned_views: expected >= 1, got {self.max_planned_views}"
            )
        if self.max_actions > 0 and (not self.positions or not self.rotations_deg):
            raise ValueError("sensing: expected at least one position and one rotation")


@dataclass(frozen=True)
class ExecutionConfig:
    """Executing plans on the robot: tracking, adaptation and the guarded insertion."""

    track: bool = True  # track the held object on the camera stream while it is carried
    # The in-hand tracker (Sec. V): region of interest, ICP steps and when the object is lost.
    tracker: _core.TrackerParams = field(default_factory=_core.TrackerParams)
    # Frames after the first view carry no labels: how they are segmented (Sec. V).
    segmentation: SegmentationConfig = field(default_factory=SegmentationConfig)
    # When the tracked pose differs from the plan's: keep, correct or re-plan (Sec. V).
    adaptation: AdaptationThresholds = field(default_factory=AdaptationThresholds)
    # Check the tracked pose before a handoff and an insertion, and act on it (False: execute
    # the plan as made, whatever tracking sees; the ablation of the benchmark).
    adapt: bool = True
    # While the object is carried, a frame that shows it turned by this much since the model last
    # grew updates the model (new viewpoints during manipulation; 0: only at sensing actions).
    update_model_every_deg: float = 30.0
    # Such a frame grows the model at the grasp's prediction (Executor.trusted_pose) only where
    # the prediction fits the frame's segment nearly as well as the tracker's fit does: a
    # prediction whose fitness is lower by more than this share of the segment's points is stale
    # (the object slipped in the hand and the frame shows it), and the frame is not fused.
    # 1: no such test.
    stale_prediction_fitness_gap: float = 0.2
    checkpoint_frames: int = 3  # frames tried at a check before a handoff or an insertion
    track_window_frames: int = 40  # a good fit among this many last frames vouches for the pose
    # A fit at a check that puts the object's gripped point farther than this from the tool of a
    # firm grasp is taken for a wrong fit: the tracker starts over from the grasp (metres).
    max_grip_point_shift: float = 0.03
    max_replans: int = 2  # re-plans after tracking saw the object move in the hand
    # A correction that re-makes the insertion this much shorter than planned is re-planned
    # instead while re-plans remain (the object would be released higher and fall), metres.
    max_insertion_loss: float = 0.02
    contact_force: float = 5.0  # wrist force change that ends a guarded move, newtons
    # After a guarded move stops at a contact, the tool goes this far back at once, metres.
    contact_relief: float = 0.002
    # An insertion a correction re-made that meets the cell is backed out of and made again by
    # the gripper's grasp (Executor._retry_insertion); False: the object is released at the
    # contact, as the paper's rule has it.
    retry_insertion: bool = True
    # At a handoff the hand first closes to contact with at most this squeeze a finger, newtons:
    # its fingers are coupled, so a grasp centred off the object (S | U is wider than the object)
    # pushes the object sideways with the squeeze of both, and the full squeeze broke the seal.
    # The cup then lets go, and the hand squeezes fully, centring the object between its pads.
    # The squeeze is lowered to what the seal can bear on top of the load the wrist reads
    # (Executor.handoff_touch; 4 N broke the bleach bottle's seal, read at 0.59 of its capacity),
    # but not below `min_handoff_contact_force`.
    handoff_contact_force: float = 4.0
    min_handoff_contact_force: float = 1.0
    guarded_speed: float = 0.04  # tool speed of guarded moves (insertion, pressing), m/s
    press_distance: float = 0.012  # the cup goes on along its axis at most this far to seal, m
    settle_time: float = 0.6  # wait after a release before the outcome is judged, seconds
    # A heavy load on the vacuum: the wrist sensor weighs the object after the lift. Above this
    # force (a quarter of the cup's rated 30 N pull-off) the seal's margin is small: the arm
    # carries it slowly, shows it to the camera without tilting the cup further (sensing) and
    # tries the placements that keep the cup down first. The lift itself, before the object is
    # weighed, is slow too.
    heavy_load: float = 8.0  # newtons
    heavy_carry_speed: float = 0.2  # fraction of the joint velocity limits
    # A carry on the vacuum whose weighed load would use more than this share of the seal's
    # capacity somewhere on the path (statically, the data sheet's: no safety factor) goes at
    # `heavy_carry_speed` too: at speed, the arm's accelerations and the bellows' swing added up
    # to 1.05 of the capacity on a carry of the mustard bottle whose static share was 0.63.
    slow_carry_load: float = 0.5
    # Past `slow_carry_load`, the carry slows further as the static share nears the capacity:
    # the arm's accelerations, and the load they add, scale with its speed, and what they may
    # add is the margin left. The speed is `heavy_carry_speed` times (1 - share) /
    # (1 - slow_carry_load), not below this fraction of the joint velocity limits.
    min_carry_speed: float = 0.05
    # The wrist weighs the object (WristLoadEstimator) with the arm still after the lift and at
    # each viewpoint: it waits this long for the arm and the bellows to settle, then averages
    # this many readings one physics step apart. The rest of the plan is re-checked against the
    # seal and the grip with what it measured, and re-planned when they would be overloaded.
    weigh_settle_time: float = 0.3  # seconds
    weigh_samples: int = 8
    # Readings at one orientation give the centre of mass's line along gravity, not its height
    # on it (the viewpoints turn the object about the vertical only): after the lift of a heavy
    # load (`heavy_load`) the tool turns by this much about a horizontal axis, weighs again and
    # turns back (degrees; more than load.MIN_SPREAD_DEG locates the point; 0: no turn, the
    # point nearest S | U's centroid). Lighter loads are not turned: the turn's frames updated
    # the model of the cracker box 20 times instead of 3 in one trial, whose S then fit no
    # placement, and their seal has margin wherever the centre lies.
    weigh_tilt_deg: float = 25.0
    # Off: what the wrist weighs is logged but reaches neither the planner nor the re-check.
    weigh_load: bool = True
    # When no plan bears the weighed load with the planner's safety factor (the seal's, 1.5 by
    # default), plans are tried with this one, then with none (1, the data sheet; never with
    # the load unchecked): the static share of the capacity it allows (1 / factor) is carried
    # slowly (`slow_carry_load`), which leaves the arm's accelerations small. Not below 1; at
    # or above the planner's factor, no such tier.
    fallback_safety_factor: float = 1.2
    # The lift-off and the lift of an object on the vacuum are guarded by the wrist: past this
    # share of the seal's capacity (the planner's seal model without its safety factor), the
    # lift stops while the table still bears part of the object, the object is set back down
    # and the task re-planned with grasps nearer its centre (ExecutionReport.set_down). 0.97: the
    # simulated cup breaks from a static 0.97 after 30 ms of overload (third_party_notes); a lift
    # it bears reads up to 0.96 on its way (the bleach bottle), one it cannot passes 0.97 and is
    # stopped at 1.07-1.12 with the seal whole. Infinity: unguarded.
    lift_guard: float = 0.97
    # When nothing from the hand bears the weighed load, the object is put back where it was
    # picked (the lift-off and the approach reversed) and the whole task re-planned with the
    # load, at most once; when that finds nothing either, the first plan is picked again.
    regrasp: bool = True

    def __post_init__(self) -> None:
        if not self.contact_force > 0:
            raise ValueError(f"execution.contact_force: expected > 0 N, got {self.contact_force}")
        if not 0 <= self.contact_relief <= 0.02:
            raise ValueError(
                f"execution.contact_relief: expected 0 to 0.02 m, got {self.contact_relief}"
            )
        if not self.max_insertion_loss >= 0:
            raise ValueError(
                f"execution.max_insertion_loss: expected >= 0 m, got {self.max_insertion_loss}"
            )
        if not self.handoff_contact_force > 0:
            raise ValueError(
                f"execution.handoff_contact_force: expected > 0 N, got {self.handoff_contact_force}"
            )
        if not 0 < self.min_handoff_contact_force <= self.handoff_contact_force:
            raise ValueError(
                "execution.min_handoff_contact_force: expected (0, handoff_contact_force] N, got "
                f"{self.min_handoff_contact_force}"
            )
        if not 0 <= self.press_distance <= 0.05:
            raise ValueError(
                f"execution.press_distance: expected 0 to 0.05 m, got {self.press_distance}"
            )
        if not 0 < self.guarded_speed <= 0.5:
            raise ValueError(
                f"execution.guarded_speed: expected (0, 0.5] m/s, got {self.guarded_speed}"
            )
        if not self.max_grip_point_shift > 0:
            raise ValueError(
                "execution.max_grip_point_shift: expected a positive distance in metres, got "
                f"{self.max_grip_point_shift}"
            )
        if not 0 <= self.stale_prediction_fitness_gap <= 1:
            raise ValueError(
                "execution.stale_prediction_fitness_gap: expected a share in [0, 1], got "
                f"{self.stale_prediction_fitness_gap}"
            )
        if self.checkpoint_frames < 1 or self.track_window_frames < 1:
            raise ValueError("execution: checkpoint_frames and track_window_frames must be >= 1")
        if not self.lift_guard > 0:
            raise ValueError(
                f"execution.lift_guard: expected a share of the seal's capacity > 0 (or inf), "
                f"got {self.lift_guard}"
            )
        if self.max_replans < 0:
            raise ValueError(f"execution.max_replans: expected >= 0, got {self.max_replans}")
        if not 0 <= self.weigh_settle_time <= 5:
            raise ValueError(
                f"execution.weigh_settle_time: expected 0 to 5 s, got {self.weigh_settle_time}"
            )
        if not 1 <= self.weigh_samples <= 1000:
            raise ValueError(
                f"execution.weigh_samples: expected 1 to 1000, got {self.weigh_samples}"
            )
        if not self.fallback_safety_factor >= 1:
            raise ValueError(
                f"execution.fallback_safety_factor: expected >= 1, got "
                f"{self.fallback_safety_factor}"
            )
        if not self.slow_carry_load > 0:
            raise ValueError(
                f"execution.slow_carry_load: expected a share of the seal's capacity > 0 (or "
                f"inf), got {self.slow_carry_load}"
            )
        if not 0 <= self.weigh_tilt_deg <= 45:
            raise ValueError(
                f"execution.weigh_tilt_deg: expected 0 to 45 degrees, got {self.weigh_tilt_deg}"
            )
        if not 0 < self.heavy_carry_speed <= 1:
            raise ValueError(
                f"execution.heavy_carry_speed: expected (0, 1], got {self.heavy_carry_speed}"
            )
        if not 0 < self.min_carry_speed <= self.heavy_carry_speed:
            raise ValueError(
                f"execution.min_carry_speed: expected (0, heavy_carry_speed], got "
                f"{self.min_carry_speed}"
            )


@dataclass(frozen=True)
class PipelineConfig:
    """The proposed pipeline: the first view, plans over S | U or S, sensing actions, execution.
    `perception`, `planning` and `placements` are the core's own parameter objects: their
    defaults are the C++ defaults, and they validate themselves."""

    perception: _core.ObjectModelParams = field(default_factory=_core.ObjectModelParams)
    planning: _core.PlannerParams = field(default_factory=default_planner_params)
    placements: _core.PlacementParams = field(default_factory=_core.PlacementParams)
    grasps: GraspConfig = field(default_factory=GraspConfig)
    sensing: SensingConfig = field(default_factory=SensingConfig)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)
