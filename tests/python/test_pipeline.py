"""The integrated loop end to end in simulation (issue 8): full trials of the proposed pipeline
judged by the simulator, the trial record, determinism, the wall between pipeline and truth,
and `cplace demo`.

Trials plan on 1500-node roadmaps cached under build/ (built once per clone, ~30 s), not the
paper's 5000 (the benchmark's setting), to keep the suite short.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import ConvexHull, cKDTree

import cplace
from cplace.bench import TrialConfig, TrialObserver, TrialRecord, run_trial
from cplace.bench.oracle import OraclePipeline
from cplace.bench.trial import make_pipeline
from cplace.config import from_dict
from cplace.config import to_dict as to_plain
from cplace.pipeline import METHODS as PIPELINE_METHODS
from cplace.pipeline import Pipeline, pose_error
from cplace.sim import (
    SENSOR_PRESETS,
    FirstView,
    SensorFrame,
    SimulatedRobot,
    World,
    WorldConfig,
)

ROADMAP_CACHE = Path(__file__).resolve().parents[2] / "build" / "test-cache" / "roadmaps"
NODES = 1500
RECORD_KEYS = {
    "method", "object", "opening", "seed", "outcome", "mode", "planning_time_s", "move_time_s",
    "sensing_actions", "safety_violations", "stage_seconds", "paper_outcome", "release_height_m",
    "fall_height_m", "planned_release_height_m", "contacts", "checks",
}  # fmt: skip
MODES = {"place", "sense-place", "hoff-place", "sense-hoff-place"}


def trial_config(
    name: str, opening: str = "wide", seed: int = 0, sensor: str | None = None, **scene
) -> TrialConfig:
    camera = dict(SENSOR_PRESETS[sensor]) if sensor else {}
    return from_dict(
        TrialConfig,
        {
            "world": {"object": {"name": name}, "scene": {"opening": opening, **scene},
                      "seed": seed, "camera": camera},
            "pipeline": {"planning": {"roadmap_nodes": NODES,
                                      "cache_dir": str(ROADMAP_CACHE)}},
        },
    )  # fmt: skip


class Truth(TrialObserver):
    """The object's true pose at the start and at the end (the judge's side), and the types of
    the frames the pipeline streamed."""

    def on_start(self, world) -> None:
        self.start = world.judge.object_pose()
        self.frame_types = set()

    def on_frame(self, frame) -> None:
        self.frame_types.add(type(frame))

    def on_end(self, world) -> None:
        self.end = world.judge.object_pose()
        self.judgement = world.judge.judge_placement()


def assert_safe(record: TrialRecord) -> None:
    """No motion hit the true object outside the active grasp, or the environment."""
    assert record.safety_violations == 0, record.violations


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_sugar_box_goes_into_the_wide_opening(seed):
    record, result = run_trial(trial_config("sugar_box", "wide", seed))
    assert record.succeeded, (record.outcome, record.detail, record.plan_calls)
    assert record.mode in MODES
    assert_safe(record)
    assert record.move_time_s > 0
    assert record.planning_time_s > 0
    # Every plan executed after the first view was checked against the model it was made for;
    # the planning calls are on the record, the last one solved.
    assert record.plan_calls[-1]["status"] == "solved"
    assert record.sensing_actions == len(result.views)
    # The judge measured the release the plan made: the true object lies inside S | U, whose
    # lowest point the plan released at `planned_release_height_m` above the floor, so it was let
    # go no lower than that (the tracker's error aside), and it came to rest on the floor.
    assert record.planned_release_height_m is not None and record.release_height_m is not None
    assert record.release_height_m >= record.planned_release_height_m - 0.01
    assert any(c["boundary"] == "floor" for c in record.contacts)
    assert record.paper_outcome in ("success", "marginal_success")
    # The judge's view of the checks before the insertion (and any handoff): the tracked S | U lay
    # within 1.5 voxels (6 mm) of the true one; a check without a fit kept the plan on the
    # gripper's prediction, which was as close (seed 1 since the seal model's grasps: the tracker
    # had no fit at its one check, the grasp was 4.4 mm off; since the weighing turn after the
    # lift, a fit 5.3 mm off where the grasp was 4.0 mm off).
    assert len(record.checks) == len(record.execution["decisions"]) >= 1
    for check in record.checks:
        if check["tracking_error_m"] is not None:
            assert check["tracking_error_m"] < 0.006, check
        else:
            assert check["kind"] == "keep" and check["true_offset_m"] < 0.006, check
    if record.mode.startswith("sense-"):
        assert record.sensing_actions >= 1
        # Sensing shrank the unobserved part.
        assert len(result.final_model.unobserved) < len(result.first_model.unobserved)


# Seed 2 no longer needs the hand: since the planner defers the picks of grasps that reach no
# placement (issue 20), its direct phase gets further down the grasps and finds the cup letting
# go 1 cm above the floor (whose carry then loses the box: the wrist weighed 0.40 of its 0.51 kg).
@pytest.mark.parametrize("seed", [0])
def test_a_lower_release_hands_the_sugar_box_off_and_the_hand_places_it(seed):
    # With the release preference on, a handoff lets the box go lower than a sideways cup: the
    # hand takes it (closed to contact first, then squeezed: the cup is not pulled off), the grasp
    # is taken as still frames show it after the squeeze, and the hand places it safely. No
    # correction that was applied made the insertion much shorter than planned (those re-plan).
    config = trial_config("sugar_box", "wide", seed)
    config.pipeline.planning.max_release_height = 0.03
    record, result = run_trial(config)
    assert record.succeeded, (record.outcome, record.detail, record.plan_calls)
    assert record.mode == "hoff-place"
    assert_safe(record)
    assert any(
        a.type == "handoff" for plan, done in result.executed_plans for a in plan.actions[:done]
    )
    # One check of the new grasp, from still frames after the squeeze, its fit within
    # 1 cm of the truth; kept or corrected as its error says.
    grasp = [c for c in record.checks if c["before"] == "grasp"]
    assert len(grasp) == 1 and grasp[0]["tracking_error_m"] < 0.01, record.checks
    decisions = record.execution["decisions"]
    assert [d["kind"] for d in decisions if d["before"] == "grasp"] in (["keep"], ["correct"])
    limit = config.pipeline.execution.max_insertion_loss
    for d in decisions:
        if d["before"] == "insert" and d.get("applied"):
            assert d["insertion_shortened_m"] <= limit, d
    assert record.release_height_m < 0.12


def test_a_bottle_the_cup_cannot_carry_with_margin_is_sensed_and_placed_at_a_lower_margin():
    # The bleach bottle (1.13 kg) lying in front of the wide opening: the first plan, made
    # before anything weighed it, holds it by the cup all the way. After the lift the wrist says
    # the seal would be overloaded at the insertion, and nothing planned over S | U bears the
    # load. Sensing actions shrink U, and the plans from the hand try handoffs: the hand's
    # grasps either cannot bear 1.13 kg or have the open fingers in S | U, which the planner
    # refuses (before it did, such a handoff's fingers met the bottle on their way). A plan at
    # the seal's reduced margin or its rating places the bottle then, carried slowly, and never
    # one with the load unchecked.
    record, _ = run_trial(trial_config("bleach_cleanser", "wide", 0))
    assert record.succeeded, (record.outcome, record.detail, record.plan_calls)
    assert_safe(record)
    (check, *_) = record.execution["load_checks"]
    assert check["gripper"] == "seal" and check["utilization"] > 1.0
    calls = [(c["kind"], c["status"]) for c in record.plan_calls]
    assert calls[:3] == [("over S u U", "solved"), ("re-plan", "no_solution"),
                         ("re-grasp", "no_solution")], calls  # fmt: skip
    assert record.sensing_actions >= 1 and ("from the hand", "no_solution") in calls
    handoffs = [
        c["rejections"] for c in record.plan_calls
        if c["kind"].startswith("from the hand")
        and any(k.startswith("handoff:") for k in c["rejections"])
    ]  # fmt: skip
    assert handoffs, record.plan_calls
    solved = [kind for kind, status in calls if status == "solved" and kind != "to a viewpoint"]
    assert solved[-1].endswith("margin"), calls
    assert record.mode == "sense-place"


def test_a_lift_the_wrist_stops_before_sensing_is_grasped_again_where_the_seal_bears_more():
    # The bleach bottle standing by the narrow opening: no placement of S | U fits, so the cup
    # picks it over S before sensing, on its sloping shoulder. The wrist stops the lift past the
    # seal's capacity and sets the bottle down (lowered until the table takes its weight: it
    # hangs tilted on the bellows, and lowered all the way its low edge levered the seal open);
    # the pick over S is planned again with the grasps whose seal the model says bears the
    # weight better, best first, and each lift the seal would not bear is stopped in turn: the
    # bottle is never dropped.
    record, _ = run_trial(trial_config("bleach_cleanser", "narrow", 1))
    assert_safe(record)
    guards = record.execution["lift_guards"]
    assert guards and all(g["utilization"] > 0.97 for g in guards)
    calls = [c["kind"] for c in record.plan_calls]
    assert calls[:3] == ["over S u U", "over S", "re-grasp nearer the centre"], calls
    assert "lost the object" not in record.detail, record.detail
    if not record.succeeded:
        assert record.outcome == "pick_failure" and "set back down" in record.detail


def test_a_ring_too_thin_for_the_cup_is_picked_by_the_hand_with_its_fingers_above_the_table(
    tmp_path,
):
    # The ring (a torus of 6 cm radius, its tube 2.8 cm thick) lying on the table: no patch of
    # it seals under the cup. The hand's grasps across the tube sampled for handoffs reach below
    # it, into the table; those sampled with the table top as an obstacle keep the fingertips
    # above it, and the hand picks the ring and places it (mode "hand-place").
    from cplace.objects.irregular import code_shape, write_obj

    shape = code_shape("ring")
    config = trial_config("ring", "wide", 0)
    config = dataclasses.replace(
        config,
        world=dataclasses.replace(
            config.world,
            object=dataclasses.replace(
                config.world.object, mesh=str(write_obj(shape, tmp_path / "ring.obj")),
                size=float(max(shape.extents)), mass=shape.mass,
            ),
        ),
    )  # fmt: skip
    record, result = run_trial(config)
    assert not result.vacuum_grasps
    assert record.succeeded and record.mode == "hand-place", (record.outcome, record.detail)
    assert_safe(record)
    assert [c["kind"] for c in record.plan_calls] == ["over S u U"]


def test_the_oracle_plans_with_the_true_solid_and_load_and_never_senses():
    # The ceiling (cplace.bench.oracle), on the simulator's side of the wall: its model is the
    # first view carved by renderings of the true mesh from all around, and its first plan,
    # made before any weighing, already checks the true load.
    class Shape(TrialObserver):
        def on_start(self, world) -> None:
            self.shape, self.T = world.judge.object_shape, world.judge.object_pose()

    truth = Shape()
    config = dataclasses.replace(trial_config("sugar_box", "wide", 0), method="oracle")
    record, result = run_trial(config, observer=truth)
    model = result.first_model
    points = np.vstack([model.observed, model.unobserved])  # S | U, world frame
    surface = truth.shape.surface_points_world(truth.T)
    assert cKDTree(points).query(surface)[0].max() < model.resolution  # it covers the truth
    T_object_world = np.linalg.inv(truth.T)
    local = points @ T_object_world[:3, :3].T + T_object_world[:3, 3]
    beyond = np.min(
        [np.max(local @ h.equations[:, :3].T + h.equations[:, 3], axis=1)
         for h in map(ConvexHull, truth.shape.parts)],
        axis=0,
    )  # fmt: skip
    assert beyond.max() < 2 * model.resolution  # and holds nothing but it
    assert record.sensing_actions == 0 and record.plan_calls[0]["kind"] == "over S u U"
    assert any("cannot bear" in why for why in record.plan_calls[0]["rejections"])
    assert record.succeeded, (record.outcome, record.detail)
    assert_safe(record)
    assert "oracle" not in PIPELINE_METHODS  # not a pipeline: no judge, no oracle
    with pytest.raises(TypeError, match="judge"):
        OraclePipeline(None, seed=0, judge=None)


def test_the_oracle_has_the_proposed_pipelines_fallbacks_of_a_weighed_load():
    # The bleach bottle (1.13 kg) with the seal's safety factor at 3: no plan bears its true
    # load at the planner's factor, one does at the reduced factor (1.2) the proposed pipeline
    # falls back to once it has weighed the load. A ceiling without that fallback placed fewer
    # bottles than the pipeline. (At the default 1.5 whether the full factor finds a plan
    # depends on the seed and the machine: bleach narrow 2 needed the fallback on one, not on
    # another.)
    import copy

    config = dataclasses.replace(trial_config("bleach_cleanser", "narrow", 2), method="oracle")
    planning = copy.copy(config.pipeline.planning)
    seal = copy.copy(planning.seal)
    seal.safety_factor = 3.0
    planning.seal = seal
    config = dataclasses.replace(
        config, pipeline=dataclasses.replace(config.pipeline, planning=planning)
    )
    with World(config.world) as sim:
        oracle = make_pipeline(config, sim.judge)
        planned, result = oracle.plan_first_view(SimulatedRobot(sim))
    assert [(c.kind, c.status) for c in result.plan_calls] == [
        ("over S u U", "no_solution"), ("over S u U, reduced margin", "solved")
    ]  # fmt: skip
    assert planned.solved and result.sensing_actions == 0


def test_the_first_view_is_planned_on_and_placed_without_a_sensing_action(monkeypatch):
    # The default sensor looks down at 80 degrees: the bottle's shadow is shallow enough for the
    # box around S | U to fit the narrow opening, and the plan over it is executed as it is.
    first_views = []
    original = SimulatedRobot.first_view

    def counted(robot, rgb=False):
        first_views.append(rgb)
        return original(robot, rgb)

    monkeypatch.setattr(SimulatedRobot, "first_view", counted)
    truth = Truth()
    record, result = run_trial(trial_config("mustard_bottle", "narrow", 0), observer=truth)
    # The wall: the target's mask once, at the first view; every later frame without labels,
    # segmented by the pipeline itself, which tracked the bottle on them.
    assert len(first_views) == 1
    assert truth.frame_types == {SensorFrame}
    assert record.execution["tracking_frames"] > 50
    assert result.plan_calls[0].kind == "over S u U"
    assert result.plan_calls[0].status == "solved"
    assert record.sensing_actions == 0
    assert record.mode in ("place", "hoff-place")
    assert record.succeeded, (record.outcome, record.detail)
    assert_safe(record)
    assert truth.judgement.inside


def test_a_hidden_far_side_needs_a_sensing_action_for_the_narrow_opening(monkeypatch):
    # The earlier sensor, in front at 48 degrees: the bottle's far side and its shadow are unknown.
    # With robot_occlusion, each reachable viewpoint is scored again with the robot's body in
    # front: never more U than over S alone (the bound the viewpoint search stops by).
    scored = []
    seen_past_the_robot = Pipeline._seen_past_the_robot

    def recorded(self, run, robot, plan, T_camera_object):
        seen = seen_past_the_robot(self, run, robot, plan, T_camera_object)
        k = robot.camera_intrinsics
        scored.append((seen, cplace.next_best_view_scores(run.model, T_camera_object[None], k)[0]))
        return seen

    monkeypatch.setattr(Pipeline, "_seen_past_the_robot", recorded)
    truth = Truth()
    config = trial_config("mustard_bottle", "narrow", 0, sensor="front-48")
    sensing = dataclasses.replace(config.pipeline.sensing, robot_occlusion=True)
    config = dataclasses.replace(
        config, pipeline=dataclasses.replace(config.pipeline, sensing=sensing)
    )
    record, result = run_trial(config, observer=truth)
    assert len(scored) >= record.sensing_actions
    assert all(0 <= seen <= alone for seen, alone in scored), scored
    # No plan over S | U from the first view: the far side is unknown.
    assert result.plan_calls[0].kind == "over S u U"
    assert result.plan_calls[0].status != "solved"
    assert record.sensing_actions >= 1
    assert record.mode in ("sense-place", "sense-hoff-place")
    assert record.succeeded, (record.outcome, record.detail)
    assert_safe(record)
    assert truth.judgement.inside


def test_an_opening_smaller_than_the_object_is_not_solvable_and_nothing_moves():
    truth = Truth()
    config = trial_config("sugar_box", seed=0, opening_size=[0.03, 0.05])
    record, result = run_trial(config, observer=truth)
    assert record.outcome == "not_solvable"
    assert record.mode is None
    assert record.move_time_s == 0.0
    assert result.executed_plans == []
    np.testing.assert_allclose(truth.end, truth.start, atol=1e-6)
    assert_safe(record)


def test_the_record_is_complete_json_and_the_same_seed_gives_the_same_trial(tmp_path):
    first, _ = run_trial(trial_config("sugar_box", "wide", 0))
    again, _ = run_trial(trial_config("sugar_box", "wide", 0))
    path = first.write_json(tmp_path / "summary.json")
    data = json.loads(path.read_text())
    assert RECORD_KEYS <= set(data)
    assert data["method"] == "proposed" and data["object"] == "sugar_box"
    assert data["opening"] == "wide" and data["seed"] == 0
    assert data["safety_violations"] == len(data["violations"])
    assert {"perception", "planning", "total"} <= set(data["stage_seconds"])
    assert from_dict(TrialConfig, data["config"]) == trial_config("sugar_box", "wide", 0)
    for key in ("outcome", "mode", "sensing_actions", "safety_violations", "move_time_s"):
        assert getattr(again, key) == getattr(first, key), key
    assert [c["status"] for c in again.plan_calls] == [c["status"] for c in first.plan_calls]


def test_the_pipeline_side_of_the_wall_has_no_truth():
    with World(from_dict(WorldConfig, {"camera": {"width": 80, "height": 60}})) as world:
        robot = SimulatedRobot(world)
        public = {name for name in dir(robot) if not name.startswith("_")}
        assert not {"judge", "world", "truth", "object_pose", "config"} & public
        # What it does give: the task as a real cell states it.
        assert robot.table_height == world.table_height
        np.testing.assert_allclose(robot.opening.T_world_opening, world.opening.T_world_opening)
        assert len(robot.environment().boxes) > len(robot.environment(with_opening=False).boxes)
        # Frames: the target's mask in the first view only, before the robot acts; later
        # frames are depth and colour without any segmentation.
        first = robot.first_view()
        assert isinstance(first, FirstView) and first.target_mask.shape == first.depth.shape
        frame = robot.capture()
        assert type(frame) is SensorFrame
        assert not {"labels", "target_mask", "robot_mask"} & set(dir(frame))
        robot.suction(False)
        with pytest.raises(RuntimeError, match="first view only"):
            robot.first_view()
        assert type(robot.capture()) is SensorFrame
    with pytest.raises(TypeError, match="world"):
        SimulatedRobot("not a world")


def test_trial_input_is_checked():
    with pytest.raises(ValueError, match="method"):
        TrialConfig(method="telepathy")
    with pytest.raises(TypeError, match="observer"):
        run_trial(trial_config("sugar_box"), observer=object())
    with pytest.raises(ValueError, match="opening_size"):
        run_trial(trial_config("sugar_box", opening_size=[0.1, 0.05]))
    with pytest.raises(ValueError, match=r"sensing\.max_actions"):
        from_dict(TrialConfig, {"pipeline": {"sensing": {"max_actions": -1}}})


def test_cplace_demo_writes_the_record_and_the_pictures(tmp_path, monkeypatch, capsys):
    from cplace.cli import main

    monkeypatch.setenv("CPLACE_CACHE", str(ROADMAP_CACHE.parent))
    out = tmp_path / "demo"
    args = ["demo", "--object", "sugar_box", "--opening", "wide", "--seed", "0"]
    assert main([*args, "--roadmap-nodes", str(NODES), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    for word in ("outcome", "mode", "planning time", "move time", "sensing actions"):
        assert word in captured.out
    # The progress lines on stderr name each stage, in order.
    stages = [
        "roadmap of the left arm", "roadmap of the right arm", "first view: S ",
        "grasps and placements over S|U", "plan over S u U", "executing ", "execution: ",
        "outcome: ", "writing the record and the pictures", "writing the animation",
    ]  # fmt: skip
    progress = captured.err.splitlines()
    at = [next((i for i, line in enumerate(progress) if stage in line), -1) for stage in stages]
    assert -1 not in at and at[2:] == sorted(at[2:]), captured.err
    said = [line for line in progress if "loaded from the cache" in line or "grown in" in line]
    assert len(said) == 2, captured.err  # one word per arm's roadmap: loaded, or grown
    summary = json.loads((out / "summary.json").read_text())
    assert RECORD_KEYS <= set(summary)
    for name in ("first_view.png", "grasps.png", "plan.png", "final.png", "execution.gif"):
        assert (out / name).stat().st_size > 1000, name
    from PIL import Image

    with Image.open(out / "execution.gif") as gif:
        assert gif.n_frames > 5


@pytest.mark.parametrize("method", ["baseline", "handoff"])
def test_the_baselines_pick_without_the_task_then_take_four_views_about_world_z(method):
    config = from_dict(TrialConfig, {**to_plain(trial_config("sugar_box", "wide", 0)),
                                     "method": method})  # fmt: skip
    record, result = run_trial(config)
    assert record.method == method
    # The pick is planned with no placement in view; then the four views, then one plan over S
    # (and the re-plans of execution when tracking sees the object off the plan's pose).
    kinds = [c["kind"] for c in record.plan_calls]
    assert kinds[0] == "pick" and "from the hand" in kinds
    after = kinds[kinds.index("from the hand") + 1 :]
    assert set(after) <= {"re-plan"}, kinds
    assert kinds.count("to a viewpoint") == 4
    assert record.sensing_actions == len(result.views) <= 4
    turns = [pose_error(a, b)[1] for a, b in itertools.pairwise(result.views)]
    np.testing.assert_allclose(turns, np.pi / 2, atol=1e-6)
    positions = np.array([T[:3, 3] for T in result.views])
    np.testing.assert_allclose(positions, positions[:1].repeat(len(positions), axis=0))
    if method == "baseline":
        executed = [a for plan, done in result.executed_plans for a in plan.actions[:done]]
        assert "handoff" not in [a.type for a in executed]
    # No plan over S | U, ever: the baselines take what they saw for the whole object.
    assert "over S u U" not in kinds


def test_a_method_is_a_checked_description_and_the_paper_has_three():
    from cplace.pipeline import BASELINE, METHODS, PROPOSED, Method, Pipeline

    assert sorted(METHODS) == ["baseline", "handoff", "proposed"]
    assert PROPOSED.conservative and not BASELINE.conservative
    assert (BASELINE.pick, BASELINE.views, BASELINE.handoffs) == ("task-agnostic", "turns", False)
    assert Pipeline(method=METHODS["handoff"]).name == "handoff"
    # A new combination runs on the same loop (the paper's belief with its baselines' views).
    custom = Method("proposed-turns", views="turns", turns=2)
    assert Pipeline(method=custom).method.conservative
    for kwargs, name in (
        ({"belief": "U"}, "belief"),
        ({"pick": "random"}, "pick"),
        ({"views": "all"}, "views"),
        ({"handoffs": 1}, "handoffs"),
        ({"turns": 0}, "turns"),
    ):
        with pytest.raises(ValueError, match=name):
            Method("m", **kwargs)
    with pytest.raises(TypeError, match="method"):
        Pipeline(method="proposed")
