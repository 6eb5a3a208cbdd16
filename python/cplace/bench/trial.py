"""One trial: a world from its configuration, a pipeline on the robot interface, the judge's
outcome, and the typed record of it all (also written as JSON).

This is the only place where the pipeline's account and the simulator's truth meet: the pipeline
runs on a `SimulatedRobot` (no truth), and the judge alone says what happened to the object.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Literal

from ..config import from_dict, to_dict
from ..pipeline import PipelineConfig, ProposedPipeline
from ..sim import SimulatedRobot, World, WorldConfig

Outcome = Literal[
    "success",
    "marginal_success",
    "placement_failure",
    "handoff_failure",
    "pick_failure",
    "tracking_failure",
    "no_solution",
    "not_solvable",
]
Mode = Literal["place", "sense-place", "hoff-place", "sense-hoff-place"]
METHODS = ("proposed",)


@dataclass(frozen=True)
class TrialConfig:
    """A trial: the method, the world (object, opening, seed, sensor) and the pipeline."""

    method: str = "proposed"
    world: WorldConfig = field(default_factory=WorldConfig)
    pipeline: PipelineConfig = field(default_factory=PipelineConfig)

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method: expected one of {list(METHODS)}, got {self.method!r}")


@dataclass(frozen=True)
class TrialRecord:
    """The result of a trial (JSON via `as_dict`/`write_json`)."""

    method: str
    object: str
    opening: str
    seed: int
    outcome: Outcome
    mode: Mode | None
    planning_time_s: float  # wall-clock seconds spent on grasps, placements and plans
    move_time_s: float  # simulated seconds the arms were in motion
    sensing_actions: int
    safety_violations: int  # contacts the judge saw outside the active grasp
    stage_seconds: dict[str, float]  # wall clock per stage (setup, perception, planning, ...)
    wall_time_s: float  # the whole trial, world construction included
    detail: str = ""
    insertion_contact: bool = False  # the insertion ended at a sensed contact
    violations: list[dict] = field(default_factory=list)
    plan_calls: list[dict] = field(default_factory=list)
    execution: dict = field(default_factory=dict)
    config: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return asdict(self)

    def write_json(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.as_dict(), indent=2, default=float) + "\n")
        return path

    @property
    def succeeded(self) -> bool:
        return self.outcome in ("success", "marginal_success")


def make_pipeline(config: TrialConfig):
    if config.method == "proposed":
        return ProposedPipeline(config.pipeline, seed=config.world.seed)
    raise ValueError(f"method: no pipeline named {config.method!r}")


def run_trial(config: TrialConfig | dict | None = None, on_frame=None, on_world=None):
    """Runs one trial; returns (TrialRecord, the pipeline's PipelineResult).

    on_frame: sees every frame streamed during execution (recording an animation).
    on_world: called with the World once the pipeline is done, before it is closed (final
    pictures); it is handed the simulator, so it must not feed anything back to the pipeline.
    """
    if config is None:
        config = TrialConfig()
    elif isinstance(config, dict):
        config = from_dict(TrialConfig, config)
    if not isinstance(config, TrialConfig):
        raise TypeError(f"config: expected a TrialConfig or a mapping, got {type(config).__name__}")
    start = time.perf_counter()
    pipeline = make_pipeline(config)
    with World(config.world) as world:
        result = pipeline.run(SimulatedRobot(world), on_frame=on_frame)
        # ---- the wall: from here on, the judge's truth ----
        if result.status == "executed":
            outcome = world.judge.judge_placement().outcome
        else:
            outcome = result.status
        violations = [asdict(v) for v in world.judge.violations]
        move_time = world.move_time
        if on_world is not None:
            on_world(world)
    world_cfg = config.world
    record = TrialRecord(
        method=config.method,
        object=world_cfg.object.name if world_cfg.object.mesh is None else str(world_cfg.object.mesh),
        opening=world_cfg.scene.opening,
        seed=world_cfg.seed,
        outcome=outcome,
        mode=result.mode if outcome not in ("no_solution", "not_solvable") else None,
        planning_time_s=result.planning_time_s,
        move_time_s=move_time,
        sensing_actions=result.sensing_actions,
        safety_violations=len(violations),
        stage_seconds=dict(result.stage_seconds),
        wall_time_s=time.perf_counter() - start,
        detail=result.detail,
        insertion_contact=result.insertion_contact,
        violations=violations,
        plan_calls=[c.as_dict() for c in result.plan_calls],
        execution=result.execution,
        config=to_dict(config),
    )
    return record, result
