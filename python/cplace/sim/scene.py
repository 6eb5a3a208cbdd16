"""The scene: the cell (one `Environment`, the planner's too), the object, its initial pose."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pybullet as pb

from cplace import Environment, Opening, PlacementTask
from cplace.objects import (
    BUILTIN_OBJECTS,
    ObjectShape,
    StablePose,
    builtin_object,
    load_mesh_object,
    stable_poses,
)
from cplace.objects.library import with_mass

from .config import ObjectConfig, SceneConfig, TaskConfig, WorldConfig
from .judge import GroundTruth
from .openings import opening_size, receptacle_depth
from .physics import Physics, matrix_to_pose, pose_matrix, rotation_z
from .robot import TABLE_HEIGHT

TABLE_THICKNESS = 0.04
# The simulator's bodies of the cell, each made of these boxes of the cell's `Environment`, in
# this order (the order of a body's boxes changes PyBullet's contacts in their last digits).
CELL_BODIES = {
    "table": ("table", "table_back", "table_front", "table_left", "table_right"),
    "receptacle_walls": ("receptacle_nx", "receptacle_px", "receptacle_ny", "receptacle_py"),
    "receptacle_floor": ("receptacle_floor",),
    "backdrop": ("wall_0",),
    "slot_walls": ("slot_wall_nx", "slot_wall_px"),
}
SLOT_WALL_THICKNESS = 0.02
COLOURS = {
    "floor": (0.55, 0.55, 0.5, 1),
    "table": (0.62, 0.47, 0.33, 1),
    "receptacle_walls": (0.35, 0.5, 0.35, 1),
    "receptacle_floor": (0.3, 0.45, 0.3, 1),
    "backdrop": (0.85, 0.85, 0.82, 1),
    "slot_walls": (0.35, 0.5, 0.35, 1),
}


def object_from_config(config: ObjectConfig) -> ObjectShape:
    """The object a configuration names: a built-in, or a user mesh with its size and mass."""
    if config.mesh is not None:
        if config.size is None:
            raise ValueError("object.size: required with object.mesh (largest extent, metres)")
        # A built-in's name (the default) does not name a user mesh: its file's name does.
        name = None if config.name in BUILTIN_OBJECTS else config.name
        return load_mesh_object(
            config.mesh, config.size, config.mass if config.mass else 0.3, name=name
        )
    shape = builtin_object(config.name)
    return with_mass(shape, config.mass) if config.mass is not None else shape


def task_opening(scene: SceneConfig, dimensions) -> Opening:
    """The task's opening in the table top for an object of these canonical dimensions: of the
    configured class (or size), centre and yaw, with a receptacle deep enough for the object."""
    if scene.opening_yaw_deg not in (0.0, 90.0):
        raise ValueError(f"scene.opening_yaw_deg: expected 0 or 90, got {scene.opening_yaw_deg}")
    width, length = opening_size(dimensions, scene.opening, scene.opening_tolerance)
    if scene.opening_size is not None:
        width, length = (float(v) for v in scene.opening_size)
        if not (0 < width <= length):
            raise ValueError(
                f"scene.opening_size: expected 0 < width <= length metres, got {scene.opening_size}"
            )
    T = rotation_z(math.radians(scene.opening_yaw_deg))
    T[:3, 3] = (scene.opening_center[0], scene.opening_center[1], TABLE_HEIGHT)
    return Opening(T, (length, width), receptacle_depth(dimensions, scene.receptacle_margin))


def task_region(task: TaskConfig, scene: SceneConfig, dimensions) -> PlacementTask:
    """The task's region (no orientation constraint: that one is relative to the initial pose)
    for an object of these canonical dimensions: the scene's opening, or a rectangle of the table
    top, or a slot between two walls on it (see TaskConfig for the defaults)."""
    if task.region == "opening":
        return PlacementTask.into_opening(task_opening(scene, dimensions))
    a, _, c = sorted(float(d) for d in dimensions)
    if task.region == "table":
        size = task.size or (c + 0.12, c + 0.12)
    else:
        size = task.size or (a + scene.opening_tolerance, c + scene.opening_tolerance)
    centre = task.center or scene.opening_center
    T = rotation_z(math.radians(task.yaw_deg))
    T[:3, 3] = (centre[0], centre[1], TABLE_HEIGHT)
    if task.region == "table":
        region = PlacementTask.on_table(T, size)
    else:
        region = PlacementTask.in_slot(T, size, task.height or c + scene.opening_tolerance)
    (x0, x1), (y0, y1) = scene.table_x, scene.table_y
    corners = region.corners_world()
    if not (np.all((x0 < corners[:, 0]) & (corners[:, 0] < x1))
            and np.all((y0 < corners[:, 1]) & (corners[:, 1] < y1))):  # fmt: skip
        raise ValueError("task.center, task.size: the region must lie on the table")
    return region


def cell_environment(scene: SceneConfig, task: PlacementTask | None) -> Environment:
    """The cell's static geometry, for the planner and the simulator alike: the table, with the
    opening cut out and the receptacle below it when `task` is an opening, with a slot's two walls
    when it is a slot (a solid table when `task` is None: the cell without the task), and the
    lab's wall behind the robot (`wall_0`) when the scene has one."""
    opening = None if task is None else task.opening
    (x0, x1), (y0, y1) = scene.table_x, scene.table_y
    T_top = _translation(0.5 * (x0 + x1), 0.5 * (y0 + y1), TABLE_HEIGHT)
    size = (x1 - x0, y1 - y0)
    if opening is None:
        env = Environment.table(T_top, size, TABLE_THICKNESS)
    else:
        # The hole's extent along world x and y, 5 cm from the table's edges at least.
        R, centre = opening.T_world_opening[:2, :2], opening.T_world_opening[:2, 3]
        half = 0.5 * (np.abs(R[:, 0]) * opening.size[0] + np.abs(R[:, 1]) * opening.size[1])
        (hx0, hy0), (hx1, hy1) = centre - half, centre + half
        if not (x0 + 0.05 < hx0 and hx1 < x1 - 0.05 and y0 + 0.05 < hy0 and hy1 < y1 - 0.05):
            raise ValueError("scene.opening_center: the opening must lie inside the table")
        env = Environment.table_with_opening(T_top, size, TABLE_THICKNESS, opening)
    if task is not None and task.kind == "slot":
        T_region, (sx, sy, height) = task.T_world_region, task.region_size
        for name, side in (("slot_wall_nx", -1.0), ("slot_wall_px", 1.0)):
            T = T_region @ _translation(side * 0.5 * (sx + SLOT_WALL_THICKNESS), 0.0, 0.5 * height)
            env.add_box(name, T, (SLOT_WALL_THICKNESS, sy, height))
    if scene.backdrop_x is not None:
        if scene.backdrop_x > -0.3:
            raise ValueError(
                f"scene.backdrop_x: expected <= -0.3 (behind the robot), got {scene.backdrop_x}"
            )
        back, front = scene.backdrop_x - 0.05, scene.backdrop_x  # 5 cm thick, 3 m wide, 2.5 m high
        T = _translation(0.5 * (back + front), 0.0, 1.25)
        env.add_box("wall_0", T, (front - back, 3.0, 2.5))
    return env


def _translation(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def parts_obj_text(shape: ObjectShape) -> str:
    """The object's convex parts as one OBJ text, one object per part: PyBullet makes a compound
    of convex hulls from it (its collision shape)."""
    lines, offset = [], 1
    for i, mesh in enumerate(shape.part_meshes):
        lines.append(f"o part{i}")
        lines += [f"v {x:.9f} {y:.9f} {z:.9f}" for x, y, z in mesh.vertices]
        lines += [f"f {a + offset} {b + offset} {c + offset}" for a, b, c in mesh.faces]
        offset += len(mesh.vertices)
    return "\n".join(lines) + "\n"


class Scene:
    """The scene of the paper's task (Sec. VI): the cell, that is the table with the opening,
    the receptacle under it and the lab's wall, on the ground; and the object, placed at a
    seeded initial configuration in the pick region. It owns the object's true pose."""

    def __init__(
        self, physics: Physics, config: WorldConfig, shape: ObjectShape, folder: Path
    ) -> None:
        self._physics = physics
        self._config = config.scene
        self.task = task_region(config.task, config.scene, shape.canonical_dimensions)
        self.environment = cell_environment(config.scene, self.task)  # the robot's cell
        # The ground (6 m x 6 m) is the simulator's alone: it is no part of the robot's cell.
        ground = Environment()
        ground.add_box("floor", _translation(0.5, 0.0, -0.01), (6.0, 6.0, 0.02))
        cell = {b.name: b for b in self.environment.boxes}
        self.boxes = {"floor": list(ground.boxes)}  # body name -> its boxes
        for name, members in CELL_BODIES.items():
            if any(m in cell for m in members):
                self.boxes[name] = [cell[m] for m in members if m in cell]
        self.bodies = {name: self._box_body(b, COLOURS[name]) for name, b in self.boxes.items()}
        self.body_names = {body: name for name, body in self.bodies.items()}  # PyBullet id -> name
        self.truth = self._object_body(shape, config.object.friction, folder)

    @property
    def opening(self) -> Opening | None:
        """The task's opening (None unless the task is an opening)."""
        return self.task.opening

    def _box_body(self, boxes, rgba, friction: float = 0.6) -> int:
        kinds = [pb.GEOM_BOX] * len(boxes)
        half_extents = [[0.5 * s for s in b.size] for b in boxes]
        # Each box's frame in the body's: "collision..." and "visual..." keywords alike.
        frames = {
            "FramePositions": [list(b.pose[:3, 3]) for b in boxes],
            "FrameOrientations": [matrix_to_pose(b.pose)[1] for b in boxes],
        }
        col = self._physics(
            pb.createCollisionShapeArray,
            kinds,
            halfExtents=half_extents,
            **{"collision" + key: value for key, value in frames.items()},
        )
        vis = self._physics(
            pb.createVisualShapeArray,
            kinds,
            halfExtents=half_extents,
            rgbaColors=[list(rgba)] * len(boxes),
            **{"visual" + key: value for key, value in frames.items()},
        )
        body = self._physics(pb.createMultiBody, 0, col, vis)
        self._physics(pb.changeDynamics, body, -1, lateralFriction=friction)
        return body

    def _object_body(self, shape: ObjectShape, friction: float, folder: Path) -> GroundTruth:
        path = folder / f"{shape.name}_parts.obj"
        path.write_text(parts_obj_text(shape))
        col = self._physics(pb.createCollisionShape, pb.GEOM_MESH, fileName=str(path))
        vis = self._physics(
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
        body = self._physics(
            pb.createMultiBody,
            shape.mass,
            col,
            vis,
            basePosition=[0, 0, -1.0],
            baseInertialFramePosition=list(shape.center_of_mass),
            baseInertialFrameOrientation=q_inertial,
        )
        self._physics(
            pb.changeDynamics,
            body,
            -1,
            lateralFriction=friction,
            localInertiaDiagonal=list(np.maximum(moments, 1e-7)),
            spinningFriction=0.001,
            rollingFriction=0.0001,
        )
        return GroundTruth(shape=shape, body=body, T_object_inertial=T_object_inertial)

    def object_inertial_pose(self) -> np.ndarray:
        """T_world of the object's centre-of-mass frame (PyBullet's base frame of its body)."""
        return pose_matrix(*self._physics(pb.getBasePositionAndOrientation, self.truth.body))

    def object_pose(self) -> np.ndarray:
        """The object's true pose T_world_object (canonical frame)."""
        return self.object_inertial_pose() @ np.linalg.inv(self.truth.T_object_inertial)

    def set_object_pose(self, T_world_object: np.ndarray) -> None:
        """Puts the object at `T_world_object`, at rest."""
        pos, quat = matrix_to_pose(T_world_object @ self.truth.T_object_inertial)
        self._physics(pb.resetBasePositionAndOrientation, self.truth.body, pos, quat)
        self._physics(pb.resetBaseVelocity, self.truth.body, [0, 0, 0], [0, 0, 0])

    def place_initial_configuration(
        self, rng: np.random.Generator, settle: Callable[[int], None]
    ) -> StablePose:
        """Puts the object on one of its stable resting poses at a random yaw and position in
        the pick region (each fixed where the configuration says), lets it settle (`settle(n)`
        runs n physics steps) and returns the resting pose once a draw stays put."""
        scene, shape = self._config, self.truth.shape
        # A rounded object's hull is many small facets, none of which holds the centre of mass's
        # projection by the default margin: then any that holds it (the settling judges them).
        poses = stable_poses(shape) or stable_poses(shape, margin=0.0)
        if not poses:
            raise ValueError(f"object: {shape.name!r} has no stable resting pose")
        probabilities = np.array([p.probability for p in poses])
        centre = np.array(scene.pick_region_center)
        half = np.array(scene.pick_region_half_size)
        fixed_pose = None
        if scene.resting_face_normal is not None:
            n = np.asarray(scene.resting_face_normal, dtype=np.float64)
            if n.shape != (3,) or not np.linalg.norm(n) > 0:
                raise ValueError("scene.resting_face_normal: expected a non-zero 3-vector")
            fixed_pose = max(poses, key=lambda p: float(np.dot(p.support_normal, n)))
        for _ in range(max(1, scene.max_redraws)):
            pose: StablePose = poses[rng.choice(len(poses), p=probabilities)]
            yaw = rng.uniform(-math.pi, math.pi)
            xy = centre + rng.uniform(-1.0, 1.0, 2) * half
            if fixed_pose is not None:
                pose = fixed_pose
            if scene.initial_yaw_deg is not None:
                yaw = math.radians(scene.initial_yaw_deg)
            if scene.initial_xy is not None:
                xy = np.asarray(scene.initial_xy, dtype=np.float64)
            T = rotation_z(yaw)
            T[:3, 3] = (xy[0], xy[1], TABLE_HEIGHT + 0.0005)
            T_world_object = T @ pose.T_support_object
            self.set_object_pose(T_world_object)
            settle(int(0.4 / self._physics.time_step))
            settled = self.object_pose()
            tilt = np.degrees(
                np.arccos(
                    np.clip(np.trace(settled[:3, :3].T @ T_world_object[:3, :3]) * 0.5 - 0.5, -1, 1)
                )
            )
            com = settled[:3, :3] @ shape.center_of_mass + settled[:3, 3]
            expected = T_world_object[:3, :3] @ shape.center_of_mass + T_world_object[:3, 3]
            if tilt < 10.0 and np.linalg.norm(com[:2] - expected[:2]) <= 0.02:
                return pose
        raise RuntimeError(
            f"no initial configuration of {shape.name!r} stayed put in {scene.max_redraws} draws"
        )
