"""`cplace scene`: the picture and the facts it prints; the world's configuration checks; the
simulated cell is the robot's."""

import numpy as np
import pybullet as pb
import pytest
from PIL import Image

from cplace.cli import main
from cplace.config import from_dict
from cplace.sim import SimulatedRobot, World, WorldConfig
from cplace.sim.physics import pose_matrix


def test_scene_command_writes_rgb_and_depth_side_by_side(tmp_path, capsys):
    out = tmp_path / "scene.png"
    args = [
        "scene",
        "--object",
        "mustard_bottle",
        "--opening",
        "narrow",
        "--seed",
        "2",
        "--width",
        "160",
        "--height",
        "120",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    picture = np.asarray(Image.open(out))
    assert picture.shape == (120, 320, 3)
    assert np.any(np.all(picture == (255, 0, 255), axis=-1))  # the opening's outline
    text = capsys.readouterr().out
    assert "mustard_bottle (50 x 85 x 175 mm, 603 g)" in text
    assert "admits 2 of 6 approach directions" in text


def test_same_seed_same_scene_other_seed_other_scene():
    config = {"camera": {"width": 64, "height": 48}, "object": {"name": "sugar_box"}}

    def initial(seed):
        with World(from_dict(WorldConfig, {**config, "seed": seed})) as world:
            return world.judge.object_pose(), world.capture(rgb=False).depth

    (T1, d1), (T2, d2), (T3, _) = initial(4), initial(4), initial(5)
    assert np.array_equal(T1, T2) and np.array_equal(d1, d2)
    assert not np.allclose(T1, T3)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"object": {"name": "teapot"}}, "name: expected one of"),
        ({"object": {"mesh": "/nonexistent.obj"}}, "object.size: required"),
        ({"scene": {"opening_yaw_deg": 45.0}}, "opening_yaw_deg"),
        ({"scene": {"opening_center": [0.1, 0.0]}}, "opening_center"),
        ({"scene": {"backdrop_x": 0.0}}, "backdrop_x"),
        ({"speed_scale": 2.0}, "speed_scale"),
        ({"time_step": 0.0}, "time_step"),
        ({"seed": -1}, "seed: expected a non-negative integer"),
        ({"corner_angle_deg": 0.0}, "corner_angle_deg"),
    ],
)
def test_bad_configuration_is_rejected(data, match):
    with pytest.raises(ValueError, match=match):
        World(from_dict(WorldConfig, {"camera": {"width": 32, "height": 24}, **data}))


def _body_of(box_name: str) -> str:
    """The simulator's body that holds the robot's box of this name."""
    if box_name.startswith("table_"):
        return "table"
    if box_name == "receptacle_floor":
        return "receptacle_floor"
    if box_name.startswith("receptacle_"):
        return "receptacle_walls"
    assert box_name.startswith("wall_"), box_name
    return "backdrop"


def _box_corners(box) -> np.ndarray:
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    return (0.5 * signs * np.asarray(box.size)) @ box.pose[:3, :3].T + box.pose[:3, 3]


@pytest.mark.parametrize(
    "scene",
    [
        {"opening": "wide"},
        {"opening": "narrow"},
        {"opening": "wide", "opening_yaw_deg": 90.0, "opening_center": [0.6, 0.1]},
    ],
)
def test_the_simulated_cell_is_the_robots_environment(scene):
    config = from_dict(WorldConfig, {"camera": {"width": 32, "height": 24}, "scene": scene})
    with World(config) as world:
        boxes = SimulatedRobot(world).environment().boxes
        bodies = world.scene.bodies
        client = world.physics.client
        assert {_body_of(b.name) for b in boxes} == set(bodies) - {"floor"}
        for name, body in bodies.items():
            if name == "floor":
                continue
            members = [b for b in boxes if _body_of(b.name) == name]
            corners = np.vstack([_box_corners(b) for b in members])
            lower, upper = pb.getAABB(body, physicsClientId=client)
            assert lower == pytest.approx(corners.min(axis=0), abs=1e-12), name
            assert upper == pytest.approx(corners.max(axis=0), abs=1e-12), name
            # Box by box: each of the robot's boxes is one box of the body, at its pose.
            children = pb.getCollisionShapeData(body, -1, physicsClientId=client)
            assert len(children) == len(members), name
            for box in members:
                assert any(
                    np.allclose(child[3], box.size, atol=1e-12)
                    and np.allclose(pose_matrix(child[5], child[6]), box.pose, atol=1e-12)
                    for child in children
                ), box.name
