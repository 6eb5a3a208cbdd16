"""Segmenting camera frames without labels (paper Sec. V, "Shape and Pose Tracking").

After the first view a real robot has no target mask: the paper segments the held object as the
points inside a region of interest around it in the gripper's frame, minus the points of the
robot's own model. `FrameSegmenter` does that on each depth image, in three tests per pixel:

- **self-filter**: the robot's own description (its URDF's visual meshes) is rendered at its
  measured joint positions; a measured point at or behind the rendered robot surface (within
  `robot_padding`, and within `robot_padding_px` pixels of the rendered silhouette) is the robot
  seen, not the object;
- **the known cell**: the static cell the robot was given (the table with the opening, the
  receptacle, the wall) rendered once; a point at or behind its surface (within `cell_band`) is
  the cell, which removes the table plane and the receptacle's walls alike;
- **region of interest**: what remains is the object when it lies inside the bounding box of the
  model (S | U) at its believed pose, grown by `roi_margin`, a box fixed in the holding tool's
  frame while the object is held.

The result is the same pair of masks the first view had: the target and the robot's own pixels
(occluders, which never carve the model).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from ..urdf import boxes_mesh, link_visuals, visual_mesh


@dataclass(frozen=True)
class SegmentationConfig:
    """Label-free segmentation of frames after the first view. Metres and pixels."""

    # A measured point no nearer than this in front of the rendered robot surface is the robot.
    robot_padding: float = 0.01
    # The rendered robot silhouette is grown by this many pixels (calibration, depth edges).
    robot_padding_px: int = 2
    # A measured point no nearer than this in front of the known cell's surface is the cell.
    cell_band: float = 0.012
    # The region of interest: the model's bounding box at the believed pose, grown by this.
    roi_margin: float = 0.03
    # Which of the URDF's geometry the self-filter renders: "collision" or "visual".
    robot_geometry: str = "collision"

    def __post_init__(self) -> None:
        for name in ("robot_padding", "cell_band", "roi_margin"):
            value = getattr(self, name)
            if not 0 <= value <= 0.2:
                raise ValueError(f"segmentation.{name}: expected 0 to 0.2 m, got {value}")
        if self.robot_geometry not in ("collision", "visual"):
            raise ValueError(
                "segmentation.robot_geometry: expected 'collision' or 'visual', got "
                f"{self.robot_geometry!r}"
            )
        if not 0 <= self.robot_padding_px <= 10:
            raise ValueError(
                f"segmentation.robot_padding_px: expected 0 to 10 pixels, got "
                f"{self.robot_padding_px}"
            )


@dataclass(frozen=True, eq=False)
class Segment:
    """One frame segmented: the held object's pixels and the robot's own (occluders)."""

    target_mask: np.ndarray  # HxW bool
    robot_mask: np.ndarray  # HxW bool


def _grow_nearest(depth: np.ndarray, pixels: int) -> np.ndarray:
    """`depth` (0 = nothing drawn) with every pixel within `pixels` (Chebyshev) of a drawn one
    set to the nearest depth drawn there: the silhouette grown, its near side kept."""
    if pixels <= 0:
        return depth
    inf = np.where(depth > 0, depth, np.inf).astype(np.float32)
    h, w = inf.shape
    grown = inf.copy()
    for axis, n in ((0, h), (1, w)):
        source = grown.copy()
        for k in range(1, min(pixels, n - 1) + 1):
            if axis == 0:
                np.minimum(grown[k:], source[:-k], out=grown[k:])
                np.minimum(grown[:-k], source[k:], out=grown[:-k])
            else:
                np.minimum(grown[:, k:], source[:, :-k], out=grown[:, k:])
                np.minimum(grown[:, :-k], source[:, k:], out=grown[:, :-k])
    return np.where(np.isfinite(grown), grown, 0.0).astype(np.float32)


def _sphere_in_view(intrinsics, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Which spheres (camera-frame centres) may cover a pixel of the image: a conservative test
    of each sphere's bounding square in the image (any sphere reaching the camera plane is in)."""
    k = intrinsics
    z = centres[:, 2]
    near = z <= radii + 1e-3
    zs = np.where(near, 1.0, z - radii)  # the sphere's nearest depth: the largest image extent
    u, v = k.fx * centres[:, 0] / zs + k.cx, k.fy * centres[:, 1] / zs + k.cy
    ru, rv = k.fx * radii / zs, k.fy * radii / zs
    # The centre's projection at its own depth and at the nearest depth bound both sides.
    uc, vc = (
        k.fx * centres[:, 0] / np.maximum(z, 1e-3) + k.cx,
        k.fy * centres[:, 1] / np.maximum(z, 1e-3) + k.cy,
    )
    u_lo, u_hi = np.minimum(u, uc) - ru, np.maximum(u, uc) + ru
    v_lo, v_hi = np.minimum(v, vc) - rv, np.maximum(v, vc) + rv
    inside = (u_hi >= -0.5) & (u_lo <= k.width - 0.5) & (v_hi >= -0.5) & (v_lo <= k.height - 0.5)
    return near | (inside & (z + radii > 0))


class FrameSegmenter:
    """Label-free segmentation of the held object in depth frames (see the module's doc).

    kinematics: the robot's own `cplace.RobotModel` (link poses at measured joints).
    environment: the cell as the robot was given it (`cplace.Environment`, boxes).
    urdf_text: the robot's description; by default the file `kinematics` was read from.
    """

    def __init__(
        self,
        kinematics,
        environment,
        config: SegmentationConfig | None = None,
        urdf_text: str | None = None,
    ) -> None:
        import xml.etree.ElementTree as ET

        self.config = config if config is not None else SegmentationConfig()
        self.kinematics = kinematics
        if urdf_text is None:
            with open(kinematics.urdf_path, encoding="utf-8") as f:
                urdf_text = f.read()
        self._robot_raster = _core.MeshRasterizer(near_clip=0.05)
        self._links = []  # (mesh handle, link name, T_link_visual)
        spheres = []  # each visual's bounding sphere in its own frame: centre, radius
        for visual in link_visuals(ET.fromstring(urdf_text), self.config.robot_geometry):
            vertices, triangles = visual_mesh(visual)
            handle = self._robot_raster.add_mesh(vertices, triangles)
            self._links.append((handle, visual.link, visual.origin))
            centre = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
            spheres.append((*centre, np.linalg.norm(vertices - centre, axis=1).max()))
        self._spheres = np.array(spheres, dtype=np.float64).reshape(-1, 4)
        if not self._links:
            raise ValueError("urdf_text: the robot's description has no visual geometry")
        self._cell_raster = _core.MeshRasterizer(near_clip=0.05)
        boxes = list(environment.boxes)
        self._cell_mesh = self._cell_raster.add_mesh(*boxes_mesh(boxes)) if boxes else None
        self._cell_depth: dict[tuple, np.ndarray] = {}
        self._bounds_key = None  # the model's state its bounds were computed for
        self._bounds = (np.zeros(3), np.zeros(3), False)

    # --------------------------------------------------------------------------- renders
    def robot_depth(self, intrinsics, T_world_camera, joints: dict) -> np.ndarray:
        """The depth image of the robot's own model at joint positions `joints` ({arm: q}).
        Links whose bounding sphere lies outside the image are not drawn."""
        q = [np.asarray(joints[arm], dtype=np.float64) for arm in self.kinematics.arm_names]
        poses = self.kinematics.link_poses(q)
        placed = np.array([poses[link] @ T for _, link, T in self._links])
        T_camera_world = np.linalg.inv(np.asarray(T_world_camera, dtype=np.float64))
        centres = (
            np.einsum("nij,nj->ni", placed[:, :3, :3], self._spheres[:, :3]) + placed[:, :3, 3]
        )
        centres = centres @ T_camera_world[:3, :3].T + T_camera_world[:3, 3]
        visible = _sphere_in_view(intrinsics, centres, self._spheres[:, 3])
        meshes = [self._links[i][0] for i in np.flatnonzero(visible)]
        k = intrinsics
        if not meshes:
            return np.zeros((k.height, k.width), np.float32)
        depth, _ = self._robot_raster.render(k, np.asarray(T_world_camera), meshes, placed[visible])
        return depth

    def cell_depth(self, intrinsics, T_world_camera) -> np.ndarray:
        """The depth image of the known cell (rendered once per camera)."""
        T = np.asarray(T_world_camera, dtype=np.float64)
        key = (intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy, intrinsics.width,
               intrinsics.height, T.tobytes())  # fmt: skip
        if key not in self._cell_depth:
            if self._cell_mesh is None:
                depth = np.zeros((intrinsics.height, intrinsics.width), np.float32)
            else:
                depth, _ = self._cell_raster.render(
                    intrinsics, T, [self._cell_mesh], np.eye(4)[None], None
                )
            self._cell_depth = {key: depth}  # one camera at a time
        return self._cell_depth[key]

    # ----------------------------------------------------------------------- segmentation
    def robot_mask(self, frame, joints: dict, window=None) -> np.ndarray:
        """Pixels of `frame` that show the robot's own body (self-filter); with `window`
        (row0, row1, col0, col1), only those inside it are tested (the rest are False)."""
        c = self.config
        k = frame.intrinsics
        depth = np.asarray(frame.depth)
        r0, r1, c0, c1 = window if window is not None else (0, k.height, 0, k.width)
        mask = np.zeros(depth.shape, dtype=bool)
        if r1 <= r0 or c1 <= c0:
            return mask
        # Rendered a few pixels beyond the window, so that the grown silhouette is whole in it.
        p = c.robot_padding_px
        R0, R1, C0, C1 = max(r0 - p, 0), min(r1 + p, k.height), max(c0 - p, 0), min(c1 + p, k.width)
        sub = _core.CameraIntrinsics(k.fx, k.fy, k.cx - C0, k.cy - R0, C1 - C0, R1 - R0)
        robot = _grow_nearest(self.robot_depth(sub, frame.T_world_camera, joints), p)
        robot = robot[r0 - R0 : r1 - R0, c0 - C0 : c1 - C0]
        d = depth[r0:r1, c0:c1]
        mask[r0:r1, c0:c1] = (robot > 0) & (d > 0) & (d >= robot - c.robot_padding)
        return mask

    def region(self, intrinsics, T_world_camera, T_world_object, model):
        """The region of interest: its box (lo, hi) in the object's frame and the window of the
        image it projects into, (row0, row1, col0, col1), empty when it is out of view."""
        k = intrinsics
        key = (id(model), model.num_observed, model.num_unobserved, model.resolution)
        if key != self._bounds_key:  # the model changed: its bounds again
            points = model.conservative_points("object")
            half = 0.5 * model.resolution + self.config.roi_margin
            if len(points):
                self._bounds = (points.min(axis=0) - half, points.max(axis=0) + half, True)
            else:
                self._bounds = (np.zeros(3), np.zeros(3), False)
            self._bounds_key = key
        lo, hi, any_voxel = self._bounds
        if not any_voxel:
            return lo, hi, (0, 0, 0, 0)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])  # fmt: skip
        T = np.linalg.inv(np.asarray(T_world_camera)) @ np.asarray(T_world_object)
        camera = corners @ T[:3, :3].T + T[:3, 3]
        if np.any(camera[:, 2] <= 0.05):  # the box reaches behind the camera: the whole image
            return lo, hi, (0, k.height, 0, k.width)
        u = k.fx * camera[:, 0] / camera[:, 2] + k.cx
        v = k.fy * camera[:, 1] / camera[:, 2] + k.cy
        c0, c1 = (
            int(np.clip(np.floor(u.min()), 0, k.width)),
            int(np.clip(np.ceil(u.max()) + 1, 0, k.width)),
        )
        r0, r1 = (
            int(np.clip(np.floor(v.min()), 0, k.height)),
            int(np.clip(np.ceil(v.max()) + 1, 0, k.height)),
        )
        return lo, hi, (r0, r1, c0, c1)

    def segment(self, frame, joints: dict, T_world_object, model) -> Segment:
        """The held object's pixels in `frame` with the robot at `joints` ({arm: measured q}) and
        the object believed at `T_world_object` (the holding tool's pose times the grasp), the
        region of interest being the bounding box of `model`'s S | U there.

        Only the window of the image that the region projects into is rendered and tested: a
        pixel outside it sees neither the object nor anything in front of the model (its ray
        misses the region), so it can neither be the target nor an occluder of the model."""
        c = self.config
        k = frame.intrinsics
        depth = np.asarray(frame.depth)
        if depth.shape != (k.height, k.width):
            raise ValueError(
                f"frame: depth of shape {depth.shape} does not match its intrinsics "
                f"({k.height}x{k.width})"
            )
        lo, hi, window = self.region(k, frame.T_world_camera, T_world_object, model)
        robot = self.robot_mask(frame, joints, window)
        target = np.zeros(depth.shape, dtype=bool)
        r0, r1, c0, c1 = window
        if r1 <= r0 or c1 <= c0:
            return Segment(target_mask=target, robot_mask=robot)
        d = depth[r0:r1, c0:c1]
        cell = self.cell_depth(k, frame.T_world_camera)[r0:r1, c0:c1]
        candidate = (d > 0) & ~robot[r0:r1, c0:c1] & ~((cell > 0) & (d >= cell - c.cell_band))
        rows, cols = np.nonzero(candidate)
        z = d[rows, cols].astype(np.float64)
        rows, cols = rows + r0, cols + c0
        camera = np.column_stack(((cols - k.cx) * z / k.fx, (rows - k.cy) * z / k.fy, z))
        T = np.linalg.inv(np.asarray(T_world_object)) @ np.asarray(frame.T_world_camera)
        local = camera @ T[:3, :3].T + T[:3, 3]
        inside = np.all((local >= lo) & (local <= hi), axis=1)
        target[rows[inside], cols[inside]] = True
        return Segment(target_mask=target, robot_mask=robot)
