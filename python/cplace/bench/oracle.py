"""The ceiling of the benchmark: how many tasks this robot can solve at all.

`OraclePipeline` is not a pipeline. It plans with the true object from the first moment: its model
is the first view carved by noise-free renderings of the true mesh at the true pose from all
around (so U is only what no view can see), and it knows the true mass and centre of mass before
the lift, so its first plan has the fallbacks the proposed pipeline has once it has weighed
the load (the reduced safety factor, then the rated capacity). It never senses. Everything else
is the proposed pipeline's: the samplers, the planner, the executor with its tracking, weighing
and adaptation, on the same robot interface.

It lives here, beside the judge, on the simulator's side of the wall: it is handed the judge at
construction, which no pipeline is. A task the oracle cannot solve is one the robot, the
planner's search and the executor cannot do even knowing the object; each method's S+MS as a
share of the oracle's says how much of what is possible the method achieves.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from ..pipeline import ModelSnapshot, Pipeline, PipelineConfig, PipelineResult
from ..pipeline.method import Method
from ..sim.camera import look_at

ORACLE = Method("oracle", belief="S|U", pick="task-aware", views="next-best", handoffs=True)

# The virtual views that carve the model: from the 26 directions of a cube's faces, edges and
# corners (below the table too: the rendering holds the object alone), at this distance.
VIEW_DISTANCE = 0.6
VIEW_DIRECTIONS = (
    np.array([d for d in np.ndindex(3, 3, 3) if d != (1, 1, 1)], dtype=np.float64) - 1.0
)


class OraclePipeline(Pipeline):
    """The proposed pipeline's planner and executor given the truth (see the module)."""

    method = ORACLE

    def __init__(self, config: PipelineConfig | None, seed: int, judge) -> None:
        super().__init__(config, seed=seed, method=ORACLE)
        if judge is None or not hasattr(judge, "object_shape"):
            raise TypeError("judge: expected the world's Judge (the oracle plans with the truth)")
        self._judge = judge
        self._executor = None

    def _first_view(self, robot, on_frame, result: PipelineResult):
        model, executor = super()._first_view(robot, on_frame, result)
        shape, T_world_true = self._judge.object_shape, self._judge.object_pose()
        frame = result.first_frame
        rasterizer = _core.MeshRasterizer()
        mesh = rasterizer.add_mesh(shape.surface_vertices, shape.surface_triangles)
        centre = T_world_true[:3, :3] @ shape.center_of_mass + T_world_true[:3, 3]
        for direction in VIEW_DIRECTIONS:
            direction = direction / np.linalg.norm(direction)
            up = (1.0, 0.0, 0.0) if abs(direction[2]) > 0.99 else (0.0, 0.0, 1.0)
            T_world_camera = look_at(centre + VIEW_DISTANCE * direction, centre, up)
            depth, ids = rasterizer.render(frame.intrinsics, T_world_camera, [mesh], [T_world_true])
            model.update(depth, ids == 0, frame.intrinsics, T_world_camera, model.T_world_object)
        # The true load in the model's frame, known before any weighing.
        T_model_world = np.linalg.inv(model.T_world_object)
        executor.load = _core.ObjectLoad(
            mass=shape.mass, center_of_mass=(T_model_world @ np.append(centre, 1.0))[:3]
        )
        self._executor = executor
        result.first_model = ModelSnapshot.of(model)
        result.model_history[-1] = (result.model_history[-1][0], result.first_model)
        return model, executor

    def planning_object(self, model, executor=None, safety_factor=None):
        # Every plan, the first included, carries the true load.
        return super().planning_object(model, executor or self._executor, safety_factor)

    def _first_beliefs(self, run) -> list:
        # The true load is known before the lift: the first plan has the proposed pipeline's
        # fallbacks of a weighed load (the reduced safety factor, then the rated capacity).
        return list(self._beliefs(run.model, run.executor, "over S u U"))

    def _run(self, robot, on_frame, kinematics, result: PipelineResult) -> None:
        run = self._begin(robot, on_frame, kinematics, result)
        for dense in self._densities():  # the default grasps, then the dense ones
            planned, _ = self._first_plan(run, robot, result, dense)
            if planned.solved:
                # Planned with the true load (at a fallback's factor, maybe): the weighing after
                # the lift can tell nothing new, and checked at the planner's factor it would stop
                # every plan of a fallback and re-grasp.
                self._execute(planned.plan, run, result, "", check_load=False)
                return
        self._unsolved(result, run.model, run, "no plan with the true shape")
