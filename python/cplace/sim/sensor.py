"""The RGB-D sensor: its frames of the simulated scene, rendered and made noisy."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pybullet as pb

from cplace import CameraIntrinsics, MeshRasterizer

from ..urdf import boxes_mesh, visual_mesh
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
from .config import CameraConfig
from .physics import Physics
from .robot import ARM_SPECS, ARMS, RobotBody
from .scene import Scene

NEAR, FAR = 0.05, 6.0
# The segmentation label of each of the scene's static bodies.
BODY_LABELS = {
    "floor": LABEL_FLOOR,
    "table": LABEL_TABLE,
    "receptacle_walls": LABEL_RECEPTACLE,
    "receptacle_floor": LABEL_RECEPTACLE,
    "backdrop": LABEL_WALL,
    "slot_walls": LABEL_RECEPTACLE,  # the task's own boundary, as the receptacle is
}


class Sensor:
    """The one fixed RGB-D sensor overlooking the pick and place regions (the paper's Azure
    Kinect): depth and labels from the core's rasterizer over the meshes and poses that PyBullet
    simulates, RGB from PyBullet's renderer, and the sensor's depth noise."""

    def __init__(
        self,
        physics: Physics,
        config: CameraConfig,
        rng: np.random.Generator,
        robot: RobotBody,
        scene: Scene,
    ) -> None:
        if config.frame_rate_hz <= 0:
            raise ValueError(f"camera.frame_rate_hz: expected > 0, got {config.frame_rate_hz}")
        self._physics = physics
        self._config = config
        self._robot = robot
        self._scene = scene
        self.intrinsics: CameraIntrinsics = intrinsics_from_config(config)
        self.stream_intrinsics: CameraIntrinsics = intrinsics_from_config(
            replace(
                config,
                width=max(1, round(config.width * config.stream_scale)),
                height=max(1, round(config.height * config.stream_scale)),
            )
        )
        self.T_world_camera = look_at(config.position, config.target)
        # The last frame captured, with its labels: for the simulator's own observers (the
        # recorder), which see the pipeline's frames without labels.
        self.last_frame: CameraFrame | None = None
        self._noise = DepthNoise(config.noise, seed=int(rng.integers(2**31)))
        self._raster = MeshRasterizer(near_clip=NEAR)
        self._raster_static = [
            (self._raster.add_mesh(*boxes_mesh(boxes)), BODY_LABELS[name])
            for name, boxes in scene.boxes.items()
        ]
        shape = scene.truth.shape
        self._raster_object = self._raster.add_mesh(shape.surface_vertices, shape.surface_triangles)
        self._raster_robot = []  # (mesh handle, link index, T_link_visual)
        for visual in robot.model.visuals:
            vertices, faces = visual_mesh(visual)
            handle = self._raster.add_mesh(vertices, faces)
            self._raster_robot.append((handle, robot.link_index(visual.link), visual.origin))
        self._robot_link_indices = sorted({link for _, link, _ in self._raster_robot if link >= 0})
        self.robot_labels = tuple(ROBOT_LABEL_BASE + i for i in robot.link_indices)
        self.gripper_labels = {
            a: tuple(ROBOT_LABEL_BASE + robot.link_index(n) for n in ARM_SPECS[a].gripper_links)
            for a in ARMS
        }

    def _render_depth_labels(self, intrinsics=None) -> tuple[np.ndarray, np.ndarray]:
        meshes, poses, ids = [], [], []
        for handle, label in self._raster_static:
            meshes.append(handle)
            poses.append(np.eye(4))
            ids.append(label)
        meshes.append(self._raster_object)
        poses.append(self._scene.object_pose())
        ids.append(LABEL_TARGET)
        links = {-1: np.eye(4), **self._robot.link_poses(self._robot_link_indices)}
        for handle, link, T_link_visual in self._raster_robot:
            meshes.append(handle)
            poses.append(links[link] @ T_link_visual)
            ids.append(ROBOT_LABEL_BASE + link)
        depth, labels = self._raster.render(
            intrinsics if intrinsics is not None else self.intrinsics,
            self.T_world_camera,
            meshes,
            np.array(poses),
            ids,
        )
        labels = np.where(labels < 0, 0, labels).astype(np.int32)
        return depth, labels

    def render_rgb(self, T_world_camera: np.ndarray | None = None, intrinsics=None) -> np.ndarray:
        """An RGB picture (H x W x 3 uint8) from the sensor, or from any camera pose (OpenCV
        convention) and intrinsics: pictures for people, not input for the pipeline."""
        return self._render_pybullet(False, T_world_camera, intrinsics)[0]

    def _render_pybullet(self, with_segmentation: bool, T_world_camera=None, intrinsics=None):
        k = self.intrinsics if intrinsics is None else intrinsics
        T_view = self.T_world_camera if T_world_camera is None else np.asarray(T_world_camera)
        flags = (
            pb.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX
            if with_segmentation
            else pb.ER_NO_SEGMENTATION_MASK
        )
        _, _, rgba, buffer, seg = self._physics(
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
            for name, static in self._scene.bodies.items():
                labels[body == static] = BODY_LABELS[name]
            labels[body == self._scene.truth.body] = LABEL_TARGET
            robot = body == self._robot.body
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

    def capture(self, rgb: bool = True, stream: bool = False) -> CameraFrame:
        """A frame of the RGB-D sensor now (depth with the configured noise); a frame of the
        stream during motions is rendered at `stream_intrinsics`."""
        k = self.stream_intrinsics if stream else self.intrinsics
        if self._config.depth_renderer == "pybullet":
            image, depth, labels = self._render_pybullet(True, intrinsics=k)
            image = image if rgb else None
        else:
            depth, labels = self._render_depth_labels(k)
            image = self._render_pybullet(False, intrinsics=k)[0] if rgb else None
        self.last_frame = CameraFrame(
            time=self._physics.time,
            intrinsics=k,
            T_world_camera=self.T_world_camera.copy(),
            depth=self._noise.apply(depth, tick=self._physics.ticks),
            labels=labels,
            rgb=image,
            gripper_labels=self.gripper_labels,
            robot_labels=self.robot_labels,
        )
        return self.last_frame
