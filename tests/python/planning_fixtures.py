"""Shared set-up of the planning tests: the dual-arm URDF, the table with the opening."""

from __future__ import annotations

import numpy as np

import cplace
from cplace.sim.robot import resolved_urdf_path

TABLE_TOP = 0.75
OPENING_CENTRE = (0.52, 0.0)


def urdf_path(tmp_path) -> str:
    return str(resolved_urdf_path(tmp_path))


def translation(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def opening(size=(0.20, 0.15), depth=0.30) -> cplace.Opening:
    return cplace.Opening(translation(*OPENING_CENTRE, TABLE_TOP), size, depth)


def environment(hole: cplace.Opening | None = None) -> cplace.Environment:
    """The simulator's table (x 0.2..1.0, y -0.6..0.6, 4 cm thick, top at 0.75) with the opening."""
    return cplace.Environment.table_with_opening(
        translation(0.60, 0.0, TABLE_TOP), (0.80, 1.20), 0.04, hole or opening()
    )


def random_configuration(robot: cplace.RobotModel, rng: np.random.Generator) -> list[np.ndarray]:
    return [
        rng.uniform(robot.lower_limits(arm), robot.upper_limits(arm)) for arm in robot.arm_names
    ]
