"""The proposed pipeline (paper Sec. IV-V, the loop of its pipeline figure).

1. The first view gives the object model: S (observed) and U (unobserved). Grasps and placements
   over S | U; a plan over S | U is safe whatever the hidden part is: execute it ("place",
   "hoff-place"; "hand-place" when the right hand picks what the cup cannot, see
   PlannerParams.hand_picks).
2. Else plan over S (every action after the pick over S; the pick over S | U). No placement
   fits S: the task cannot be done ("not_solvable"), and nothing moves. A plan over S fixes the
   pick. Before a run ends for want of a plan (none over S; none from the hand after the last
   view), the grasps are sampled more densely and planned once more (GraspConfig.dense_sampling).
3. Execute the pick; show the object to the camera from the next-best view among pre-defined
   viewpoints reachable by the holding arm (one sensing action); update the model at the tracked
   pose; grasps and placements over S | U again; plan from the object in the hand. Repeat up to
   the configured number of sensing actions ("sense-place", "sense-hoff-place").
4. Execution tracks the held object and checks its pose before the handoff and the insertion;
   the insertion stops at a sensed contact.

The pipeline talks to a robot interface (`cplace.sim.SimulatedRobot` in simulation) that gives
camera frames, the target's mask, the table's height, the opening, the cell and the robot's own
state; nothing here reads the simulator's ground truth.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.spatial.transform import Rotation

from .. import _core
from ..progress import RoadmapProgressBars, log
from .config import PipelineConfig
from .executor import APPROACH_MET_OBJECT, NO_SEAL, ExecutionReport, Executor
from .method import PROPOSED, Method

# The plan-call kinds of the dense grasp sets (GraspConfig.dense_sampling) end with this.
DENSE = ", dense grasps"

# Planning time is the wall clock of these stages: grasps and placements, viewpoint scores, plans.
PLANNING_STAGES = ("grasps_and_placements", "next_best_view", "planning")

Status = Literal[
    "executed",
    "no_solution",
    "not_solvable",
    "pick_failure",
    "handoff_failure",
    "tracking_failure",
]


@dataclass
class RunContext:
    """What one run works with: the planner over the robot's cell (roadmaps loaded or built), the
    task (its region, and its orientation constraint relative to the object's frame at the first
    view), the grasp samplers, the placement generator, the object model of the first view and
    the executor that tracks it."""

    planner: _core.ManipulationPlanner
    task: _core.PlacementTask
    vacuum_sampler: GravityRankedVacuumSampler
    finger_sampler: _core.FingerGraspSampler
    placements: _core.PlacementGenerator
    model: _core.ObjectModel
    executor: Executor
    # The same samplers at GraspConfig.dense_sampling times the samples (None: never used).
    dense_samplers: tuple[GravityRankedVacuumSampler, _core.FingerGraspSampler] | None = None

    def samplers(self, dense: bool = False) -> tuple:
        """(vacuum sampler, finger sampler): the dense ones with `dense`."""
        if dense and self.dense_samplers is not None:
            return self.dense_samplers
        return self.vacuum_sampler, self.finger_sampler


@dataclass
class ModelSnapshot:
    """S and U of the model at one moment, world frame (pictures, records)."""

    observed: np.ndarray
    unobserved: np.ndarray
    T_world_object: np.ndarray
    box_pose: np.ndarray  # B_O, the box enclosing S | U, world frame
    box_extents: np.ndarray
    resolution: float = float("nan")  # the voxel edge, metres

    @property
    def T_object_box(self) -> np.ndarray:
        """B_O in the model's frame (it moves with the object)."""
        return np.linalg.inv(self.T_world_object) @ self.box_pose

    @staticmethod
    def of(model) -> ModelSnapshot:
        box = model.enclosing_box(True, "world")
        return ModelSnapshot(
            model.observed_points("world"),
            model.unobserved_points("world"),
            np.array(model.T_world_object),
            np.array(box.pose),
            np.array(box.extents),
            float(model.resolution),
        )


@dataclass
class PlanCall:
    """One call of the planner, for the record."""

    kind: str  # "over S u U", "over S", "from the hand", "to a viewpoint", "re-plan"
    status: str
    mode: str
    seconds: float
    grasps_tried: int
    rejections: dict[str, int]

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass
class PipelineResult:
    """What the pipeline did (its own account; the judge gives the outcome)."""

    status: Status
    mode: str | None = None
    sensing_actions: int = 0
    detail: str = ""
    planning_time_s: float = 0.0  # the stages of PLANNING_STAGES together
    stage_seconds: dict[str, float] = field(default_factory=dict)
    plan_calls: list[PlanCall] = field(default_factory=list)
    insertion_contact: bool = False
    # The executed plan's release height: the object's lowest point above its placement when the
    # gripper lets go, as planned (metres; None when no placement was executed).
    planned_release_height: float | None = None
    # For pictures: the first view and the model then, the grasps considered, the plans executed.
    first_frame: object = None
    first_model: ModelSnapshot | None = None
    vacuum_grasps: list = field(default_factory=list)
    finger_grasps: list = field(default_factory=list)
    # (plan, how many of its actions were executed), in order
    executed_plans: list[tuple[object, int]] = field(default_factory=list)
    views: list[np.ndarray] = field(default_factory=list)  # object poses shown to the camera
    final_model: ModelSnapshot | None = None
    # The model as it grew: (robot clock, snapshot) at the first view and after each sensing view.
    model_history: list[tuple[float, ModelSnapshot]] = field(default_factory=list)
    execution: dict = field(default_factory=dict)
    # The tracker's estimate per tracked frame: (time, T_world_object, fitness, lost).
    tracked: list[tuple[float, np.ndarray, float, bool]] = field(default_factory=list)


def cup_tilt_deg(grasp, T_world_object: np.ndarray) -> float:
    """The angle between a vacuum grasp's cup axis (the tool's z, into the object) and straight
    down, with the object at `T_world_object`."""
    axis = np.asarray(T_world_object)[:3, :3] @ np.asarray(grasp.T_object_tool)[:3, 2]
    return math.degrees(math.acos(np.clip(-axis[2] / np.linalg.norm(axis), -1.0, 1.0)))


class GravityRankedVacuumSampler:
    """A `VacuumGraspSampler` whose ranking also weighs the cup's tilt from straight down at the
    model's pose (GraspConfig.vacuum_tilt_penalty); the grasps come back best first."""

    def __init__(self, sampler, tilt_penalty: float) -> None:
        if not tilt_penalty >= 0:
            raise ValueError(f"tilt_penalty: expected >= 0 metres, got {tilt_penalty!r}")
        self.sampler = sampler
        self.tilt_penalty = float(tilt_penalty)

    def sample(self, model, conservative: bool, seed: int) -> list:
        grasps = self.sampler.sample(model, conservative, seed)
        if self.tilt_penalty == 0:
            return list(grasps)
        T = model.T_world_object
        ranked = []
        for g in grasps:
            score = g.score - self.tilt_penalty * (1.0 - math.cos(math.radians(cup_tilt_deg(g, T))))
            ranked.append(_core.Grasp(g.gripper, g.T_object_tool, score, g.width, g.contact))
        return sorted(ranked, key=lambda g: -g.score)

    def tool_points(self, grasp):
        return self.sampler.tool_points(grasp)


def table_top_points(model, table_height: float, spacing: float = 0.01) -> np.ndarray:
    """Points of the table top under and around the object (in the model's object frame, at its
    pose): the obstacle a hand that picks the object from the table must keep its fingers above
    (FingerGraspSampler's `obstacles`). The square reaches half the palm's width (21 cm) and a
    little beyond S | U's footprint on every side; `spacing` below a finger's thickness (12 mm)
    puts a point under every fingertip."""
    T = np.asarray(model.T_world_object)
    points = model.conservative_points("world")
    reach = 0.12
    low, high = points[:, :2].min(axis=0) - reach, points[:, :2].max(axis=0) + reach
    xs = np.arange(low[0], high[0] + 0.5 * spacing, spacing)
    ys = np.arange(low[1], high[1] + 0.5 * spacing, spacing)
    X, Y = np.meshgrid(xs, ys)
    world = np.column_stack((X.ravel(), Y.ravel(), np.full(X.size, float(table_height))))
    return (world - T[:3, 3]) @ T[:3, :3]


class Pipeline:
    """The loop of perception and manipulation planning that runs a `Method` (which belief,
    which pick, which views, handoffs or not) on a robot interface.

    method: the description to run; by default the class's (`ProposedPipeline`: the paper's
    method; `BaselinePipeline`, `HandoffBaselinePipeline`: its baselines).
    """

    method: Method = PROPOSED

    def __init__(
        self, config: PipelineConfig | None = None, seed: int = 0, method: Method | None = None
    ) -> None:
        self.config = config if config is not None else PipelineConfig()
        if not isinstance(self.config, PipelineConfig):
            raise TypeError(f"config: expected a PipelineConfig, got {type(config).__name__}")
        if method is not None:
            if not isinstance(method, Method):
                raise TypeError(f"method: expected a Method, got {type(method).__name__}")
            self.method = method
        self.seed = int(seed)

    @property
    def name(self) -> str:
        return self.method.name

    # --------------------------------------------------------------------------- helpers
    @contextmanager
    def _stage(self, result: PipelineResult, name: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            elapsed = time.perf_counter() - start
            result.stage_seconds[name] = result.stage_seconds.get(name, 0.0) + elapsed

    def planner(self, robot, kinematics):
        """The planner over the robot's cell; roadmaps built once and cached."""
        # One cached roadmap per arm serves every opening: it is built in the cell without it.
        params = self.config.planning
        bars = RoadmapProgressBars(params.cache_dir) if RoadmapProgressBars.wanted() else None
        if bars is not None:
            log.info(
                "roadmaps: both arms' (%d milestones each), from the cache %s or grown",
                params.roadmap_nodes, params.cache_dir or "(none)",
            )  # fmt: skip
        return _core.ManipulationPlanner(
            kinematics,
            robot.environment(),
            params,
            robot.environment(with_opening=False),
            progress=bars,
        )

    def _samplers(self, density: int = 1):
        """The vacuum and finger samplers of GraspConfig, with `density` times the samples."""
        g = self.config.grasps
        vacuum_params, finger_params = copy.copy(g.vacuum), copy.copy(g.fingers)
        vacuum_params.num_samples *= density
        finger_params.num_samples *= density
        vacuum = GravityRankedVacuumSampler(
            _core.VacuumGraspSampler(vacuum_params),
            g.vacuum_tilt_penalty,
        )
        fingers = _core.FingerGraspSampler(finger_params)
        return vacuum, fingers

    def _densities(self) -> tuple[bool, ...]:
        """The grasp sets the first plans try in turn: the default, then the dense one."""
        return (False, True) if self.config.grasps.dense_sampling > 1 else (False,)

    def _record(self, result: PipelineResult, kind: str, planned) -> None:
        s = planned.stats
        log.info(
            "plan %s: %s%s in %.2f s (%d grasps tried)",
            kind, planned.status.name.lower(),
            f", mode {planned.plan.mode}" if planned.solved else "", s.planning_time,
            s.grasps_tried,
        )  # fmt: skip
        result.plan_calls.append(
            PlanCall(
                kind,
                str(planned.status),
                planned.plan.mode,
                s.planning_time,
                s.grasps_tried,
                dict(s.rejections),
            )
        )

    # ------------------------------------------------------------------------------ run
    def run(self, robot, on_frame: Callable | None = None, kinematics=None) -> PipelineResult:
        """One task on `robot` (a robot interface). `on_frame` sees every frame streamed during
        execution (recording). `kinematics`: the robot's `cplace.RobotModel` (read from the
        robot's URDF when None)."""
        result = PipelineResult("no_solution")
        wall = time.perf_counter()
        try:
            self._run(robot, on_frame, kinematics, result)
        finally:
            result.stage_seconds["total"] = time.perf_counter() - wall
            result.planning_time_s = sum(result.stage_seconds.get(s, 0.0) for s in PLANNING_STAGES)
        return result

    def _setup(self, robot, kinematics) -> dict:
        """The planner (roadmaps loaded or built), the task's region, the samplers, the
        placements."""
        if kinematics is None:
            kinematics = _core.RobotModel.from_urdf(robot.urdf_path())
        self._kinematics = kinematics
        vacuum_sampler, finger_sampler = self._samplers()
        density = self.config.grasps.dense_sampling
        return {
            "planner": self.planner(robot, kinematics),
            "task": robot.task,
            "vacuum_sampler": vacuum_sampler,
            "finger_sampler": finger_sampler,
            "dense_samplers": self._samplers(density) if density > 1 else None,
            "placements": _core.PlacementGenerator(self.config.placements),
        }

    def _first_view(self, robot, on_frame, result: PipelineResult):
        """The model from the first view, and the executor that will track it."""
        frame = robot.first_view(rgb=on_frame is not None)
        model = _core.ObjectModel.from_view(
            frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera,
            robot.table_height, self.config.perception,
        )  # fmt: skip
        result.first_frame = frame
        result.first_model = ModelSnapshot.of(model)
        result.model_history.append((float(frame.time), result.first_model))
        log.info(
            "first view: S %d voxels, U %d voxels (%.1f cm voxels)",
            model.num_observed, model.num_unobserved, 100 * model.resolution,
        )  # fmt: skip
        executor = Executor(
            robot, self._kinematics, model, self.config.execution, on_frame=on_frame
        )
        return model, executor

    def _begin(self, robot, on_frame, kinematics, result: PipelineResult) -> RunContext:
        """Set-up (timed as "setup") and the first view (timed as "perception")."""
        with self._stage(result, "setup"):
            tools = self._setup(robot, kinematics)
        with self._stage(result, "perception"):
            model, executor = self._first_view(robot, on_frame, result)
        executor.planner = tools["planner"]  # its collision model checks local corrections
        # A turn the task asks is relative to the initial pose: the model's frame as first seen.
        orientation = robot.task_config.orientation(model.T_world_object)
        if orientation is not None:
            tools["task"] = tools["task"].with_orientation(orientation)
        return RunContext(model=model, executor=executor, **tools)

    def planning_object(
        self, model, executor: Executor | None = None, safety_factor: float | None = None
    ):
        """What the planner is told the object is: the model (S and S | U), or S alone when
        the method believes S is the whole object; with the load the executor's wrist weighed
        (before the lift the load is unknown, and the seal's and the grip's loads unchecked).
        `safety_factor`: the load checked with this factor in place of the planner's seal's
        (the shares of the seal's and the grip's capacities are linear in the mass: the mass
        told to the planner is the weighed one times this factor over the planner's)."""
        load = executor.object_load() if executor is not None else None
        if self.method.conservative and load is None:
            return model
        planned = _core.PlanningObject.from_model(model, conservative=self.method.conservative)
        if load is not None:
            if safety_factor is not None:
                scale = safety_factor / self.config.planning.seal.safety_factor
                load = _core.ObjectLoad(mass=load.mass * scale, center_of_mass=load.center_of_mass)
            planned.load = load
        return planned

    def _beliefs(self, model, executor: Executor, kind: str):
        """(planning object, plan-call kind) to plan with in turn: with the load the wrist
        weighed; when that found nothing, with it at the seal's and the grip's reduced safety
        factor (`ExecutionConfig.fallback_safety_factor`; such carries go slowly, see
        `slow_carry_load`); then at the grippers' rated capacity (a factor of 1, "no margin").
        Never with the load unchecked: a plan the weighed load overloads statically drops the
        object (the bleach bottle, in 4 of 14 such plans executed; the 10 that held stayed
        within 0.98 of the capacity), and the object is better kept in the cup than let fall."""
        yield self.planning_object(model, executor), kind
        if executor.object_load() is not None:
            planner = self.config.planning.seal.safety_factor
            factor = self.config.execution.fallback_safety_factor
            if factor < planner:
                yield self.planning_object(model, executor, factor), kind + ", reduced margin"
            if 1.0 < min(factor, planner):
                yield self.planning_object(model, executor, 1.0), kind + ", no margin"

    def _run(self, robot, on_frame, kinematics, result: PipelineResult) -> None:
        run = self._begin(robot, on_frame, kinematics, result)
        if self.method.pick == "task-aware":
            held_grasp = self._task_aware_pick(run, robot, result)
        else:
            held_grasp = self._task_agnostic_pick(run, robot, result)
        if held_grasp is not None:
            self._sense_and_place(run, robot, held_grasp, result)

    def plan_first_view(self, robot, kinematics=None) -> tuple[object, PipelineResult]:
        """The first plan of a task-aware method from the first view alone, without moving the
        robot: (the planner's result, the pipeline's account with the first view, the grasps and
        the timings; nothing is executed, so its status says nothing). Is the task solvable with
        no sensing action (modes "place", "hoff-place")?"""
        if self.method.pick != "task-aware":
            raise ValueError(f"method: expected a task-aware pick, got {self.method.pick!r}")
        result = PipelineResult("no_solution")
        run = self._begin(robot, None, kinematics, result)
        return self._first_plan(run, robot, result)[0], result

    def _first_beliefs(self, run: RunContext) -> list:
        """(planning object, plan-call kind) the first plan tries in turn until one is solved:
        the model as the method believes it, its load unknown before the lift."""
        kind = "over S u U" if self.method.conservative else "over S"
        return [(self.planning_object(run.model), kind)]

    def _first_plan(self, run: RunContext, robot, result: PipelineResult, dense: bool = False):
        """The plan over the method's belief from the model as it is (the first view), with each
        of `_first_beliefs` in turn, and the vacuum grasps it was given (`dense`: the grasps of
        the dense samplers, GraspConfig.dense_sampling)."""
        m, model = self.method, run.model
        u = m.conservative
        vacuum_sampler, finger_sampler = run.samplers(dense)
        with self._stage(result, "grasps_and_placements"):
            vacuum = vacuum_sampler.sample(model, u, self.seed)
            fingers = finger_sampler.sample(model, u, self.seed) if m.handoffs else []
            targets = run.placements.generate(model, run.task, u)
            hand_picks = self._hand_pick_grasps(run, robot, u, finger_sampler)
        result.vacuum_grasps, result.finger_grasps = list(vacuum), list(fingers)
        log.info(
            "grasps and placements over %s%s: %d vacuum, %d finger grasps; %d placements",
            m.belief, DENSE if dense else "", len(vacuum), len(fingers), len(targets),
        )  # fmt: skip
        for belief, kind in self._first_beliefs(run):
            kind += DENSE if dense else ""
            with self._stage(result, "planning"):
                planned = run.planner.plan(
                    belief, vacuum, fingers, targets, *self._q(robot), u, hand_picks
                )
            self._record(result, kind, planned)
            if planned.solved:
                break
        return planned, vacuum

    def _hand_pick_grasps(self, run: RunContext, robot, conservative: bool, sampler=None):
        """The finger grasps of a pick by the hand from the table, sampled (by `sampler`, the
        run's finger sampler unless given) with the table top as an obstacle
        (`table_top_points`); None where the planner tries no hand pick (not over S | U, a method
        without the hand, PlannerParams.hand_picks off)."""
        if not (conservative and self.method.handoffs and run.planner.params.hand_picks):
            return None
        model = run.model
        table = table_top_points(model, robot.table_height)
        return (sampler or run.finger_sampler).sample(model, True, self.seed, table)

    def _task_aware_pick(self, run: RunContext, robot, result: PipelineResult):
        """The first plan over the method's belief, executed when it exists (modes "place",
        "hoff-place"); else, believing S | U, the pick of a plan over S (is the task solvable at
        all, and which pick is safe?). Returns the held vacuum grasp when the pick was made and
        the task goes on; None when the run has ended."""
        m, model, planner = self.method, run.model, run.planner
        u = m.conservative
        q = self._q(robot)
        # With the default grasps, then (before the run ends for want of a plan) the dense ones.
        for dense in self._densities():
            planned, vacuum = self._first_plan(run, robot, result, dense)
            if planned.solved:
                self._execute(planned.plan, run, result, "")
                return None
            if not u:
                continue
            with self._stage(result, "grasps_and_placements"):
                targets_s = run.placements.generate(model, run.task, False)
                fingers_s = (
                    run.samplers(dense)[1].sample(model, False, self.seed)
                    if targets_s and m.handoffs
                    else []
                )
            if not targets_s:
                result.status = "not_solvable"
                result.detail = "no placement of the observed part S fits the task"
                return None
            with self._stage(result, "planning"):
                planned_s = planner.plan(model, vacuum, fingers_s, targets_s, *q, False)
            self._record(result, "over S" + (DENSE if dense else ""), planned_s)
            if planned_s.solved:
                break
        else:
            if u:
                result.status = "no_solution"
                result.detail = "no plan over S"
            else:
                self._unsolved(result, model, run, "no plan over S")
            return None
        plan, regrasps = planned_s.plan, 0
        while True:
            report = run.executor.run(plan, stop_after="lift")
            result.executed_plans.append((plan, report.actions_done))
            if not report.set_down or regrasps == self.config.execution.max_replans:
                break
            # The wrist stopped the lift and the object is back on the table: the pick over S
            # again, nearer the centre (as after the lift of a complete plan, _execute).
            regrasps += 1
            plan = self._regrasp(run, result, plan, report, conservative=False)
            if plan is None:
                break
        if report.status != "stopped":
            self._finish(result, report, run.executor, model)
            return None
        return plan.vacuum_grasp

    def _task_agnostic_pick(self, run: RunContext, robot, result: PipelineResult):
        """The first feasible vacuum grasp on the first view, chosen without the task."""
        model, executor = run.model, run.executor
        with self._stage(result, "grasps_and_placements"):
            vacuum = run.vacuum_sampler.sample(model, self.method.conservative, self.seed)
        result.vacuum_grasps = list(vacuum)
        for attempt in range(self.config.execution.max_replans + 1):
            if attempt > 0:  # the cup did not seal: another grasp, clear of where it failed
                vacuum = self._clear_of_unsealed(run)(vacuum)
            with self._stage(result, "planning"):
                picked = run.planner.plan_pick(self.planning_object(model), vacuum, *self._q(robot))
            self._record(result, "pick", picked)
            if not picked.solved:
                result.status = "no_solution"
                result.detail = "no feasible pick"
                if attempt > 0:
                    result.detail += f" clear of where the cup did not seal ({attempt})"
                    self._finish(result, None, executor, model)
                return None
            executor.adopt(picked.plan)
            report = executor.run(picked.plan)
            result.executed_plans.append((picked.plan, report.actions_done))
            if report.status in ("done", "stopped"):
                return picked.plan.vacuum_grasp
            if not (report.set_down and report.detail == NO_SEAL):
                break
        self._finish(result, report, executor, model)
        return None

    def _sense_and_place(
        self, run: RunContext, robot, held_grasp, result: PipelineResult, for_the_load=False
    ) -> bool:
        """Sensing actions with the object in the hand, each view merged into the model, and a
        plan from the hand (after each view for next-best views; after the last for turns).
        With `for_the_load` (the weighed load overloads the plan being executed), the plans after
        each view must bear the load, and only after the last may they ignore it; when no view
        could be shown, the run goes on (False). True when the run has ended."""
        m, model, executor = self.method, run.model, run.executor
        shown = 0
        tool = run.vacuum_sampler.tool_points(held_grasp)
        every_view = m.views == "next-best"
        if every_view:  # (the views of the trial so far count: a run after a re-plan has fewer)
            count = max(0, self.config.sensing.max_actions - result.sensing_actions)
        else:
            count = m.turns
            R0 = model.T_world_object[:3, :3]
        for k in range(count):
            if every_view:
                view = self._next_view(run, robot, held_grasp, result)
                if view is None:
                    result.detail = "no reachable viewpoint shows unobserved voxels"
                    break
            else:
                view = self._turn_view(k, R0, run, robot, held_grasp, result)
                if view is None:
                    continue
            T_view, view_plan = view
            if not self._show(view_plan, executor, model, result):
                return True
            shown += 1
            result.sensing_actions += 1
            result.views.append(T_view)
            with self._stage(result, "perception"):
                view_frame = robot.capture()
                sensed = executor.observe(view_frame)
            if sensed:
                result.model_history.append((float(view_frame.time), ModelSnapshot.of(model)))
            log.info(
                "sensing action %d: %s; S %d voxels, U %d voxels",
                result.sensing_actions,
                "merged the view" if sensed else "the object was hidden or its pose in doubt",
                model.num_observed, model.num_unobserved,
            )  # fmt: skip
            if not sensed:
                result.detail = "at a viewpoint, the held object was hidden or its pose in doubt"
                continue
            if every_view and self._place_from_hand(
                run, robot, held_grasp, tool, result, weighed=True if for_the_load else None
            ):
                return True
        if for_the_load and not shown:
            return False
        if (not every_view or for_the_load) and self._place_from_hand(
            run, robot, held_grasp, tool, result, weighed=False if for_the_load else None
        ):
            return True
        # The last chance before the run ends without a plan: the dense finger grasps (none for
        # a method without handoffs: its plan would be the one just made).
        if m.handoffs and len(self._densities()) > 1 and self._place_from_hand(
            run, robot, held_grasp, tool, result, weighed=False if for_the_load else None,
            dense=True,
        ):  # fmt: skip
            return True
        self._unsolved(
            result, model, run,
            result.detail or f"no plan over {m.belief} after {result.sensing_actions} views",
        )  # fmt: skip
        return True

    def _place_from_hand(
        self,
        run: RunContext,
        robot,
        held_grasp,
        tool,
        result,
        weighed: bool | None = None,
        dense: bool = False,
    ) -> bool:
        """Grasps and placements over the method's belief, a plan from the hand (bearing the load
        the wrist weighed; when none does, ignoring it; `weighed` True or False plans only the
        one or the other), executed when it exists. True when the run has ended: executed, or no
        placement of S fits any more. `dense`: the finger grasps of the dense sampler."""
        m, model = self.method, run.model
        u = m.conservative
        with self._stage(result, "grasps_and_placements"):
            sampler = run.samplers(dense)[1]
            fingers = sampler.sample(model, u, self.seed, tool) if m.handoffs else []
            targets = self._for_the_load(
                run.placements.generate(model, run.task, u), run.executor, held_grasp
            )
        if not result.finger_grasps:
            result.finger_grasps = list(fingers)
        planned = None
        kind = "from the hand" + (DENSE if dense else "")
        candidates = list(self._beliefs(model, run.executor, kind))
        for belief, kind in self._tiers(candidates, weighed):
            with self._stage(result, "planning"):
                planned = run.planner.plan_holding(
                    belief, held_grasp, fingers, targets, *self._q(robot), u
                )
            self._record(result, kind, planned)
            if planned.solved:
                break
        if planned is not None and planned.solved:
            self._execute(planned.plan, run, result, "sense-")
            return True
        if not run.placements.generate(model, run.task, False):
            result.status = "not_solvable"
            result.detail = "after sensing, no placement of S fits the task"
            self._finish(result, None, run.executor, model)
            return True
        return False

    def _unsolved(self, result, model, run: RunContext, detail: str) -> None:
        """The run ends without a plan: not solvable when no placement of S fits the task."""
        fits = bool(run.placements.generate(model, run.task, False))
        result.status = "no_solution" if fits else "not_solvable"
        result.detail = detail if fits else "no placement of S fits the task"
        if run.executor.held is not None:
            self._finish(result, None, run.executor, model)

    def _q(self, robot) -> list[np.ndarray]:
        """The measured joint positions, clipped to the limits (a controller at a limit
        overshoots it by a hair)."""
        k = self._kinematics
        return [
            np.clip(robot.joint_positions(arm), k.lower_limits(arm), k.upper_limits(arm))
            for arm in ("left", "right")
        ]

    def view_candidates(self, T_world_object: np.ndarray) -> list[np.ndarray]:
        """The pre-defined viewpoints: each position with each turn of the current orientation."""
        s = self.config.sensing
        out = []
        for position in s.positions:
            for rotvec in s.rotations_deg:
                T = np.eye(4)
                R = Rotation.from_rotvec(np.radians(rotvec)).as_matrix()
                T[:3, :3] = R @ T_world_object[:3, :3]
                T[:3, 3] = position
                out.append(T)
        return out

    def _next_view(self, run: RunContext, robot, held_grasp, result):
        """The reachable viewpoint that exposes the most U (Sec. IV), with its motion.

        The candidates are scored over S alone (the paper's rendering), then planned for in that
        order; the first reachable one is taken. With `sensing.robot_occlusion`, each reachable
        one is scored again with the robot's own body at the viewpoint's configuration drawn in
        front of the object (its pixels never carve U: a view whose U the arm hides shows
        nothing); the first score bounds the second from above, so the search stops at the first
        candidate that cannot beat the best reachable one found, or after
        `sensing.max_planned_views` plans from the first reachable one on."""
        model, executor = run.model, run.executor
        T_now = model.T_world_object
        candidates = self.view_candidates(T_now)
        T_camera_world = np.linalg.inv(robot.T_world_camera)
        T_camera_object = np.stack([T_camera_world @ T for T in candidates])
        with self._stage(result, "next_best_view"):
            scores = _core.next_best_view_scores(model, T_camera_object, robot.camera_intrinsics)
        if executor.heavy():
            # Only viewpoints that do not tilt a heavy load's seal (see SensingConfig).
            tilt = [cup_tilt_deg(held_grasp, T) for T in candidates]
            limit = max(self.config.sensing.heavy_max_cup_tilt_deg, cup_tilt_deg(held_grasp, T_now))
            scores = [
                s if t <= limit + 1.0 else -math.inf for s, t in zip(scores, tilt, strict=True)
            ]
        sensing = self.config.sensing
        for belief, kind in self._beliefs(model, executor, "to a viewpoint"):
            best = None  # (the score with the robot in front, the viewpoint, its motion)
            reachable = 0  # viewpoints planned for since the first reachable one
            for i in np.argsort(-np.asarray(scores), kind="stable"):
                if scores[i] < sensing.min_score:
                    break
                if best is not None and (
                    scores[i] <= best[0] or reachable >= sensing.max_planned_views
                ):
                    break  # no better than the best reachable (the bound), or enough tried
                with self._stage(result, "planning"):
                    moved = run.planner.plan_move_holding(
                        belief, held_grasp, candidates[i], *self._q(robot)
                    )
                self._record(result, kind, moved)
                reachable += best is not None or moved.solved
                if not moved.solved:
                    continue
                if not sensing.robot_occlusion:
                    return candidates[i], moved.plan
                with self._stage(result, "next_best_view"):
                    seen = self._seen_past_the_robot(run, robot, moved.plan, T_camera_object[i])
                if best is None or seen > best[0]:
                    best = (seen, candidates[i], moved.plan)
            if best is not None:
                if best[0] < sensing.min_score:
                    log.info("every reachable viewpoint hides U behind the robot")
                    return None
                return best[1], best[2]
        return None

    def _seen_past_the_robot(self, run: RunContext, robot, plan, T_camera_object) -> float:
        """The U voxels the view at `T_camera_object` shows in front of S and of the robot's own
        body, with the arm that moves in `plan` at the plan's end and the other one where it is
        (next_best_view_scores with the robot as occluder)."""
        joints = dict(zip(("left", "right"), self._q(robot), strict=True))
        for action in reversed(plan.actions):
            if len(action.path):
                joints[action.arm] = np.asarray(action.path[-1])
                break
        k = robot.camera_intrinsics
        occluder = run.executor.segmenter.robot_depth(k, robot.T_world_camera, joints)
        return float(
            _core.next_best_view_scores(run.model, T_camera_object[None], k, [occluder])[0]
        )

    def _turn_view(self, k: int, R0, run: RunContext, robot, held_grasp, result):
        """The k-th of the turns about world Z at the first sensing position (the orientation at
        the pick, `R0`, turned by k pi/2), with its motion; None when it is out of reach."""
        T_view = np.eye(4)
        T_view[:3, :3] = Rotation.from_euler("z", k * np.pi / 2).as_matrix() @ R0
        T_view[:3, 3] = np.asarray(self.config.sensing.positions[0], dtype=np.float64)
        for belief, kind in self._beliefs(run.model, run.executor, "to a viewpoint"):
            with self._stage(result, "planning"):
                moved = run.planner.plan_move_holding(belief, held_grasp, T_view, *self._q(robot))
            self._record(result, kind, moved)
            if moved.solved:
                return T_view, moved.plan
        return None

    @staticmethod
    def _for_the_load(targets, executor: Executor, held_grasp) -> list:
        """The placements in the order the planner tries them: for a heavy load on the vacuum
        (Executor.heavy), those that keep the cup's axis nearest straight down first (a
        tilted seal carries the weight as peel and shear); else as generated."""
        if not executor.heavy():
            return list(targets)
        return sorted(targets, key=lambda t: cup_tilt_deg(held_grasp, t.T_world_object))

    def _show(self, plan, executor: Executor, model, result) -> bool:
        """Executes a partial plan (a pick, a carry to a viewpoint); False, with the result
        finished, when execution failed."""
        executor.adopt(plan)
        report = executor.run(plan)
        result.executed_plans.append((plan, report.actions_done))
        if report.status in ("done", "stopped"):
            return True
        self._finish(result, report, executor, model)
        return False

    def _execute(self, plan, run: RunContext, result, prefix: str, check_load: bool = True) -> None:
        """Executes a complete plan; re-plans from the hand when tracking says the object is not
        where the plan expects it. `check_load`: the weighing after the lift may stop the plan
        when the rest of it would overload a gripper with the weighed load (not after a
        re-grasp, nor for a plan made with the load already known)."""
        model, executor = run.model, run.executor
        replans = 0
        handed_off = False  # a re-plan after the handoff is still a hoff-place
        hand_picked = False  # ... and one after a pick by the hand a hand-place
        start = 0  # the action a run starts from (the rest of a plan kept after an overload)
        while True:
            executor.adopt(plan)
            last_chance = replans >= self.config.execution.max_replans
            report = executor.run(
                plan, accept_corrections=last_chance, start=start, check_load=check_load
            )
            start = 0
            result.executed_plans.append((plan, report.actions_done))
            done = plan.actions[: report.actions_done]
            handed_off = handed_off or any(a.type == "handoff" for a in done)
            hand_picked = hand_picked or any(
                a.type == "attach" and a.arm != executor.vacuum_arm for a in done
            )
            if report.status == "replan" and replans < self.config.execution.max_replans:
                replans += 1
                planned = self._replan_from_hand(run, result, weighed=True)
                if not planned.solved and report.overload:
                    check_load = False
                    regrasp = (
                        self._replan_with_load(run, result, plan, report.actions_done)
                        if self.config.execution.regrasp
                        else None
                    )
                    if regrasp is not None and executor.set_down(plan, report.actions_done):
                        # Put back where it was picked: the task again, with a grasp that bears
                        # the load the wrist weighed.
                        plan = regrasp
                        continue
                    if executor.held is None:
                        report = ExecutionReport("pick_failure", report.actions_done,
                                                 "the vacuum lost the object")  # fmt: skip
                        self._finish(result, report, executor, model)
                        return
                    if self._sense_for_the_load(run, result, plan, report.actions_done):
                        return
                    # Nothing bears the weighed load better: the plan goes on as it was (no
                    # worse than not weighing), and its outcome says whether the seal held.
                    result.detail = f"kept the plan: {report.detail}; the re-plan found nothing"
                    start = report.actions_done
                    continue
                if not planned.solved and executor.object_load() is not None:
                    # No plan bears the weighed load: with the reduced margin, then as if it
                    # were unknown (no worse than not weighing).
                    planned = self._replan_from_hand(run, result, weighed=False)
                if not planned.solved and getattr(report.decision, "kind", "") == "correct":
                    # No plan from the tracked pose: the plan goes on from where it stopped, as
                    # its last chance, with the executor's local correction (checked by the
                    # planner's collision model) where one exists. Ended here instead, the run
                    # kept the object in the hand (3 of 108 trials of the development set).
                    log.info("re-plan after tracking found nothing: the plan goes on as it can")
                    result.detail = (
                        f"re-plan after tracking ({report.detail}) found nothing: went on, "
                        "corrected where a correction was in reach"
                    )
                    replans = self.config.execution.max_replans
                    start = report.actions_done
                    continue
                if not planned.solved:
                    result.status = "no_solution"
                    result.detail = f"re-plan after tracking ({report.detail}) found nothing"
                    self._finish(result, None, executor, model)
                    return
                plan = planned.plan
                continue
            if report.set_down and replans < self.config.execution.max_replans:
                replans += 1
                regrasp = self._regrasp(run, result, plan, report)
                if regrasp is not None:
                    plan = regrasp
                    continue
            if report.status == "replan" and report.detail == APPROACH_MET_OBJECT:
                report = ExecutionReport("handoff_failure", report.actions_done, report.detail)
            elif report.status == "replan":
                report = ExecutionReport("tracking_failure", report.actions_done,
                                         "the object kept moving in the hand")  # fmt: skip
            mode = "hoff-place" if handed_off else "hand-place" if hand_picked else plan.mode
            result.mode = prefix + mode if report.status == "done" else None
            if report.status == "done":
                result.planned_release_height = float(plan.release_height)
            self._finish(result, report, executor, model)
            return

    def _sense_for_the_load(self, run: RunContext, result, plan, actions_done: int) -> bool:
        """The weighed load overloads the rest of the plan and no plan over the model as it is
        bears it: sensing actions (as after a pick over S) shrink U, which may let the hand take
        the object in a handoff. Only with next-best views and handoffs, before any handoff;
        True when the run ended (placed or not), False when no viewpoint was reachable and the
        plan may go on."""
        m, executor = self.method, run.executor
        held = executor.held
        if (
            m.views != "next-best"
            or not m.handoffs
            or held is None
            or held.arm != executor.vacuum_arm
            or any(a.type == "handoff" for a in plan.actions[:actions_done])
            or self.config.sensing.max_actions == 0
        ):
            return False
        return self._sense_and_place(run, executor.robot, held.grasp, result, for_the_load=True)

    @staticmethod
    def _tiers(beliefs: list, weighed: bool | None) -> list:
        """Of `_beliefs`' list: all (`weighed` None), the weighed load's alone (True) or its
        fallbacks (False; the one belief when nothing was weighed)."""
        if weighed is None:
            return beliefs
        return beliefs[:1] if weighed else beliefs[1:] or beliefs

    def _replan_from_hand(self, run: RunContext, result, weighed: bool):
        """A plan from the hand from the pose tracking observed (the executor moved the model
        there), with the load the wrist weighed (`weighed`) or else with the fallbacks of
        `_beliefs` (the reduced margin, then none)."""
        model, executor = run.model, run.executor
        held = executor.held
        u = self.method.conservative
        beliefs = list(self._beliefs(model, executor, "re-plan"))
        planned = None
        with self._stage(result, "planning"):
            fingers = (
                run.finger_sampler.sample(model, u, self.seed)
                if held.arm == executor.vacuum_arm and self.method.handoffs
                else []
            )
            targets = self._for_the_load(
                run.placements.generate(model, run.task, u), executor, held.grasp
            )
        for belief, kind in self._tiers(beliefs, weighed):
            with self._stage(result, "planning"):
                planned = run.planner.plan_holding(
                    belief, held.grasp, fingers, targets, *self._q(executor.robot), u
                )
            self._record(result, kind, planned)
            if planned.solved:
                break
        return planned

    def _replan_with_load(self, run: RunContext, result, plan, actions_done: int):
        """The whole task planned again with the load the wrist weighed, for the object put back
        where it was picked and the left arm back at the pre-grasp pose of `plan` (executed up
        to `actions_done`, the lift-off): the new plan, or None when none bears the load (then
        the object stays in the cup)."""
        model, executor = run.model, run.executor
        approach = next((a for a in plan.actions[:actions_done] if a.label == "approach"), None)
        if approach is None or executor.picked_from is None:
            return None
        T_now = np.array(model.T_world_object)
        model.T_world_object = executor.picked_from
        try:
            q_pregrasp = np.asarray(approach.path)[0]  # where the arm will be once it let go
            return self._plan_again(run, result, q_pregrasp, "re-grasp")
        finally:
            model.T_world_object = T_now

    def _regrasp(self, run: RunContext, result, plan, report, conservative: bool | None = None):
        """The whole task planned again from the table after a pick that left the object where
        it stood (`report.set_down`): elsewhere on it when the cup did not seal, nearer its
        centre when the seal guard stopped the lift. The new plan, or None."""
        if report.detail == NO_SEAL:
            q_left = self._q(run.executor.robot)[0]
            return self._plan_again(
                run, result, q_left, "re-grasp elsewhere", self._clear_of_unsealed(run),
                conservative,
            )  # fmt: skip
        return self._regrasp_nearer(run, result, plan, conservative)

    def _clear_of_unsealed(self, run: RunContext):
        """A filter of vacuum grasps: those whose cup lies clear of every patch where a cup did
        not seal in this run (contacts more than the cup's diameter apart: a patch the sampler
        misjudged on S, its neighbours share most of its surface)."""
        failed = [
            np.asarray(u["contact"]) for u in run.executor.log.unsealed if u["contact"] is not None
        ]
        apart = 2.0 * self.config.grasps.vacuum.seal_fit_radius

        def clear(grasps) -> list:
            return [
                g for g in grasps
                if all(np.linalg.norm(np.asarray(g.contact) - c) > apart for c in failed)
            ]  # fmt: skip

        return clear

    def _regrasp_nearer(self, run: RunContext, result, plan, conservative: bool | None = None):
        """The whole task planned again from the table after the seal guard set the object back
        down (ExecutionReport.set_down), over S | U or, with `conservative` False, over S (the
        pick that precedes sensing): with the load as far as the wrist weighed it, and only the
        vacuum grasps that the seal model says bear the weight better, the best first.

        The lift keeps the grasp's orientation, so the seal's share at the pick pose, with the
        weight at the centre of S | U, says how a grasp bears it (the pull, the shear of a tilted
        cup, the moment of a grasp off the centre). The share is proportional to the unknown
        mass, which cancels against the failed grasp's: that one reached `peak` of the capacity
        (with the table still bearing part of the object), so a grasp bears the weight at most
        where its share is below the failed one's times lift_guard / peak. The new plan, or
        None."""
        model, executor = run.model, run.executor
        T = np.asarray(model.T_world_object)
        centre = T[:3, :3] @ model.conservative_points().mean(axis=0) + T[:3, 3]
        seal = run.planner.params.seal

        def share(grasp) -> float:  # the seal's share per kilogram at the pick pose
            T_world_tool = T @ np.asarray(grasp.T_object_tool)
            return _core.seal_utilization(_core.grasp_load(T_world_tool, centre, 1.0), seal)

        failed = share(plan.vacuum_grasp)
        limit = (
            failed * self.config.execution.lift_guard / executor.log.lift_guards[-1]["utilization"]
        )
        log.info(
            "re-grasp: the vacuum grasps whose seal bears the weight with less than %.2f of the "
            "failed one's share", limit / failed,
        )  # fmt: skip

        def bearing_better(grasps) -> list:
            shares = [(share(g), g) for g in grasps]
            return [
                _core.Grasp(g.gripper, g.T_object_tool, -s, g.width, g.contact)
                for s, g in sorted(shares, key=lambda sg: sg[0])
                if s < limit
            ]

        q_left = self._q(executor.robot)[0]
        return self._plan_again(
            run, result, q_left, "re-grasp nearer the centre", bearing_better, conservative
        )

    def _plan_again(
        self, run: RunContext, result, q_left, kind: str, select=None, conservative=None
    ):
        """The whole task from the table, the object at the model's pose and the left arm at
        `q_left`, with the load the wrist weighed: placed over the method's belief, or over S
        with `conservative` False (the pick is still the method's: a pick over S | U avoids U);
        the vacuum grasps as `select` picks and orders them (all, as sampled, without). The
        plan, or None."""
        model, executor = run.model, run.executor
        u = self.method.conservative if conservative is None else conservative
        with self._stage(result, "grasps_and_placements"):
            vacuum = run.vacuum_sampler.sample(model, self.method.conservative, self.seed)
            if select is not None:
                vacuum = select(vacuum)
            fingers = run.finger_sampler.sample(model, u, self.seed) if self.method.handoffs else []
            targets = run.placements.generate(model, run.task, u)
            hand_picks = self._hand_pick_grasps(run, executor.robot, u)
        with self._stage(result, "planning"):
            planned = run.planner.plan(
                self.planning_object(model, executor), vacuum, fingers, targets,
                q_left, self._q(executor.robot)[1], u, hand_picks,
            )  # fmt: skip
        self._record(result, kind, planned)
        return planned.plan if planned.solved else None

    def _finish(self, result, report: ExecutionReport | None, executor: Executor, model) -> None:
        if report is not None:
            result.status = "executed" if report.status == "done" else report.status
            result.insertion_contact = report.insertion_contact
            if report.detail:
                result.detail = report.detail
        result.execution = dataclasses.asdict(executor.log)
        result.tracked = list(executor.tracked)
        result.final_model = ModelSnapshot.of(model)
        log.info("execution: %s%s", result.status, f" ({result.detail})" if result.detail else "")


class ProposedPipeline(Pipeline):
    """The paper's method: belief S | U, task-aware pick, next-best views, handoffs."""

    method = PROPOSED
