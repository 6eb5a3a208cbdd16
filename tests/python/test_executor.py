"""Execution on the simulated robot with its own sensing: corner stops of joint paths, the guarded
descent that ends at a contact felt by the wrist force/torque sensor, the pressed vacuum seal."""

from types import SimpleNamespace

import numpy as np
import pytest
from test_sim_grippers import DOWN, pose, upright

import cplace
from cplace.pipeline import ExecutionConfig
from cplace.pipeline.executor import ContactDetector, Executor, Held, straight_line
from cplace.sim import SimulatedRobot, World
from cplace.sim.motion import _runs_between_corners


def test_paths_are_cut_at_sharp_corners_only():
    square = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 2]], dtype=float)
    assert _runs_between_corners(square, 10.0) == [slice(0, 3), slice(2, 5), slice(4, 6)]
    gentle = np.array([[0, 0], [1, 0], [2, 0.05], [3, 0.1]], dtype=float)
    assert _runs_between_corners(gentle, 10.0) == [slice(0, 4)]
    repeated = np.array([[0, 0], [0, 0], [1, 0], [1, 0], [1, 1]], dtype=float)
    assert _runs_between_corners(repeated, 10.0) == [slice(0, 4), slice(3, 5)]


@pytest.fixture
def holding():
    """The left arm holding the cracker box 10 cm above the table by the top face."""
    with World(upright("cracker_box", [0.47, 0.33])) as world:
        robot = SimulatedRobot(world)
        kinematics = cplace.RobotModel.from_urdf(robot.urdf_path())
        top = world.judge.object_pose()[:3, 3] + [0.0, 0.0, 0.105]
        world.move_to("left", world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.05]))))
        # The cup stops 1 cm short of the face: the seal needs the cup pressed on.
        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.010])))
        )
        unloaded = robot.wrist_wrench("left")[:3]  # the cup off the object
        assert not robot.suction(True)
        path = straight_line(kinematics, "left", robot.joint_positions("left"), 0.016)
        robot.execute("left", path, guard=lambda: robot.vacuum_holding, speed_scale=0.05)
        assert robot.vacuum_holding
        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.10])))
        )
        world.unloaded = unloaded
        yield world, robot, kinematics


def test_a_guarded_descent_stops_at_the_contact_with_the_table(holding):
    world, robot, kinematics = holding
    bottom_before = world.judge.object_pose()[2, 3] - 0.105
    assert bottom_before > world.table_height + 0.08
    # Straight down 15 cm: 5 cm further than the table allows.
    path = straight_line(kinematics, "left", robot.joint_positions("left"), 0.15)
    contact = ContactDetector(robot, "left", threshold=5.0)
    result = robot.execute("left", path, guard=contact, speed_scale=0.05)
    assert result.stopped and contact.sensed
    bottom = world.judge.object_pose()[2, 3] - 0.105
    assert abs(bottom - world.table_height) < 0.01
    assert robot.vacuum_holding
    assert not [v for v in world.judge.violations if v.kind == "robot_environment"]


def test_moving_without_contact_is_not_a_contact(holding):
    _, robot, kinematics = holding
    path = straight_line(kinematics, "left", robot.joint_positions("left"), 0.05)
    contact = ContactDetector(robot, "left", threshold=5.0)
    result = robot.execute("left", path, guard=contact, speed_scale=0.05)
    assert not result.stopped and not contact.sensed
    with pytest.raises(ValueError, match="speed_scale"):
        robot.execute("left", path, speed_scale=0.0)


def test_the_wrist_weighs_the_held_object_and_a_heavy_load_is_carried_slowly(holding):
    world, robot, kinematics = holding
    config = ExecutionConfig()
    executor = Executor(robot, kinematics, None, config)
    executor.held = Held("left", None, np.eye(4))
    executor._unloaded = world.unloaded
    executor._weigh("left")
    weight = world.judge.object_shape.mass * 9.81  # the cracker box, about 4 N
    assert executor.held.load == pytest.approx(weight, rel=0.15)
    assert not executor.heavy() and executor._carry_scale("left", True) is None
    heavy = Executor(robot, kinematics, None, ExecutionConfig(heavy_load=0.5 * weight))
    heavy.held = Held("left", None, np.eye(4), load=executor.held.load)
    assert heavy.heavy()
    assert heavy._carry_scale("left", True) == config.heavy_carry_speed
    assert heavy._carry_scale("left", False) is None  # moves without the object: full speed


def test_only_the_sealed_vacuum_grasp_outranks_the_tracker(holding):
    _, robot, kinematics = holding
    executor = Executor(robot, kinematics, None, ExecutionConfig())
    T_tool_object = np.eye(4)
    T_tool_object[2, 3] = 0.105
    tracked = np.eye(4)
    tracked[:3, 3] = [0.5, 0.3, 1.0]
    fit = SimpleNamespace(lost=False, T_world_object=tracked)  # a tracker's result, as recorded
    # The sealed cup is rigid: the grasp's prediction stands, whatever the fit says.
    executor.held = Held("left", None, T_tool_object)
    predicted = executor.tool_pose("left") @ T_tool_object
    np.testing.assert_allclose(executor.trusted_pose(fit), predicted)
    np.testing.assert_allclose(executor.trusted_pose(None), predicted)
    # A hand's grasp slips: the tracked pose is the belief, and none without a fit.
    assert robot.finger_width() >= 0.004  # the hand reports a hold (it is not closed on nothing)
    executor.held = Held("right", None, T_tool_object)
    np.testing.assert_allclose(executor.trusted_pose(fit), tracked)
    assert executor.trusted_pose(None) is None
    assert executor.trusted_pose(SimpleNamespace(lost=True, T_world_object=tracked)) is None
