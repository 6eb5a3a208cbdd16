"""The wrist weighs and locates (issue 18): the vacuum lifts the bleach bottle (1.131 kg, lying on
its side, the cup 2 cm off its centre of mass) with the default bellows; still readings of the
wrist's force/torque sensor with the tool pointing down and tilted by 35 degrees give its mass
and centre of mass, one reading the line through it; without a load the gripper's own weight is
compensated.

The estimator sees only the robot's side (`SimulatedRobot`: the wrist wrench and the joints,
the tool pose from the robot's own kinematics); the object's true centre of mass (the scene's)
only judges."""

import numpy as np
import pytest
from test_sim_grippers import DOWN, pose

import cplace
from cplace.config import from_dict
from cplace.pipeline.load import WristLoadEstimator
from cplace.sim import SimulatedRobot, World, WorldConfig
from cplace.sim.robot import resolved_urdf_path

MASS = 1.131  # the bleach bottle's, kilograms
TILT = np.radians(35.0)
UP = np.array([0.0, 0.0, 1.0])


def rot_y(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


class Reading:
    """A still reading: the bellows settle 0.5 s, then 24 physics steps averaged."""

    def __init__(self, world, robot, kinematics, steps=24):
        robot.wait(0.5)
        samples = []
        for _ in range(steps):
            robot.wait(world.config.time_step)
            samples.append((robot.wrist_wrench("left"), robot.joint_positions("left"),
                            world.scene.object_inertial_pose()[:3, 3]))  # fmt: skip
        wrench, q, com = (np.mean(s, axis=0) for s in zip(*samples, strict=True))
        self.wrench = wrench
        self.T_world_tool = kinematics.tip_pose("left", q)  # the robot's own tool pose
        self.true_com = com  # the judge's: world frame
        self.holding = world.vacuum_holding


@pytest.fixture(scope="module")
def kinematics():
    return cplace.RobotModel.from_urdf(str(resolved_urdf_path()))


@pytest.fixture(scope="module")
def readings(kinematics):
    """{"empty": [down, tilted], "held": [down, tilted]}: the tool 15 cm above the bottle's top,
    first without it, then carrying it."""
    config = from_dict(
        WorldConfig,
        {
            "object": {"name": "bleach_cleanser"},
            "scene": {
                "resting_face_normal": [1, 0, 0],  # on its side, the bottle's axis along x
                "initial_yaw_deg": 0.0,
                "initial_xy": [0.47, 0.33],
            },
            "camera": {"width": 80, "height": 60, "noise": {"enabled": False}},
        },
    )
    with World(config) as world:
        assert world.config.vacuum.compliance == "bellows"
        robot = SimulatedRobot(world)
        com = world.scene.object_inertial_pose()[:3, 3]
        top = com + np.array([0.02, 0.0, 0.0325])  # its flat side, 2 cm off the centre of mass
        above = [pose(DOWN, top + 0.15 * UP), pose(rot_y(-TILT) @ DOWN, top + 0.15 * UP)]

        def visit(T):
            q = world.solve_ik("left", T, world.joint_positions("left"))
            assert q is not None
            world.move_to("left", q)
            return Reading(world, robot, kinematics)

        empty = [visit(T) for T in above]
        world.execute("left", world.cartesian_path("left", pose(DOWN, top + 0.002 * UP)))
        assert robot.suction(True)
        world.execute("left", world.cartesian_path("left", above[0]))
        held = [visit(T) for T in above]
        assert all(r.holding for r in held) and world.vacuum_drops == 0
        yield {"empty": empty, "held": held}


def estimator(kinematics, readings, tares=()):
    e = WristLoadEstimator(kinematics, "left")
    for r in tares:
        e.tare(r.wrench, r.T_world_tool)
    for r in readings:
        e.add(r.wrench, r.T_world_tool)
    return e


def world_point(T, p):
    return T[:3, :3] @ p + T[:3, 3]


def test_the_sensor_reads_the_flanges_push_on_the_still_gripper(kinematics, readings):
    # The force on the gripper from the flange, in the sensor's frame (the tool's axes): its
    # weight, 0.27 kg, held up.
    e = WristLoadEstimator(kinematics, "left")
    assert e.gripper_mass == pytest.approx(0.27)
    for r in readings["empty"]:
        R = r.T_world_tool[:3, :3] @ e.T_tool_sensor[:3, :3]
        np.testing.assert_allclose(R @ r.wrench[:3], [0, 0, 0.27 * 9.81], atol=0.01)


@pytest.mark.parametrize("tared", [False, True])
def test_two_orientations_weigh_the_bottle_and_locate_its_centre_of_mass(
    kinematics, readings, tared
):
    held = readings["held"]
    tilt = np.degrees(
        np.arccos(np.clip(held[0].T_world_tool[:3, 2] @ held[1].T_world_tool[:3, 2], -1, 1))
    )
    assert tilt > 30
    e = estimator(kinematics, held, tares=readings["empty"] if tared else ())
    est = e.estimate()
    assert est.readings == 2 and est.located
    assert est.mass == pytest.approx(MASS, rel=0.05)
    for r in held:  # the bellows tilt the bottle a little differently at each orientation
        assert np.linalg.norm(world_point(r.T_world_tool, est.com_tool) - r.true_com) < 0.01
    assert est.residual < 0.02


def test_one_orientation_gives_the_line_and_the_prior_the_point_on_it(kinematics, readings):
    r = readings["held"][0]
    e = estimator(kinematics, [r])
    # The prior: the true centre of mass, 5 cm off along gravity (the measured line).
    T_tool_world = np.linalg.inv(r.T_world_tool)
    prior = world_point(T_tool_world, r.true_com + 0.05 * UP)
    est = e.estimate(prior)
    assert est.readings == 1 and not est.located
    assert est.mass == pytest.approx(MASS, rel=0.05)
    com = world_point(r.T_world_tool, est.com_tool)
    assert np.linalg.norm(com[:2] - r.true_com[:2]) < 0.01  # across gravity: measured
    assert com[2] == pytest.approx(r.true_com[2] + 0.05, abs=0.005)  # along it: the prior's
    # Another prior on the same line, the same point.
    other = e.estimate(world_point(T_tool_world, r.true_com - 0.03 * UP))
    assert np.linalg.norm(world_point(r.T_world_tool, other.com_tool)[:2] - com[:2]) < 1e-4


def test_one_reading_gives_the_load_on_the_cup_as_the_planners_model_computes_it(
    kinematics, readings
):
    # The object's weight on the tool and its moment about the cup's face, from a single still
    # reading, against the load model (grasp_load) of the bottle's true mass and centre of mass.
    e = WristLoadEstimator(kinematics, "left")
    for r in readings["held"]:
        measured = e.load_on_tool(r.wrench, r.T_world_tool)
        expected = cplace.grasp_load(r.T_world_tool, r.true_com, MASS)
        np.testing.assert_allclose(measured.force, expected.force, atol=0.05 * MASS * 9.81)
        np.testing.assert_allclose(measured.moment, expected.moment, atol=0.01)
        used = cplace.seal_utilization(measured)
        assert used == pytest.approx(cplace.seal_utilization(expected), abs=0.03)
    with pytest.raises(ValueError, match="wrench"):
        e.load_on_tool([0.0] * 5, readings["held"][0].T_world_tool)
    with pytest.raises(ValueError, match="force"):
        cplace.GraspLoad([np.nan, 0, 0], [0, 0, 0])


def test_without_a_load_the_gripper_is_compensated(kinematics, readings):
    empty = readings["empty"]
    for r in empty:
        assert abs(estimator(kinematics, [r]).estimate().mass) < 0.05
    est = estimator(kinematics, empty).estimate()
    assert est.readings == 2 and abs(est.mass) < 0.05
    assert not est.located and np.all(np.isnan(est.com_tool))  # nothing to locate
    assert est.residual < 0.01


def test_readings_are_checked_and_cleared(kinematics):
    e = WristLoadEstimator(kinematics, "left")
    assert e.estimate() is None
    with pytest.raises(ValueError, match="wrench"):
        e.add(np.zeros(5), np.eye(4))
    with pytest.raises(ValueError, match="wrench"):
        e.add([0, 0, np.nan, 0, 0, 0], np.eye(4))
    with pytest.raises(ValueError, match="T_world_tool"):
        e.add(np.zeros(6), np.eye(3))
    with pytest.raises(ValueError, match="T_world_tool"):
        e.tare(np.zeros(6), 2 * np.eye(4))
    with pytest.raises(ValueError, match="arm"):
        WristLoadEstimator(kinematics, "middle")
    e.add([0, 0, -10, 0, 0, 0], pose(DOWN, [0.5, 0.3, 1.0]))
    with pytest.raises(ValueError, match="prior_com_tool"):
        e.estimate([0, 0])
    assert e.estimate().readings == 1
    e.clear()
    assert e.estimate() is None
