"""The robot description: a fixed torso with two 7-DOF Franka Panda arms.

The URDF is package data (``cplace/data/dual_panda.urdf.in``) whose mesh paths name the Franka
meshes that pybullet_data ships; `resolved_urdf_path` writes the standalone URDF with absolute
mesh paths, which PyBullet and the C++ planner (urdfdom) both read, and beside it the robot
description ``dual_panda.arms`` (which chain is which arm, its gripper, its home), which the core
and `ARM_SPECS` both read. `RobotModel` is the URDF's kinematics in numpy (forward kinematics,
joint limits, visuals) for the simulator's bookkeeping and as an independent check of the core's
kinematics; inverse kinematics comes from the core. `RobotBody` is the URDF loaded into a world's
physics: its links and joints and the state the robot measures.

LEFT arm: a narrow cylindrical vacuum tool (2 cm diameter, 14 cm from flange to the cup's face),
tool frame ``left_tool_tip`` at the cup's face with z along the tool axis, pointing out.
RIGHT arm: the Panda hand (8 cm maximum opening), tool frame ``right_tcp`` between the finger
pads with z along the approach direction and the fingers closing along y.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

import numpy as np
import pybullet as pb

from ..urdf import Visual, link_visuals, origin_matrix
from .physics import Physics, pose_matrix

ARMS = ("left", "right")
TABLE_HEIGHT = 0.75  # the torso's top, where the arms are mounted, is flush with the table


@dataclass(frozen=True)
class ArmSpec:
    """Names in the URDF of one arm's joints and tool frame."""

    side: str
    joints: tuple[str, ...]
    tool_link: str
    gripper: str  # "vacuum" or "fingers"
    gripper_links: tuple[
        str, ...
    ]  # every link of the gripper (contacts with a held object allowed)
    contact_links: tuple[str, ...]  # the links that may touch the object while it is grasped
    home: tuple[float, ...]  # joint positions that keep the arm out of the camera's view


def arms_description_path() -> Path:
    """The robot description beside the URDF template: which chain is which arm, its gripper, its
    gripper and contact links, its home (``cplace/data/dual_panda.arms``)."""
    return Path(str(resources.files("cplace").joinpath("data/dual_panda.arms")))


def _arm_specs() -> dict[str, ArmSpec]:
    """The arms as the robot description says, read by the core's own reader (the planner reads
    the same file beside the resolved URDF)."""
    from cplace import _core

    specs = {}
    for arm in _core.RobotModel.arms_from_file(str(arms_description_path())):
        specs[arm.name] = ArmSpec(
            side=arm.name,
            joints=tuple(arm.joints),
            tool_link=arm.tip_link,
            gripper=arm.gripper,
            gripper_links=tuple(arm.gripper_links),
            contact_links=tuple(arm.contact_links),
            home=tuple(float(v) for v in arm.home),
        )
    return specs


ARM_SPECS = _arm_specs()
FINGER_JOINTS = ("right_panda_finger_joint1", "right_panda_finger_joint2")
FINGER_MAX_OPENING = 0.08  # metres between the pads, fully open


def arm_spec(arm: str) -> ArmSpec:
    if arm not in ARM_SPECS:
        raise ValueError(f"arm: expected 'left' or 'right', got {arm!r}")
    return ARM_SPECS[arm]


def panda_mesh_dir() -> Path:
    """The folder of the Franka Panda meshes shipped by pybullet_data."""
    import pybullet_data

    path = Path(pybullet_data.getDataPath()) / "franka_panda" / "meshes"
    if not path.is_dir():
        raise RuntimeError(f"pybullet_data has no Franka Panda meshes at {path}")
    return path


def urdf_template() -> str:
    return resources.files("cplace").joinpath("data/dual_panda.urdf.in").read_text("utf-8")


def resolved_urdf_text() -> str:
    return urdf_template().replace("@PANDA_MESHES@", str(panda_mesh_dir()))


def resolved_urdf_path(out_dir: str | Path | None = None) -> Path:
    """Writes the standalone URDF (absolute mesh paths), and the robot description beside it
    (the same name with ``.arms``, which `cplace.RobotModel.from_urdf` reads), and returns the
    URDF's path.

    The default folder is a per-user cache in the temporary directory; the file name carries a
    hash of the content, so differently installed copies never overwrite each other's file.
    """
    text = resolved_urdf_text()
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    folder = Path(out_dir) if out_dir is not None else Path(tempfile.gettempdir()) / "cplace-urdf"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"cplace_dual_panda-{digest}.urdf"
    _write_if_changed(path, text)
    _write_if_changed(path.with_suffix(".arms"), arms_description_path().read_text("utf-8"))
    return path


def _write_if_changed(path: Path, text: str) -> None:
    """Writes `text` to `path` unless it holds it already, atomically (processes share the
    folder)."""
    if not path.exists() or path.read_text("utf-8") != text:
        scratch = path.parent / f".{path.name}.{os.getpid()}"
        scratch.write_text(text, "utf-8")
        os.replace(scratch, path)


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray  # 4x4, parent link frame to joint frame
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float
    effort: float


class RobotModel:
    """Kinematics of the dual-arm robot, read from the URDF (no physics client needed)."""

    def __init__(self, urdf_text: str | None = None) -> None:
        root = ET.fromstring(urdf_text if urdf_text is not None else resolved_urdf_text())
        self.joints: dict[str, Joint] = {}
        for j in root.findall("joint"):
            limit = j.find("limit")
            axis = j.find("axis")
            self.joints[j.get("name")] = Joint(
                name=j.get("name"),
                kind=j.get("type"),
                parent=j.find("parent").get("link"),
                child=j.find("child").get("link"),
                origin=origin_matrix(j.find("origin")),
                axis=np.array([float(v) for v in axis.get("xyz").split()])
                if axis is not None
                else np.array([0.0, 0.0, 1.0]),
                lower=float(limit.get("lower", 0)) if limit is not None else 0.0,
                upper=float(limit.get("upper", 0)) if limit is not None else 0.0,
                velocity=float(limit.get("velocity", 0)) if limit is not None else 0.0,
                effort=float(limit.get("effort", 0)) if limit is not None else 0.0,
            )
        self.links = [link.get("name") for link in root.findall("link")]
        self.visuals: list[Visual] = link_visuals(root)
        self._parent_joint = {j.child: j for j in self.joints.values()}

    def chain(self, link: str) -> list[Joint]:
        """Joints from the root to `link`, root first."""
        if link not in self.links:
            raise ValueError(f"link: no link named {link!r} in the robot")
        joints = []
        while link in self._parent_joint:
            joint = self._parent_joint[link]
            joints.append(joint)
            link = joint.parent
        return joints[::-1]

    def limits(self, arm: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lower, upper, velocity) limits of the arm's seven joints."""
        spec = arm_spec(arm)
        js = [self.joints[n] for n in spec.joints]
        return (
            np.array([j.lower for j in js]),
            np.array([j.upper for j in js]),
            np.array([j.velocity for j in js]),
        )

    def forward_kinematics(self, arm: str, q: np.ndarray, link: str | None = None) -> np.ndarray:
        """T_world_link (the arm's tool frame by default) for joint positions q (7,)."""
        spec = arm_spec(arm)
        q = _check_q(q)
        T, _, _ = self._fk(spec, q, link or spec.tool_link)
        return T

    def _fk(self, spec: ArmSpec, q: np.ndarray, link: str):
        values = dict(zip(spec.joints, q, strict=True))
        T = np.eye(4)
        axes, origins = [], []
        for joint in self.chain(link):
            T = T @ joint.origin
            if joint.kind in ("revolute", "continuous"):
                angle = values.get(joint.name, 0.0)
                if joint.name in values:
                    axes.append(T[:3, :3] @ joint.axis)
                    origins.append(T[:3, 3].copy())
                R = np.eye(4)
                R[:3, :3] = _axis_angle(joint.axis / np.linalg.norm(joint.axis), angle)
                T = T @ R
        return T, np.array(axes), np.array(origins)


def _check_q(q) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    if q.shape != (7,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q: expected 7 finite joint positions, got shape {q.shape}")
    return q


@cache
def robot_model() -> RobotModel:
    return RobotModel()


class RobotBody:
    """The robot in a world's physics: the URDF's body, its link and joint indices, the wrist
    force/torque sensors, and what the robot measures of itself (joint positions, link poses,
    wrist wrenches)."""

    def __init__(self, physics: Physics) -> None:
        self._physics = physics
        self.model = robot_model()
        flags = pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
        self.body: int = physics(
            pb.loadURDF, str(resolved_urdf_path()), useFixedBase=True, flags=flags
        )
        self._links: dict[str, int] = {physics(pb.getBodyInfo, self.body)[0].decode(): -1}
        self._joints: dict[str, int] = {}
        for j in range(physics(pb.getNumJoints, self.body)):
            info = physics(pb.getJointInfo, self.body, j)
            self._joints[info[1].decode()] = j
            self._links[info[12].decode()] = j
        self._link_names = {i: n for n, i in self._links.items()}
        self._link_arm = {
            index: next((a for a in ARMS if name.startswith(a + "_")), "torso")
            for name, index in self._links.items()
        }
        # Wrist force/torque sensors: the fixed joints between each flange and its gripper.
        self._wrist_joints = {"left": self._links["left_vacuum_tool"],
                              "right": self._links["right_panda_hand"]}  # fmt: skip
        for joint in self._wrist_joints.values():
            physics(pb.enableJointForceTorqueSensor, self.body, joint, 1)

    def link_index(self, link: str) -> int:
        """PyBullet's index of the named link (-1: the torso, the base)."""
        if link not in self._links:
            raise ValueError(f"link: no robot link named {link!r}")
        return self._links[link]

    @property
    def link_indices(self) -> tuple[int, ...]:
        """Every link's index, the base's (-1) first."""
        return tuple(sorted(self._links.values()))

    def link_name(self, index: int) -> str:
        return self._link_names.get(index, str(index))

    def arm_of_link(self, index: int) -> str:
        """The arm the link belongs to: 'left', 'right' or 'torso'."""
        return self._link_arm.get(index, "torso")

    def joint_indices(self, joints) -> list[int]:
        """PyBullet's indices of the named joints."""
        return [self._joints[n] for n in joints]

    def joint_positions(self, arm: str) -> np.ndarray:
        joints = self.joint_indices(arm_spec(arm).joints)
        states = self._physics(pb.getJointStates, self.body, joints)
        return np.array([s[0] for s in states])

    def tool_pose(self, arm: str) -> np.ndarray:
        """T_world_tool of the arm's tool frame (vacuum cup face / hand TCP), as simulated."""
        return self.link_pose(arm_spec(arm).tool_link)

    def wrist_wrench(self, arm: str) -> np.ndarray:
        """The arm's wrist force/torque sensor (between flange and gripper): (Fx, Fy, Fz, Mx, My,
        Mz) in newtons and newton-metres, in the gripper's frame. It carries the gripper's and the
        held object's weight and every contact force on them."""
        joint = self._wrist_joints[arm_spec(arm).side]
        state = self._physics(pb.getJointState, self.body, joint)
        return np.array(state[2], dtype=np.float64)

    def link_pose(self, link: str) -> np.ndarray:
        """T_world_link of the URDF link frame."""
        index = self.link_index(link)
        if index < 0:
            return np.eye(4)
        state = self._physics(pb.getLinkState, self.body, index, computeForwardKinematics=1)
        return pose_matrix(state[4], state[5])

    def link_poses(self, indices) -> dict[int, np.ndarray]:
        """T_world_link of the links with these indices (none the base's), in one call."""
        states = self._physics(
            pb.getLinkStates, self.body, list(indices), computeForwardKinematics=1
        )
        return {
            index: pose_matrix(state[4], state[5])
            for index, state in zip(indices, states, strict=True)
        }

    def link_inertial_pose(self, link: str) -> np.ndarray:
        """T_world of the link's centre-of-mass frame: PyBullet's constraint frames are given
        relative to it, not to the URDF link frame of `link_pose`."""
        state = self._physics(
            pb.getLinkState, self.body, self.link_index(link), computeForwardKinematics=1
        )
        return pose_matrix(state[0], state[1])
