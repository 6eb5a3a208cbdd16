"""Placement tasks beyond the opening: a region of the table top, a slot between two walls, and a
turn of the object relative to its initial pose (the flip). The candidates meet the task, the
judge holds the final pose to it, and the command line states it."""

import numpy as np
import pytest

from cplace import ObjectModel, OrientationConstraint, PlacementGenerator, PlacementTask
from cplace.cli import build_parser
from cplace.config import from_dict
from cplace.sim import SimulatedRobot, TaskConfig, World, WorldConfig
from cplace.sim.scene import task_region


def flip_world(obj="cracker_box", seed=0, face=None, region="table", turn="upside_down", **task):
    scene = {} if face is None else {"resting_face_normal": list(face)}
    return World(
        from_dict(
            WorldConfig,
            {
                "seed": seed,
                "object": {"name": obj},
                "scene": scene,
                "task": {"region": region, "turn": turn, **task},
            },
        )
    )


def box_corners(box) -> np.ndarray:
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    local = signs * 0.5 * np.asarray(box.extents)
    T = np.asarray(box.pose)
    return local @ T[:3, :3].T + T[:3, 3]


@pytest.mark.parametrize(
    ("obj", "seed", "face"),
    [("cracker_box", 0, None), ("cracker_box", 1, (0, -1, 0)), ("sugar_box", 2, (0, 0, -1))],
)
def test_flip_candidates_are_upside_down_and_inside_the_region(obj, seed, face):
    with flip_world(obj, seed, face) as world:
        robot = SimulatedRobot(world)
        frame = robot.first_view()
        model = ObjectModel.from_view(
            frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera,
            robot.table_height,
        )  # fmt: skip
        R_initial = np.asarray(model.T_world_object)[:3, :3]
        constraint = robot.task_config.orientation(R_initial)
        task = robot.task.with_orientation(constraint)
        up_then = R_initial.T @ np.array([0.0, 0.0, 1.0])  # the object's up, in its frame
        for conservative in (True, False):
            placements = PlacementGenerator().generate(model, task, conservative)
            assert placements, "the region is large enough for every face"
            for p in placements:
                T = np.asarray(p.T_world_object)
                # What was up points down, within the task's tolerance.
                down = T[:3, :3] @ up_then
                assert np.degrees(np.arccos(np.clip(-down[2], -1, 1))) <= 15.0 + 1e-6
                assert constraint.satisfied(T[:3, :3])
                # The estimate's box, moved there, lies in the region and rests on the table.
                for box in (model.enclosing_box(conservative, "object"),
                            model.upright_box(conservative, "object")):  # fmt: skip
                    corners = box_corners(box) @ T[:3, :3].T + T[:3, 3]
                    if task.contains(corners, 1e-6).all():
                        assert corners[:, 2].min() == pytest.approx(robot.table_height, abs=1e-6)
                        break
                else:
                    pytest.fail("no box of the estimate fits the region at a candidate")
        # Without the turn the same region admits the unturned poses too.
        assert len(PlacementGenerator().generate(model, robot.task, True)) > len(
            PlacementGenerator().generate(model, task, True)
        )


def settle_at(world, T_world_object):
    world.judge.reset_insertion()
    world.scene.set_object_pose(T_world_object)
    world.step(240)
    return world.judge.judge_placement()


def test_the_judge_rejects_a_final_pose_that_is_not_flipped():
    with flip_world("sugar_box", 0, (0, 0, -1)) as world:  # standing on its end
        T0 = world.judge.object_pose()
        centre = world.task.T_world_region[:3, 3]
        lowest = world.judge.object_shape.hull_points_world(T0)[:, 2].min()
        # The same orientation, moved into the region: inside, but not flipped.
        T = T0.copy()
        T[:2, 3] = centre[:2]
        T[2, 3] += world.table_height - lowest + 0.001
        unflipped = settle_at(world, T)
        assert unflipped.inside
        assert unflipped.outcome == "placement_failure"
        assert np.degrees(unflipped.orientation_error) == pytest.approx(180.0, abs=5.0)
        # A half turn about world x: upside down, inside.
        half = np.diag([1.0, -1.0, -1.0])
        T = np.eye(4)
        T[:3, :3] = half @ T0[:3, :3]
        T[:3, 3] = (*centre[:2], 0.0)
        T[2, 3] = world.table_height - world.judge.object_shape.hull_points_world(T)[:, 2].min()
        T[2, 3] += 0.001
        flipped = settle_at(world, T)
        assert flipped.outcome == "success", flipped
        assert np.degrees(flipped.orientation_error) < 5.0
        # Flipped but off the region: a placement failure again.
        T[0, 3] += world.task.region_size[0]
        assert settle_at(world, T).outcome == "placement_failure"


def test_a_slot_has_walls_the_planner_and_the_simulator_share():
    with flip_world("sugar_box", 0, region="slot", turn="none") as world:
        names = {b.name for b in world.scene.environment.boxes}
        assert {"slot_wall_nx", "slot_wall_px"} <= names
        assert "slot_walls" in world.scene.bodies
        robot_env = {b.name for b in SimulatedRobot(world).environment().boxes}
        assert {"slot_wall_nx", "slot_wall_px"} <= robot_env
        a, _, c = sorted(world.judge.object_shape.canonical_dimensions)
        sx, _, height = world.task.region_size
        assert sx == pytest.approx(a + 0.02) and height == pytest.approx(c + 0.02)
        # The walls stand just outside the footprint: its centre line is free between them.
        T = world.task.T_world_region
        inside = T[:3, 3] + np.array([0.0, 0.0, 0.5 * height])
        assert world.task.contains(inside[None])[0]
        assert not world.task.contains((inside + T[:3, 0] * (0.5 * sx + 0.01))[None])[0]


def test_task_configuration_is_checked_and_named():
    with pytest.raises(ValueError, match=r"task\.region"):
        TaskConfig(region="shelf")
    with pytest.raises(ValueError, match=r"task\.turn"):
        TaskConfig(turn="sideways")
    with pytest.raises(ValueError, match=r"task\.size"):
        TaskConfig(region="table", size=(0.2, -0.1))
    with pytest.raises(ValueError, match="not for the opening"):
        TaskConfig(size=(0.2, 0.2))
    assert TaskConfig().name == "opening" and TaskConfig().orientation(np.eye(3)) is None
    assert TaskConfig(region="table", turn="upside_down").name == "table-upside_down"
    # A quarter turn about the normal is exact: the same up, the yaw turned by 90 degrees.
    c = TaskConfig(region="table", turn="quarter_turn", tolerance_deg=2.0).orientation(np.eye(3))
    Rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert c.satisfied(Rz) and not c.satisfied(np.eye(3)) and not c.free_yaw
    with pytest.raises(ValueError, match="R_world_object_initial"):
        OrientationConstraint.relative(np.ones((3, 3)), np.eye(3))
    with pytest.raises(ValueError, match="T_world_region"):
        PlacementTask.on_table(np.ones((4, 4)), (0.2, 0.2))
    with pytest.raises(ValueError, match="the region must lie on the table"):
        task_region(
            TaskConfig(region="table", center=(0.95, 0.0)),
            WorldConfig().scene,
            (0.06, 0.158, 0.21),
        )


def test_the_command_line_states_the_flip_and_the_hidden_handle():
    from cplace.cli import UsageError, _world_config

    args = build_parser().parse_args(["demo", "--task", "flip", "--object", "sugar_box"])
    config = _world_config(args)
    assert (config.task.region, config.task.turn) == ("table", "upside_down")
    # On its side: the middle extent (8.9 cm of 3.8 x 8.9 x 17.5) up.
    assert np.abs(config.scene.resting_face_normal).tolist() == [0.0, 1.0, 0.0]
    args = build_parser().parse_args(["demo", "--object", "mug"])
    config = _world_config(args)
    assert config.scene.resting_face_normal == (0.0, 0.0, -1.0)
    # The handle (+x of the mug) points away from the sensor, horizontally.
    yaw = np.radians(config.scene.initial_yaw_deg)
    away = np.asarray(config.scene.initial_xy) - np.asarray(config.camera.position[:2])
    assert np.dot([np.cos(yaw), np.sin(yaw)], away / np.linalg.norm(away)) == pytest.approx(1.0)
    with pytest.raises(UsageError, match="--resting-face"):
        _world_config(build_parser().parse_args(["demo", "--resting-face", "0,0"]))


@pytest.mark.parametrize(
    ("obj", "seed"), [("mug", 0), ("mug", 1), ("mug_no_handle", 0), ("mug_no_handle", 1)]
)
def test_a_mug_whose_handle_is_hidden_is_touched_by_no_link_but_the_active_gripper(obj, seed):
    """The demonstration's scene (the handle turned away from the sensor; the mug without one
    stands the same way): whatever the outcome, no robot link but the active gripper's touches
    the mug, and nothing touches the cell or the other arm; the true surface the first view
    missed (the handle) lies in S | U. (Five seeds of each: benchmarks/task_demos.py.)"""
    from test_pipeline import NODES, ROADMAP_CACHE

    from cplace.bench import TrialConfig, run_trial
    from cplace.bench.demo import Recorder
    from cplace.bench.pictures import hidden_truth
    from cplace.cli import _world_config
    from cplace.config import to_dict

    args = build_parser().parse_args(["demo", "--object", obj, "--seed", str(seed)])
    data = to_dict(TrialConfig())
    data["world"] = to_dict(_world_config(args))
    data["pipeline"]["planning"].update(roadmap_nodes=NODES, cache_dir=str(ROADMAP_CACHE))
    config = from_dict(TrialConfig, data)
    recorder = Recorder(animate=False)
    record, result = run_trial(config, observer=recorder)
    assert record.violations == [], record.violations
    hidden, covered = hidden_truth(
        result.first_frame, result.first_model, recorder.truth_points,
        config.pipeline.perception.resolution,
    )  # fmt: skip
    assert hidden.sum() > 0.3 * len(hidden)  # the back of the mug, and its handle
    assert covered.sum() >= 0.95 * hidden.sum()


@pytest.mark.parametrize("task", ["slot", "flip"])
def test_the_scene_command_outlines_a_task_region_on_the_table(task, tmp_path, capsys):
    from PIL import Image

    from cplace.cli import main

    out = tmp_path / "scene.png"
    args = ["scene", "--task", task, "--object", "sugar_box", "--width", "160", "--height", "120"]
    assert main([*args, "--out", str(out)]) == 0
    picture = np.asarray(Image.open(out))
    assert np.any(np.all(picture == (255, 0, 255), axis=-1))  # the region's outline
    text = capsys.readouterr().out
    assert {"slot": "task: slot, slot region 58 x 195 mm, walls 195 mm",
            "flip": "task: table-upside_down, table region 295 x 295 mm"}[task] in text  # fmt: skip


def test_before_a_run_ends_without_a_plan_over_s_the_grasps_are_sampled_densely():
    """The mug without a handle at seed 0, seen from its far side: the default vacuum grasps on
    S give no reachable pick, and "no plan over S" would call the task unsolvable. With
    GraspConfig.dense_sampling the pipeline samples four times as densely first, plans over
    S | U and over S again, and places the mug; with it off the run ends after two plans."""
    from test_pipeline import NODES, ROADMAP_CACHE

    from cplace.bench import TrialConfig, run_trial
    from cplace.cli import _world_config
    from cplace.config import to_dict
    from cplace.pipeline import GraspConfig

    for bad in (0, 2.0, True, 65, 10**12):
        with pytest.raises(ValueError, match=r"grasps\.dense_sampling: expected an integer in"):
            GraspConfig(dense_sampling=bad)
    args = build_parser().parse_args(["demo", "--object", "mug_no_handle", "--seed", "0"])
    data = to_dict(TrialConfig())
    data["world"] = to_dict(_world_config(args))
    data["pipeline"]["planning"].update(roadmap_nodes=NODES, cache_dir=str(ROADMAP_CACHE))
    records = {}
    for density in (1, 4):
        data["pipeline"]["grasps"]["dense_sampling"] = density
        records[density], _ = run_trial(from_dict(TrialConfig, data))
    calls = [(c["kind"], c["status"]) for c in records[1].plan_calls]
    assert calls == [("over S u U", "not_solvable"), ("over S", "no_solution")]
    assert (records[1].outcome, records[1].detail) == ("no_solution", "no plan over S")
    dense = records[4].plan_calls
    assert [c["kind"] for c in dense[:4]] == [
        "over S u U", "over S", "over S u U, dense grasps", "over S, dense grasps"
    ]  # fmt: skip
    assert [c["status"] for c in dense[:2]] == ["not_solvable", "no_solution"]
    assert dense[3]["status"] == "solved"
    assert records[4].outcome in ("success", "marginal_success"), records[4].detail
    assert records[4].violations == []
