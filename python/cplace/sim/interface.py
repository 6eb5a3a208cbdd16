"""The wall between the simulator and the pipeline: what a real robot would give it.

`SimulatedRobot` wraps a `World` and passes on only the robot's own state and commands (joint
positions, trajectories, grippers, the wrist force/torque sensor), the camera and the task as a
real cell would state it (the table's height and extent, the opening, the lab's wall). It has no
path to the judge, the true object's shape or its true pose: a pipeline handed a
`SimulatedRobot` cannot see what a real robot could not.

Frames follow the same rule. `first_view()` gives the task's first frame with the target's mask
(the paper's T_mask), and only before the robot has moved; every other frame (`capture()`, the
stream during motions) is a `SensorFrame`, depth and colour without any segmentation.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import _core
from .camera import FirstView, SensorFrame
from .config import TaskConfig
from .motion import ExecutionResult
from .robot import resolved_urdf_path
from .scene import cell_environment
from .world import World


class SimulatedRobot:
    """The pipeline's robot: the dual-arm robot, its sensor and its task, in simulation."""

    def __init__(self, world: World) -> None:
        if not isinstance(world, World):
            raise TypeError(f"world: expected a cplace.sim.World, got {type(world).__name__}")
        self.__world = world  # name-mangled: not part of the interface
        self.__moved = False  # the robot has acted: the first view's mask is gone

    # ---------------------------------------------------------------------------- the task
    @property
    def table_height(self) -> float:
        return self.__world.table_height

    @property
    def opening(self) -> _core.Opening | None:
        """The task's opening: its pose, (length, width) and depth (None when the task's region
        is not an opening)."""
        o = self.__world.opening
        return None if o is None else _core.Opening(o.T_world_opening, o.size, o.depth)

    @property
    def task(self) -> _core.PlacementTask:
        """The task's region (the opening, a rectangle of the table, a slot), without the
        orientation constraint: that one is stated relative to the object's initial pose
        (`task_config.orientation(R_initial)` with the pipeline's own estimate of it)."""
        return self.__world.task

    @property
    def task_config(self) -> TaskConfig:
        """The task as the operator states it: the region and the turn asked of the object."""
        return self.__world.config.task

    def environment(self, with_opening: bool = True) -> _core.Environment:
        """The cell's static geometry as the robot knows it: the table with the task's opening
        and the receptacle below (or a slot's walls), and the wall behind the robot.
        `with_opening=False`: the cell without the task (a solid table), which is the same for
        every task. The simulator builds its cell from the same function."""
        return cell_environment(self.__world.config.scene, self.task if with_opening else None)

    def urdf_path(self) -> str:
        """The robot's own description (the URDF the simulator loaded)."""
        return str(resolved_urdf_path())

    # ----------------------------------------------------------------------------- sensing
    def first_view(self, rgb: bool = False) -> FirstView:
        """The task's first frame with the target's mask; before the robot's first command
        only (RuntimeError after it: from then on the pipeline segments frames itself)."""
        if self.__moved:
            raise RuntimeError(
                "first_view: the target mask is given for the first view only, before the "
                "robot moves; segment later frames from capture()"
            )
        return self.__world.capture(rgb=rgb).first_view()

    def capture(self, rgb: bool = False) -> SensorFrame:
        """A frame now: depth (and colour), without segmentation."""
        return self.__world.capture(rgb=rgb).sensor_frame()

    @property
    def camera_intrinsics(self) -> _core.CameraIntrinsics:
        return self.__world.camera_intrinsics

    @property
    def T_world_camera(self) -> np.ndarray:
        return self.__world.T_world_camera.copy()

    def wrist_wrench(self, arm: str) -> np.ndarray:
        return self.__world.wrist_wrench(arm)

    # ------------------------------------------------------------------------ robot state
    def joint_positions(self, arm: str) -> np.ndarray:
        return self.__world.joint_positions(arm)

    @property
    def time(self) -> float:
        """The robot's clock (simulated seconds)."""
        return self.__world.time

    @property
    def move_time(self) -> float:
        """Seconds the arms have been in motion."""
        return self.__world.move_time

    # ---------------------------------------------------------------------------- commands
    def execute(
        self,
        arm: str,
        path,
        on_frame: Callable[[SensorFrame], None] | None = None,
        guard: Callable[[], bool] | None = None,
        speed_scale: float | None = None,
    ) -> ExecutionResult:
        """Follows a joint path; `guard` ends it early, `speed_scale` (a fraction of the
        velocity limits) slows it down."""
        self.__moved = True
        stream = None if on_frame is None else (lambda frame: on_frame(frame.sensor_frame()))
        return self.__world.execute(
            arm, path, on_frame=stream, guard=guard, speed_scale=speed_scale
        )

    def suction(self, on: bool) -> bool:
        """Vacuum on or off; whether the cup holds something afterwards (its pressure sensor)."""
        self.__moved = True
        return self.__world.suction(on)

    @property
    def vacuum_holding(self) -> bool:
        return self.__world.vacuum_holding

    def close_fingers(self, force: float | None = None) -> float:
        """Closes the hand, squeezing with `force` newtons a finger (default: the hand's full
        force); returns the width between the pads (about 0: nothing grasped)."""
        self.__moved = True
        return self.__world.close_fingers(force=force)

    def open_fingers(self) -> float:
        self.__moved = True
        return self.__world.open_fingers()

    def finger_width(self) -> float:
        return self.__world.finger_width()

    def wait(self, seconds: float) -> None:
        """Lets time pass with the arms holding still (the object settles after a release)."""
        if not 0 <= seconds <= 10:
            raise ValueError(f"seconds: expected 0 to 10, got {seconds}")
        self.__world.step(round(seconds / self.__world.config.time_step))
