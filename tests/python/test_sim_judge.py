"""The outcome judge: straight down through the opening and released low is a success, against
the rim is not; contacts are recorded with the phase they happened in (lowering, fall, settle),
and the release and fall heights are measured; safety violations are recorded."""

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
                # Scripted carries with an exact grasp: the judge's phases, not the bellows'
                # sag, decide what touches what.
                "vacuum": {"compliance": "rigid"},
            },
        )
    )


def teleport_down(world, offset_xy, yaw=0.0):
    """Moves the object kinematically straight down over the opening, 2 mm a step, until it is
    1 cm above the receptacle's floor or blocked, then lets it go. Nothing holds it: the judge
    sees no lowering phase, only contacts of an object at rest (`settle`)."""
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


def turned(yaw=0.0, tilt=0.0):
    """The vacuum tool pointing down, turned by `yaw` about world Z and tilted by `tilt` about
    world X."""
    cy, sy, ct, st = np.cos(yaw), np.sin(yaw), np.cos(tilt), np.sin(tilt)
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Rx = np.array([[1, 0, 0], [0, ct, -st], [0, st, ct]])
    return Rx @ Rz @ np.diag([1.0, -1.0, -1.0])


def move_tool(world, T, straight=True):
    """The left tool to `T`: along a straight line, or by a joint motion (in free space)."""
    if straight:
        world.execute("left", world.cartesian_path("left", T, step=0.005))
    else:
        q = world.solve_ik("left", T, world.joint_positions("left"))
        assert q is not None, "no IK"
        world.move_to("left", q)


def carry_down(world, offset_xy, yaw, release_above_floor, tilt=0.0):
    """The robot's way: the vacuum picks the standing sugar box from its top, carries it over
    the opening (turned by `yaw`, shifted by `offset_xy`, tilted by `tilt`), lowers it straight
    down until its bottom would be `release_above_floor` above the receptacle's floor, and
    releases it there. Returns the judgement once it has come to rest."""
    # The right arm stretched out to its side: the left elbow passes where it stood.
    world.move_to("right", np.array([-1.57, 0.3, 0.0, -1.5, 0.0, 1.8, 0.785]))
    height = world.judge.object_shape.extents[2]
    top = world.judge.object_pose()[:3, 3] + np.array([0.0, 0.0, 0.5 * height])
    T = np.eye(4)
    T[:3, :3] = turned()
    T[:3, 3] = top + np.array([0.0, 0.0, 0.03])
    move_tool(world, T, straight=False)
    T[2, 3] = top[2] + 0.001
    move_tool(world, T)
    assert world.suction(True), "the cup did not seal"
    T[2, 3] += 0.25
    move_tool(world, T)
    opening = world.opening
    T[:3, :3] = turned(yaw, tilt)
    T[:2, 3] = opening.T_world_opening[:2, 3] + offset_xy
    T[2, 3] = world.table_height + height + 0.03
    move_tool(world, T)
    floor = opening.T_world_opening[2, 3] - opening.depth
    T[2, 3] = floor + release_above_floor + height
    move_tool(world, T)
    world.suction(False)
    world.step(480)
    return world.judge.judge_placement()


def phases_of(judgement, boundary):
    return {c.phase for c in judgement.contacts if c.boundary == boundary}


def test_straight_down_through_the_opening_released_low_is_a_success():
    with make_world("narrow") as world:
        # Narrow opening (a + 2 cm) x (b + 2 cm): the sugar box standing on its c axis, the
        # 38 mm side along the opening's 58 mm width.
        judgement = carry_down(world, (0.0, 0.0), yaw=np.pi / 2, release_above_floor=0.01)
        assert judgement.outcome == judgement.paper_outcome == "success", judgement
        assert judgement.inside and not judgement.touched()
        assert phases_of(judgement, "rim") == phases_of(judgement, "walls") == set()
        assert phases_of(judgement, "floor") >= {"settle"}
        # Released about 1 cm above the floor (the tool's tracking error aside), it fell that far.
        assert judgement.release_height == pytest.approx(0.01, abs=0.006)
        assert judgement.fall_height == pytest.approx(judgement.release_height, abs=0.004)
        assert world.judge.violations == ()


def test_pushed_against_the_rim_records_a_rim_contact_while_lowered():
    with make_world("narrow") as world:
        judgement = carry_down(world, (0.0, 0.03), yaw=np.pi / 2, release_above_floor=0.01)
        assert "lowering" in phases_of(judgement, "rim"), judgement
        assert judgement.outcome != "success" and judgement.paper_outcome != "success"


def test_released_high_above_a_tight_opening_it_tips_and_grazes_in_the_fall():
    with make_world("narrow") as world:
        # Tilted by 8 degrees and let go with its bottom 3 cm above the table top: it goes in,
        # tips on the way down and meets a wall or the rim while it falls.
        depth = world.opening.depth
        judgement = carry_down(
            world, (0.0, 0.0), yaw=np.pi / 2, release_above_floor=depth + 0.03,
            tilt=np.radians(8.0),
        )  # fmt: skip
        assert not phases_of(judgement, "rim") & {"lowering"}
        assert phases_of(judgement, "rim") | phases_of(judgement, "walls") >= {"fall"}, judgement
        assert judgement.release_height == pytest.approx(depth + 0.03, abs=0.01)
        if judgement.inside:  # grazed in the fall: the strict S is marginal, the paper's is not
            assert (judgement.outcome, judgement.paper_outcome) == ("marginal_success", "success")


def test_an_object_moved_by_no_gripper_is_never_lowered():
    with make_world("narrow") as world:
        # Pushed through the rim by the simulator itself: every contact is one of an object at
        # rest, and with no release there is no release height.
        judgement = teleport_down(world, (0.0, 0.04), yaw=np.pi / 2)
        assert phases_of(judgement, "rim") == {"settle"}
        assert judgement.release_height is None and judgement.fall_height is None


def test_the_wrong_orientation_does_not_fit():
    with make_world("narrow") as world:
        # Turned by 90 degrees the 89 mm side meets the 58 mm width: stopped on the rim.
        judgement = teleport_down(world, (0.0, 0.0), yaw=0.0)
        assert judgement.outcome == "placement_failure"
        assert not judgement.inside and phases_of(judgement, "rim")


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
