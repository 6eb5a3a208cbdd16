"""The seal agreement (issue 19), on the simulator's side of the wall: the sampler's vacuum grasps
on the first view's model, each judged by the simulated cup on the object's true surface."""

from __future__ import annotations

from .. import _core
from ..pipeline.config import PipelineConfig
from ..sim import World, WorldConfig
from ..sim.interface import SimulatedRobot


def judged_grasps(shape, seed: int, top: int = 20, config: PipelineConfig | None = None):
    """(the number of vacuum grasps the sampler returns on the first view of `shape` in a world
    of `seed`, [(grasp, the cup's SealAssessment at its pose) for the top `top`])."""
    config = config or PipelineConfig()
    with World(WorldConfig(seed=seed), shape=shape) as world:
        robot = SimulatedRobot(world)
        frame = robot.first_view()
        model = _core.ObjectModel.from_view(
            frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera,
            robot.table_height, config.perception,
        )  # fmt: skip
        grasps = _core.VacuumGraspSampler(config.grasps.vacuum).sample(model, True, seed)
        judged = [(g, world.vacuum.assess(model.T_world_object @ g.T_object_tool)) for g in grasps]
        return len(grasps), judged[:top]
