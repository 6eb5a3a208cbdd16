"""Motion: the arms' joint control and the execution of joint paths, with the frame stream."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from cplace import RobotModel as CoreRobotModel

from .camera import CameraFrame
from .config import WorldConfig
from .physics import Physics
from .robot import ARM_SPECS, ARMS, RobotBody, arm_spec, resolved_urdf_path


@dataclass(frozen=True)
class ExecutionResult:
    duration: float  # simulated seconds the arm was in motion
    final_error: float  # max |q - q_goal| at the end, radians
    frames: int  # frames streamed
    stopped: bool = False  # the guard stopped the motion before the end of the path


def _runs_between_corners(scaled: np.ndarray, corner_angle_deg: float) -> list[slice]:
    """Slices of knot indices between the corners of a polyline (knots scaled by the velocity
    limits) where its direction turns by more than `corner_angle_deg`; consecutive runs share
    their corner knot. Zero-length segments are skipped over."""
    steps = np.diff(scaled, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    cos_limit = math.cos(math.radians(corner_angle_deg))
    cuts, previous = [0], None
    for i, (step, length) in enumerate(zip(steps, lengths, strict=True)):
        if length <= 1e-12:
            continue
        direction = step / length
        if previous is not None and float(np.dot(previous, direction)) < cos_limit:
            cuts.append(i)
        previous = direction
    cuts.append(len(scaled) - 1)
    return [slice(a, b + 1) for a, b in itertools.pairwise(cuts) if b > a]


class Motion:
    """The robot's trajectory execution: each arm's joints follow a target under position
    control; a joint path is followed at a fraction of the velocity limits, stopping at its sharp
    corners, with the camera streaming frames at 20 Hz and a guard that can end the move (the
    guarded moves of the insertion). Also the scripting aids: inverse kinematics and straight
    tool lines from the core's robot model, the planner's own."""

    def __init__(
        self,
        physics: Physics,
        config: WorldConfig,
        robot: RobotBody,
        step: Callable[[], None],
        capture: Callable[..., CameraFrame],
    ) -> None:
        self._physics = physics
        self._config = config
        self._robot = robot
        self._step = step  # one physics step of the world
        self._capture = capture  # a frame of the world's sensor
        self._kinematics = CoreRobotModel.from_urdf(str(resolved_urdf_path()))
        self._joints = {a: robot.joint_indices(ARM_SPECS[a].joints) for a in ARMS}
        self._efforts = {
            a: np.array([robot.model.joints[n].effort for n in ARM_SPECS[a].joints]) for a in ARMS
        }
        # Each arm's commanded joint positions and velocities.
        self.targets = {a: np.array(ARM_SPECS[a].home) for a in ARMS}
        self._target_velocities = {a: np.zeros(7) for a in ARMS}
        self.move_time = 0.0  # simulated seconds the arms have been in motion
        self.following = False  # an arm is following a path now
        for a in ARMS:
            for joint, q in zip(self._joints[a], self.targets[a], strict=True):
                physics(pb.resetJointState, robot.body, joint, q)

    def apply_controls(self) -> None:
        """Commands each arm's joints to their targets (position control, the joints' efforts)."""
        gains_p = [0.3] * 7
        gains_d = [1.0] * 7
        for a in ARMS:
            self._physics(
                pb.setJointMotorControlArray,
                self._robot.body,
                self._joints[a],
                pb.POSITION_CONTROL,
                targetPositions=list(self.targets[a]),
                targetVelocities=list(self._target_velocities[a]),
                forces=list(self._efforts[a]),
                positionGains=gains_p,
                velocityGains=gains_d,
            )

    def _check_path(self, arm: str, path) -> np.ndarray:
        path = np.asarray(path, dtype=np.float64)
        if path.ndim == 1:
            path = path[None]
        if path.ndim != 2 or path.shape[1] != 7 or len(path) == 0:
            raise ValueError(f"path: expected an Nx7 array of joint positions, got {path.shape}")
        if not np.all(np.isfinite(path)):
            raise ValueError("path: expected finite joint positions")
        lower, upper, _ = self._robot.model.limits(arm)
        bad = np.argwhere((path < lower - 1e-6) | (path > upper + 1e-6))
        if len(bad):
            i, j = bad[0]
            raise ValueError(
                f"path[{i}][{j}]: {path[i, j]:.4f} is outside joint {j + 1}'s "
                f"limits [{lower[j]:.4f}, {upper[j]:.4f}]"
            )
        return path

    def execute(
        self,
        arm: str,
        path,
        on_frame: Callable[[CameraFrame], None] | None = None,
        settle_time: float = 0.3,
        guard: Callable[[], bool] | None = None,
        speed_scale: float | None = None,
    ) -> ExecutionResult:
        """Follows a joint path (Nx7 waypoints, linear in joint space between them) at the
        configured fraction of the velocity limits. The path is cut at its sharp corners (a turn
        of more than `corner_angle_deg`); each run is followed with a trapezoidal time scaling,
        so the arm stops at a corner instead of turning it at speed. `on_frame` receives camera
        frames at the configured rate (20 Hz of simulated time) while the arm moves. `guard` is
        called after every physics step; when it returns True the arm stops where it is (a
        guarded move: the robot's own sensing, such as the wrist force, ends it). `speed_scale`
        overrides the configured fraction of the velocity limits for this path (a slow guarded
        move)."""
        arm = arm_spec(arm).side
        path = self._check_path(arm, path)
        scale = self._config.speed_scale if speed_scale is None else speed_scale
        if not 0 < scale <= 1:
            raise ValueError(f"speed_scale: expected (0, 1], got {speed_scale}")
        _, _, vmax = self._robot.model.limits(arm)
        vmax = vmax * scale
        frame_every = max(
            1, round(1.0 / (self._config.camera.frame_rate_hz * self._config.time_step))
        )
        start_time = self._physics.time
        stream = {"count": 0, "frames": 0}
        knots = np.vstack((self.targets[arm].copy(), path))
        stopped = False
        self.following = True
        try:
            for run in _runs_between_corners(knots / vmax, self._config.corner_angle_deg):
                stopped = self._follow(arm, knots[run], vmax, on_frame, guard, frame_every, stream)
                if stopped:
                    break
        finally:
            self.following = False
        current = self._robot.joint_positions(arm) if stopped else knots[-1].copy()
        self.targets[arm] = current.copy()
        self._target_velocities[arm] = np.zeros(7)
        for _ in range(int(settle_time / self._config.time_step)):
            self._step()
            if np.max(np.abs(self._robot.joint_positions(arm) - current)) < 2e-3:
                break
        duration = self._physics.time - start_time
        self.move_time += duration
        error = float(np.max(np.abs(self._robot.joint_positions(arm) - current)))
        return ExecutionResult(duration, error, stream["frames"], stopped)

    def _follow(self, arm, knots, vmax, on_frame, guard, frame_every, stream) -> bool:
        """One run of knots with a trapezoidal time scaling; True when the guard stopped it."""
        dt = self._config.time_step
        # Nominal knot times: each segment as fast as the scaled velocity limits allow.
        durations = np.max(np.abs(np.diff(knots, axis=0)) / vmax, axis=1)
        times = np.concatenate(([0.0], np.cumsum(durations)))
        total = float(times[-1])
        if total <= 0:
            return False
        # The rate along the nominal times rises to `peak` and falls back at 1 / accel per
        # second: full speed in `accel` seconds, a triangular profile for a run too short to
        # reach it (the same acceleration: ramped within its own 20 ms, a 15 mm lift-off pulled
        # on the cup with up to 32 N from a 1.1 kg bottle the table still mostly bore).
        accel = self._config.acceleration_time
        peak = min(1.0, math.sqrt(total / accel))
        ramp = peak * accel
        cruise_end = ramp + (total - peak * ramp) / peak
        end = cruise_end + ramp
        steps = max(1, math.ceil(end / dt))
        for k in range(1, steps + 1):
            t = min(end, k * dt)
            if t < ramp:
                nominal, rate = t * t / (2 * accel), t / accel
            elif t <= cruise_end:
                nominal, rate = 0.5 * peak * ramp + peak * (t - ramp), peak
            else:
                nominal, rate = total - (end - t) ** 2 / (2 * accel), (end - t) / accel
            i = int(
                np.clip(np.searchsorted(times, nominal, side="right") - 1, 0, len(durations) - 1)
            )
            f = 0.0 if durations[i] <= 0 else (nominal - times[i]) / durations[i]
            f = float(np.clip(f, 0.0, 1.0))
            segment = knots[i + 1] - knots[i]
            self.targets[arm] = knots[i] + f * segment
            self._target_velocities[arm] = (
                rate * segment / durations[i] if durations[i] > 0 else np.zeros(7)
            )
            self._step()
            stream["count"] += 1
            if on_frame is not None and stream["count"] % frame_every == 0:
                on_frame(self._capture(rgb=self._config.camera.stream_rgb, stream=True))
                stream["frames"] += 1
            if guard is not None and guard():
                return True
        return False

    def move_to(self, arm: str, q, **kwargs) -> ExecutionResult:
        """`execute` of a path of one waypoint, `q`."""
        return self.execute(arm, np.asarray(q, dtype=np.float64)[None], **kwargs)

    def solve_ik(self, arm: str, T_world_tool: np.ndarray, q_seed=None) -> np.ndarray | None:
        """Joint positions putting the arm's tool frame at `T_world_tool` (a scripting aid)."""
        side = arm_spec(arm).side
        seed = self.targets[side] if q_seed is None else np.asarray(q_seed, dtype=np.float64)
        solutions = self._kinematics.inverse_kinematics(side, T_world_tool, seed=seed)
        return np.asarray(solutions[0]) if solutions else None

    def cartesian_path(self, arm: str, T_goal: np.ndarray, step: float = 0.01) -> np.ndarray:
        """Joint waypoints moving the tool in a straight line from the arm's current target to
        `T_goal` (a scripting aid; the core's `RobotModel.cartesian_path`)."""
        arm = arm_spec(arm).side
        path = self._kinematics.cartesian_path(arm, self.targets[arm], T_goal, step)
        if not len(path):
            raise RuntimeError("cartesian_path: a step of the straight line has no IK solution")
        return path[1:]
