"""The outcome judge: the only part of the system besides the simulator that knows the object.

It watches every physics step's contacts and records each contact of the object with a boundary
of the constrained space (the opening's rim, the receptacle's walls, its floor; for a task on the
table top, the table is the floor and a slot's walls are the walls) with the phase it happened
in:

- `lowering`: the object is held (the vacuum's seal, or the closed hand touching it);
- `fall`: released, and not yet on the floor;
- `settle`: on the floor since the release (tipping over, sliding to rest; also the object's
  state before it is first picked).

At the release it measures the object's true lowest point above the receptacle's floor (the
release height) and, at its first touch of the floor, how far it fell. After an insertion it
decides the outcome: `success` (inside the region, resting, turned as the task asks, and no rim
or wall contact while it was lowered or while it fell), `marginal_success` (inside and turned
right, but it grazed one), `placement_failure` (not inside, not resting on the table for a task
on it, or turned wrong: `Judgement.orientation_error` against the task's constraint, relative to
the true initial pose). The paper's narrower S, no contact while lowered, is kept beside it
(`Judgement.paper_outcome`). It also records safety violations during execution: a robot link
touching the object other than the active gripper's, and a robot link touching the environment
or the other arm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from cplace import Opening, OrientationConstraint

OutcomeLabel = Literal["success", "marginal_success", "placement_failure"]
Boundary = Literal["rim", "walls", "floor"]
Phase = Literal["lowering", "fall", "settle"]
# The phases in words: "the object touched the rim while it was lowered".
PHASE_WORDS: dict[str, str] = {
    "lowering": "while it was lowered", "fall": "while it fell", "settle": "while it settled",
}  # fmt: skip
# Contacts in these phases with these boundaries make a success marginal (the strict S).
GRAZING_PHASES: tuple[Phase, ...] = ("lowering", "fall")
SIDES: tuple[Boundary, ...] = ("rim", "walls")


@dataclass(frozen=True)
class BoundaryContact:
    """The object touching a boundary of the constrained space in one phase."""

    boundary: Boundary
    phase: Phase
    first_time: float  # simulated seconds
    count: int  # physics steps in contact
    # Where the object first touched it, world (a contact point of that physics step).
    first_point: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class SafetyViolation:
    kind: Literal["robot_object", "robot_environment", "arm_arm"]
    link: str  # the robot link
    other: str  # what it touched
    first_time: float  # simulated seconds
    count: int  # physics steps in contact


@dataclass(frozen=True)
class Judgement:
    """The outcome of a placement and what led to it.

    outcome: the strict label (no rim or wall contact while lowered or while falling).
    paper_outcome: the paper's label (no rim or wall contact while lowered; the fall may graze).
    contacts: every boundary contact, by boundary and phase, in order of first time.
    release_height: the object's lowest point above the receptacle floor when it was last
        released, metres (None when it never was).
    fall_height: how far its lowest point dropped from that release to its first touch of the
        floor, metres (None when it has not reached the floor since).
    """

    outcome: OutcomeLabel
    paper_outcome: OutcomeLabel
    inside: bool  # the whole object is inside the receptacle
    contacts: tuple[BoundaryContact, ...] = field(default=())
    release_height: float | None = None
    fall_height: float | None = None
    violations: tuple[SafetyViolation, ...] = field(default=())
    # Radians from the final orientation to the nearest the task allows (None: no constraint).
    orientation_error: float | None = None

    def touched(self, boundaries=SIDES, phases=GRAZING_PHASES) -> bool:
        """Whether the object touched any of `boundaries` in any of `phases`."""
        return any(c.boundary in boundaries and c.phase in phases for c in self.contacts)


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
        # The farthest a point of the object can be from any other (its box's diagonal).
        self._reach = float(np.linalg.norm(truth.shape.extents))
        self._violations: dict[tuple[str, str, str], list] = {}
        self._orientation: OrientationConstraint | None = None
        # The bodies the object lands on and grazes: the receptacle's, or for a task on the table
        # top the table and a slot's walls (None: none).
        bodies, opening = world.scene.bodies, world.scene.opening
        self._floor = bodies["receptacle_floor" if opening is not None else "table"]
        self._walls = bodies.get("receptacle_walls" if opening is not None else "slot_walls")
        self.reset_insertion()

    def record_initial_pose(self) -> None:
        """Takes the true initial pose (call once the initial configuration has settled): the task's
        orientation constraint is relative to it."""
        self._orientation = self._world.config.task.orientation(self.object_pose()[:3, :3])

    @property
    def orientation(self) -> OrientationConstraint | None:
        """The task's orientation constraint on the true object (None: none)."""
        return self._orientation

    @property
    def object_shape(self):
        return self._truth.shape

    def object_pose(self) -> np.ndarray:
        """The object's true pose T_world_object (canonical frame)."""
        return self._world.scene.object_pose()

    def reset_insertion(self) -> None:
        """Forgets boundary contacts and the release: call before an insertion starts."""
        self._contacts: dict[tuple[str, str], list] = {}
        self._phase: Phase = "settle"
        self._release_lowest: float | None = None
        self._fall_height: float | None = None

    @property
    def phase(self) -> Phase:
        return self._phase

    @property
    def contacts(self) -> tuple[BoundaryContact, ...]:
        return tuple(
            BoundaryContact(boundary, phase, first, count, point)  # type: ignore[arg-type]
            for (boundary, phase), (first, count, point) in sorted(
                self._contacts.items(), key=lambda item: item[1][0]
            )
        )

    def _floor_height(self) -> float:
        opening = self._world.scene.opening
        if opening is None:  # a task on the table top
            return float(self._world.scene.task.T_world_region[2, 3])
        return float(opening.T_world_opening[2, 3] - opening.depth)

    def _lowest(self) -> float:
        """The true object's lowest point, world z."""
        return float(np.min(self._truth.shape.hull_points_world(self.object_pose())[:, 2]))

    def _touch(self, boundary: str, time: float, point) -> None:
        entry = self._contacts.setdefault(
            (boundary, self._phase), [time, 0, tuple(float(v) for v in point)]
        )
        entry[1] += 1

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
        vacuum, fingers = self._world.vacuum, self._world.fingers
        hand = fingers.object_contact_links() if fingers.closed else set()
        allowed = vacuum.object_contact_links() | fingers.object_contact_links()
        held = vacuum.holding or any(
            body == robot.body and link in hand for body, link, _ in contacts_of_object
        )
        opening, floor = scene.opening, self._floor
        if held:
            self._phase = "lowering"
        elif self._phase == "lowering":  # released
            self._phase = "fall"
            self._release_lowest = self._lowest()
            self._fall_height = None
        if self._phase == "fall" and any(b == floor for b, _, _ in contacts_of_object):
            self._phase = "settle"
            self._fall_height = self._release_lowest - self._lowest()
        touched: dict[str, object] = {}  # boundary: a contact point of this step
        over_hole = None  # computed at most once a step, when the table is touched
        for body, link, position in contacts_of_object:
            if body == robot.body:
                if link not in allowed:
                    self._record("robot_object", robot.link_name(link), "object", time)
            elif body == floor:
                touched.setdefault("floor", position)
            elif body == self._walls:
                touched.setdefault("walls", position)
            elif body == scene.bodies["table"]:
                # The rim: the table near the hole, or anywhere while the object reaches over the
                # hole (a box straddling the edge is reported at its far corners).
                # (The hull is looked at only for a contact within the object's reach of the
                # hole: it rests on the table far from it for most of a trial's steps.)
                near = self._near_hole(opening, position, self._rim_margin)
                if not near and over_hole is None:
                    over_hole = self._near_hole(opening, position, self._reach) and self._over_hole(
                        opening
                    )
                if near or over_hole:
                    touched.setdefault("rim", position)
        for boundary in sorted(touched):
            self._touch(boundary, time, touched[boundary])
        for link, body, other_link in contacts_of_robot:
            if body in scene.body_names:
                self._record(
                    "robot_environment", robot.link_name(link), scene.body_names[body], time
                )
            elif body == robot.body and robot.arm_of_link(link) != robot.arm_of_link(other_link):
                a, b = sorted((robot.link_name(link), robot.link_name(other_link)))
                self._record("arm_arm", a, b, time)

    def _near_hole(self, opening: Opening, position, m: float) -> bool:
        """Whether `position` lies within `m` of the hole's footprint."""
        T_inv = np.linalg.inv(opening.T_world_opening)
        local = T_inv[:3, :3] @ np.asarray(position) + T_inv[:3, 3]
        return (
            abs(local[0]) <= 0.5 * opening.size[0] + m
            and abs(local[1]) <= 0.5 * opening.size[1] + m
        )

    def _over_hole(self, opening: Opening) -> bool:
        """Whether any part of the true object lies over the hole (inside its footprint)."""
        points = self._truth.shape.hull_points_world(self.object_pose())
        local = points @ np.linalg.inv(opening.T_world_opening)[:3, :3].T
        local += np.linalg.inv(opening.T_world_opening)[:3, 3]
        half = 0.5 * np.asarray(opening.size)
        return bool(np.any(np.all(np.abs(local[:, :2]) < half, axis=1)))

    def judge_placement(self, tolerance: float = 0.003) -> Judgement:
        """The outcome of the insertion, from the object's true pose now and the contacts seen."""
        pose = self.object_pose()
        points = self._truth.shape.hull_points_world(pose)
        inside = bool(np.all(self._world.scene.task.contains(points, tolerance)))
        if self._world.scene.opening is None:
            # On the table top: resting on it, not stuck to a gripper above it.
            inside = inside and float(np.min(points[:, 2])) <= self._floor_height() + 0.005
        contacts = self.contacts
        turn = self._orientation
        error = None if turn is None else turn.error(pose[:3, :3])
        turned = turn is None or turn.satisfied(pose[:3, :3])

        def label(phases) -> OutcomeLabel:
            if not (inside and turned):
                return "placement_failure"
            grazed = any(c.boundary in SIDES and c.phase in phases for c in contacts)
            return "marginal_success" if grazed else "success"

        release = (
            None if self._release_lowest is None else self._release_lowest - self._floor_height()
        )
        return Judgement(
            label(GRAZING_PHASES), label(("lowering",)), inside, contacts, release,
            self._fall_height, self.violations, error,
        )  # fmt: skip
