"""The physics server of one simulated world, its clock, and pose conversions for PyBullet."""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb


class Physics:
    """One PyBullet server (no GUI) and the simulated clock: every part of a `World` calls
    PyBullet through it, so each call goes to that world's own server."""

    def __init__(self, time_step: float) -> None:
        self.client: int | None = pb.connect(pb.DIRECT)
        self.time_step = time_step
        self.time = 0.0  # simulated seconds
        self.ticks = 0  # physics steps so far

    def __call__(self, fn, *args, **kwargs):
        """`fn(*args, **kwargs)` on this world's server (`fn` is a PyBullet function)."""
        return fn(*args, physicsClientId=self.client, **kwargs)

    def step(self) -> None:
        """One physics step; the clock advances by `time_step`."""
        self(pb.stepSimulation)
        self.time += self.time_step
        self.ticks += 1

    def close(self) -> None:
        if self.client is not None and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = None


def pose_matrix(position, quaternion) -> np.ndarray:
    """The 4x4 pose of a PyBullet (position, quaternion xyzw)."""
    T = np.eye(4)
    T[:3, :3] = np.array(pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
    T[:3, 3] = position
    return T


def matrix_to_pose(T: np.ndarray) -> tuple[list[float], list[float]]:
    """PyBullet's (position, quaternion xyzw) of a 4x4 pose."""
    from scipy.spatial.transform import Rotation

    return list(T[:3, 3]), list(Rotation.from_matrix(T[:3, :3]).as_quat())


def rotation_z(yaw: float) -> np.ndarray:
    """The 4x4 turn by `yaw` radians about the world's z axis."""
    T = np.eye(4)
    c, s = math.cos(yaw), math.sin(yaw)
    T[:2, :2] = [[c, -s], [s, c]]
    return T
