"""Typed configuration of the simulated world (YAML via `cplace.config.from_dict`/`load_yaml`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.spatial.transform import Rotation

from .. import _core


@dataclass(frozen=True)
class DepthNoiseConfig:
    """Depth noise of the simulated (Azure Kinect-like) sensor; `enabled: false`: exact depth."""

    enabled: bool = True
    sigma_base: float = 0.0005  # standard deviation at zero range, metres
    sigma_per_square_metre: float = 0.0015  # growth of the standard deviation with depth², m/m²
    quantisation: float = 0.001  # depth step, metres (0 = none)
    edge_threshold: float = 0.02  # a jump to a 4-neighbour above this is a discontinuity, metres
    edge_dropout_probability: float = 0.5  # chance that a discontinuity pixel returns nothing
    min_range: float = 0.25  # nearer than this: no return, metres
    max_range: float = 2.88  # farther than this: no return, metres


@dataclass(frozen=True)
class CameraConfig:
    """The one fixed RGB-D sensor overlooking the pick and place regions. The defaults are the
    `high-80` mount of SENSOR_PRESETS (see there and the README for why)."""

    width: int = 1280  # pixels; the Azure Kinect colour camera's 720p mode (depth registered)
    height: int = 720
    horizontal_fov_deg: float = 90.0  # the Azure Kinect colour camera's (depth registered to it)
    position: tuple[float, float, float] = (0.62, 0.20, 1.60)  # world, metres
    target: tuple[float, float, float] = (0.48, 0.17, 0.75)  # the point it looks at
    frame_rate_hz: float = 20.0  # stream rate during arm motions, in simulated time
    # The 20 Hz stream during arm motions (tracking) is rendered at this fraction of width and
    # height: single views (the first view, sensing actions) use the full resolution, the
    # stream's frames a quarter of the pixels at 0.5 (tracking registers a subsampled cloud).
    stream_scale: float = 0.5
    stream_rgb: bool = False  # also render RGB for streamed frames (slower)
    depth_renderer: Literal["rasterizer", "pybullet"] = "rasterizer"
    noise: DepthNoiseConfig = field(default_factory=DepthNoiseConfig)

    def __post_init__(self) -> None:
        if not 0 < self.stream_scale <= 1:
            raise ValueError(f"camera.stream_scale: expected (0, 1], got {self.stream_scale!r}")

    @staticmethod
    def preset(name: str, **overrides) -> CameraConfig:
        """The sensor of mount `name` (a key of SENSOR_PRESETS), with any field overridden."""
        if name not in SENSOR_PRESETS:
            raise ValueError(f"sensor: expected one of {sorted(SENSOR_PRESETS)}, got {name!r}")
        return CameraConfig(**{**SENSOR_PRESETS[name], **overrides})


# Named sensor mounts: where the one sensor is and at what resolution. `high-80` (the default)
# looks down on the pick and place regions at 80 degrees of elevation in 720p, as the paper's
# robot-mounted Azure Kinect overlooks both; `front-48` is the mount of earlier releases (in
# front of the robot at 48 degrees, 640 x 480, every frame at full resolution). From the first
# view of a lying box, the shadow behind it is its height / tan(elevation) deep: 54 mm at 48
# degrees for a 6 cm tall cracker box, 11 mm at 80 (see README, "The sensor").
SENSOR_PRESETS: dict[str, dict] = {
    "high-80": {
        "position": (0.62, 0.20, 1.60),
        "target": (0.48, 0.17, 0.75),
        "width": 1280,
        "height": 720,
        "stream_scale": 0.5,
    },
    "front-48": {
        "position": (1.10, 0.17, 1.45),
        "target": (0.48, 0.17, 0.75),
        "width": 640,
        "height": 480,
        "stream_scale": 1.0,
    },
}


@dataclass(frozen=True)
class VacuumConfig:
    """The suction cup on the left arm's tool."""

    holding_force: float = 30.0  # pull-off force the seal holds, newtons
    shear_coefficient: float = 0.8  # shear capacity = this x holding_force
    moment_capacity: float = 1.0  # bending/twisting moment the seal holds, N m
    attach_distance: float = 0.004  # the cup's face must be this close to a surface, metres
    # What the cup needs to seal on the true surface under it: the model the grasp sampler judges
    # S with (cplace.assess_seal), with the same tolerances.
    seal: _core.SuctionSealParams = field(default_factory=_core.SuctionSealParams)
    overload_time: float = 0.03  # overload sustained this long (seconds) breaks the seal
    seal_time: float = 0.1  # after attaching, loads are not judged for this long (seconds)
    # "bellows": the seal is a pivot at the cup's face with the bellows' springs about it, and
    # slides over the surface under shear; "rigid": the object is fixed to the cup (for tests
    # that need an exact grasp). See third_party_notes.md for where the numbers come from.
    compliance: Literal["bellows", "rigid"] = "bellows"
    tilt_stiffness: float = 4.0  # restoring moment per radian of tilt off the cup's axis, N m
    twist_stiffness: float = 1.5  # ... per radian of twist about the cup's axis, N m
    angular_damping: float = 0.1  # N m s per radian
    # Past this tilt the bellows are folded flat on one side: ten times stiffer.
    max_tilt_deg: float = 15.0
    # The seal slides over the surface when the shear exceeds this times what the vacuum presses
    # it on with (holding_force less the pull); it slides at (excess shear) / slide_damping.
    slide_friction: float = 0.6
    slide_damping: float = 40.0  # N s/m

    def __post_init__(self) -> None:
        for name in ("holding_force", "moment_capacity", "tilt_stiffness", "twist_stiffness",
                     "slide_damping"):  # fmt: skip
            if not getattr(self, name) > 0:
                raise ValueError(f"vacuum.{name}: expected a positive value")
        for name in ("shear_coefficient", "angular_damping", "slide_friction", "seal_time",
                     "overload_time"):  # fmt: skip
            if not getattr(self, name) >= 0:
                raise ValueError(f"vacuum.{name}: expected a non-negative value")
        if not 0 < self.max_tilt_deg < 90:
            raise ValueError(f"vacuum.max_tilt_deg: expected (0, 90), got {self.max_tilt_deg}")
        if self.compliance not in ("bellows", "rigid"):
            raise ValueError(
                f"vacuum.compliance: expected 'bellows' or 'rigid', got {self.compliance!r}"
            )


@dataclass(frozen=True)
class DisturbanceConfig:
    """An in-hand disturbance of the simulated world, for experiments on tracking and
    adaptation: once per trial, at a random moment of the vacuum's carry, the held object slips
    in the cup by `slip` metres along the cup's face (in a random direction) and turns by
    `turn_deg` about the cup's axis (either way). Off when both are 0."""

    slip: float = 0.0  # metres
    turn_deg: float = 0.0  # degrees
    # The moment: uniform over this many seconds of carried motion (the arm moving while the
    # cup holds the object), drawn from the world's seed.
    window_s: tuple[float, float] = (0.3, 2.5)

    def __post_init__(self) -> None:
        if not 0 <= self.slip <= 0.05:
            raise ValueError(f"disturbance.slip: expected 0 to 0.05 m, got {self.slip}")
        if not 0 <= self.turn_deg <= 45:
            raise ValueError(f"disturbance.turn_deg: expected 0 to 45, got {self.turn_deg}")
        lo, hi = self.window_s
        if not 0 <= lo <= hi:
            raise ValueError(f"disturbance.window_s: expected 0 <= start <= end, got {lo}, {hi}")

    @property
    def enabled(self) -> bool:
        return self.slip > 0 or self.turn_deg > 0


@dataclass(frozen=True)
class FingerConfig:
    """The Panda hand on the right arm."""

    # The squeeze, newtons: the Panda hand's continuous grasping force (its data sheet; the
    # URDF's finger effort limit, 20 N, let a 1 kg box turn 20 degrees in the pads in a carry).
    force: float = 70.0
    friction: float = 1.0  # lateral friction of the pads
    speed: float = 0.1  # finger speed while opening/closing, m/s

    def __post_init__(self) -> None:
        for name in ("force", "speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"fingers.{name}: expected > 0, got {getattr(self, name)!r}")
        if not self.friction >= 0:
            raise ValueError(f"fingers.friction: expected >= 0, got {self.friction!r}")


@dataclass(frozen=True)
class ObjectConfig:
    """The object to place: a built-in by name, or a user mesh scaled to a largest extent."""

    name: str = "cracker_box"
    mesh: Path | None = None  # OBJ/STL/PLY; then `size` is required
    size: float | None = None  # largest extent of the user mesh, metres
    mass: float | None = None  # kilograms (built-ins: the YCB mass unless given)
    friction: float = 0.6


@dataclass(frozen=True)
class SceneConfig:
    """Table, opening and pick region (world frame: z up, floor at z = 0, robot facing +x)."""

    opening: Literal["wide", "narrow"] = "wide"
    opening_tolerance: float = 0.02  # added to the object's dimensions, metres
    # (width, length) of the opening in metres, instead of the class's (a custom task, e.g. one
    # that no orientation of the object fits).
    opening_size: tuple[float, float] | None = None
    opening_center: tuple[float, float] = (0.52, 0.0)  # on the table, metres
    opening_yaw_deg: float = 0.0  # the opening's length along world x when 0
    receptacle_margin: float = 0.05  # receptacle depth = largest dimension + this, metres
    pick_region_center: tuple[float, float] = (0.47, 0.33)  # in front of the LEFT arm
    pick_region_half_size: tuple[float, float] = (0.05, 0.04)
    table_x: tuple[float, float] = (0.20, 1.00)
    table_y: tuple[float, float] = (-0.60, 0.60)
    # The lab's wall behind the robot at this world x (None: open space). Without it the rays over
    # the robot return nothing within the sensor's range, and the space above the object that they
    # cross is never seen empty.
    backdrop_x: float | None = -0.8
    max_redraws: int = 20  # attempts at an initial configuration that stays put
    # Fixing parts of the initial configuration (scripted scenes, per-pose benchmarks); each
    # left at None is drawn from the seed.
    resting_face_normal: tuple[float, float, float] | None = None  # object frame; nearest face
    initial_yaw_deg: float | None = None
    initial_xy: tuple[float, float] | None = None


# The turns a task may ask of the object, relative to its initial pose: a world-frame rotation
# (as a rotation vector, degrees) and whether any turn about the table's normal may follow it.
TASK_TURNS: dict[str, tuple[tuple[float, float, float], bool]] = {
    "none": ((0.0, 0.0, 0.0), True),  # no constraint (the turn is not checked)
    "upside_down": ((180.0, 0.0, 0.0), True),  # what was up points down, any yaw
    "quarter_turn": ((0.0, 0.0, 90.0), False),  # turned 90 degrees about the table's normal
}
TASK_REGIONS = ("opening", "table", "slot")


@dataclass(frozen=True)
class TaskConfig:
    """The placement task: where the object must end and how it must be turned there.

    region: "opening" (the paper's: into the receptacle under the scene's opening; the default
    and the benchmark's), "table" (a rectangle of the table top) or "slot" (the table top between
    two walls standing along the rectangle's y sides; entered from above).
    turn: a name of TASK_TURNS (relative to the object's initial pose), within `tolerance_deg`.
    """

    region: Literal["opening", "table", "slot"] = "opening"
    # table and slot: the footprint's centre on the table (None: the scene's opening_center), its
    # sides (None: from the object's dimensions a <= b <= c: c + 12 cm square on the table;
    # a + 2 cm across a slot, c + 2 cm along it) and its yaw; a slot's walls are `height` tall
    # (None: c + 2 cm), and the object must stay below their top.
    center: tuple[float, float] | None = None
    size: tuple[float, float] | None = None
    yaw_deg: float = 0.0
    height: float | None = None
    turn: str = "none"
    tolerance_deg: float = 15.0

    def __post_init__(self) -> None:
        if self.region not in TASK_REGIONS:
            raise ValueError(
                f"task.region: expected one of {list(TASK_REGIONS)}, got {self.region!r}"
            )
        if self.turn not in TASK_TURNS:
            raise ValueError(f"task.turn: expected one of {list(TASK_TURNS)}, got {self.turn!r}")
        if not 0 < self.tolerance_deg <= 90:
            raise ValueError(f"task.tolerance_deg: expected (0, 90], got {self.tolerance_deg!r}")
        if self.size is not None and not (
            len(self.size) == 2 and all(isinstance(v, (int, float)) and v > 0 for v in self.size)
        ):
            raise ValueError(
                f"task.size: expected two positive lengths in metres, got {self.size!r}"
            )
        if self.height is not None and not self.height > 0:
            raise ValueError(
                f"task.height: expected a positive length in metres, got {self.height!r}"
            )
        if self.region == "opening" and (self.size, self.center, self.height) != (None,) * 3:
            raise ValueError("task.size, task.center, task.height: not for the opening (see scene)")

    @property
    def constrained(self) -> bool:
        return self.turn != "none"

    def orientation(self, R_world_object_initial) -> _core.OrientationConstraint | None:
        """The task's orientation constraint for an object that started at this rotation (the
        judge: the true one; the pipeline: its model's frame at the first view). None: none."""
        if not self.constrained:
            return None
        vector, free_yaw = TASK_TURNS[self.turn]
        R_turn = Rotation.from_rotvec(vector, degrees=True).as_matrix()
        return _core.OrientationConstraint.relative(
            np.asarray(R_world_object_initial, dtype=np.float64)[:3, :3],
            R_turn,
            free_yaw,
            np.radians(self.tolerance_deg),
        )

    @property
    def name(self) -> str:
        """ "opening", or the region and the turn ("table-upside_down")."""
        if self.region == "opening" and not self.constrained:
            return "opening"
        return self.region + ("" if not self.constrained else f"-{self.turn}")


@dataclass(frozen=True)
class WorldConfig:
    seed: int = 0  # every random choice of the world (initial configuration, noise) comes from it
    time_step: float = 1.0 / 240.0  # physics step, seconds
    speed_scale: float = 0.5  # fraction of the joint velocity limits used by trajectories
    acceleration_time: float = 0.25  # seconds to reach (and leave) a trajectory's full speed
    corner_angle_deg: float = 10.0  # a path turning more than this stops at the corner
    object: ObjectConfig = field(default_factory=ObjectConfig)
    scene: SceneConfig = field(default_factory=SceneConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    vacuum: VacuumConfig = field(default_factory=VacuumConfig)
    disturbance: DisturbanceConfig = field(default_factory=DisturbanceConfig)
    fingers: FingerConfig = field(default_factory=FingerConfig)
    task: TaskConfig = field(default_factory=TaskConfig)

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed: expected a non-negative integer, got {self.seed!r}")
        if not 0 < self.time_step <= 0.01:
            raise ValueError(f"time_step: expected (0, 0.01] seconds, got {self.time_step}")
        if not 0 < self.speed_scale <= 1:
            raise ValueError(f"speed_scale: expected (0, 1], got {self.speed_scale}")
        if not self.acceleration_time > 0:
            raise ValueError(
                f"acceleration_time: expected > 0 seconds, got {self.acceleration_time}"
            )
        if not 0 < self.corner_angle_deg < 180:
            raise ValueError(
                f"corner_angle_deg: expected (0, 180) degrees, got {self.corner_angle_deg}"
            )
