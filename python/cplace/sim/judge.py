"""The outcome judge: the only part of the system besides the simulator that knows the object.

It watches every physics step's contacts and, after an insertion, decides the outcome in the
paper's terms (Sec. VI): `success` (inside the receptacle, touching neither the rim nor the
walls on the way), `marginal_success` (inside, but it grazed them), `placement_failure` (not
inside). It also records safety violations during execution: a robot link touching the object
other than the active gripper's, and a robot link touching the environment or the other arm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from cplace import Opening

OutcomeLabel = Literal["success", "marginal_success", "placement_failure"]


@dataclass(frozen=True)
class SafetyViolation:
    kind: Literal["robot_object", "robot_environment", "arm_arm"]
    link: str  # the robot link
    other: str  # what it touched
    first_time: float  # simulated seconds
    count: int  # physics steps in contact


@dataclass(frozen=True)
class Judgement:
    outcome: OutcomeLabel
    inside: bool  # the whole object is inside the receptacle
    touched_rim: bool
    touched_walls: bool
    violations: tuple[SafetyViolation, ...] = field(default=())


@dataclass
class GroundTruth:
    """The true object: its shape and its body in the simulator. Only the judge reads it."""

    shape: object  # cplace.objects.ObjectShape
    body: int
    T_object_inertial: np.ndarray


class Judge:
    """Records contacts each step (called by the World) and judges placements."""

    def __init__(self, world, truth: GroundTruth, rim_margin: float = 0.01) -> None:
        self._world = world
        self._truth = truth
        self._rim_margin = rim_margin
        self.touched_rim = False
        self.touched_walls = False
        self._violations: dict[tuple[str, str, str], list] = {}

    @property
    def object_shape(self):
        return self._truth.shape

    def object_pose(self) -> np.ndarray:
        """The object's true pose T_world_object (canonical frame)."""
        return self._world.scene.object_pose()

    def reset_insertion(self) -> None:
        """Forgets rim and wall contacts: call before an insertion starts."""
        self.touched_rim = False
        self.touched_walls = False

    def reset_violations(self) -> None:
        self._violations.clear()

    @property
    def violations(self) -> tuple[SafetyViolation, ...]:
        return tuple(
            SafetyViolation(kind, link, other, first, count)  # type: ignore[arg-type]
            for (kind, link, other), (first, count) in sorted(
                self._violations.items(), key=lambda item: item[1][0]
            )
        )

    def _record(self, kind: str, link: str, other: str, time: float) -> None:
        entry = self._violations.setdefault((kind, link, other), [time, 0])
        entry[1] += 1

    def observe(self, contacts_of_object, contacts_of_robot, time: float) -> None:
        """One physics step's contacts, as the World hands them over (see World._observe)."""
        robot, scene = self._world.robot, self._world.scene
        allowed = (
            self._world.vacuum.object_contact_links() | self._world.fingers.object_contact_links()
        )
        for body, link, position in contacts_of_object:
            if body == robot.body:
                if link not in allowed:
                    self._record("robot_object", robot.link_name(link), "object", time)
            elif body == scene.bodies["table"]:
                if self._near_hole(scene.opening, position):
                    self.touched_rim = True
            elif body == scene.bodies["receptacle_walls"]:
                self.touched_walls = True
        for link, body, other_link in contacts_of_robot:
            if body in scene.body_names:
                self._record(
                    "robot_environment", robot.link_name(link), scene.body_names[body], time
                )
            elif body == robot.body and robot.arm_of_link(link) != robot.arm_of_link(other_link):
                a, b = sorted((robot.link_name(link), robot.link_name(other_link)))
                self._record("arm_arm", a, b, time)

    def _near_hole(self, opening: Opening, position) -> bool:
        T_inv = np.linalg.inv(opening.T_world_opening)
        local = T_inv[:3, :3] @ np.asarray(position) + T_inv[:3, 3]
        m = self._rim_margin
        return (
            abs(local[0]) <= 0.5 * opening.size[0] + m
            and abs(local[1]) <= 0.5 * opening.size[1] + m
        )

    def judge_placement(self, tolerance: float = 0.003) -> Judgement:
        """The outcome of the insertion, from the object's true pose now and the contacts seen."""
        points = self._truth.shape.hull_points_world(self.object_pose())
        inside = bool(np.all(self._world.opening.contains(points, tolerance)))
        touched = self.touched_rim or self.touched_walls
        if not inside:
            outcome: OutcomeLabel = "placement_failure"
        elif touched:
            outcome = "marginal_success"
        else:
            outcome = "success"
        return Judgement(outcome, inside, self.touched_rim, self.touched_walls, self.violations)
