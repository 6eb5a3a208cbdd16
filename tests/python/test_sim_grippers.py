"""Grippers in physics, scripted: the vacuum lifts the cracker box from its top face and holds it
through a motion, the fingers lift the sugar box, a too-heavy object drops from the vacuum."""

import numpy as np
import pybullet as pb
import pytest

import cplace
from cplace.config import from_dict
from cplace.pipeline import pose_error
from cplace.sim import World, WorldConfig

DOWN = np.diag([1.0, -1.0, -1.0])  # tool z pointing down
# The hand closes across the sugar box's 38 mm side: its y (closing) axis along world x.
ACROSS = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def upright(name, xy, mass=None, scene=None, **extra):
    return from_dict(
        WorldConfig,
        {
            "object": {"name": name, "mass": mass},
            "scene": {
                "resting_face_normal": [0, 0, -1],
                "initial_yaw_deg": 0.0,
                "initial_xy": xy,
                **(scene or {}),
            },
            "camera": {"width": 80, "height": 60, "noise": {"enabled": False}},
            **extra,
        },
    )


def rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def pose(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def vacuum_pick(world, height):
    T0 = world.judge.object_pose()
    top = T0[:3, 3] + np.array([0.0, 0.0, 0.5 * height])
    world.move_to("left", world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.10]))))
    world.execute("left", world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.002]))))
    attached = world.suction(True)
    world.execute("left", world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.15]))))
    return T0, top, attached


def test_vacuum_lifts_the_cracker_box_from_its_top_face_and_holds_it_through_a_motion():
    with World(upright("cracker_box", [0.47, 0.33])) as world:
        T0, top, attached = vacuum_pick(world, 0.21)
        assert attached
        T_tool_object = np.linalg.inv(world.tool_pose("left")) @ world.judge.object_pose()
        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0.05, -0.12, 0.15])))
        )
        T1 = world.judge.object_pose()
        assert world.vacuum_holding and world.vacuum_drops == 0
        assert T1[2, 3] - T0[2, 3] > 0.14  # lifted
        assert np.linalg.norm(T1[:2, 3] - T0[:2, 3]) > 0.12  # and carried
        moved = np.linalg.inv(world.tool_pose("left")) @ T1
        assert np.linalg.norm(moved[:3, 3] - T_tool_object[:3, 3]) < 0.003  # rigidly
        assert world.judge.violations == ()
        assert world.move_time > 0 and world.move_time <= world.time
        # Off, the box falls back to the table.
        world.suction(False)
        world.step(240)
        assert world.judge.object_pose()[2, 3] < T1[2, 3] - 0.1


@pytest.mark.parametrize("compliance", ["bellows", "rigid"])
def test_the_bellows_let_a_heavy_box_held_off_centre_tilt_and_a_rigid_seal_does_not(compliance):
    # 0.8 kg held 5 cm from the top face's centre: 0.39 N m about the cup, then a fast carry.
    config = upright("cracker_box", [0.47, 0.33], mass=0.8, vacuum={"compliance": compliance})
    with World(config) as world:
        top = world.judge.object_pose()[:3, 3] + np.array([0.0, 0.05, 0.105])
        world.move_to("left", world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.10]))))
        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.002])))
        )
        assert world.suction(True)
        T_sealed = np.linalg.inv(world.tool_pose("left")) @ world.judge.object_pose()
        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.15])))
        )
        tilts = []

        def tilt(_frame):
            T = np.linalg.inv(world.tool_pose("left")) @ world.judge.object_pose()
            R = T_sealed[:3, :3].T @ T[:3, :3]
            tilts.append(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))))

        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0.25, -0.1, 0.15]))),
            on_frame=tilt,
        )  # fmt: skip
        assert world.vacuum_holding and tilts
        if compliance == "bellows":
            # The weight's moment bends the bellows (about 5 degrees at 4 N m per radian).
            assert max(tilts) > 3.0 and tilts[-1] > 2.5, tilts
        else:
            assert max(tilts) < 0.5, tilts


@pytest.mark.parametrize("name, height", [("cracker_box", 0.21), ("sugar_box", 0.175)])
def test_a_slip_during_a_carry_moves_the_object_in_the_cup_and_keeps_it_moving(name, height):
    # A slip of 12 mm along the cup's face and 6 degrees about its axis in the middle of a fast
    # carry: the object is moved in the cup and keeps the arm's motion (it is not stopped dead,
    # which would make the seal jerk it to the arm's speed in one step), and the seal holds.
    with World(upright(name, [0.47, 0.33])) as world:
        body = world.scene.truth.body
        top = world.judge.object_pose()[:3, 3] + np.array([0.0, 0.0, 0.5 * height])
        world.move_to("left", world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.10]))))
        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.002])))
        )
        assert world.suction(True)
        lift = world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.15])))
        world.move_to("left", lift)
        before = np.linalg.inv(world.tool_pose("left")) @ world.judge.object_pose()
        far = world.solve_ik("left", pose(DOWN, top + np.array([0.05, -0.3, 0.10])))
        speeds = []

        def slip(_frame):
            if speeds:
                return
            v_before = np.asarray(world.physics(pb.getBaseVelocity, body)[0])
            if np.linalg.norm(v_before) < 0.1:
                return  # not yet at speed
            world.disturb_held_object(pose(rot_z(np.radians(6.0)), [0.012, 0.0, 0.0]))
            speeds.append((v_before, np.asarray(world.physics(pb.getBaseVelocity, body)[0])))

        world.execute("left", np.linspace(lift, far, 50), on_frame=slip, speed_scale=1.0)
        assert speeds, "the carry never reached 0.1 m/s"
        v_before, v_after = speeds[0]
        assert np.linalg.norm(v_after - v_before) < 0.2 * np.linalg.norm(v_before)
        assert world.vacuum_holding and world.vacuum_drops == 0
        after = np.linalg.inv(world.tool_pose("left")) @ world.judge.object_pose()
        # Moved in the cup by about the slip (the bellows swing by a few millimetres besides).
        slid = np.linalg.norm(after[:2, 3] - before[:2, 3])
        assert 0.008 < slid < 0.02, slid


def test_a_too_heavy_object_drops_from_the_vacuum():
    # 5 kg pulls 49 N on a seal that holds 30 N.
    with World(upright("cracker_box", [0.47, 0.33], mass=5.0)) as world:
        T0, _, attached = vacuum_pick(world, 0.21)
        assert attached  # the seal formed, but could not hold
        assert not world.vacuum_holding and world.vacuum_drops >= 1
        assert world.judge.object_pose()[2, 3] == pytest.approx(T0[2, 3], abs=0.01)


def test_vacuum_does_not_attach_at_a_steep_angle_or_without_contact():
    with World(upright("cracker_box", [0.47, 0.33])) as world:
        T0 = world.judge.object_pose()
        top = T0[:3, 3] + np.array([0.0, 0.0, 0.105])
        world.move_to("left", world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.05]))))
        assert not world.suction(True)  # 5 cm above the box: nothing to seal on
        world.suction(False)
        c, s = np.cos(np.radians(40)), np.sin(np.radians(40))
        tilted = DOWN @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
        world.move_to("left", world.solve_ik("left", pose(tilted, top + np.array([0, 0, 0.03]))))
        world.execute(
            "left", world.cartesian_path("left", pose(tilted, top + np.array([0, 0, 0.004])))
        )
        assert not world.suction(True)
    with pytest.raises(TypeError, match="on"):
        World.suction(world, 1)


def test_fingers_lift_the_sugar_box():
    with World(upright("sugar_box", [0.45, -0.2])) as world:
        T0 = world.judge.object_pose()
        grasp = pose(ACROSS, T0[:3, 3] + np.array([0, 0, 0.0875 - 0.03]))
        assert world.open_fingers() == pytest.approx(0.08, abs=1e-3)
        world.move_to("right", world.solve_ik("right", grasp @ pose(np.eye(3), [0, 0, -0.12])))
        world.execute("right", world.cartesian_path("right", grasp))
        width = world.close_fingers()
        assert 0.036 < width < 0.045  # stopped by the box, not closed
        lift = grasp.copy()
        lift[2, 3] += 0.10
        world.execute("right", world.cartesian_path("right", lift))
        T1 = world.judge.object_pose()
        assert T1[2, 3] - T0[2, 3] == pytest.approx(0.10, abs=0.01)
        assert world.judge.violations == ()
        world.open_fingers()
        world.step(240)
        assert world.judge.object_pose()[2, 3] < T1[2, 3] - 0.05  # held by contact only


def hand_pick(world, offset):
    """Closes the hand on the upright sugar box 3 cm below its top, `offset` metres along the
    box's width from its centre (a twist of the weight about the closing axis), and lifts it
    15 cm. Returns the object in the tool frame as grasped, and the weight's share of the grip
    model's capacity there (before the safety factor)."""
    T0 = world.judge.object_pose()
    grasp = pose(ACROSS, T0[:3, 3] + np.array([0.0, offset, 0.0875 - 0.03]))
    world.open_fingers()
    world.move_to("right", world.solve_ik("right", grasp @ pose(np.eye(3), [0, 0, -0.12])))
    world.execute("right", world.cartesian_path("right", grasp))
    world.close_fingers()
    T_tool, T_object = world.tool_pose("right"), world.judge.object_pose()
    mass = world.physics(pb.getDynamicsInfo, world.scene.truth.body, -1)[0]
    load = cplace.grasp_load(T_tool, T_object[:3, 3], mass)
    share = cplace.grip_utilization(load, cplace.GripCapacity(safety_factor=1.0))
    lift = grasp.copy()
    lift[2, 3] += 0.15
    world.execute("right", world.cartesian_path("right", lift))
    return np.linalg.inv(T_tool) @ T_object, share


def moved_in_hand(world, before):
    """How far the object moved in the hand since `before`: (millimetres, degrees)."""
    now = np.linalg.inv(world.tool_pose("right")) @ world.judge.object_pose()
    slid, turned = pose_error(before, now)
    return 1000.0 * slid, np.degrees(turned)


def test_the_coupled_fingers_carry_a_heavy_box_held_off_centre_without_letting_it_move():
    # 1 kg held 3 cm off its centre, swung 37 cm and turned 90 degrees at full speed. The
    # fingers are coupled (one rack, as on the Panda hand): uncoupled, the box drifted 19 mm
    # along the closing axis, and at the URDF's 20 N it also turned 24 degrees in the pads.
    with World(upright("sugar_box", [0.45, -0.2], mass=1.0)) as world:
        before, _ = hand_pick(world, 0.03)
        goal = world.tool_pose("right")
        goal[:3, 3] += [0.0, 0.35, 0.10]
        goal[:3, :3] = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]) @ goal[:3, :3]
        world.move_to("right", world.solve_ik("right", goal), speed_scale=1.0)
        world.step(120)
        slid, turned = moved_in_hand(world, before)
        assert slid < 3.0 and turned < 2.0, (slid, turned)
        assert world.finger_width() == pytest.approx(0.038, abs=0.002)


@pytest.mark.parametrize("mass, holds", [(2.0, True), (4.0, False)])
def test_the_grip_model_agrees_with_the_simulated_hand(mass, holds):
    # Held 4 cm off centre across the approach: 2 kg is within the grip model's capacity before
    # its safety factor, and the hand holds it; 4 kg is well beyond, and the box turns out of line.
    with World(upright("sugar_box", [0.45, -0.2], mass=mass)) as world:
        before, share = hand_pick(world, 0.04)
        world.step(240)
        slid, turned = moved_in_hand(world, before)
        if holds:
            assert share < 1.0 and slid < 2.0 and turned < 2.0, (share, slid, turned)
        else:
            assert share > 1.3 and turned > 10.0, (share, slid, turned)


@pytest.mark.parametrize("gentle", [False, True])
def test_a_handoff_off_centre_breaks_the_seal_with_the_full_squeeze_and_not_to_contact_first(
    gentle,
):
    # The hand closes on a box the cup holds, its grasp 6 mm off the box's centre along the
    # closing axis (a grasp centred on S | U, wider than the box). The coupled fingers push the
    # box sideways with the squeeze of both: the full 70 N breaks the seal. Closed to contact
    # gently, the seal holds; the cup lets go and the full squeeze takes the box, near centre.
    side = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])  # approach along +y
    with World(upright("sugar_box", [0.47, 0.33])) as world:
        _, _, attached = vacuum_pick(world, 0.175)
        assert attached
        T_box = world.judge.object_pose()
        grasp = pose(side, T_box[:3, 3] + np.array([0.006, -0.0195, -0.04]))
        world.open_fingers()
        world.move_to("right", world.solve_ik("right", grasp @ pose(np.eye(3), [0, 0, -0.10])))
        world.execute("right", world.cartesian_path("right", grasp))
        world.close_fingers(force=4.0 if gentle else None)
        assert world.vacuum_holding == gentle
        world.suction(False)
        width = world.close_fingers()
        if gentle:  # the box squarely between the pads: its 38 mm
            assert width == pytest.approx(0.038, abs=0.002)
        else:  # knocked off the cup, it lies in the pads as it fell (askew on some machines)
            assert 0.036 <= width < 0.06
        world.step(120)
        T = np.linalg.inv(world.tool_pose("right")) @ world.judge.object_pose()
        if gentle:
            assert abs(T[1, 3]) < 0.003  # along the closing axis: within 3 mm of the centre
            assert world.judge.object_pose()[2, 3] == pytest.approx(T_box[2, 3], abs=0.002)
    with pytest.raises(ValueError, match="force"):
        world.fingers.close(force=100.0)


def test_trajectory_input_is_checked():
    with World(upright("sugar_box", [0.45, -0.2])) as world:
        with pytest.raises(ValueError, match="path: expected an Nx7"):
            world.execute("left", np.zeros((3, 6)))
        with pytest.raises(ValueError, match=r"path\[0\]\[3\]"):
            world.execute("left", np.zeros(7))  # joint 4 must be below -0.0698
        with pytest.raises(ValueError, match="arm"):
            world.execute("middle", np.zeros(7))
        with pytest.raises(ValueError, match="width"):
            world.open_fingers(0.2)


def test_the_bellows_hold_a_light_small_object_through_the_lift_and_a_carry():
    # A 0.14 kg box of 7 x 10 x 5 cm: about its seal its inertia is 1.7e-4 kg m^2, and the
    # bellows' damping of 0.1 N m s applied once per 1/240 s step would overshoot and grow (the
    # seal broke on the lift). Limited to what the step can show, the seal holds it still.
    from cplace.objects.irregular import code_shape

    shape = code_shape("box")
    with World(upright("cracker_box", [0.47, 0.33]), shape=shape) as world:
        _, top, attached = vacuum_pick(world, shape.extents[2])
        assert attached
        T_tool_object = np.linalg.inv(world.tool_pose("left")) @ world.judge.object_pose()
        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0.05, -0.12, 0.15])))
        )
        assert world.vacuum_holding and world.vacuum_drops == 0
        moved = np.linalg.inv(world.tool_pose("left")) @ world.judge.object_pose()
        error, angle = pose_error(moved, T_tool_object)
        assert error < 0.003 and angle < np.radians(3), (error, np.degrees(angle))


def test_a_short_move_accelerates_no_harder_than_a_long_one():
    # A lift-off of a few millimetres ramped up and down within its own few milliseconds took a
    # 1.1 kg bottle at 60 m/s^2: the inertia alone overloaded the seal. Every run of a path
    # reaches its speed at the same acceleration (a triangular profile when it is too short).
    config = upright("sugar_box", [0.45, -0.2])
    with World(config) as world:
        _, _, vmax = world.robot.model.limits("left")
        bound = vmax * config.speed_scale / config.acceleration_time
        dt = config.time_step
        for rise in (0.004, 0.015, 0.3):
            T = world.tool_pose("left")
            T[2, 3] += rise
            path = world.cartesian_path("left", T, step=0.002)
            targets = [world.motion.targets["left"].copy()]  # where the move starts

            def record(targets=targets):
                targets.append(world.motion.targets["left"].copy())
                return False

            world.execute("left", path, guard=record)
            q = np.vstack([targets[0], *targets, targets[-1]])  # at rest before and after
            acceleration = np.abs(np.diff(q, 2, axis=0)) / dt**2
            assert np.max(acceleration / bound) <= 1.05, rise
            assert np.allclose(targets[-1], path[-1])  # and it still gets there
