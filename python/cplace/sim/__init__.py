"""The simulated world (PyBullet): robot, grippers, RGB-D sensor, opening, outcome judge."""

from .camera import CameraFrame, look_at
from .config import (
    CameraConfig,
    DepthNoiseConfig,
    FingerConfig,
    ObjectConfig,
    SceneConfig,
    VacuumConfig,
    WorldConfig,
)
from .interface import SimulatedRobot
from .judge import Judge, Judgement, SafetyViolation
from .openings import admitted_approach_directions, opening_size
from .robot import ARM_SPECS, RobotModel, resolved_urdf_path, robot_model
from .world import ExecutionResult, World

__all__ = [
    "ARM_SPECS",
    "CameraConfig",
    "CameraFrame",
    "DepthNoiseConfig",
    "ExecutionResult",
    "FingerConfig",
    "Judge",
    "Judgement",
    "ObjectConfig",
    "RobotModel",
    "SafetyViolation",
    "SceneConfig",
    "SimulatedRobot",
    "VacuumConfig",
    "World",
    "WorldConfig",
    "admitted_approach_directions",
    "look_at",
    "opening_size",
    "resolved_urdf_path",
    "robot_model",
]
