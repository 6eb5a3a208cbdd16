"""The robot description: a standalone URDF, Franka's limits, kinematics agreeing with PyBullet."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from cplace.sim.robot import ARM_SPECS, RobotModel, resolved_urdf_path, robot_model

FRANKA_LIMITS = [
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
]
FRANKA_VELOCITIES = [2.175] * 4 + [2.61] * 3


def test_resolved_urdf_is_standalone(tmp_path):
    path = resolved_urdf_path(tmp_path)
    root = ET.parse(path).getroot()
    meshes = [m.get("filename") for m in root.iter("mesh")]
    assert meshes and all(Path(m).is_absolute() and Path(m).is_file() for m in meshes)
    assert "@" not in path.read_text()
    # One tree: every link but the root is the child of exactly one joint.
    children = [j.find("child").get("link") for j in root.iter("joint")]
    links = [link.get("name") for link in root.iter("link")]
    assert len(children) == len(set(children)) == len(links) - 1
    assert resolved_urdf_path(tmp_path) == path  # same content, same file


@pytest.mark.parametrize("arm", ["left", "right"])
def test_franka_joint_limits(arm):
    lower, upper, velocity = robot_model().limits(arm)
    assert np.allclose(np.column_stack((lower, upper)), FRANKA_LIMITS)
    assert np.allclose(velocity, FRANKA_VELOCITIES)


def test_tools():
    model = robot_model()
    # The vacuum tool: 2 cm across, 12-15 cm from the flange to the cup's face.
    flange = model.forward_kinematics("left", np.zeros(7), "left_panda_link8")
    tip = model.forward_kinematics("left", np.zeros(7))
    assert 0.12 <= np.linalg.norm(tip[:3, 3] - flange[:3, 3]) <= 0.15
    shaft = [v for v in model.visuals if v.link == "left_vacuum_tool" and v.size[0] == 0.01]
    assert shaft and shaft[0].kind == "cylinder"
    fingers = [model.joints[n] for n in ("right_panda_finger_joint1", "right_panda_finger_joint2")]
    assert sum(j.upper for j in fingers) == pytest.approx(0.08)


def test_forward_kinematics_agrees_with_pybullet(rng):
    model = robot_model()
    client = pb.connect(pb.DIRECT)
    try:
        robot = pb.loadURDF(str(resolved_urdf_path()), useFixedBase=True, physicsClientId=client)
        index = {
            pb.getJointInfo(robot, j, physicsClientId=client)[1].decode(): j
            for j in range(pb.getNumJoints(robot, physicsClientId=client))
        }
        links = {
            pb.getJointInfo(robot, j, physicsClientId=client)[12].decode(): j
            for j in range(pb.getNumJoints(robot, physicsClientId=client))
        }
        for arm, spec in ARM_SPECS.items():
            lower, upper, _ = model.limits(arm)
            for _ in range(5):
                q = rng.uniform(lower, upper)
                for name, value in zip(spec.joints, q, strict=True):
                    pb.resetJointState(robot, index[name], value, physicsClientId=client)
                state = pb.getLinkState(
                    robot, links[spec.tool_link], computeForwardKinematics=1, physicsClientId=client
                )
                T = model.forward_kinematics(arm, q)
                R = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
                assert np.allclose(T[:3, 3], state[4], atol=1e-6)
                assert np.allclose(T[:3, :3], R, atol=1e-6)
    finally:
        pb.disconnect(client)


def test_bad_input_is_rejected():
    model = robot_model()
    with pytest.raises(ValueError, match="arm"):
        model.forward_kinematics("middle", np.zeros(7))
    with pytest.raises(ValueError, match="q: expected 7"):
        model.forward_kinematics("left", np.zeros(6))
    with pytest.raises(ValueError, match="link"):
        RobotModel().chain("nonexistent")
