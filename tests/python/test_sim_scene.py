"""`cplace scene`: the picture and the facts it prints; the world's configuration checks."""

import numpy as np
import pytest
from PIL import Image

from cplace.cli import main
from cplace.config import from_dict
from cplace.sim import World, WorldConfig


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
        ({"speed_scale": 2.0}, "speed_scale"),
    ],
)
def test_bad_configuration_is_rejected(data, match):
    with pytest.raises(ValueError, match=match):
        World(from_dict(WorldConfig, {"camera": {"width": 32, "height": 24}, **data}))
