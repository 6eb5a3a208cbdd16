"""The paper's two baselines (Sec. VI), on the same planner, grasp samplers and executor as the
proposed pipeline; only the paper's differences:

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

import numpy as np
from scipy.spatial.transform import Rotation

from .. import _core
from .proposed import PipelineResult, ProposedPipeline


class BaselinePipeline(ProposedPipeline):
    """BL: task-agnostic pick, 4 views about world Z, merge, pick-place with the left arm."""

    name = "baseline"
    believes_unobserved = False
    handoffs = False
    views = 4

    def planning_object(self, model):
        """S alone stands for the object (the baseline has no notion of U)."""
        return _core.PlanningObject.from_model(model, conservative=False)

    def _run(self, robot, on_frame, kinematics, result: PipelineResult) -> None:
        cfg = self.config
        run = self._begin(robot, on_frame, kinematics, result)
        planner, model, executor = run.planner, run.model, run.executor

        # The task-agnostic pick over what was seen.
        with self._stage(result, "grasps_and_placements"):
            vacuum = run.vacuum_sampler.sample(model, False, self.seed)
        result.vacuum_grasps = list(vacuum)
        with self._stage(result, "planning"):
            picked = planner.plan_pick(self.planning_object(model), vacuum, *self._q(robot))
        self._record(result, "pick", picked)
        if not picked.solved:
            result.status = "no_solution"
            result.detail = "no feasible pick"
            return
        if not self._show(picked.plan, executor, model, result):
            return
        held = picked.plan.vacuum_grasp

        # Four views about world Z at a fixed pose in front of the camera.
        position = np.asarray(cfg.sensing.positions[0], dtype=np.float64)
        R0 = executor.object_pose()[:3, :3]
        for k in range(self.views):
            T_view = np.eye(4)
            T_view[:3, :3] = Rotation.from_euler("z", k * np.pi / 2).as_matrix() @ R0
            T_view[:3, 3] = position
            model.T_world_object = executor.object_pose()
            with self._stage(result, "planning"):
                moved = planner.plan_move_holding(
                    self.planning_object(model), held, T_view, *self._q(robot)
                )
            self._record(result, "to a viewpoint", moved)
            if not moved.solved:
                continue
            if not self._show(moved.plan, executor, model, result):
                return
            result.sensing_actions += 1
            result.views.append(T_view)
            with self._stage(result, "perception"):
                self._sense(robot, executor, model)

        # Plan over S, S taken for the whole object.
        with self._stage(result, "grasps_and_placements"):
            tool = run.vacuum_sampler.tool_points(held)
            fingers = (
                run.finger_sampler.sample(model, False, self.seed, tool) if self.handoffs else []
            )
            targets = self._for_the_load(
                run.placements.generate(model, run.opening, False), executor, held
            )
        result.finger_grasps = list(fingers)
        with self._stage(result, "planning"):
            planned = planner.plan_holding(
                self.planning_object(model), held, fingers, targets, *self._q(robot), False
            )
        self._record(result, "from the hand", planned)
        if not planned.solved:
            result.status = "not_solvable" if not targets else "no_solution"
            result.detail = "no placement of S fits" if not targets else "no plan over S"
            self._finish(result, None, executor, model)
            return
        self._execute(planned.plan, run, result, "sense-")


class HandoffBaselinePipeline(BaselinePipeline):
    """HO: the baseline with handoffs to the right arm allowed."""

    name = "handoff"
    handoffs = True
