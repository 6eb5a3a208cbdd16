"""The grippers: the vacuum cup on the left arm, the parallel-jaw hand on the right."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pybullet as pb

from .. import _core
from .config import FingerConfig, VacuumConfig
from .physics import Physics, matrix_to_pose
from .robot import ARM_SPECS, FINGER_JOINTS, FINGER_MAX_OPENING, RobotBody
from .scene import Scene

CUP_LINK = "left_suction_cup"
# The seal model's rays start this far behind the cup's face (a convex surface stands into the
# cup) and reach this far along the axis, metres.
RAY_START = 0.02
RAY_LENGTH = 0.04
# The bellows' moments are applied once per physics step: their stiffness and damping are kept
# within these shares of inertia / step² and inertia / step, where the explicit step stays stable
# beside the seal's constraint. The inertia is the object's own, about its centre of mass: within
# a step the moment turns the body about it, and the seal's pivot constraint answers only in the
# solver's next pass. (Limits on the inertia about the pivot, with its parallel-axis term, let a
# 0.118 kg mug held on its side spin up to 10 rad/s in a carry and break its seal at 1.15 times
# its capacity. At a stiffness of inertia / step² a 0.14 kg box of 10 cm tipped 16 degrees and
# broke its seal on the lift; at a quarter of it it holds. Tilt damped up to inertia / step let
# the mug's cup touch the rim in an insertion that half of it does not.)
STABLE_STIFFNESS = 0.25
STABLE_DAMPING = 0.5
# Twisting is damped up to inertia / step: at 0.5 a sugar box the hand pushed off centre turned
# 20 degrees on the cup (the bellows' 0.1 N m s halved), at 1 it stays square as before.
STABLE_TWIST_DAMPING = 1.0


def _ray_origins(cup_radius: float) -> np.ndarray:
    """Origins of the rays that sample the surface under the cup, in the tool's frame: the axis
    and 16 rays on each of five rings out to the lip, RAY_START behind the face."""
    angles = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
    rings = [np.zeros((1, 2))] + [
        cup_radius * f * np.column_stack((np.cos(angles), np.sin(angles)))
        for f in (0.25, 0.5, 0.75, 0.9, 1.0)
    ]
    xy = np.vstack(rings)
    return np.column_stack((xy, np.full(len(xy), -RAY_START)))


def surface_under(
    vertices: np.ndarray, triangles: np.ndarray, xy: np.ndarray, z_min: float, z_max: float
) -> np.ndarray:
    """Where lines parallel to z through the points `xy` (Kx2) first meet a triangle mesh
    (`vertices` Nx3 in the lines' frame) between `z_min` and `z_max`: the hits, one per line that
    meets it (Mx3)."""
    tri = vertices[np.asarray(triangles)]  # T x 3 x 3
    low, high = tri.min(axis=1), tri.max(axis=1)
    reach = np.abs(xy).max() if len(xy) else 0.0
    keep = (
        (high[:, 2] >= z_min) & (low[:, 2] <= z_max)
        & np.all(high[:, :2] >= -reach, axis=1) & np.all(low[:, :2] <= reach, axis=1)
    )  # fmt: skip
    tri = tri[keep]
    if len(tri) == 0 or len(xy) == 0:
        return np.zeros((0, 3))
    # Triangles seen edge-on along z are met by no line.
    edge = tri[:, 1:, :2] - tri[:, :1, :2]
    det = edge[:, 0, 0] * edge[:, 1, 1] - edge[:, 0, 1] * edge[:, 1, 0]
    tri, det = tri[np.abs(det) > 1e-14], det[np.abs(det) > 1e-14]
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    # Barycentric coordinates of each line's point in each triangle's xy projection.
    v0, v1 = (b - a)[:, :2], (c - a)[:, :2]
    d = xy[:, None, :] - a[None, :, :2]  # K x T x 2
    u = (d[..., 0] * v1[:, 1] - d[..., 1] * v1[:, 0]) / det
    v = (v0[:, 0] * d[..., 1] - v0[:, 1] * d[..., 0]) / det
    inside = (u >= -1e-12) & (v >= -1e-12) & (u + v <= 1 + 1e-12)
    z = a[:, 2] + u * (b - a)[:, 2] + v * (c - a)[:, 2]  # K x T
    z = np.where(inside & (z >= z_min) & (z <= z_max), z, np.inf)
    first = z.min(axis=1)
    hit = np.isfinite(first)
    return np.column_stack((xy[hit], first[hit]))


def _object_contact_links(robot: RobotBody, arm: str, engaged: bool) -> set[int]:
    """Links of the arm that may touch the object: its gripper's contact surfaces, and the whole
    gripper while it is `engaged` (holding or closed)."""
    spec = ARM_SPECS[arm]
    names = spec.contact_links + (spec.gripper_links if engaged else ())
    return {robot.link_index(n) for n in names}


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """The rotation vector (axis times angle, radians) of a rotation matrix."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_rotvec()


class Vacuum:
    """The suction cup of the vacuum grasps (paper Sec. V): it seals where its face is pressed on
    a surface that the seal model (`cplace.assess_seal`, the grasp sampler's) accepts on the
    object's true surface (`assess`), holds the object by that seal, and the seal breaks when
    the pull, shear and moment on it exceed its capacity for long enough (the object drops).

    The cup complies as a bellows does (`VacuumConfig.compliance = "bellows"`): the seal is a
    pivot at the cup's face about which the object tilts and twists against the bellows'
    springs (stiffer once folded flat), and the seal slides over the surface when the shear
    exceeds its friction, which the vacuum's pressing sets. A heavy or off-centre object so
    sags, swings during fast motions and creeps in the cup, as on a real robot. "rigid" fixes the
    object to the cup instead."""

    def __init__(self, physics: Physics, config: VacuumConfig, robot: RobotBody, scene: Scene):
        self._physics = physics
        self._config = config
        self._robot = robot
        self._scene = scene
        self._cup = robot.link_index(CUP_LINK)
        # The rays that sample the true surface under the cup, for the seal model.
        self._ray_origins = _ray_origins(config.seal.cup_radius)
        self.on = False  # the vacuum is switched on
        self._constraint: int | None = None  # the seal, while it holds the object
        self._bellows = config.compliance == "bellows"
        # Bellows: the object's orientation in the cup's frame at rest, and the seal's point on
        # the object (its centre-of-mass frame), which moves when the seal slides.
        self._R_cup_object_rest = np.eye(3)
        self._pivot_object = np.zeros(3)
        self._limit_inertias = (np.inf, np.inf)  # tilting, twisting (set when sealed)
        self.tilt = 0.0  # the bellows' tilt off the rest orientation at the last step, radians
        self._moment = np.zeros(3)  # the bellows' moment applied in the last step, N m
        self.slide = 0.0  # how far the seal has slid over the surface since it formed, metres
        self._attached_at = 0.0  # simulated time the seal formed
        self._overload = 0.0  # seconds the seal has been overloaded without a break
        self.load = 0.0  # the seal's load at the last step: 1 is its capacity
        self.drops = 0  # seals broken by an overload
        # A seal broken by an overload leaks: the cup seals again only when the vacuum is
        # switched on anew (else it would re-seal at once while the object still touches it).
        self._broken = False

    @property
    def holding(self) -> bool:
        """The cup holds the object (its pressure sensor)."""
        return self._constraint is not None

    def object_contact_links(self) -> set[int]:
        """The left arm's links that may touch the object now."""
        return _object_contact_links(self._robot, "left", self.holding)

    def suction(self, on: bool) -> bool:
        """Switches the vacuum on or off; returns whether an object is held afterwards."""
        if not isinstance(on, bool):
            raise TypeError(f"on: expected a bool, got {type(on).__name__}")
        self.on = on
        self._broken = False
        if not on:
            self._release()
        else:
            self._try_attach()
        return self.holding

    def _release(self) -> None:
        if self._constraint is not None:
            self._physics(pb.removeConstraint, self._constraint)
            self._constraint = None
            if self._bellows:
                self._collide_cup(True)
        self._overload = 0.0

    def _collide_cup(self, enable: bool) -> None:
        self._physics(
            pb.setCollisionFilterPair, self._robot.body, self._scene.truth.body, self._cup, -1,
            int(enable),
        )  # fmt: skip

    def _seal(self, cup_point, object_point, q_object_cup) -> None:
        """Seals the object to the cup: `cup_point` in the cup's inertial frame coincides with
        `object_point` in the object's, with the cup turned by `q_object_cup` in the object's
        (fixed, or the rest orientation of the bellows' springs)."""
        self._constraint = self._physics(
            pb.createConstraint,
            self._robot.body,
            self._cup,
            self._scene.truth.body,
            -1,
            pb.JOINT_POINT2POINT if self._bellows else pb.JOINT_FIXED,
            [0, 0, 0],
            list(cup_point),
            list(object_point),
            [0, 0, 0, 1],
            list(q_object_cup),
        )
        self._physics(
            pb.changeConstraint, self._constraint, maxForce=5.0 * self._config.holding_force
        )
        if self._bellows:
            # The bellows, not the cup's rigid rim, carry the moment: the rim does not collide
            # with the sealed object.
            self._collide_cup(False)
            # The springs' rest: the object as it is now, in the cup link's frame.
            R_world_object = self._scene.object_inertial_pose()[:3, :3]
            self._R_cup_object_rest = self._robot.link_pose(CUP_LINK)[:3, :3].T @ R_world_object
            self._pivot_object = np.asarray(object_point, dtype=np.float64)
            self._limit_inertias = self._step_inertias()
            self.tilt = self.slide = 0.0
            self._moment = np.zeros(3)

    def _step_inertias(self) -> tuple[float, float]:
        """The object's least moment of inertia about its centre of mass across the cup's axis
        (tilting on the bellows), and about the cup's axis (twisting), kg m^2."""
        shape = self._scene.truth.shape
        R_object = self._scene.object_pose()[:3, :3]  # shape.inertia is in the object's axes
        inertia = R_object @ shape.inertia @ R_object.T
        axis = self._robot.link_pose(CUP_LINK)[:3, 2]
        across = np.linalg.svd(np.eye(3) - np.outer(axis, axis))[0][:, :2]
        i_tilt = float(np.linalg.eigvalsh(across.T @ inertia @ across).min())
        return i_tilt, float(axis @ inertia @ axis)

    def apply_control(self) -> None:
        """Before a physics step: the bellows' spring and damping moments between the cup and
        the sealed object (equal and opposite, so that the wrist's sensor feels them)."""
        if not (self._bellows and self._constraint is not None):
            return
        self._moment = torque = self._bellows_moment()
        body, cup = self._scene.truth.body, self._cup
        self._physics(pb.applyExternalTorque, body, -1, list(torque), pb.WORLD_FRAME)
        self._physics(pb.applyExternalTorque, self._robot.body, cup, list(-torque), pb.WORLD_FRAME)

    def _bellows_moment(self) -> np.ndarray:
        """The moment the bellows exert on the object (world frame, N m)."""
        v = self._config
        T_cup = self._robot.link_pose(CUP_LINK)
        axis = T_cup[:3, 2]
        R_object = self._scene.object_inertial_pose()[:3, :3]
        R_rest = T_cup[:3, :3] @ self._R_cup_object_rest
        error = _rotation_vector(R_object @ R_rest.T)  # world frame: rest -> now
        twist = np.dot(error, axis) * axis
        tilt = error - twist
        self.tilt = float(np.linalg.norm(tilt))
        k_tilt = v.tilt_stiffness * (10.0 if self.tilt > math.radians(v.max_tilt_deg) else 1.0)
        # Applied once per step (explicitly), a damping near inertia / step or a stiffness near
        # inertia / step² overshoots and grows every step: a light, small object (a 0.14 kg box
        # of 10 cm) tipped on the bellows and broke its seal on the lift. Beyond the limits
        # (STABLE_*) the bellows are as stiff as the step can show.
        dt, (i_tilt, i_twist) = self._physics.time_step, self._limit_inertias
        k_tilt = min(k_tilt, STABLE_STIFFNESS * i_tilt / dt**2)
        k_twist = min(v.twist_stiffness, STABLE_STIFFNESS * i_twist / dt**2)
        c_tilt = min(v.angular_damping, STABLE_DAMPING * i_tilt / dt)
        c_twist = min(v.angular_damping, STABLE_TWIST_DAMPING * i_twist / dt)
        _, w_object = self._physics(pb.getBaseVelocity, self._scene.truth.body)
        w_cup = self._physics(pb.getLinkState, self._robot.body, self._cup, 1)[7]
        relative = np.asarray(w_object) - np.asarray(w_cup)
        spin = np.dot(relative, axis) * axis
        return -k_tilt * tilt - k_twist * twist - c_tilt * (relative - spin) - c_twist * spin

    def _try_attach(self) -> None:
        v = self._config
        points = self._physics(
            pb.getClosestPoints,
            self._robot.body,
            self._scene.truth.body,
            v.attach_distance,
            linkIndexA=self._cup,
        )
        if not points:
            return
        T_tip = self._robot.tool_pose("left")
        axis = T_tip[:3, 2]
        best = min(points, key=lambda c: c[8])
        # The face of the cup must be what touches: the contact lies near the tool axis' tip.
        contact = np.asarray(best[6])
        offset = contact - T_tip[:3, 3]
        if (
            abs(np.dot(offset, axis)) > v.attach_distance + 0.002
            or np.linalg.norm(offset - np.dot(offset, axis) * axis) > 0.012
        ):
            return
        # And the surface under it must be one the cup seals on (the sampler's model).
        if not self.assess(T_tip).seals:
            return
        self._seal_at(contact)
        self._attached_at = self._physics.time
        self._overload = 0.0

    def assess(self, T_world_tip: np.ndarray | None = None) -> _core.SealAssessment:
        """The seal model (`cplace.assess_seal`, the grasp sampler's) on the object's true
        surface under the cup with its face at `T_world_tip` (the left tool's frame: +z the
        cup's axis into the surface; default: where the cup is now). The surface is sampled by
        rays along the axis, on rings out to beyond the lip, onto the object's surface mesh."""
        T_tip = self._robot.tool_pose("left") if T_world_tip is None else T_world_tip
        T_tip_object = np.linalg.inv(np.asarray(T_tip)) @ self._scene.object_pose()
        shape = self._scene.truth.shape
        vertices = shape.surface_vertices @ T_tip_object[:3, :3].T + T_tip_object[:3, 3]
        points = surface_under(vertices, shape.surface_triangles, self._ray_origins[:, :2],
                               -RAY_START, RAY_LENGTH - RAY_START)  # fmt: skip
        return _core.assess_seal(points, self._config.seal)

    def _seal_at(self, point) -> None:
        """Seals the object to the cup as they are now, the seal at the world `point`."""
        T_world_cup = self._robot.link_inertial_pose(CUP_LINK)
        T_inertial_world = np.linalg.inv(self._scene.object_inertial_pose())
        pivot_cup = np.linalg.inv(T_world_cup) @ np.append(point, 1.0)
        pivot_obj = T_inertial_world @ np.append(point, 1.0)
        R_rel = T_inertial_world[:3, :3] @ T_world_cup[:3, :3]
        _, q_rel = matrix_to_pose(np.block([[R_rel, np.zeros((3, 1))], [np.zeros((1, 3)), 1]]))
        self._seal(pivot_cup[:3], pivot_obj[:3], q_rel)

    def _slide(self, tangential: np.ndarray, shear: float, pull: float) -> None:
        """The seal slides over the surface while the shear exceeds its friction: the object
        moves against the cup along the shear it bears (the constraint's force on the object is
        the opposite of that on the cup)."""
        v = self._config
        limit = v.slide_friction * max(0.0, v.holding_force - pull)
        if shear <= limit or shear <= 0:
            return
        step = (shear - limit) / v.slide_damping * self._physics.time_step
        direction = -tangential / shear  # the object's way, world frame
        R_object = self._scene.object_inertial_pose()[:3, :3]
        # The object's point at the cup moves the opposite way over the object.
        self._pivot_object = self._pivot_object - R_object.T @ (direction * step)
        self._physics(
            pb.changeConstraint,
            self._constraint,
            jointChildPivot=list(self._pivot_object),
            maxForce=5.0 * v.holding_force,
        )
        self.slide += step

    def disturb_held_object(self, T_cup_delta: np.ndarray) -> None:
        """Makes the object held by the vacuum slip in the cup: moves it by `T_cup_delta` (a rigid
        motion in the suction cup's frame, e.g. a slide along the face and a turn about the cup's
        axis) and re-seals it there. A disturbance of the simulated world, for experiments on
        in-hand motion; the pipeline never calls it."""
        T = np.asarray(T_cup_delta, dtype=np.float64)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ValueError("T_cup_delta: expected a finite 4x4 rigid transform")
        if self._constraint is None:
            raise RuntimeError("disturb_held_object: the vacuum holds no object")
        T_world_cup = self._robot.link_pose(CUP_LINK)
        moved = T_world_cup @ T @ np.linalg.inv(T_world_cup) @ self._scene.object_pose()
        body = self._scene.truth.body
        # The object keeps moving with the arm: its velocity is carried over to the moved pose
        # (a rigid motion's, about the new centre of mass), not zeroed, which would make the
        # seal jerk it to the arm's speed in one step and break.
        linear, angular = (np.asarray(v) for v in self._physics(pb.getBaseVelocity, body))
        com_before = self._scene.object_inertial_pose()[:3, 3]
        self._physics(pb.removeConstraint, self._constraint)
        self._scene.set_object_pose(moved)
        com_after = self._scene.object_inertial_pose()[:3, 3]
        # The body turns as the arm does, whatever its pose in the cup: its angular velocity is
        # the same, and its new centre of mass moves with it.
        self._physics(
            pb.resetBaseVelocity,
            body,
            list(linear + np.cross(angular, com_after - com_before)),
            list(angular),
        )
        # Re-seal at the cup's face where the object is now (the seal itself is kept: this is a
        # slip, not a release).
        self._seal_at(self._robot.tool_pose("left")[:3, 3])

    def update(self) -> None:
        """After a physics step: seals when the vacuum is on and the cup meets a surface; judges
        the seal's load and breaks it after a sustained overload."""
        if not self.on:
            return
        if self._constraint is None:
            if not self._broken:
                self._try_attach()
            return
        v = self._config
        state = np.asarray(self._physics(pb.getConstraintState, self._constraint))
        # The force on the cup: PyBullet reports a fixed constraint's on the parent (the cup),
        # a point-to-point one's on the child (the object). The bellows pass their springs'
        # moment; a fixed seal, the constraint's.
        force = -state[:3] if self._bellows else state[:3]
        moment = self._moment if self._bellows else state[3:]
        axis = self._robot.tool_pose("left")[:3, 2]
        # The constraint force acts on the cup (parent): pulling it along its axis is tension.
        pull = max(0.0, float(np.dot(force, axis)))
        tangential = force - np.dot(force, axis) * axis
        shear = float(np.linalg.norm(tangential))
        if self._bellows and self._physics.time - self._attached_at >= v.seal_time:
            self._slide(tangential, shear, pull)
        load = (
            pull / v.holding_force
            + shear / (v.shear_coefficient * v.holding_force)
            + float(np.linalg.norm(moment)) / v.moment_capacity
        )
        self.load = load
        if self._physics.time - self._attached_at < v.seal_time:
            return  # the seal is still forming; the constraint settles the contact meanwhile
        if load > 1.0:
            self._overload += self._physics.time_step
            if self._overload >= v.overload_time:
                self._release()
                self._broken = True
                self.drops += 1
        else:
            self._overload = 0.0


class Fingers:
    """The parallel-jaw hand of the finger grasps (paper Sec. V): two position-controlled fingers
    that close with the configured force and stop where they meet the object.

    The fingers are coupled as the Panda hand's are (one motor drives both through a rack, the
    URDF's mimic joint): a gear constraint keeps their openings equal. PyBullet does not enforce
    mimic joints, and two fingers driven apart hold an object between them in neutral balance:
    it drifted about 20 mm along the closing axis in a carry."""

    def __init__(
        self,
        physics: Physics,
        config: FingerConfig,
        robot: RobotBody,
        step: Callable[[], None],
    ) -> None:
        self._physics = physics
        self._config = config
        self._robot = robot
        self._step = step  # one physics step of the world
        self._joints = robot.joint_indices(FINGER_JOINTS)
        self._target = 0.5 * FINGER_MAX_OPENING  # each finger's joint position, metres
        self._force = config.force  # each finger's squeeze now, newtons
        self._closed = False
        pads = [robot.link_index(n) for n in ("right_panda_leftfinger", "right_panda_rightfinger")]
        physics(pb.setCollisionFilterPair, robot.body, robot.body, *pads, 0)
        for link in pads:
            physics(
                pb.changeDynamics,
                robot.body,
                link,
                lateralFriction=config.friction,
                spinningFriction=0.01,
            )
        for joint in self._joints:
            physics(pb.resetJointState, robot.body, joint, self._target)
        coupling = physics(
            pb.createConstraint, robot.body, pads[0], robot.body, pads[1],
            jointType=pb.JOINT_GEAR, jointAxis=[1, 0, 0],
            parentFramePosition=[0, 0, 0], childFramePosition=[0, 0, 0],
        )  # fmt: skip
        physics(pb.changeConstraint, coupling, gearRatio=-1, erp=0.1, maxForce=config.force)

    @property
    def closed(self) -> bool:
        """The hand was last commanded closed (it grips, or closed on nothing)."""
        return self._closed

    def object_contact_links(self) -> set[int]:
        """The right arm's links that may touch the object now."""
        return _object_contact_links(self._robot, "right", self._closed)

    def apply_control(self) -> None:
        """Commands the fingers' joints to the target with the configured force and speed."""
        for joint in self._joints:
            self._physics(
                pb.setJointMotorControl2,
                self._robot.body,
                joint,
                pb.POSITION_CONTROL,
                targetPosition=self._target,
                force=self._force,
                maxVelocity=self._config.speed,
            )

    def width(self) -> float:
        """Distance between the Panda hand's finger pads, metres."""
        states = self._physics(pb.getJointStates, self._robot.body, self._joints)
        return float(sum(s[0] for s in states))

    def _run(self, target_width: float, timeout: float) -> float:
        self._target = 0.5 * target_width
        still, last = 0, self.width()
        for _ in range(int(timeout / self._physics.time_step)):
            self._step()
            width = self.width()
            still = still + 1 if abs(width - last) < 2e-5 else 0
            last = width
            if still >= 12:
                break
        return self.width()

    def close(self, timeout: float = 1.5, force: float | None = None) -> float:
        """Closes the hand until the fingers stop, squeezing with `force` newtons (default: the
        configured force; at most that); returns the width (0 when nothing is between them)."""
        if force is None:
            force = self._config.force
        if not 0 < force <= self._config.force:
            raise ValueError(f"force: expected (0, {self._config.force}] newtons, got {force!r}")
        self._closed = True
        self._force = force
        return self._run(0.0, timeout)

    def open(self, width: float = FINGER_MAX_OPENING, timeout: float = 1.5) -> float:
        """Opens the hand to `width` metres between the pads; returns the width reached."""
        if not 0 <= width <= FINGER_MAX_OPENING:
            raise ValueError(f"width: expected [0, {FINGER_MAX_OPENING}] metres, got {width!r}")
        self._closed = False
        self._force = self._config.force
        return self._run(width, timeout)
