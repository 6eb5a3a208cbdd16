"""The paper's two baselines (Sec. VI), on the same planner, grasp samplers and executor as the
proposed pipeline; only the paper's differences, each a field of their `Method`:

- a task-agnostic pick: the first feasible vacuum grasp on the first view, chosen without
  planning the placement;
- then always 4 views: the object carried to a fixed pose in front of the camera and turned
  about world Z by pi/2 between views, each view merged into the model;
- what was seen is taken for the whole object (no U): grasps, placements and plans over S, with S
  standing for the object in every collision check;
- `baseline` (BL) places with the left arm only; `handoff` (HO) may hand the object to the right
  arm.
"""

from __future__ import annotations

from .method import BASELINE, HANDOFF_BASELINE
from .proposed import Pipeline


class BaselinePipeline(Pipeline):
    """BL: task-agnostic pick, 4 views about world Z, merge, pick-place with the left arm."""

    method = BASELINE


class HandoffBaselinePipeline(Pipeline):
    """HO: the baseline with handoffs to the right arm allowed."""

    method = HANDOFF_BASELINE
