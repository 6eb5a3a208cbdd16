"""The simulated world (PyBullet): the dual-arm robot, its grippers, the table with the opening,
the object and the RGB-D sensor.

The wall between the pipeline and the truth: a `World` gives the pipeline camera frames (with
the target mask), the table height, the opening's pose and size, and the robot's own state and
commands. The object's true shape and pose live in a `GroundTruth` that only `world.judge`
reads; the pipeline must not touch `world.judge`.
"""

from __future__ import annotations

import itertools
import math
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pybullet as pb
import trimesh

from cplace import CameraIntrinsics, MeshRasterizer, Opening
from cplace import RobotModel as CoreRobotModel
from cplace.objects import ObjectShape, StablePose, builtin_object, load_mesh_object, stable_poses
from cplace.objects.library import with_mass

from .camera import (
    LABEL_FLOOR,
    LABEL_RECEPTACLE,
    LABEL_TABLE,
    LABEL_TARGET,
    LABEL_WALL,
    ROBOT_LABEL_BASE,
    CameraFrame,
    DepthNoise,
    intrinsics_from_config,
    linearise_depth_buffer,
    look_at,
    opengl_projection,
    opengl_view,
)
from .config import ObjectConfig, WorldConfig
from .judge import GroundTruth, Judge
from .openings import opening_size, receptacle_depth
from .robot import (
    ARM_SPECS,
    ARMS,
    FINGER_JOINTS,
    FINGER_MAX_OPENING,
    TABLE_HEIGHT,
    arm_spec,
    resolved_urdf_path,
    robot_model,
)

TABLE_THICKNESS = 0.04
CONTACT_DISTANCE = 0.0005  # metres: closer than this, two bodies touch
WALL_THICKNESS = 0.01
NEAR, FAR = 0.05, 6.0


def object_from_config(config: ObjectConfig) -> ObjectShape:
    """The object a configuration names: a built-in, or a user mesh with its size and mass."""
    if config.mesh is not None:
        if config.size is None:
            raise ValueError("object.size: required with object.mesh (largest extent, metres)")
        return load_mesh_object(config.mesh, config.size, config.mass if config.mass else 0.3)
    shape = builtin_object(config.name)
    return with_mass(shape, config.mass) if config.mass is not None else shape


def pose_matrix(position, quaternion) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.array(pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
    T[:3, 3] = position
    return T


def matrix_to_pose(T: np.ndarray) -> tuple[list[float], list[float]]:
    from scipy.spatial.transform import Rotation

    return list(T[:3, 3]), list(Rotation.from_matrix(T[:3, :3]).as_quat())


def rotation_z(yaw: float) -> np.ndarray:
    T = np.eye(4)
    c, s = math.cos(yaw), math.sin(yaw)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


@cache
def _visual_mesh(filename: str) -> tuple[np.ndarray, np.ndarray]:
    mesh = trimesh.load(filename, force="mesh", process=False)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def _runs_between_corners(scaled: np.ndarray, corner_angle_deg: float) -> list[slice]:
    """Slices of knot indices between the corners of a polyline (knots scaled by the velocity
    limits) where its direction turns by more than `corner_angle_deg`; consecutive runs share
    their corner knot. Zero-length segments are skipped over."""
    steps = np.diff(scaled, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    cos_limit = math.cos(math.radians(corner_angle_deg))
    cuts, previous = [0], None
    for i, (step, length) in enumerate(zip(steps, lengths, strict=True)):
        if length <= 1e-12:
            continue
        direction = step / length
        if previous is not None and float(np.dot(previous, direction)) < cos_limit:
            cuts.append(i)
        previous = direction
    cuts.append(len(scaled) - 1)
    return [slice(a, b + 1) for a, b in itertools.pairwise(cuts) if b > a]


@dataclass(frozen=True)
class ExecutionResult:
    duration: float  # simulated seconds the arm was in motion
    final_error: float  # max |q - q_goal| at the end, radians
    frames: int  # frames streamed
    stopped: bool = False  # the guard stopped the motion before the end of the path


@dataclass(frozen=True)
class Box:
    centre: tuple[float, float, float]
    size: tuple[float, float, float]


class World:
    """A scene from a `WorldConfig`: robot at home, object at a seeded initial configuration."""

    def __init__(self, config: WorldConfig | None = None, shape: ObjectShape | None = None) -> None:
        self.config = config = config if config is not None else WorldConfig()
        if not 0 < config.time_step <= 0.01:
            raise ValueError(f"time_step: expected (0, 0.01] seconds, got {config.time_step}")
        if not 0 < config.speed_scale <= 1:
            raise ValueError(f"speed_scale: expected (0, 1], got {config.speed_scale}")
        self._rng = np.random.default_rng(config.seed)
        self._client = pb.connect(pb.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix="cplace-world-")
        self.time = 0.0
        self._ticks = 0  # physics steps so far
        self.move_time = 0.0
        try:
            self._build(shape if shape is not None else object_from_config(config.object))
        except Exception:
            self.close()
            raise

    # ----------------------------------------------------------------------------- building
    def _pb(self, fn, *args, **kwargs):
        return fn(*args, physicsClientId=self._client, **kwargs)

    def _build(self, shape: ObjectShape) -> None:
        c = self.config
        self._pb(pb.setGravity, 0, 0, -9.81)
        self._pb(pb.setPhysicsEngineParameter, fixedTimeStep=c.time_step, numSolverIterations=100)
        self.model = robot_model()
        urdf = str(resolved_urdf_path())
        # Inverse kinematics for scripting comes from the core, the planner's own robot model.
        self._kinematics = CoreRobotModel.from_urdf(urdf)
        flags = pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
        self._robot = self._pb(pb.loadURDF, urdf, useFixedBase=True, flags=flags)
        self._links: dict[str, int] = {self._pb(pb.getBodyInfo, self._robot)[0].decode(): -1}
        self._joints: dict[str, int] = {}
        for j in range(self._pb(pb.getNumJoints, self._robot)):
            info = self._pb(pb.getJointInfo, self._robot, j)
            self._joints[info[1].decode()] = j
            self._links[info[12].decode()] = j
        self._link_names = {i: n for n, i in self._links.items()}
        # Wrist force/torque sensors: the fixed joints between each flange and its gripper.
        self._wrist_joints = {"left": self._links["left_vacuum_tool"],
                              "right": self._links["right_panda_hand"]}  # fmt: skip
        for joint in self._wrist_joints.values():
            self._pb(pb.enableJointForceTorqueSensor, self._robot, joint, 1)
        self._arm_joint_ids = {a: [self._joints[n] for n in ARM_SPECS[a].joints] for a in ARMS}
        self._finger_ids = [self._joints[n] for n in FINGER_JOINTS]
        lf, rf = (self._links["right_panda_leftfinger"], self._links["right_panda_rightfinger"])
        self._pb(pb.setCollisionFilterPair, self._robot, self._robot, lf, rf, 0)
        for link in (lf, rf):
            self._pb(
                pb.changeDynamics,
                self._robot,
                link,
                lateralFriction=c.fingers.friction,
                spinningFriction=0.01,
            )
        self._link_arm = {}
        for name, index in self._links.items():
            self._link_arm[index] = next((a for a in ARMS if name.startswith(a + "_")), "torso")
        self._efforts = {
            a: np.array([self.model.joints[n].effort for n in ARM_SPECS[a].joints]) for a in ARMS
        }
        self._targets = {a: np.array(ARM_SPECS[a].home) for a in ARMS}
        self._target_velocities = {a: np.zeros(7) for a in ARMS}
        for a in ARMS:
            for jid, q in zip(self._arm_joint_ids[a], self._targets[a], strict=True):
                self._pb(pb.resetJointState, self._robot, jid, q)
        self._finger_target = 0.5 * FINGER_MAX_OPENING
        for jid in self._finger_ids:
            self._pb(pb.resetJointState, self._robot, jid, self._finger_target)
        self._fingers_closed = False
        self._build_environment(shape)
        self._build_object(shape)
        self.vacuum_on = False
        self._vacuum_constraint: int | None = None
        self._vacuum_overload = 0.0
        self.vacuum_drops = 0
        # A seal broken by an overload leaks: the cup seals again only when the vacuum is
        # switched on anew (else it would re-seal at once while the object still touches it).
        self._vacuum_broken = False
        self.judge = Judge(self, self._truth)
        self._build_camera(shape)
        self._apply_controls()
        self._place_initial_configuration(shape)

    def _box_body(self, boxes: list[Box], rgba, friction: float = 0.6) -> int:
        col = self._pb(
            pb.createCollisionShapeArray,
            [pb.GEOM_BOX] * len(boxes),
            halfExtents=[[0.5 * s for s in b.size] for b in boxes],
            collisionFramePositions=[list(b.centre) for b in boxes],
        )
        vis = self._pb(
            pb.createVisualShapeArray,
            [pb.GEOM_BOX] * len(boxes),
            halfExtents=[[0.5 * s for s in b.size] for b in boxes],
            visualFramePositions=[list(b.centre) for b in boxes],
            rgbaColors=[list(rgba)] * len(boxes),
        )
        body = self._pb(pb.createMultiBody, 0, col, vis)
        self._pb(pb.changeDynamics, body, -1, lateralFriction=friction)
        return body

    @staticmethod
    def _boxes_mesh(boxes: list[Box]) -> tuple[np.ndarray, np.ndarray]:
        meshes = []
        for b in boxes:
            m = trimesh.creation.box(extents=b.size)
            m.apply_translation(b.centre)
            meshes.append(m)
        m = trimesh.util.concatenate(meshes)
        return np.asarray(m.vertices), np.asarray(m.faces)

    def _build_environment(self, shape: ObjectShape) -> None:
        s = self.config.scene
        if s.opening_yaw_deg not in (0.0, 90.0):
            raise ValueError(f"scene.opening_yaw_deg: expected 0 or 90, got {s.opening_yaw_deg}")
        dims = shape.canonical_dimensions
        width, length = opening_size(dims, s.opening, s.opening_tolerance)
        if s.opening_size is not None:
            width, length = (float(v) for v in s.opening_size)
            if not (0 < width <= length):
                raise ValueError(
                    f"scene.opening_size: expected 0 < width <= length metres, got {s.opening_size}"
                )
        depth = receptacle_depth(dims, s.receptacle_margin)
        top = TABLE_HEIGHT
        T = rotation_z(math.radians(s.opening_yaw_deg))
        T[:3, 3] = (s.opening_center[0], s.opening_center[1], top)
        self.opening = Opening(T, (length, width), depth)
        (x0, x1), (y0, y1) = s.table_x, s.table_y
        sx, sy = (length, width) if s.opening_yaw_deg == 0.0 else (width, length)
        hx0, hx1 = s.opening_center[0] - 0.5 * sx, s.opening_center[0] + 0.5 * sx
        hy0, hy1 = s.opening_center[1] - 0.5 * sy, s.opening_center[1] + 0.5 * sy
        if not (x0 + 0.05 < hx0 and hx1 < x1 - 0.05 and y0 + 0.05 < hy0 and hy1 < y1 - 0.05):
            raise ValueError("scene.opening_center: the opening must lie inside the table")
        zc, t = top - 0.5 * TABLE_THICKNESS, TABLE_THICKNESS

        def box(xa, xb, ya, yb, za, zb) -> Box:
            return Box(
                (0.5 * (xa + xb), 0.5 * (ya + yb), 0.5 * (za + zb)), (xb - xa, yb - ya, zb - za)
            )

        table = [
            Box((0.5 * (x0 + hx0), 0.5 * (y0 + y1), zc), (hx0 - x0, y1 - y0, t)),
            Box((0.5 * (hx1 + x1), 0.5 * (y0 + y1), zc), (x1 - hx1, y1 - y0, t)),
            Box((0.5 * (hx0 + hx1), 0.5 * (hy1 + y1), zc), (hx1 - hx0, y1 - hy1, t)),
            Box((0.5 * (hx0 + hx1), 0.5 * (y0 + hy0), zc), (hx1 - hx0, hy0 - y0, t)),
        ]
        w = WALL_THICKNESS
        bottom = top - depth
        under = top - TABLE_THICKNESS
        walls = [
            box(hx0 - w, hx0, hy0 - w, hy1 + w, bottom, under),
            box(hx1, hx1 + w, hy0 - w, hy1 + w, bottom, under),
            box(hx0, hx1, hy0 - w, hy0, bottom, under),
            box(hx0, hx1, hy1, hy1 + w, bottom, under),
        ]
        floor_of_receptacle = [box(hx0 - w, hx1 + w, hy0 - w, hy1 + w, bottom - w, bottom)]
        floor = [Box((0.5, 0.0, -0.01), (6.0, 6.0, 0.02))]
        backdrop = []
        if s.backdrop_x is not None:
            if s.backdrop_x > -0.3:
                raise ValueError(
                    f"scene.backdrop_x: expected <= -0.3 (behind the robot), got {s.backdrop_x}"
                )
            backdrop = [box(s.backdrop_x - 0.05, s.backdrop_x, -1.5, 1.5, 0.0, 2.5)]
        self.backdrop = tuple(backdrop)
        self._bodies = {
            "floor": self._box_body(floor, (0.55, 0.55, 0.5, 1)),
            "table": self._box_body(table, (0.62, 0.47, 0.33, 1)),
            "receptacle_walls": self._box_body(walls, (0.35, 0.5, 0.35, 1)),
            "receptacle_floor": self._box_body(floor_of_receptacle, (0.3, 0.45, 0.3, 1)),
        }
        self._environment_names = {body: name for name, body in self._bodies.items()}
        self._static_meshes = [
            (self._boxes_mesh(floor), LABEL_FLOOR),
            (self._boxes_mesh(table), LABEL_TABLE),
            (self._boxes_mesh(walls + floor_of_receptacle), LABEL_RECEPTACLE),
        ]
        if backdrop:
            self._bodies["backdrop"] = self._box_body(backdrop, (0.85, 0.85, 0.82, 1))
            self._static_meshes.append((self._boxes_mesh(backdrop), LABEL_WALL))

    def _build_object(self, shape: ObjectShape) -> None:
        path = Path(self._tmp.name) / f"{shape.name}_parts.obj"
        lines, offset = [], 1
        for i, mesh in enumerate(shape.part_meshes):
            lines.append(f"o part{i}")
            lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in mesh.vertices]
            lines += [f"f {a + offset} {b + offset} {c + offset}" for a, b, c in mesh.faces]
            offset += len(mesh.vertices)
        path.write_text("\n".join(lines) + "\n")
        col = self._pb(pb.createCollisionShape, pb.GEOM_MESH, fileName=str(path))
        vis = self._pb(
            pb.createVisualShape,
            pb.GEOM_MESH,
            vertices=shape.surface_vertices.tolist(),
            indices=shape.surface_triangles.reshape(-1).tolist(),
            rgbaColor=list(shape.rgba),
        )
        moments, axes = np.linalg.eigh(shape.inertia)
        if np.linalg.det(axes) < 0:
            axes[:, 0] = -axes[:, 0]
        T_object_inertial = np.eye(4)
        T_object_inertial[:3, :3] = axes
        T_object_inertial[:3, 3] = shape.center_of_mass
        _, q_inertial = matrix_to_pose(T_object_inertial)
        body = self._pb(
            pb.createMultiBody,
            shape.mass,
            col,
            vis,
            basePosition=[0, 0, -1.0],
            baseInertialFramePosition=list(shape.center_of_mass),
            baseInertialFrameOrientation=q_inertial,
        )
        self._pb(
            pb.changeDynamics,
            body,
            -1,
            lateralFriction=self.config.object.friction,
            localInertiaDiagonal=list(np.maximum(moments, 1e-7)),
            spinningFriction=0.001,
            rollingFriction=0.0001,
        )
        self._truth = GroundTruth(shape=shape, body=body, T_object_inertial=T_object_inertial)

    # ------------------------------------------------------------------------ object (truth)
    def _object_pose(self) -> np.ndarray:
        pos, quat = self._pb(pb.getBasePositionAndOrientation, self._truth.body)
        return pose_matrix(pos, quat) @ np.linalg.inv(self._truth.T_object_inertial)

    def _set_object_pose(self, T_world_object: np.ndarray) -> None:
        pos, quat = matrix_to_pose(T_world_object @ self._truth.T_object_inertial)
        self._pb(pb.resetBasePositionAndOrientation, self._truth.body, pos, quat)
        self._pb(pb.resetBaseVelocity, self._truth.body, [0, 0, 0], [0, 0, 0])

    def _place_initial_configuration(self, shape: ObjectShape) -> None:
        s = self.config.scene
        poses = stable_poses(shape)
        if not poses:
            raise ValueError(f"object: {shape.name!r} has no stable resting pose")
        probabilities = np.array([p.probability for p in poses])
        centre = np.array(s.pick_region_center)
        half = np.array(s.pick_region_half_size)
        fixed_pose = None
        if s.resting_face_normal is not None:
            n = np.asarray(s.resting_face_normal, dtype=np.float64)
            if n.shape != (3,) or not np.linalg.norm(n) > 0:
                raise ValueError("scene.resting_face_normal: expected a non-zero 3-vector")
            fixed_pose = max(poses, key=lambda p: float(np.dot(p.support_normal, n)))
        for _ in range(max(1, s.max_redraws)):
            pose: StablePose = poses[self._rng.choice(len(poses), p=probabilities)]
            yaw = self._rng.uniform(-math.pi, math.pi)
            xy = centre + self._rng.uniform(-1.0, 1.0, 2) * half
            if fixed_pose is not None:
                pose = fixed_pose
            if s.initial_yaw_deg is not None:
                yaw = math.radians(s.initial_yaw_deg)
            if s.initial_xy is not None:
                xy = np.asarray(s.initial_xy, dtype=np.float64)
            T = rotation_z(yaw)
            T[:3, 3] = (xy[0], xy[1], TABLE_HEIGHT + 0.0005)
            T_world_object = T @ pose.T_support_object
            self._set_object_pose(T_world_object)
            self.step(int(0.4 / self.config.time_step))
            settled = self._object_pose()
            tilt = np.degrees(
                np.arccos(
                    np.clip(np.trace(settled[:3, :3].T @ T_world_object[:3, :3]) * 0.5 - 0.5, -1, 1)
                )
            )
            com = settled[:3, :3] @ shape.center_of_mass + settled[:3, 3]
            expected = T_world_object[:3, :3] @ shape.center_of_mass + T_world_object[:3, 3]
            if tilt < 10.0 and np.linalg.norm(com[:2] - expected[:2]) <= 0.02:
                self.initial_stable_pose = pose
                self.time = 0.0
                self.move_time = 0.0
                self.judge.reset_insertion()
                self.judge.reset_violations()
                return
        raise RuntimeError(
            f"no initial configuration of {shape.name!r} stayed put in {s.max_redraws} draws"
        )

    # ----------------------------------------------------------------------------- camera
    def _build_camera(self, shape: ObjectShape) -> None:
        cam = self.config.camera
        if cam.frame_rate_hz <= 0:
            raise ValueError(f"camera.frame_rate_hz: expected > 0, got {cam.frame_rate_hz}")
        self.camera_intrinsics: CameraIntrinsics = intrinsics_from_config(cam)
        self.T_world_camera = look_at(cam.position, cam.target)
        self._noise = DepthNoise(cam.noise, seed=int(self._rng.integers(2**31)))
        self._raster = MeshRasterizer(near_clip=NEAR)
        self._raster_static = []
        for (vertices, faces), label in self._static_meshes:
            self._raster_static.append((self._raster.add_mesh(vertices, faces), np.eye(4), label))
        self._raster_object = self._raster.add_mesh(shape.surface_vertices, shape.surface_triangles)
        self._raster_robot = []  # (mesh handle, link index, T_link_visual)
        for visual in self.model.visuals:
            if visual.kind == "mesh":
                vertices, faces = _visual_mesh(visual.filename)
                vertices = vertices * np.asarray(visual.scale)
            elif visual.kind == "box":
                m = trimesh.creation.box(extents=visual.size)
                vertices, faces = np.asarray(m.vertices), np.asarray(m.faces)
            else:
                m = trimesh.creation.cylinder(
                    radius=visual.size[0], height=visual.size[1], sections=24
                )
                vertices, faces = np.asarray(m.vertices), np.asarray(m.faces)
            handle = self._raster.add_mesh(vertices, faces)
            self._raster_robot.append((handle, self._links[visual.link], visual.origin))
        self._robot_link_indices = sorted({link for _, link, _ in self._raster_robot if link >= 0})
        self.robot_labels = tuple(ROBOT_LABEL_BASE + i for i in sorted(self._links.values()))
        self.gripper_labels = {
            a: tuple(ROBOT_LABEL_BASE + self._links[n] for n in ARM_SPECS[a].gripper_links)
            for a in ARMS
        }

    def _link_poses(self) -> dict[int, np.ndarray]:
        poses = {-1: np.eye(4)}
        states = self._pb(
            pb.getLinkStates, self._robot, self._robot_link_indices, computeForwardKinematics=1
        )
        for index, state in zip(self._robot_link_indices, states, strict=True):
            poses[index] = pose_matrix(state[4], state[5])
        return poses

    def _render_depth_labels(self) -> tuple[np.ndarray, np.ndarray]:
        meshes, poses, ids = [], [], []
        for handle, T, label in self._raster_static:
            meshes.append(handle)
            poses.append(T)
            ids.append(label)
        meshes.append(self._raster_object)
        poses.append(self._object_pose())
        ids.append(LABEL_TARGET)
        links = self._link_poses()
        for handle, link, T_link_visual in self._raster_robot:
            meshes.append(handle)
            poses.append(links[link] @ T_link_visual)
            ids.append(ROBOT_LABEL_BASE + link)
        depth, labels = self._raster.render(
            self.camera_intrinsics, self.T_world_camera, meshes, np.array(poses), ids
        )
        labels = np.where(labels < 0, 0, labels).astype(np.int32)
        return depth, labels

    def render_rgb(self, T_world_camera: np.ndarray | None = None, intrinsics=None) -> np.ndarray:
        """An RGB picture (H x W x 3 uint8) from the sensor, or from any camera pose (OpenCV
        convention) and intrinsics: pictures for people, not input for the pipeline."""
        return self._render_pybullet(False, T_world_camera, intrinsics)[0]

    def _render_pybullet(self, with_segmentation: bool, T_world_camera=None, intrinsics=None):
        k = self.camera_intrinsics if intrinsics is None else intrinsics
        T_view = self.T_world_camera if T_world_camera is None else np.asarray(T_world_camera)
        flags = (
            pb.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX
            if with_segmentation
            else pb.ER_NO_SEGMENTATION_MASK
        )
        _, _, rgba, buffer, seg = self._pb(
            pb.getCameraImage,
            k.width,
            k.height,
            viewMatrix=opengl_view(T_view),
            projectionMatrix=opengl_projection(k, NEAR, FAR),
            renderer=pb.ER_TINY_RENDERER,
            flags=flags,
            lightDirection=[0.4, 0.2, 1.0],
            shadow=0,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(k.height, k.width, 4)[:, :, :3].copy()
        depth = linearise_depth_buffer(np.asarray(buffer).reshape(k.height, k.width), NEAR, FAR)
        labels = None
        if with_segmentation:
            seg = np.asarray(seg, dtype=np.int64).reshape(k.height, k.width)
            body = np.where(seg >= 0, seg & ((1 << 24) - 1), -1)
            link = np.where(seg >= 0, (seg >> 24) - 1, -2)
            labels = np.zeros(seg.shape, dtype=np.int32)
            labels[body == self._bodies["floor"]] = LABEL_FLOOR
            labels[body == self._bodies["table"]] = LABEL_TABLE
            labels[body == self._bodies["receptacle_walls"]] = LABEL_RECEPTACLE
            labels[body == self._bodies["receptacle_floor"]] = LABEL_RECEPTACLE
            if "backdrop" in self._bodies:
                labels[body == self._bodies["backdrop"]] = LABEL_WALL
            labels[body == self._truth.body] = LABEL_TARGET
            robot = body == self._robot
            labels[robot] = ROBOT_LABEL_BASE + link[robot]
        return rgb, depth, labels

    def render_truth_depth(self, renderer: str = "rasterizer") -> tuple[np.ndarray, np.ndarray]:
        """Noise-free (depth, labels) from either renderer; for checking one against the other."""
        if renderer == "rasterizer":
            return self._render_depth_labels()
        if renderer == "pybullet":
            _, depth, labels = self._render_pybullet(True)
            return depth, labels
        raise ValueError(f"renderer: expected 'rasterizer' or 'pybullet', got {renderer!r}")

    def capture(self, rgb: bool = True) -> CameraFrame:
        """A frame of the RGB-D sensor now (depth with the configured noise)."""
        if self.config.camera.depth_renderer == "pybullet":
            image, depth, labels = self._render_pybullet(True)
            image = image if rgb else None
        else:
            depth, labels = self._render_depth_labels()
            image = self._render_pybullet(False)[0] if rgb else None
        return CameraFrame(
            time=self.time,
            intrinsics=self.camera_intrinsics,
            T_world_camera=self.T_world_camera.copy(),
            depth=self._noise.apply(depth, tick=self._ticks),
            labels=labels,
            rgb=image,
            gripper_labels=self.gripper_labels,
            robot_labels=self.robot_labels,
        )

    # ---------------------------------------------------------------------------- stepping
    def _apply_controls(self) -> None:
        gains_p = [0.3] * 7
        gains_d = [1.0] * 7
        for a in ARMS:
            self._pb(
                pb.setJointMotorControlArray,
                self._robot,
                self._arm_joint_ids[a],
                pb.POSITION_CONTROL,
                targetPositions=list(self._targets[a]),
                targetVelocities=list(self._target_velocities[a]),
                forces=list(self._efforts[a]),
                positionGains=gains_p,
                velocityGains=gains_d,
            )
        for jid in self._finger_ids:
            self._pb(
                pb.setJointMotorControl2,
                self._robot,
                jid,
                pb.POSITION_CONTROL,
                targetPosition=self._finger_target,
                force=self.config.fingers.force,
                maxVelocity=self.config.fingers.speed,
            )

    def step(self, steps: int = 1) -> None:
        """Advances the simulation `steps` physics steps with the current commands."""
        for _ in range(steps):
            self._apply_controls()
            self._pb(pb.stepSimulation)
            self.time += self.config.time_step
            self._ticks += 1
            self._update_vacuum()
            self._observe()

    def _observe(self) -> None:
        # PyBullet's contact manifolds keep points up to its contact threshold apart (millimetres
        # of air); only points that touch or penetrate (distance, c[8], at most CONTACT_DISTANCE)
        # are contacts for the judge.
        body = self._truth.body
        object_contacts = [
            (c[2], c[4], c[6])
            for c in self._pb(pb.getContactPoints, bodyA=body)
            if c[8] <= CONTACT_DISTANCE
        ]
        robot_contacts = [
            (c[3], c[2], c[4])
            for c in self._pb(pb.getContactPoints, bodyA=self._robot)
            if c[2] != body and c[8] <= CONTACT_DISTANCE
        ]
        self.judge.observe(object_contacts, robot_contacts, self.time)

    def _link_name(self, index: int) -> str:
        return self._link_names.get(index, str(index))

    def _arm_of_link(self, index: int) -> str:
        return self._link_arm.get(index, "torso")

    def _allowed_object_contact_links(self) -> set[int]:
        allowed = {self._links[n] for a in ARMS for n in ARM_SPECS[a].contact_links}
        if self._vacuum_constraint is not None:
            allowed |= {self._links[n] for n in ARM_SPECS["left"].gripper_links}
        if self._fingers_closed:
            allowed |= {self._links[n] for n in ARM_SPECS["right"].gripper_links}
        return allowed

    # ------------------------------------------------------------------------- robot state
    def joint_positions(self, arm: str) -> np.ndarray:
        states = self._pb(pb.getJointStates, self._robot, self._arm_joint_ids[arm_spec(arm).side])
        return np.array([s[0] for s in states])

    def tool_pose(self, arm: str) -> np.ndarray:
        """T_world_tool of the arm's tool frame (vacuum cup face / hand TCP), as simulated."""
        link = self._links[arm_spec(arm).tool_link]
        state = self._pb(pb.getLinkState, self._robot, link, computeForwardKinematics=1)
        return pose_matrix(state[4], state[5])

    def wrist_wrench(self, arm: str) -> np.ndarray:
        """The arm's wrist force/torque sensor (between flange and gripper): (Fx, Fy, Fz, Mx, My,
        Mz) in newtons and newton-metres, in the gripper's frame. It carries the gripper's and the
        held object's weight and every contact force on them."""
        joint = self._wrist_joints[arm_spec(arm).side]
        state = self._pb(pb.getJointState, self._robot, joint)
        return np.array(state[2], dtype=np.float64)

    def link_pose(self, link: str) -> np.ndarray:
        if link not in self._links:
            raise ValueError(f"link: no robot link named {link!r}")
        index = self._links[link]
        if index < 0:
            return np.eye(4)
        state = self._pb(pb.getLinkState, self._robot, index, computeForwardKinematics=1)
        return pose_matrix(state[4], state[5])

    def _link_inertial_pose(self, link: str) -> np.ndarray:
        """T_world of the link's centre-of-mass frame: PyBullet's constraint frames are given
        relative to it, not to the URDF link frame of `link_pose`."""
        state = self._pb(
            pb.getLinkState, self._robot, self._links[link], computeForwardKinematics=1
        )
        return pose_matrix(state[0], state[1])

    @property
    def table_height(self) -> float:
        return TABLE_HEIGHT

    def home(self, arm: str) -> np.ndarray:
        return np.array(arm_spec(arm).home)

    # --------------------------------------------------------------------------- execution
    def _check_path(self, arm: str, path) -> np.ndarray:
        path = np.asarray(path, dtype=np.float64)
        if path.ndim == 1:
            path = path[None]
        if path.ndim != 2 or path.shape[1] != 7 or len(path) == 0:
            raise ValueError(f"path: expected an Nx7 array of joint positions, got {path.shape}")
        if not np.all(np.isfinite(path)):
            raise ValueError("path: expected finite joint positions")
        lower, upper, _ = self.model.limits(arm)
        bad = np.argwhere((path < lower - 1e-6) | (path > upper + 1e-6))
        if len(bad):
            i, j = bad[0]
            raise ValueError(
                f"path[{i}][{j}]: {path[i, j]:.4f} is outside joint {j + 1}'s "
                f"limits [{lower[j]:.4f}, {upper[j]:.4f}]"
            )
        return path

    def execute(
        self,
        arm: str,
        path,
        on_frame: Callable[[CameraFrame], None] | None = None,
        settle_time: float = 0.3,
        guard: Callable[[], bool] | None = None,
        speed_scale: float | None = None,
    ) -> ExecutionResult:
        """Follows a joint path (Nx7 waypoints, linear in joint space between them) at the
        configured fraction of the velocity limits. The path is cut at its sharp corners (a turn
        of more than `corner_angle_deg`); each run is followed with a trapezoidal time scaling,
        so the arm stops at a corner instead of turning it at speed. `on_frame` receives camera
        frames at the configured rate (20 Hz of simulated time) while the arm moves. `guard` is
        called after every physics step; when it returns True the arm stops where it is (a
        guarded move: the robot's own sensing, such as the wrist force, ends it). `speed_scale`
        overrides the configured fraction of the velocity limits for this path (a slow guarded
        move)."""
        arm = arm_spec(arm).side
        path = self._check_path(arm, path)
        scale = self.config.speed_scale if speed_scale is None else speed_scale
        if not 0 < scale <= 1:
            raise ValueError(f"speed_scale: expected (0, 1], got {speed_scale}")
        _, _, vmax = self.model.limits(arm)
        vmax = vmax * scale
        frame_every = max(
            1, round(1.0 / (self.config.camera.frame_rate_hz * self.config.time_step))
        )
        start_time = self.time
        stream = {"count": 0, "frames": 0}
        knots = np.vstack((self._targets[arm].copy(), path))
        stopped = False
        for run in _runs_between_corners(knots / vmax, self.config.corner_angle_deg):
            stopped = self._follow(arm, knots[run], vmax, on_frame, guard, frame_every, stream)
            if stopped:
                break
        current = self.joint_positions(arm) if stopped else knots[-1].copy()
        self._targets[arm] = current.copy()
        self._target_velocities[arm] = np.zeros(7)
        for _ in range(int(settle_time / self.config.time_step)):
            self.step()
            if np.max(np.abs(self.joint_positions(arm) - current)) < 2e-3:
                break
        duration = self.time - start_time
        self.move_time += duration
        error = float(np.max(np.abs(self.joint_positions(arm) - current)))
        return ExecutionResult(duration, error, stream["frames"], stopped)

    def _follow(self, arm, knots, vmax, on_frame, guard, frame_every, stream) -> bool:
        """One run of knots with a trapezoidal time scaling; True when the guard stopped it."""
        dt = self.config.time_step
        # Nominal knot times: each segment as fast as the scaled velocity limits allow.
        durations = np.max(np.abs(np.diff(knots, axis=0)) / vmax, axis=1)
        times = np.concatenate(([0.0], np.cumsum(durations)))
        total = float(times[-1])
        if total <= 0:
            return False
        # Ramp up and down in `ramp` seconds.
        ramp = min(self.config.acceleration_time, total)
        end = total + ramp
        steps = max(1, math.ceil(end / dt))
        for k in range(1, steps + 1):
            t = min(end, k * dt)
            if t < ramp:
                nominal, rate = t * t / (2 * ramp), t / ramp
            elif t <= end - ramp:
                nominal, rate = t - 0.5 * ramp, 1.0
            else:
                nominal, rate = total - (end - t) ** 2 / (2 * ramp), (end - t) / ramp
            i = int(
                np.clip(np.searchsorted(times, nominal, side="right") - 1, 0, len(durations) - 1)
            )
            f = 0.0 if durations[i] <= 0 else (nominal - times[i]) / durations[i]
            f = float(np.clip(f, 0.0, 1.0))
            segment = knots[i + 1] - knots[i]
            self._targets[arm] = knots[i] + f * segment
            self._target_velocities[arm] = (
                rate * segment / durations[i] if durations[i] > 0 else np.zeros(7)
            )
            self.step()
            stream["count"] += 1
            if on_frame is not None and stream["count"] % frame_every == 0:
                on_frame(self.capture(rgb=self.config.camera.stream_rgb))
                stream["frames"] += 1
            if guard is not None and guard():
                return True
        return False

    def move_to(self, arm: str, q, **kwargs) -> ExecutionResult:
        return self.execute(arm, np.asarray(q, dtype=np.float64)[None], **kwargs)

    def solve_ik(self, arm: str, T_world_tool: np.ndarray, q_seed=None) -> np.ndarray | None:
        """Joint positions putting the arm's tool frame at `T_world_tool` (a scripting aid)."""
        side = arm_spec(arm).side
        seed = self._targets[side] if q_seed is None else np.asarray(q_seed, dtype=np.float64)
        solutions = self._kinematics.inverse_kinematics(side, T_world_tool, seed=seed)
        return np.asarray(solutions[0]) if solutions else None

    def cartesian_path(self, arm: str, T_goal: np.ndarray, step: float = 0.01) -> np.ndarray:
        """Joint waypoints moving the tool in a straight line from the arm's current target to
        `T_goal` (a scripting aid; the core's `RobotModel.cartesian_path`)."""
        arm = arm_spec(arm).side
        path = self._kinematics.cartesian_path(arm, self._targets[arm], T_goal, step)
        if not len(path):
            raise RuntimeError("cartesian_path: a step of the straight line has no IK solution")
        return path[1:]

    # ---------------------------------------------------------------------------- grippers
    def suction(self, on: bool) -> bool:
        """Switches the vacuum on or off; returns whether an object is held afterwards."""
        if not isinstance(on, bool):
            raise TypeError(f"on: expected a bool, got {type(on).__name__}")
        self.vacuum_on = on
        self._vacuum_broken = False
        if not on:
            self._release_vacuum()
        else:
            self._try_attach()
        return self._vacuum_constraint is not None

    @property
    def vacuum_holding(self) -> bool:
        return self._vacuum_constraint is not None

    def _release_vacuum(self) -> None:
        if self._vacuum_constraint is not None:
            self._pb(pb.removeConstraint, self._vacuum_constraint)
            self._vacuum_constraint = None
        self._vacuum_overload = 0.0

    def _try_attach(self) -> None:
        v = self.config.vacuum
        cup = self._links["left_suction_cup"]
        points = self._pb(
            pb.getClosestPoints, self._robot, self._truth.body, v.attach_distance, linkIndexA=cup
        )
        if not points:
            return
        T_tip = self.tool_pose("left")
        axis = T_tip[:3, 2]
        best = min(points, key=lambda c: c[8])
        outward = np.asarray(best[7])  # contactNormalOnB: from B (the object) towards A (the cup)
        # The cup's axis must point into the surface: against the surface's outward normal.
        angle = math.degrees(math.acos(np.clip(np.dot(axis, -outward), -1, 1)))
        if angle > v.max_axis_angle_deg:
            return
        # The face of the cup must be what touches: the contact lies near the tool axis' tip.
        contact = np.asarray(best[6])
        offset = contact - T_tip[:3, 3]
        if (
            abs(np.dot(offset, axis)) > v.attach_distance + 0.002
            or np.linalg.norm(offset - np.dot(offset, axis) * axis) > 0.012
        ):
            return
        T_world_cup = self._link_inertial_pose("left_suction_cup")
        T_world_obj_inertial = pose_matrix(
            *self._pb(pb.getBasePositionAndOrientation, self._truth.body)
        )
        pivot_cup = np.linalg.inv(T_world_cup) @ np.append(contact, 1.0)
        T_inertial_world = np.linalg.inv(T_world_obj_inertial)
        pivot_obj = T_inertial_world @ np.append(contact, 1.0)
        R_rel = T_inertial_world[:3, :3] @ T_world_cup[:3, :3]
        _, q_rel = matrix_to_pose(np.block([[R_rel, np.zeros((3, 1))], [np.zeros((1, 3)), 1]]))
        self._vacuum_constraint = self._pb(
            pb.createConstraint,
            self._robot,
            cup,
            self._truth.body,
            -1,
            pb.JOINT_FIXED,
            [0, 0, 0],
            list(pivot_cup[:3]),
            list(pivot_obj[:3]),
            [0, 0, 0, 1],
            q_rel,
        )
        self._pb(pb.changeConstraint, self._vacuum_constraint, maxForce=5.0 * v.holding_force)
        self._vacuum_attached_at = self.time
        self._vacuum_overload = 0.0

    def disturb_held_object(self, T_cup_delta: np.ndarray) -> None:
        """Makes the object held by the vacuum slip in the cup: moves it by `T_cup_delta` (a rigid
        motion in the suction cup's frame, e.g. a slide along the face and a turn about the cup's
        axis) and re-seals it there. A disturbance of the simulated world, for experiments on
        in-hand motion; the pipeline never calls it."""
        T = np.asarray(T_cup_delta, dtype=np.float64)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ValueError("T_cup_delta: expected a finite 4x4 rigid transform")
        if self._vacuum_constraint is None:
            raise RuntimeError("disturb_held_object: the vacuum holds no object")
        T_world_cup = self.link_pose("left_suction_cup")
        moved = T_world_cup @ T @ np.linalg.inv(T_world_cup) @ self._object_pose()
        self._pb(pb.removeConstraint, self._vacuum_constraint)
        self._set_object_pose(moved)
        # Re-seal with the cup where it is now relative to the object (the seal itself is kept:
        # this is a slip, not a release).
        T_inertial_cup = np.linalg.inv(
            pose_matrix(*self._pb(pb.getBasePositionAndOrientation, self._truth.body))
        ) @ self._link_inertial_pose("left_suction_cup")
        position, quaternion = matrix_to_pose(T_inertial_cup)
        self._vacuum_constraint = self._pb(
            pb.createConstraint,
            self._robot,
            self._links["left_suction_cup"],
            self._truth.body,
            -1,
            pb.JOINT_FIXED,
            [0, 0, 0],
            [0, 0, 0],
            list(position),
            [0, 0, 0, 1],
            list(quaternion),
        )
        self._pb(
            pb.changeConstraint,
            self._vacuum_constraint,
            maxForce=5.0 * self.config.vacuum.holding_force,
        )

    def _update_vacuum(self) -> None:
        if not self.vacuum_on:
            return
        if self._vacuum_constraint is None:
            if not self._vacuum_broken:
                self._try_attach()
            return
        v = self.config.vacuum
        state = np.asarray(self._pb(pb.getConstraintState, self._vacuum_constraint))
        force, moment = state[:3], state[3:]
        axis = self.tool_pose("left")[:3, 2]
        # The constraint force acts on the cup (parent): pulling it along its axis is tension.
        pull = max(0.0, float(np.dot(force, axis)))
        shear = float(np.linalg.norm(force - np.dot(force, axis) * axis))
        load = (
            pull / v.holding_force
            + shear / (v.shear_coefficient * v.holding_force)
            + float(np.linalg.norm(moment)) / v.moment_capacity
        )
        self.vacuum_load = load
        if self.time - self._vacuum_attached_at < v.seal_time:
            return  # the seal is still forming; the constraint settles the contact meanwhile
        if load > 1.0:
            self._vacuum_overload += self.config.time_step
            if self._vacuum_overload >= v.overload_time:
                self._release_vacuum()
                self._vacuum_broken = True
                self.vacuum_drops += 1
        else:
            self._vacuum_overload = 0.0

    @property
    def fingers_closed(self) -> bool:
        """The hand was last commanded closed (it grips, or closed on nothing)."""
        return self._fingers_closed

    def finger_width(self) -> float:
        """Distance between the Panda hand's finger pads, metres."""
        states = self._pb(pb.getJointStates, self._robot, self._finger_ids)
        return float(sum(s[0] for s in states))

    def _run_fingers(self, target_width: float, timeout: float) -> float:
        self._finger_target = 0.5 * target_width
        still, last = 0, self.finger_width()
        for _ in range(int(timeout / self.config.time_step)):
            self.step()
            width = self.finger_width()
            still = still + 1 if abs(width - last) < 2e-5 else 0
            last = width
            if still >= 12:
                break
        return self.finger_width()

    def close_fingers(self, timeout: float = 1.5) -> float:
        """Closes the hand with the configured force until the fingers stop; returns the width
        (0 when nothing is between them)."""
        self._fingers_closed = True
        return self._run_fingers(0.0, timeout)

    def open_fingers(self, width: float = FINGER_MAX_OPENING, timeout: float = 1.5) -> float:
        if not 0 <= width <= FINGER_MAX_OPENING:
            raise ValueError(f"width: expected [0, {FINGER_MAX_OPENING}] metres, got {width!r}")
        self._fingers_closed = False
        return self._run_fingers(width, timeout)

    # ------------------------------------------------------------------------------- misc
    def close(self) -> None:
        if getattr(self, "_client", None) is not None and pb.isConnected(self._client):
            pb.disconnect(self._client)
        self._client = None
        if getattr(self, "_tmp", None) is not None:
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
