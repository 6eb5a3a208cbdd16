"""A method as a description: what the robot believes the object is, how it picks, how it looks
at the object in the hand, and whether it may hand the object over (paper Sec. VI compares three
such descriptions on the same planner, samplers and executor).

`Pipeline(method=...)` runs any description; the paper's three are `PROPOSED`, `BASELINE` and
`HANDOFF_BASELINE`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

BELIEFS = ("S|U", "S")
PICKS = ("task-aware", "task-agnostic")
VIEWS = ("next-best", "turns")


@dataclass(frozen=True)
class Method:
    """What distinguishes one method from another.

    belief: "S|U" plans every action that must be safe over the conservative volume S | U (the
        paper's contribution); "S" takes what was seen for the whole object (S stands for it in
        every collision check, and placements fit S).
    pick: "task-aware" chooses the pick by planning the whole task (a plan over S | U that is
        executed at once when it exists, else the pick of a plan over S); "task-agnostic" takes
        the first feasible vacuum grasp on the first view without planning the placement.
    views: "next-best" shows the object to the camera from the reachable pre-defined viewpoint
        that exposes the most of U and plans after each view, up to
        `SensingConfig.max_actions` views; "turns" carries it to the first of
        `SensingConfig.positions` and turns it `turns` times by pi/2 about world Z, one view
        each, then plans once.
    handoffs: whether the plan may hand the object from the vacuum to the hand.
    """

    name: str
    belief: Literal["S|U", "S"] = "S|U"
    pick: Literal["task-aware", "task-agnostic"] = "task-aware"
    views: Literal["next-best", "turns"] = "next-best"
    handoffs: bool = True
    turns: int = 4

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name: expected a non-empty string, got {self.name!r}")
        for field, value, allowed in (
            ("belief", self.belief, BELIEFS),
            ("pick", self.pick, PICKS),
            ("views", self.views, VIEWS),
        ):
            if value not in allowed:
                raise ValueError(f"{field}: expected one of {list(allowed)}, got {value!r}")
        if not isinstance(self.handoffs, bool):
            raise ValueError(f"handoffs: expected a bool, got {self.handoffs!r}")
        if isinstance(self.turns, bool) or not isinstance(self.turns, int) or self.turns < 1:
            raise ValueError(f"turns: expected an integer >= 1, got {self.turns!r}")

    @property
    def conservative(self) -> bool:
        """Whether plans, grasps and placements are made over S | U (else over S)."""
        return self.belief == "S|U"


PROPOSED = Method("proposed")
BASELINE = Method("baseline", belief="S", pick="task-agnostic", views="turns", handoffs=False)
HANDOFF_BASELINE = Method("handoff", belief="S", pick="task-agnostic", views="turns")
METHODS = {m.name: m for m in (PROPOSED, BASELINE, HANDOFF_BASELINE)}
