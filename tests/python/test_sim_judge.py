"""The outcome judge: straight down through the opening is a success, against the rim is not;
safety violations are recorded."""

import numpy as np
import pytest

from cplace.config import from_dict
from cplace.sim import World, WorldConfig


def make_world(opening="narrow"):
    return World(
        from_dict(
            WorldConfig,
            {
                "object": {"name": "sugar_box"},
                "scene": {
                    "opening": opening,
                    "resting_face_normal": [0, 0, -1],
                    "initial_yaw_deg": 0.0,
                    "initial_xy": [0.45, 0.33],
                },
                "camera": {"width": 80, "height": 60, "noise": {"enabled": False}},
            },
        )
    )


def teleport_down(world, offset_xy, yaw=0.0):
    """Moves the object kinematically straight down over the opening, 2 mm a step, until it is
    1 cm above the receptacle's floor or blocked, then lets it go."""
    opening = world.opening
    T = opening.T_world_opening.copy()
    c, s = np.cos(yaw), np.sin(yaw)
    T[:3, :3] = T[:3, :3] @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    T[:2, 3] += offset_xy
    half_height = 0.5 * world.judge.object_shape.extents[2]
    start, stop = (
        opening.T_world_opening[2, 3] + half_height + 0.01,
        opening.T_world_opening[2, 3] - opening.depth + half_height + 0.01,
    )
    world.judge.reset_insertion()
    for z in np.arange(start, stop, -0.002):
        T[2, 3] = z
        world.scene.set_object_pose(T)  # the simulator's hand of god: this is a test of the judge
        world.step()
    world.step(240)
    return world.judge.judge_placement()


def test_straight_down_through_the_opening_is_a_success():
    with make_world("narrow") as world:
        # Narrow opening (a + 2 cm) x (b + 2 cm): the sugar box standing on its c axis, the
        # 38 mm side along the opening's 58 mm width.
        judgement = teleport_down(world, (0.0, 0.0), yaw=np.pi / 2)
        assert judgement.outcome == "success", judgement
        assert judgement.inside and not judgement.touched_rim and not judgement.touched_walls


def test_pushing_against_the_rim_is_not_a_success():
    with make_world("narrow") as world:
        judgement = teleport_down(world, (0.0, 0.04), yaw=np.pi / 2)
        assert judgement.outcome != "success"
        assert judgement.touched_rim


def test_the_wrong_orientation_does_not_fit():
    with make_world("narrow") as world:
        # Turned by 90 degrees the 89 mm side meets the 58 mm width: stopped on the rim.
        judgement = teleport_down(world, (0.0, 0.0), yaw=0.0)
        assert judgement.outcome == "placement_failure"
        assert not judgement.inside and judgement.touched_rim


def test_resting_on_the_table_is_a_placement_failure_and_arm_contact_a_violation():
    with make_world("wide") as world:
        assert world.judge.judge_placement().outcome == "placement_failure"
        assert world.judge.violations == ()
        # Drive the left tool down into the table: a robot-environment violation.
        T = np.eye(4)
        T[:3, :3] = np.diag([1.0, -1.0, -1.0])
        T[:3, 3] = (0.7, 0.2, world.table_height + 0.05)
        world.move_to("left", world.solve_ik("left", T))
        T[2, 3] = world.table_height - 0.02
        world.execute("left", world.cartesian_path("left", T))
        kinds = {v.kind for v in world.judge.violations}
        assert "robot_environment" in kinds
        violation = next(v for v in world.judge.violations if v.kind == "robot_environment")
        assert violation.link.startswith("left_") and violation.count >= 1
        assert violation.first_time > 0


def test_opening_is_what_the_pipeline_is_told():
    with make_world("wide") as world:
        opening = world.opening
        a, _, c = world.judge.object_shape.canonical_dimensions
        assert (opening.size[1], opening.size[0]) == pytest.approx((a + 0.02, c + 0.02))
        assert opening.depth >= c
        assert opening.T_world_opening[2, 3] == pytest.approx(world.table_height)
