"""Reaction to sensing updates (paper Sec. V): before a handoff and before a placement, compare the
pose the plan expects (the tool's pose times the grasp, assuming a rigid grasp) with the tracked
pose, and decide how the rest of the plan must change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np


@dataclass(frozen=True)
class AdaptationThresholds:
    """Below `ignore_*` the plan stands as it is; up to `correct_*` the target is corrected and
    the local connection re-planned; beyond, the rest of the plan is re-planned from the current
    state. Metres and radians.

    Below 4 mm and 2 degrees the plan holds: the tracker's own noise is about 2 mm, and the
    opening's tolerance is 1 cm a side. Up to 2 cm and 8 degrees the holding arm corrects
    locally (`Executor.correct`: the object put where the plan expects it, the straight moves
    that follow re-made); beyond, the rest of the plan is re-planned from the tracked pose."""

    ignore_translation: float = 0.004
    ignore_rotation: float = math.radians(2.0)
    correct_translation: float = 0.02
    correct_rotation: float = math.radians(8.0)

    def __post_init__(self) -> None:
        for name in ("ignore_translation", "ignore_rotation"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}: expected a non-negative value")
        if not self.correct_translation >= self.ignore_translation:
            raise ValueError("correct_translation: expected a value >= ignore_translation")
        if not self.correct_rotation >= self.ignore_rotation:
            raise ValueError("correct_rotation: expected a value >= ignore_rotation")


@dataclass(frozen=True)
class AdaptationDecision:
    """What to do before the next risky action.

    kind: "keep" (the plan holds), "correct" (re-target with the observed grasp and re-plan the
    local connection), "replan" (re-plan from the current state with the observed grasp), or
    "tracking_failure" (the pose is unknown: stop before the risky action).
    T_tool_object: the grasp as observed (tool to object), for "correct" and "replan".
    """

    kind: Literal["keep", "correct", "replan", "tracking_failure"]
    translation_error: float
    rotation_error: float
    T_tool_object: np.ndarray | None = None

    def tool_target(self, T_world_object_target: np.ndarray) -> np.ndarray:
        """The tool pose that puts the object at `T_world_object_target` with the observed grasp."""
        if self.T_tool_object is None:
            raise ValueError(f"tool_target: a '{self.kind}' decision has no observed grasp")
        return np.asarray(T_world_object_target) @ np.linalg.inv(self.T_tool_object)


def pose_error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """(translation distance in metres, rotation angle in radians) between two poses."""
    T_a, T_b = np.asarray(T_a, dtype=np.float64), np.asarray(T_b, dtype=np.float64)
    for name, T in (("T_a", T_a), ("T_b", T_b)):
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ValueError(f"{name}: expected a finite 4x4 pose")
    dt = float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]))
    c = (np.trace(T_a[:3, :3].T @ T_b[:3, :3]) - 1.0) / 2.0
    return dt, float(np.arccos(np.clip(c, -1.0, 1.0)))


def shape_displacement(T_a, T_b, points: np.ndarray) -> float:
    """How far the object's shape moves between poses `T_a` and `T_b`: the 95th percentile,
    over `points` (Nx3, object frame) placed at `T_b`, of the distance to the nearest point
    placed at `T_a`, metres. A turn that maps the shape onto itself (a can about its axis) moves
    it by about nothing, though its rotation angle is large: only what changes the occupied
    space matters to a placement."""
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise ValueError("points: expected a non-empty Nx3 array")
    T_a, T_b = np.asarray(T_a, dtype=np.float64), np.asarray(T_b, dtype=np.float64)
    a = points @ T_a[:3, :3].T + T_a[:3, 3]
    b = points @ T_b[:3, :3].T + T_b[:3, 3]
    distances, _ = cKDTree(a).query(b)
    return float(np.percentile(distances, 95))


def adapt_to_tracking(
    T_world_tool: np.ndarray,
    T_tool_object_planned: np.ndarray,
    tracking,
    thresholds: AdaptationThresholds | None = None,
    model_points: np.ndarray | None = None,
) -> AdaptationDecision:
    """Compares the expected object pose (T_world_tool · T_tool_object_planned) with the tracked
    one (`tracking`: a `cplace.TrackingResult`) and decides; a lost track is a tracking failure.

    With `model_points` (the model's S | U in the object frame) the decision is on the shape's
    displacement (`shape_displacement`, against the `*_translation` thresholds), which ignores
    the turns a symmetric shape cannot show; without, on the pose's translation and rotation."""
    thresholds = thresholds or AdaptationThresholds()
    expected = np.asarray(T_world_tool) @ np.asarray(T_tool_object_planned)
    if tracking is None or tracking.lost:
        return AdaptationDecision("tracking_failure", float("nan"), float("nan"))
    tracked = tracking.T_world_object
    dt, dr = pose_error(expected, tracked)
    observed = np.linalg.inv(np.asarray(T_world_tool)) @ tracked
    if model_points is not None:
        moved = shape_displacement(expected, tracked, model_points)
        small = moved <= thresholds.ignore_translation
        within = moved <= thresholds.correct_translation
    else:
        small = dt <= thresholds.ignore_translation and dr <= thresholds.ignore_rotation
        within = dt <= thresholds.correct_translation and dr <= thresholds.correct_rotation
    if small:
        return AdaptationDecision("keep", dt, dr, observed)
    if within:
        return AdaptationDecision("correct", dt, dr, observed)
    return AdaptationDecision("replan", dt, dr, observed)


def corrected_configuration(
    robot, arm: str, decision: AdaptationDecision, T_world_object_target, q_seed
) -> np.ndarray | None:
    """The local correction: the arm configuration that puts the object at the same target with
    the observed grasp (inverse kinematics of `decision.tool_target`, the solution nearest
    `q_seed` first), or None when the corrected target is out of reach (then re-plan).

    robot: a `cplace.RobotModel` of the robot's own description."""
    if decision.kind == "tracking_failure":
        raise ValueError("decision: a tracking failure has no corrected target; stop instead")
    solutions = robot.inverse_kinematics(
        arm, decision.tool_target(T_world_object_target), seed=np.asarray(q_seed, dtype=np.float64)
    )
    return np.asarray(solutions[0]) if solutions else None
