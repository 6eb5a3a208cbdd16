"""Execution on the simulated robot with its own sensing: corner stops of joint paths, the guarded
descent that ends at a contact felt by the wrist force/torque sensor, the pressed vacuum seal."""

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


def test_a_tracked_slip_is_replanned_in_the_hand_and_outranked_by_the_sealed_cup(holding):
    world, robot, kinematics = holding
    frame = robot.capture()
    model = cplace.ObjectModel.from_view(
        frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera, world.table_height
    )
    executor = Executor(robot, kinematics, model, ExecutionConfig())
    slip = np.eye(4)
    slip[:3, 3] = [0.03, 0.0, 0.0]  # the plan expects the object 3 cm from where it is
    T_tool_object = np.linalg.inv(executor.tool_pose("left")) @ model.T_world_object
    decisions = {}
    # The same hold, as the sealed cup's, then as a hand's: the executor told the vacuum is on
    # the other arm (whose open hand reports a hold, not being closed on nothing).
    for grip, vacuum_arm in (("cup", "left"), ("hand", "right")):
        executor.vacuum_arm = vacuum_arm
        executor.held = Held("left", None, T_tool_object)
        executor._start_tracking()  # the tracker starts at the true pose
        executor.held.T_tool_object = T_tool_object @ slip
        decisions[grip] = executor.check_pose("insert")
    # The tracker finds the object where it is, 3 cm off the expectation: beyond a correction.
    for grip, decision in decisions.items():
        assert decision.translation_error == pytest.approx(0.03, abs=0.005), grip
    # The sealed cup is rigid: its grasp outranks a fit to a partial model. A hand's grasp slips:
    # its error is re-planned.
    assert decisions["cup"].kind == "keep"
    assert executor.log.decisions[0]["predicted"]
    assert decisions["hand"].kind == "replan"
