"""What the wrist feels of a held object (issue 18): its mass and its centre of mass, from still
readings of the wrist's force/torque sensor.

Held still, the gripper and its load hang on the sensor: the force is their weight, the torque
their weight's moment, M = r x F. The robot's own description gives the gripper's share (its
links' `<inertial>` masses and origins) and the sensor's frame; taken off, the rest is the
object's weight and the line through its centre of mass along gravity. A second reading with the
tool turned (gravity another way in the tool frame) crosses that line: the point. With one
orientation only, the point along the line comes from a prior (e.g. the centroid of the object's
model in the grasp).

The sensor's convention (PyBullet's joint reaction, checked in the simulator): the wrench the
flange exerts on the gripper and what it holds, about the origin of the gripper link's
centre-of-mass frame (its `<inertial><origin>`), in that frame's axes. For the vacuum that frame
is 5 cm out from the flange, the tool frame axes': a still, empty gripper reads +2.65 N up.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..urdf import subtree_inertials

GRAVITY = (0.0, 0.0, -9.81)  # world frame (z up), m/s^2
MIN_SPREAD_DEG = 20.0  # readings this far apart in gravity's direction (tool frame) locate
TARE_MATCH_DEG = 5.0  # a tare at most this far from a reading's orientation compensates it
MIN_MASS = 0.01  # kilograms: a lighter load has no centre of mass to speak of


@dataclass(frozen=True)
class LoadEstimate:
    """The held object as the wrist weighs it.

    mass: kilograms (the gripper's own taken off).
    com_tool: the centre of mass in the arm's tool frame (the vacuum's cup face), metres; NaN
    when the mass is below `MIN_MASS`.
    readings: how many readings it comes from.
    located: the readings span at least `MIN_SPREAD_DEG` of orientation and fix the point; False:
    only the line along gravity is measured, the point on it is the one nearest the prior.
    residual: root mean square of the torque fit's residuals over the readings, N m.
    """

    mass: float
    com_tool: np.ndarray
    readings: int
    located: bool
    residual: float


def _wrench(wrench) -> np.ndarray:
    w = np.asarray(wrench, dtype=np.float64)
    if w.shape != (6,) or not np.all(np.isfinite(w)):
        raise ValueError(f"wrench: expected 6 finite values (Fx, Fy, Fz, Mx, My, Mz), got {w}")
    return w


def _rigid(T, name: str) -> np.ndarray:
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"{name}: expected a finite 4x4 rigid transform")
    R = T[:3, :3]
    if (
        not np.allclose(T[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9)
        or not np.allclose(R.T @ R, np.eye(3), atol=1e-6)
        or np.linalg.det(R) < 0
    ):
        raise ValueError(f"{name}: expected a rigid transform (a rotation and a translation)")
    return T


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    c = np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return math.degrees(math.acos(float(np.clip(c, -1.0, 1.0))))


class WristLoadEstimator:
    """The held object's mass and centre of mass from the arm's wrist force/torque readings.

    kinematics: the robot's own `cplace.RobotModel` (its URDF and robot description name the
    arm's gripper links and tool frame).
    arm: the arm's name.
    urdf_text: the robot's description; by default the file `kinematics` was read from.
    T_tool_sensor: the sensor's frame in the tool frame; by default the simulated sensor's (the
    gripper's root link's centre-of-mass frame, see the module's docstring).
    gravity: in the world frame of the tool poses.

    Add readings with the arm still and the object held (`add`), optionally "tare" readings
    without a load (`tare`), which then compensate the gripper's weight at their orientation
    instead of its model. Average a reading over a few physics steps or sensor samples, after the
    arm and a compliant grasp have settled.
    """

    def __init__(
        self,
        kinematics: _core.RobotModel,
        arm: str,
        urdf_text: str | None = None,
        T_tool_sensor: np.ndarray | None = None,
        gravity=GRAVITY,
    ) -> None:
        if arm not in kinematics.arm_names:
            raise ValueError(f"arm: expected one of {kinematics.arm_names}, got {arm!r}")
        self.arm = arm
        self.gravity = np.asarray(gravity, dtype=np.float64)
        if self.gravity.shape != (3,) or not np.linalg.norm(self.gravity) > 0:
            raise ValueError(f"gravity: expected a non-zero 3-vector, got {gravity}")
        if urdf_text is None:
            with open(kinematics.urdf_path, encoding="utf-8") as f:
                urdf_text = f.read()
        arms = _core.RobotModel.arms_from_file(_core.RobotModel.arms_path(kinematics.urdf_path))
        gripper_links = next(a.gripper_links for a in arms if a.name == arm)
        root = ET.fromstring(urdf_text)
        # The sensor sits below the gripper's root: the gripper link no other gripper link holds.
        held = {
            j.find("child").get("link")
            for j in root.findall("joint")
            if j.find("parent").get("link") in gripper_links
        }
        gripper = next(link for link in gripper_links if link not in held)
        links = subtree_inertials(root, gripper)
        tool = next((i.pose for i in links if i.link == kinematics.tip_link(arm)), None)
        if tool is None:
            raise ValueError(f"kinematics: the tool frame of arm {arm!r} is not on its gripper")
        T_tool_gripper = np.linalg.inv(tool)
        self.T_tool_sensor = (
            T_tool_gripper @ links[0].origin
            if T_tool_sensor is None
            else _rigid(T_tool_sensor, "T_tool_sensor")
        )
        # The gripper's own mass and centre of mass (tool frame), every joint of it at zero.
        self.gripper_mass = sum(i.mass for i in links)
        moment = sum(i.mass * (i.pose @ i.origin)[:3, 3] for i in links)
        com = moment / self.gripper_mass if self.gripper_mass > 0 else np.zeros(3)
        self.gripper_com = (T_tool_gripper @ np.append(com, 1.0))[:3]
        self._readings: list[tuple[np.ndarray, np.ndarray]] = []  # (wrench, gravity), tool frame
        self._tares: list[tuple[np.ndarray, np.ndarray]] = []

    def _in_tool(self, wrench, T_world_tool) -> tuple[np.ndarray, np.ndarray]:
        """(the flange's wrench on the gripper about the tool origin, gravity), tool frame."""
        w, T = _wrench(wrench), _rigid(T_world_tool, "T_world_tool")
        R, p = self.T_tool_sensor[:3, :3], self.T_tool_sensor[:3, 3]
        force = R @ w[:3]
        return np.r_[force, R @ w[3:] + np.cross(p, force)], T[:3, :3].T @ self.gravity

    def add(self, wrench, T_world_tool) -> None:
        """One reading (Fx, Fy, Fz, Mx, My, Mz: newtons, newton-metres, as the sensor gives it)
        with the arm still and the object held, the tool at `T_world_tool`."""
        self._readings.append(self._in_tool(wrench, T_world_tool))

    def tare(self, wrench, T_world_tool) -> None:
        """One reading without a load: it compensates the readings at its orientation (within
        `TARE_MATCH_DEG`), which then need no gripper model (nor a zeroed sensor)."""
        self._tares.append(self._in_tool(wrench, T_world_tool))

    def load_on_tool(self, wrench, T_world_tool) -> _core.GraspLoad:
        """What the object loads the tool with in one reading, moving or still (tool frame: the
        force on the tool and its moment about the tool's origin, the gripper's own weight taken
        off): for judging the seal as the load comes on it, as in a lift."""
        load = self._object_wrench(*self._in_tool(wrench, T_world_tool))
        return _core.GraspLoad(load[:3], load[3:])

    def clear(self, tares: bool = False) -> None:
        """Forgets the readings (a new object), and with `tares` the tares too."""
        self._readings.clear()
        if tares:
            self._tares.clear()

    def _object_wrench(self, wrench: np.ndarray, gravity: np.ndarray) -> np.ndarray:
        """The object's own weight and its moment about the tool origin (tool frame)."""
        tare = min(self._tares, key=lambda t: _angle_deg(t[1], gravity), default=None)
        if tare is not None and _angle_deg(tare[1], gravity) <= TARE_MATCH_DEG:
            unloaded = tare[0]
        else:
            weight = self.gripper_mass * gravity
            unloaded = -np.r_[weight, np.cross(self.gripper_com, weight)]
        return -(wrench - unloaded)  # what balances the flange's share is the object's

    def estimate(self, prior_com_tool=None) -> LoadEstimate | None:
        """The load from the readings so far (None without any).

        mass: the mean weight along gravity over the readings. Centre of mass: the least-squares
        point c of c x W_i = M_i (weights and moments in the tool frame). With the readings all
        within `MIN_SPREAD_DEG` of one orientation, the point of the measured line nearest
        `prior_com_tool` (tool frame; by default the tool's origin), and `located` is False.
        """
        if not self._readings:
            return None
        prior = np.zeros(3) if prior_com_tool is None else np.asarray(prior_com_tool, float)
        if prior.shape != (3,) or not np.all(np.isfinite(prior)):
            raise ValueError(f"prior_com_tool: expected 3 finite values, got {prior_com_tool}")
        gravities = np.array([g for _, g in self._readings])
        loads = np.array([self._object_wrench(w, g) for w, g in self._readings])
        weights, moments = loads[:, :3], loads[:, 3:]
        g = float(np.linalg.norm(self.gravity))
        mass = float(np.mean(np.einsum("ij,ij->i", weights, gravities)) / g**2)
        n = len(loads)
        spread = max(_angle_deg(a, b) for a in gravities for b in gravities)
        located = spread >= MIN_SPREAD_DEG
        if mass < MIN_MASS:  # nothing held: what is left of the moments is the residual
            residual = float(np.sqrt(np.sum(moments**2) / n))
            return LoadEstimate(mass, np.full(3, np.nan), n, False, residual)
        # c x W = -[W]x c = M, stacked over the readings.
        A = np.concatenate([-_skew(w) for w in weights])
        b = moments.reshape(-1)
        if located:
            com = np.linalg.lstsq(A, b, rcond=None)[0]
        else:
            # Only the plane across the mean weight is measured; the prior gives the rest.
            axis = weights.sum(axis=0) / np.linalg.norm(weights.sum(axis=0))
            plane = np.linalg.svd(np.eye(3) - np.outer(axis, axis))[0][:, :2]
            com = plane @ np.linalg.lstsq(A @ plane, b, rcond=None)[0] + axis * (axis @ prior)
        residual = float(np.sqrt(np.sum((A @ com - b) ** 2) / n))
        return LoadEstimate(mass, com, n, located, residual)


def rotation_about(axis, angle: float) -> np.ndarray:
    """The 3x3 rotation by `angle` radians about the unit vector `axis` (Rodrigues)."""
    k = _skew(np.asarray(axis, dtype=np.float64))
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * k @ k


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
