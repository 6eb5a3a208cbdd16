"""Typed configuration of the perception-planning loop (YAML via `cplace.config`)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from .adaptation import AdaptationThresholds


def default_roadmap_cache() -> Path:
    """$CPLACE_CACHE/roadmaps, else ~/.cache/cplace/roadmaps: roadmaps are built once per robot
    and cell and reloaded by every later trial."""
    root = os.environ.get("CPLACE_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "cplace"
    return base / "roadmaps"


@dataclass(frozen=True)
class PerceptionConfig:
    """The object model (Sec. IV)."""

    # Voxel edge, metres: at 5 mm the box around S | U grows past the opening's 2 cm tolerance.
    resolution: float = 0.004
    max_dim: float = 0.30  # D_max: no voxel farther than this from the origin, metres

    def params(self):
        from .. import _core

        return _core.ObjectModelParams(resolution=self.resolution, max_dim=self.max_dim)


@dataclass(frozen=True)
class PlanningConfig:
    """The manipulation planner (Sec. V)."""

    roadmap_nodes: int = 5000  # PRM* milestones per arm, as in the paper
    roadmap_cache: Path | None = field(default_factory=default_roadmap_cache)  # None: no cache
    # Seed of the roadmaps, IK restarts and handoff samples; fixed, so that one cached roadmap
    # serves every trial (a trial's own seed varies its scene and its grasp samples).
    seed: int = 0
    time_limit: float = 30.0  # seconds per plan call
    max_grasps: int = 100  # vacuum grasps tried, best first (a pick is cheap to reject)
    max_finger_grasps: int = 10  # finger grasps tried per handoff pose
    handoff_samples: int = 12  # object poses sampled for handoffs per vacuum grasp
    # The robot's meshes grow by this much in planning: the executed arm lags its path by a few
    # milliradians, millimetres at the links (1 mm lets the arms graze each other).
    mesh_padding: float = 0.004


@dataclass(frozen=True)
class GraspConfig:
    """Grasp sampling over the object model (Sec. V)."""

    vacuum_samples: int = 400  # surface points of S tried as vacuum grasps
    finger_samples: int = 40  # surface points of S | U at which finger-grasp frames are sampled
    # Vacuum grasps are ranked by their distance to the model's centroid (Sec. V) plus this
    # many metres per unit of (1 - cos tilt), the tilt of the cup's axis from straight down at
    # the object's pose: a seal holds weight best as a pull along its axis (0: the paper's rank).
    vacuum_tilt_penalty: float = 0.4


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
    # A heavy load on the vacuum (ExecutionConfig.heavy_load) is shown only at viewpoints where
    # the cup's axis is within this angle of straight down, or no more tilted than now: a tilted
    # seal carries the weight as peel and shear.
    heavy_max_cup_tilt_deg: float = 30.0


@dataclass(frozen=True)
class ExecutionConfig:
    """Executing plans on the robot: tracking, adaptation and the guarded insertion."""

    track: bool = True  # track the held object on the camera stream while it is carried
    # Below 4 mm and 2 degrees the plan holds (the tracker's own noise is about 2 mm, and the
    # opening's tolerance is 1 cm a side); up to 2 cm and 5 degrees the plan is re-made from the
    # tracked pose; beyond, a fit of a partial model is less likely than a slip of a firm grasp.
    adaptation: AdaptationThresholds = field(
        default_factory=lambda: AdaptationThresholds(
            ignore_translation=0.004,
            ignore_rotation=math.radians(2.0),
            correct_translation=0.02,
            correct_rotation=math.radians(5.0),
        )
    )
    # The tracker loses the object below this fraction of segment points near S: while S is
    # incomplete, faces never seen before can be half of the segment of a good fit.
    tracker_min_fitness: float = 0.3
    # While the object is carried, a frame that shows it turned by this much since the model last
    # grew updates the model (new viewpoints during manipulation; 0: only at sensing actions).
    update_model_every_deg: float = 30.0
    checkpoint_frames: int = 3  # frames tried at a check before a handoff or an insertion
    track_window_frames: int = 40  # a good fit among this many last frames vouches for the pose
    max_replans: int = 2  # re-plans after tracking saw the object move in the hand
    contact_force: float = 5.0  # wrist force change that ends a guarded move, newtons
    guarded_speed: float = 0.04  # tool speed of guarded moves (insertion, pressing), m/s
    press_distance: float = 0.012  # the cup goes on along its axis at most this far to seal, m
    settle_time: float = 0.6  # wait after a release before the outcome is judged, seconds
    # After the planned insertion the object goes on down, guarded, until the model (S | U) is
    # this far above the receptacle's floor or the arm would reach the cell (Executor._deepen):
    # the object is released closer to the floor instead of dropped.
    deepen_insertion: bool = True
    floor_margin: float = 0.01  # metres
    # A heavy load on the vacuum: the wrist sensor weighs the object after the lift. Above this
    # force (a quarter of the cup's rated 30 N pull-off) the seal's margin is small: the arm
    # carries it slowly, shows it to the camera without tilting the cup further (sensing) and
    # tries the placements that keep the cup down first. The lift itself, before the object is
    # weighed, is slow too.
    heavy_load: float = 8.0  # newtons
    heavy_carry_speed: float = 0.2  # fraction of the joint velocity limits


@dataclass(frozen=True)
class PipelineConfig:
    """The proposed pipeline: the first view, plans over S | U or S, sensing actions, execution."""

    perception: PerceptionConfig = field(default_factory=PerceptionConfig)
    planning: PlanningConfig = field(default_factory=PlanningConfig)
    grasps: GraspConfig = field(default_factory=GraspConfig)
    sensing: SensingConfig = field(default_factory=SensingConfig)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)

    def __post_init__(self) -> None:
        self.perception.params()  # validates resolution and max_dim (names the bad one)
        p = self.planning
        if p.roadmap_nodes < 10:
            raise ValueError(f"planning.roadmap_nodes: expected >= 10, got {p.roadmap_nodes}")
        if not p.time_limit > 0:
            raise ValueError(f"planning.time_limit: expected > 0 seconds, got {p.time_limit}")
        s = self.sensing
        if s.max_actions < 0:
            raise ValueError(f"sensing.max_actions: expected >= 0, got {s.max_actions}")
        if s.max_actions > 0 and (not s.positions or not s.rotations_deg):
            raise ValueError("sensing: expected at least one position and one rotation")
        if self.grasps.vacuum_samples < 1 or self.grasps.finger_samples < 1:
            raise ValueError("grasps: expected at least one vacuum and one finger sample")
        e = self.execution
        if not e.contact_force > 0:
            raise ValueError(f"execution.contact_force: expected > 0 N, got {e.contact_force}")
        if not 0 <= e.press_distance <= 0.05:
            raise ValueError(
                f"execution.press_distance: expected 0 to 0.05 m, got {e.press_distance}"
            )
        if not 0 < e.guarded_speed <= 0.5:
            raise ValueError(
                f"execution.guarded_speed: expected (0, 0.5] m/s, got {e.guarded_speed}"
            )
        if not 0 <= e.tracker_min_fitness <= 1:
            raise ValueError(
                f"execution.tracker_min_fitness: expected [0, 1], got {e.tracker_min_fitness}"
            )
        if e.checkpoint_frames < 1 or e.track_window_frames < 1:
            raise ValueError("execution: checkpoint_frames and track_window_frames must be >= 1")
        if e.max_replans < 0:
            raise ValueError(f"execution.max_replans: expected >= 0, got {e.max_replans}")
