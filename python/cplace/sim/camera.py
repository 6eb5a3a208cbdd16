"""The simulated RGB-D sensor: one fixed camera modelled on the Azure Kinect.

Depth and segmentation come from the core's `MeshRasterizer` over the same meshes and poses
that PyBullet simulates (fast enough for a 20 Hz stream); RGB, when asked for, comes from
PyBullet's TinyRenderer with the same intrinsics. Depth is float32 metres, camera-frame z,
0 = no return. Conventions are the core's: OpenCV camera axes, `T_world_camera` maps camera
coordinates to world coordinates, pixel (u, v) = (column, row).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cplace import CameraIntrinsics

from .config import CameraConfig, DepthNoiseConfig

# Segmentation labels. Robot links are ROBOT_LABEL_BASE + PyBullet link index (the torso,
# PyBullet's base, is ROBOT_LABEL_BASE - 1).
LABEL_NONE = 0
LABEL_FLOOR = 1
LABEL_TABLE = 2
LABEL_RECEPTACLE = 3
LABEL_TARGET = 4
LABEL_WALL = 5
ROBOT_LABEL_BASE = 100


@dataclass(frozen=True, eq=False)
class SensorFrame:
    """One frame as a real RGB-D sensor gives it, and all that the pipeline receives of a frame
    after the first view: depth (and colour), the camera, the time. No segmentation: the
    pipeline segments such frames itself (`cplace.pipeline.FrameSegmenter`)."""

    time: float  # seconds
    intrinsics: CameraIntrinsics
    T_world_camera: np.ndarray  # 4x4, camera to world
    depth: np.ndarray  # HxW float32, metres, 0 = no return
    rgb: np.ndarray | None  # HxWx3 uint8, when rendered


@dataclass(frozen=True, eq=False)
class FirstView(SensorFrame):
    """The task's first view: a frame with the target's mask (the paper's T_mask), the one
    segmentation a real robot is given."""

    target_mask: np.ndarray  # HxW bool, where depth has a return


@dataclass(frozen=True, eq=False)
class CameraFrame:
    """One frame of the simulated sensor with the renderer's labels: the simulator's own record
    (the judge's, the recorder's). The pipeline gets `first_view()` once, then
    `sensor_frame()`s."""

    time: float  # simulated time, seconds
    intrinsics: CameraIntrinsics
    T_world_camera: np.ndarray  # 4x4, camera to world
    depth: np.ndarray  # HxW float32, metres, 0 = no return
    labels: np.ndarray  # HxW int32 segmentation labels (LABEL_* and robot link labels)
    rgb: np.ndarray | None  # HxWx3 uint8, when rendered
    gripper_labels: dict  # arm -> tuple of labels of that arm's gripper links
    robot_labels: tuple[int, ...]  # labels of every robot link

    @property
    def target_mask(self) -> np.ndarray:
        """The target object's pixels (the paper's T_mask), where depth has a return."""
        return (self.labels == LABEL_TARGET) & (self.depth > 0)

    @property
    def robot_mask(self) -> np.ndarray:
        return np.isin(self.labels, self.robot_labels)

    def sensor_frame(self) -> SensorFrame:
        """The frame without its labels, as a real sensor gives it."""
        return SensorFrame(self.time, self.intrinsics, self.T_world_camera, self.depth, self.rgb)

    def first_view(self) -> FirstView:
        """The frame with the target's mask and no other label."""
        return FirstView(
            self.time, self.intrinsics, self.T_world_camera, self.depth, self.rgb,
            target_mask=self.target_mask,
        )  # fmt: skip

    def gripper_mask(self, arm: str) -> np.ndarray:
        if arm not in self.gripper_labels:
            raise ValueError(f"arm: expected one of {sorted(self.gripper_labels)}, got {arm!r}")
        return np.isin(self.labels, self.gripper_labels[arm])


def look_at(position, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """T_world_camera of a camera at `position` whose optical axis points at `target`."""
    position = np.asarray(position, dtype=np.float64)
    z = np.asarray(target, dtype=np.float64) - position
    if np.linalg.norm(z) < 1e-9:
        raise ValueError("target: expected a point different from the camera position")
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-6:
        raise ValueError("target: the optical axis must not be parallel to the up direction")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, position
    return T


def intrinsics_from_config(config: CameraConfig) -> CameraIntrinsics:
    if not 0 < config.horizontal_fov_deg < 170:
        raise ValueError(
            f"camera.horizontal_fov_deg: expected (0, 170) degrees, got {config.horizontal_fov_deg}"
        )
    if config.width <= 0 or config.height <= 0:
        raise ValueError(
            f"camera.width/height: expected positive sizes, got {config.width}x{config.height}"
        )
    f = 0.5 * config.width / np.tan(0.5 * np.radians(config.horizontal_fov_deg))
    return CameraIntrinsics(
        f, f, 0.5 * (config.width - 1), 0.5 * (config.height - 1), config.width, config.height
    )


def opengl_projection(intrinsics: CameraIntrinsics, near: float, far: float) -> list[float]:
    """PyBullet's (column-major) projection matrix that renders the pinhole `intrinsics`."""
    W, H = intrinsics.width, intrinsics.height
    P = np.array(
        [
            [2 * intrinsics.fx / W, 0.0, 1.0 - 2.0 * (intrinsics.cx + 0.5) / W, 0.0],
            [0.0, 2 * intrinsics.fy / H, 2.0 * (intrinsics.cy + 1.0) / H - 1.0, 0.0],
            [0.0, 0.0, -(far + near) / (far - near), -2.0 * far * near / (far - near)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )
    return P.T.reshape(-1).tolist()


def opengl_view(T_world_camera: np.ndarray) -> list[float]:
    """PyBullet's (column-major) view matrix of an OpenCV-convention camera pose."""
    T_world_gl = T_world_camera @ np.diag([1.0, -1.0, -1.0, 1.0])
    return np.linalg.inv(T_world_gl).T.reshape(-1).tolist()


def linearise_depth_buffer(buffer: np.ndarray, near: float, far: float) -> np.ndarray:
    """Camera-frame z from an OpenGL depth buffer in [0, 1] (1 = nothing drawn -> 0)."""
    buffer = np.asarray(buffer, dtype=np.float64)
    z = far * near / (far - (far - near) * buffer)
    z[buffer >= 1.0] = 0.0
    return z.astype(np.float32)


class DepthNoise:
    """Gaussian noise growing with depth², quantisation, drop-outs at depth discontinuities and
    outside the sensor's range. A frame's noise is drawn from a generator seeded by the seed and
    the frame's `tick` (its physics step): the same moment always gets the same noise, however
    many other frames were captured (an observer's extra frames do not change a trial)."""

    def __init__(self, config: DepthNoiseConfig, seed: int) -> None:
        for name in ("sigma_base", "sigma_per_square_metre", "quantisation", "edge_threshold"):
            if getattr(config, name) < 0:
                raise ValueError(f"camera.noise.{name}: expected a non-negative value")
        if not 0 <= config.edge_dropout_probability <= 1:
            raise ValueError("camera.noise.edge_dropout_probability: expected a value in [0, 1]")
        if not 0 <= config.min_range < config.max_range:
            raise ValueError("camera.noise.min_range/max_range: expected 0 <= min < max")
        self.config = config
        self.seed = int(seed)

    def apply(self, depth: np.ndarray, tick: int = 0) -> np.ndarray:
        c = self.config
        if not c.enabled:
            return depth
        rng = np.random.default_rng([self.seed, int(tick)])
        z = depth.astype(np.float64)
        valid = z > 0
        edges = np.zeros_like(valid)
        dz = np.abs(np.diff(z, axis=0)) > c.edge_threshold
        edges[:-1] |= dz
        edges[1:] |= dz
        dz = np.abs(np.diff(z, axis=1)) > c.edge_threshold
        edges[:, :-1] |= dz
        edges[:, 1:] |= dz
        sigma = c.sigma_base + c.sigma_per_square_metre * z**2
        z = z + sigma * rng.standard_normal(z.shape)
        if c.quantisation > 0:
            z = np.round(z / c.quantisation) * c.quantisation
        drop = edges & (rng.random(z.shape) < c.edge_dropout_probability)
        drop |= (z < c.min_range) | (z > c.max_range) | ~valid
        z[drop] = 0.0
        return z.astype(np.float32)
