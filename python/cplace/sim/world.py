"""The simulated world (PyBullet): the dual-arm robot, its grippers, the cell with the opening,
the object and the RGB-D sensor, each a part of a `World`.

The wall between the pipeline and the truth: a `World` gives the pipeline camera frames (with
the target mask), the table height, the opening's pose and size, and the robot's own state and
commands. The object's true shape and pose live in a `GroundTruth` that only `world.judge`
reads; the pipeline must not touch `world.judge`.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pybullet as pb

from cplace import CameraIntrinsics, Opening, PlacementTask
from cplace.objects import ObjectShape

from .camera import CameraFrame
from .config import WorldConfig
from .grippers import Fingers, Vacuum
from .judge import Judge
from .motion import ExecutionResult, Motion
from .physics import Physics, rotation_z
from .robot import FINGER_MAX_OPENING, TABLE_HEIGHT, RobotBody, arm_spec
from .scene import Scene, object_from_config
from .sensor import Sensor

CONTACT_DISTANCE = 0.0005  # metres: closer than this, two bodies touch


class World:
    """The simulated cell of the paper's experiments (Sec. VI) from a `WorldConfig`: the robot at
    home and the object at a seeded initial configuration. It is made of its parts: `physics`
    (the PyBullet server and the clock), `robot` (the robot's body), `scene` (the cell and the
    object), `vacuum` and `fingers` (the grippers), `motion` (the arms' execution), `sensor`
    (the RGB-D camera) and `judge`. Its other methods hand on to the part that does the work;
    `step` advances them all."""

    def __init__(self, config: WorldConfig | None = None, shape: ObjectShape | None = None) -> None:
        self.config = config = config if config is not None else WorldConfig()
        if not isinstance(config, WorldConfig):
            raise TypeError(f"config: expected a WorldConfig, got {type(config).__name__}")
        self._rng = np.random.default_rng(config.seed)
        self.physics = Physics(config.time_step)
        self._tmp = tempfile.TemporaryDirectory(prefix="cplace-world-")
        try:
            self._build(shape if shape is not None else object_from_config(config.object))
        except Exception:
            self.close()
            raise

    def _build(self, shape: ObjectShape) -> None:
        c, physics = self.config, self.physics
        # The in-hand disturbance (config.disturbance): its own generator, so that enabling it
        # leaves every other draw of the world as it was.
        d = c.disturbance
        rng = np.random.default_rng([c.seed, 0x5119])
        self._slip_after = float(rng.uniform(*d.window_s))
        self._slip_direction = float(rng.uniform(0.0, 2.0 * np.pi))
        self._slip_sign = float(rng.choice([-1.0, 1.0]))
        self._carried = 0.0  # seconds of carried motion so far
        self.disturbed_at: float | None = None  # simulated time the slip happened
        physics(pb.setGravity, 0, 0, -9.81)
        physics(pb.setPhysicsEngineParameter, fixedTimeStep=c.time_step, numSolverIterations=100)
        self.robot = RobotBody(physics)
        self.model = self.robot.model
        # The fingers' dynamics are set before any joint is reset: the order of PyBullet's calls
        # changes the last digits of what it simulates.
        self.fingers = Fingers(physics, c.fingers, self.robot, self.step)
        self.motion = Motion(physics, c, self.robot, self.step, self.capture)
        self.scene = Scene(physics, c, shape, Path(self._tmp.name))
        self.vacuum = Vacuum(physics, c.vacuum, self.robot, self.scene)
        self.judge = Judge(self, self.scene.truth)
        # The sensor draws its noise seed from the world's generator before the initial
        # configuration draws its own.
        self.sensor = Sensor(physics, c.camera, self._rng, self.robot, self.scene)
        self.motion.apply_controls()
        self.fingers.apply_control()
        self.initial_stable_pose = self.scene.place_initial_configuration(self._rng, self.step)
        physics.time = 0.0
        self.motion.move_time = 0.0
        self.judge.record_initial_pose()
        self.judge.reset_insertion()
        self.judge.reset_violations()

    def step(self, steps: int = 1) -> None:
        """Advances the simulation `steps` physics steps with the current commands."""
        for _ in range(steps):
            self.motion.apply_controls()
            self.fingers.apply_control()
            self.vacuum.apply_control()
            self.physics.step()
            self.vacuum.update()
            self._disturb()
            self._observe()

    def _disturb(self) -> None:
        """The configured slip, once, after `_slip_after` seconds of carried motion."""
        d = self.config.disturbance
        if not d.enabled or self.disturbed_at is not None:
            return
        if self.vacuum.holding and self.motion.following:
            self._carried += self.physics.time_step
            if self._carried >= self._slip_after:
                c, s = np.cos(self._slip_direction), np.sin(self._slip_direction)
                T = rotation_z(self._slip_sign * np.radians(d.turn_deg))
                T[:3, 3] = [d.slip * c, d.slip * s, 0.0]
                self.vacuum.disturb_held_object(T)
                self.disturbed_at = self.physics.time

    def _observe(self) -> None:
        # PyBullet's contact manifolds keep points up to its contact threshold apart (millimetres
        # of air); only points that touch or penetrate (distance, c[8], at most CONTACT_DISTANCE)
        # are contacts for the judge.
        body, robot = self.scene.truth.body, self.robot.body
        object_contacts = [
            (c[2], c[4], c[6])
            for c in self.physics(pb.getContactPoints, bodyA=body)
            if c[8] <= CONTACT_DISTANCE
        ]
        robot_contacts = [
            (c[3], c[2], c[4])
            for c in self.physics(pb.getContactPoints, bodyA=robot)
            if c[2] != body and c[8] <= CONTACT_DISTANCE
        ]
        self.judge.observe(object_contacts, robot_contacts, self.physics.time)

    @property
    def time(self) -> float:
        """Simulated seconds since the initial configuration settled."""
        return self.physics.time

    @property
    def move_time(self) -> float:
        """Simulated seconds the arms have been in motion."""
        return self.motion.move_time

    @property
    def opening(self) -> Opening | None:
        """The task's opening (None when the task is another region)."""
        return self.scene.opening

    @property
    def task(self) -> PlacementTask:
        """The task's region (its orientation constraint is relative to the initial pose: the
        judge's `orientation`)."""
        return self.scene.task

    @property
    def table_height(self) -> float:
        return TABLE_HEIGHT

    def home(self, arm: str) -> np.ndarray:
        return np.array(arm_spec(arm).home)

    def joint_positions(self, arm: str) -> np.ndarray:
        return self.robot.joint_positions(arm)

    def tool_pose(self, arm: str) -> np.ndarray:
        return self.robot.tool_pose(arm)

    def wrist_wrench(self, arm: str) -> np.ndarray:
        return self.robot.wrist_wrench(arm)

    def link_pose(self, link: str) -> np.ndarray:
        return self.robot.link_pose(link)

    def execute(
        self,
        arm: str,
        path,
        on_frame: Callable[[CameraFrame], None] | None = None,
        settle_time: float = 0.3,
        guard: Callable[[], bool] | None = None,
        speed_scale: float | None = None,
    ) -> ExecutionResult:
        """Follows a joint path (see `Motion.execute`)."""
        return self.motion.execute(arm, path, on_frame, settle_time, guard, speed_scale)

    def move_to(self, arm: str, q, **kwargs) -> ExecutionResult:
        return self.motion.move_to(arm, q, **kwargs)

    def solve_ik(self, arm: str, T_world_tool: np.ndarray, q_seed=None) -> np.ndarray | None:
        return self.motion.solve_ik(arm, T_world_tool, q_seed)

    def cartesian_path(self, arm: str, T_goal: np.ndarray, step: float = 0.01) -> np.ndarray:
        return self.motion.cartesian_path(arm, T_goal, step)

    def suction(self, on: bool) -> bool:
        return self.vacuum.suction(on)

    @property
    def vacuum_on(self) -> bool:
        return self.vacuum.on

    @property
    def vacuum_holding(self) -> bool:
        return self.vacuum.holding

    @property
    def vacuum_drops(self) -> int:
        return self.vacuum.drops

    @property
    def vacuum_load(self) -> float:
        return self.vacuum.load

    def disturb_held_object(self, T_cup_delta: np.ndarray) -> None:
        self.vacuum.disturb_held_object(T_cup_delta)

    @property
    def fingers_closed(self) -> bool:
        return self.fingers.closed

    def finger_width(self) -> float:
        return self.fingers.width()

    def close_fingers(self, timeout: float = 1.5, force: float | None = None) -> float:
        return self.fingers.close(timeout, force)

    def open_fingers(self, width: float = FINGER_MAX_OPENING, timeout: float = 1.5) -> float:
        return self.fingers.open(width, timeout)

    @property
    def camera_intrinsics(self) -> CameraIntrinsics:
        return self.sensor.intrinsics

    @property
    def T_world_camera(self) -> np.ndarray:
        return self.sensor.T_world_camera

    @property
    def robot_labels(self) -> tuple[int, ...]:
        return self.sensor.robot_labels

    @property
    def gripper_labels(self) -> dict[str, tuple[int, ...]]:
        return self.sensor.gripper_labels

    def capture(self, rgb: bool = True, stream: bool = False) -> CameraFrame:
        return self.sensor.capture(rgb, stream)

    @property
    def last_frame(self) -> CameraFrame | None:
        """The last frame the sensor captured, with its labels (for the simulator's observers)."""
        return self.sensor.last_frame

    def render_rgb(self, T_world_camera: np.ndarray | None = None, intrinsics=None) -> np.ndarray:
        return self.sensor.render_rgb(T_world_camera, intrinsics)

    def render_truth_depth(self, renderer: str = "rasterizer") -> tuple[np.ndarray, np.ndarray]:
        return self.sensor.render_truth_depth(renderer)

    def close(self) -> None:
        if getattr(self, "physics", None) is not None:
            self.physics.close()
        if getattr(self, "_tmp", None) is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
