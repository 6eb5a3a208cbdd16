from pathlib import Path

import numpy as np
import pytest
from planning_fixtures import random_configuration, urdf_path

import cplace


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    return cplace.RobotModel.from_urdf(urdf_path(tmp_path_factory.mktemp("urdf")))


def rotation_angle(R: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def test_arms_joints_and_limits_match_the_urdf(robot):
    assert robot.arm_names == ["left", "right"]
    assert robot.joint_names("left") == [f"left_panda_joint{i}" for i in range(1, 8)]
    assert robot.tip_link("right") == "right_tcp"
    np.testing.assert_allclose(robot.upper_limits("right")[3], -0.0698)
    np.testing.assert_allclose(robot.velocity_limits(0)[0], 2.175)
    assert robot.within_limits("left", robot.home("left"))


def test_forward_kinematics_agrees_with_the_simulators_model(robot, rng):
    from cplace.sim.robot import robot_model

    numpy_model = robot_model()
    for _ in range(20):
        q = random_configuration(robot, rng)
        for arm, qa in zip(robot.arm_names, q, strict=True):
            np.testing.assert_allclose(
                robot.tip_pose(arm, qa), numpy_model.forward_kinematics(arm, qa), atol=1e-9
            )
        poses = robot.link_poses(q)
        np.testing.assert_allclose(poses["left_tool_tip"], robot.tip_pose("left", q[0]))


@pytest.mark.parametrize("arm", ["left", "right"])
def test_inverse_kinematics_round_trip_on_500_reachable_poses(robot, arm):
    rng = np.random.default_rng(1 if arm == "left" else 2)
    params = cplace.IkParams(max_solutions=1, seed=3)
    failures = 0
    for _ in range(500):
        q = rng.uniform(robot.lower_limits(arm), robot.upper_limits(arm))
        goal = robot.tip_pose(arm, q)
        solutions = robot.inverse_kinematics(arm, goal, params)
        if not solutions:
            failures += 1
            continue
        for s in solutions:
            assert robot.within_limits(arm, s)
            T = robot.tip_pose(arm, s)
            assert np.linalg.norm(T[:3, 3] - goal[:3, 3]) < 1e-3
            assert np.degrees(rotation_angle(T[:3, :3].T @ goal[:3, :3])) < 0.1
    assert failures <= 5  # at most 1 % of reachable poses without a solution


def test_several_distinct_solutions_and_seed_first(robot):
    q = robot.home("left").copy()
    q[[0, 1, 3]] = (0.3, 0.2, -1.8)
    goal = robot.tip_pose("left", q)
    solutions = robot.inverse_kinematics("left", goal, cplace.IkParams(max_solutions=4), seed=q)
    assert len(solutions) >= 2
    np.testing.assert_allclose(solutions[0], q, atol=1e-3)
    for i in range(len(solutions)):
        for k in range(i):
            assert np.abs(solutions[i] - solutions[k]).max() > 0.2
    again = robot.inverse_kinematics("left", goal, cplace.IkParams(max_solutions=4), seed=q)
    for a, b in zip(solutions, again, strict=True):
        np.testing.assert_array_equal(a, b)


def test_bad_input_raises_value_error(robot, tmp_path):
    with pytest.raises(ValueError, match="urdf_path"):
        cplace.RobotModel.from_urdf(str(tmp_path / "missing.urdf"))
    with pytest.raises(ValueError, match="arm"):
        robot.tip_pose("middle", np.zeros(7))
    with pytest.raises(ValueError, match="q"):
        robot.tip_pose("left", np.zeros(6))
    with pytest.raises(ValueError, match="T_world_tip"):
        robot.inverse_kinematics("left", np.eye(3))
    with pytest.raises(ValueError, match="max_attempts"):
        cplace.IkParams(max_attempts=0)
    assert "max_solutions=4" in repr(cplace.IkParams())


def test_the_robot_description_beside_the_urdf_says_which_arm_holds_what(tmp_path):
    """One description of the robot: the URDF and its .arms file, read by the core and the
    simulator alike."""
    from cplace.sim.robot import ARM_SPECS

    path = urdf_path(tmp_path)
    robot = cplace.RobotModel.from_urdf(path)
    arms = cplace.RobotModel.arms_from_file(cplace.RobotModel.arms_path(path))
    assert [a.name for a in arms] == robot.arm_names == ["left", "right"]
    assert robot.arm_names[robot.arm_with_gripper("vacuum")] == "left"
    assert robot.arm_names[robot.arm_with_gripper("fingers")] == "right"
    for arm in arms:
        spec = ARM_SPECS[arm.name]
        assert spec.tool_link == arm.tip_link and spec.gripper == arm.gripper
        assert spec.joints == tuple(arm.joints)
        np.testing.assert_array_equal(robot.home(arm.name), spec.home)
        assert set(arm.contact_links) <= set(arm.gripper_links) | {arm.tip_link}
    with pytest.raises(ValueError, match="gripper"):
        robot.arm_with_gripper("magnet")
    bad = tmp_path / "other.urdf"
    bad.write_text(Path(path).read_text())
    with pytest.raises(ValueError, match="arms"):
        cplace.RobotModel.from_urdf(str(bad))  # no other.arms beside it
