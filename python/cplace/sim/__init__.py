"""The simulated world (PyBullet): robot, grippers, RGB-D sensor, the task's region, judge.

A `World` (world.py) is made of its parts: the physics server and clock (physics.py), the robot's
body (robot.py), the scene with the cell and the object (scene.py), the grippers (grippers.py),
the arms' motion (motion.py), the RGB-D sensor (sensor.py and camera.py) and the judge (judge.py).
`SimulatedRobot` (interface.py) is all of it that the pipeline sees.
"""

from .camera import CameraFrame, FirstView, SensorFrame, look_at
from .config import (
    SENSOR_PRESETS,
    CameraConfig,
    DepthNoiseConfig,
    DisturbanceConfig,
    FingerConfig,
    ObjectConfig,
    SceneConfig,
    TaskConfig,
    VacuumConfig,
    WorldConfig,
)
from .interface import SimulatedRobot
from .judge import Judge, Judgement, SafetyViolation
from .motion import ExecutionResult
from .openings import admitted_approach_directions, opening_size
from .robot import ARM_SPECS, RobotModel, resolved_urdf_path, robot_model
from .world import World

__all__ = [
    "ARM_SPECS",
    "SENSOR_PRESETS",
    "CameraConfig",
    "CameraFrame",
    "DepthNoiseConfig",
    "DisturbanceConfig",
    "ExecutionResult",
    "FingerConfig",
    "FirstView",
    "Judge",
    "Judgement",
    "ObjectConfig",
    "RobotModel",
    "SafetyViolation",
    "SceneConfig",
    "SensorFrame",
    "SimulatedRobot",
    "TaskConfig",
    "VacuumConfig",
    "World",
    "WorldConfig",
    "admitted_approach_directions",
    "look_at",
    "opening_size",
    "resolved_urdf_path",
    "robot_model",
]
