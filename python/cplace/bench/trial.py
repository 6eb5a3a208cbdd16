"""One trial: a world from its configuration, a pipeline on the robot interface, the judge's
outcome, and the typed record of it all (also written as JSON).

This is the only place where the pipeline's account and the simulator's truth meet: the pipeline
runs on a `SimulatedRobot` (no truth), and the judge alone says what happened to the object.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from ..config import from_dict, to_dict
from ..objects import BUILTIN_OBJECTS
from ..pipeline import METHODS as METHOD_DESCRIPTIONS
from ..pipeline import Pipeline, PipelineConfig, shape_displacement
from ..progress import log
from ..sim import SimulatedRobot, World, WorldConfig
from ..sim.judge import PHASE_WORDS
from .oracle import ORACLE, OraclePipeline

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
Mode = Literal["place", "sense-place", "hoff-place", "sense-hoff-place", "hand-place"]
# The pipelines, and the oracle (the ceiling: the truth given, on this side of the wall).
METHODS = (*METHOD_DESCRIPTIONS, ORACLE.name)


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
    # The paper's label: like `outcome`, but a graze in the fall after the release still counts
    # as a success (only contacts while lowered make it marginal). None in records written
    # before the judge recorded phases.
    paper_outcome: Outcome | None = None
    # The object's true lowest point above the receptacle floor when released, and how far it
    # fell to the floor, metres (None when it was not released over the opening, or old records).
    release_height_m: float | None = None
    fall_height_m: float | None = None
    # The release height the plan expected (its placement's), metres.
    planned_release_height_m: float | None = None
    # The object's contacts with the rim, the walls and the floor: boundary, phase, first time.
    contacts: list[dict] = field(default_factory=list)
    violations: list[dict] = field(default_factory=list)
    plan_calls: list[dict] = field(default_factory=list)
    execution: dict = field(default_factory=dict)
    config: dict = field(default_factory=dict)
    # When the configured in-hand slip happened (simulated seconds; None: none configured, or the
    # carry ended before its moment).
    disturbed_at_s: float | None = None
    # The judge's view of each adaptation check (before an insertion or a handoff), in the order
    # of execution.decisions: `tracking_error_m`, how far the tracked S | U lay from the true one;
    # `true_offset_m`, how far the true S | U lay from where the plan expected it (what a
    # correction had to make up). Shape displacements (adaptation.shape_displacement) of the
    # final S | U; None where the check had no fit.
    checks: list[dict] = field(default_factory=list)
    # The task (TaskConfig.name: "opening", or the region and the turn, "table-upside_down") and
    # how far the final orientation was from what its turn allows, degrees (None: no turn asked,
    # or nothing was placed).
    task: str = "opening"
    orientation_error_deg: float | None = None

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


def _opening_name(scene) -> str:
    if scene.opening_size is None:
        return scene.opening
    width, length = scene.opening_size
    return f"{width * 1000:.0f}x{length * 1000:.0f}mm"


def make_pipeline(config: TrialConfig, judge=None):
    """The trial's pipeline; the oracle's is handed the world's `judge` (it plans with the
    truth), which no pipeline is."""
    if config.method == ORACLE.name:
        return OraclePipeline(config.pipeline, seed=config.world.seed, judge=judge)
    if config.method not in METHOD_DESCRIPTIONS:
        raise ValueError(f"method: no pipeline named {config.method!r}")
    method = METHOD_DESCRIPTIONS[config.method]
    return Pipeline(config.pipeline, seed=config.world.seed, method=method)


class TrialObserver:
    """Watches a trial from the simulator's side (pictures, animations); every hook optional.
    It is handed the simulator, so it must never feed anything back to the pipeline."""

    def on_start(self, world) -> None:
        """The world is built; nothing has moved."""

    def on_frame(self, frame) -> None:
        """A frame streamed during execution (20 Hz of simulated time)."""

    def on_end(self, world) -> None:
        """The pipeline is done and the outcome judged; the world is still open."""


class Observers(TrialObserver):
    """Several observers of one trial, each hook called on each in turn."""

    def __init__(self, *observers: TrialObserver) -> None:
        for o in observers:
            if not isinstance(o, TrialObserver):
                raise TypeError(f"observers: expected TrialObservers, got {type(o).__name__}")
        self.observers = observers

    def on_start(self, world) -> None:
        for o in self.observers:
            o.on_start(world)

    def on_frame(self, frame) -> None:
        for o in self.observers:
            o.on_frame(frame)

    def on_end(self, world) -> None:
        for o in self.observers:
            o.on_end(world)


class _TruthLog(TrialObserver):
    """The true object pose at each frame the pipeline was handed (by the frame's time), chained
    to the caller's observer. The judge's side: nothing of it reaches the pipeline."""

    def __init__(self, world, observer: TrialObserver | None):
        self.world, self.observer = world, observer
        self.poses: dict[float, np.ndarray] = {}

    def on_frame(self, frame) -> None:
        self.poses[float(frame.time)] = self.world.judge.object_pose()
        if self.observer is not None:
            self.observer.on_frame(frame)


def judge_checks(result, T_true_first: np.ndarray, truth: dict[float, np.ndarray]) -> list[dict]:
    """The judge's view of the pipeline's adaptation checks (TrialRecord.checks): the tracked and
    the expected pose of each against the truth at its frame. The model's frame is rigid on the
    object, placed at the first view: T_true_model = T_true_first⁻¹ · the model's first pose."""
    decisions = (result.execution or {}).get("decisions", [])
    if not decisions or result.first_model is None:
        return []
    T_true_model = np.linalg.inv(T_true_first) @ result.first_model.T_world_object
    snapshot = result.final_model or result.first_model
    world_points = np.vstack([snapshot.observed, snapshot.unobserved])
    T_object_world = np.linalg.inv(snapshot.T_world_object)
    shape = world_points @ T_object_world[:3, :3].T + T_object_world[:3, 3]
    shape = shape[:: max(1, len(shape) // 2000)]
    checks = []
    for d in decisions:
        T_true = truth.get(d.get("time_s"))
        check = {"before": d["before"], "kind": d["kind"], "tracking_error_m": None,
                 "true_offset_m": None}  # fmt: skip
        if T_true is not None and len(shape):
            T_model = T_true @ T_true_model
            expected = np.asarray(d["T_world_object_expected"])
            check["true_offset_m"] = shape_displacement(expected, T_model, shape)
            if d.get("T_world_object_tracked") is not None:
                tracked = np.asarray(d["T_world_object_tracked"])
                check["tracking_error_m"] = shape_displacement(tracked, T_model, shape)
        checks.append(check)
    return checks


def run_trial(config: TrialConfig | dict | None = None, observer: TrialObserver | None = None):
    """Runs one trial; returns (TrialRecord, the pipeline's PipelineResult)."""
    if config is None:
        config = TrialConfig()
    elif isinstance(config, dict):
        config = from_dict(TrialConfig, config)
    if not isinstance(config, TrialConfig):
        raise TypeError(f"config: expected a TrialConfig or a mapping, got {type(config).__name__}")
    if observer is not None and not isinstance(observer, TrialObserver):
        raise TypeError(f"observer: expected a TrialObserver, got {type(observer).__name__}")
    start = time.perf_counter()
    with World(config.world) as world:
        pipeline = make_pipeline(config, world.judge)
        if observer is not None:
            observer.on_start(world)
        truth = _TruthLog(world, observer)
        T_true_first = world.judge.object_pose()
        result = pipeline.run(SimulatedRobot(world), on_frame=truth.on_frame)
        # ---- the wall: from here on, the judge's truth ----
        checks = judge_checks(result, T_true_first, truth.poses)
        judgement = world.judge.judge_placement() if result.status == "executed" else None
        outcome = judgement.outcome if judgement else result.status
        violations = [asdict(v) for v in world.judge.violations]
        move_time = world.move_time
        disturbed_at = world.disturbed_at
        if observer is not None:
            observer.on_end(world)
    world_cfg = config.world
    record = TrialRecord(
        method=config.method,
        # A user mesh by its own name (a benchmark's object set names them), else by its path.
        object=world_cfg.object.name
        if world_cfg.object.mesh is None or world_cfg.object.name not in BUILTIN_OBJECTS
        else str(world_cfg.object.mesh),
        opening=_opening_name(world_cfg.scene),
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
        paper_outcome=judgement.paper_outcome if judgement else outcome,
        release_height_m=judgement.release_height if judgement else None,
        fall_height_m=judgement.fall_height if judgement else None,
        planned_release_height_m=result.planned_release_height,
        contacts=[asdict(c) for c in judgement.contacts] if judgement else [],
        violations=violations,
        plan_calls=[c.as_dict() for c in result.plan_calls],
        execution=result.execution,
        config=to_dict(config),
        disturbed_at_s=disturbed_at,
        checks=checks,
        task=world_cfg.task.name,
        orientation_error_deg=None
        if judgement is None or judgement.orientation_error is None
        else math.degrees(judgement.orientation_error),
    )
    log_outcome(record)
    return record, result


def log_outcome(record: TrialRecord) -> None:
    """The judge's word on a trial, as lines of the ``cplace`` logger: the outcome and why."""
    why = record.detail if record.outcome not in ("success", "marginal_success") else ""
    log.info("outcome: %s%s", record.outcome, f" ({why})" if why else "")
    if record.release_height_m is not None:
        fell = record.fall_height_m
        log.info(
            "  released %.1f cm above the floor%s", 100 * record.release_height_m,
            f", fell {100 * fell:.1f} cm" if fell is not None else "",
        )  # fmt: skip
    for c in record.contacts:
        log.info(
            "  the object touched the %s %s, first at %.2f s (%d steps)",
            c["boundary"], PHASE_WORDS[c["phase"]], c["first_time"], c["count"],
        )  # fmt: skip
    for v in record.violations:
        log.info(
            "  safety violation: %s touched %s at %.2f s (%s)",
            v["link"], v["other"], v["first_time"], v["kind"],
        )  # fmt: skip
