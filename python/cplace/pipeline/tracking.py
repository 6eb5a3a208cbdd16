"""In-hand tracking on the camera stream (paper Sec. V, "Shape and Pose Tracking").

`InHandTracker` turns camera frames into the held object's pose with `cplace.Tracker` (PCL ICP in
the C++ core) and, when the object shows itself from a new viewpoint, feeds the tracked pose to
`ObjectModel.update`, so the shape improves as the object moves.
"""

from __future__ import annotations

import numpy as np

from .. import _core


def segment_points(frame, segment) -> np.ndarray:
    """World-frame points of `segment`'s target pixels in `frame`, without the robot's own.

    `frame` needs `intrinsics`, `T_world_camera` and `depth`; `segment` a `target_mask` and a
    `robot_mask` of the frame's size (a `Segment` from `FrameSegmenter`, or the first view's).
    """
    mask = np.asarray(segment.target_mask, dtype=bool) & ~np.asarray(segment.robot_mask, bool)
    return _core.back_project(frame.intrinsics, frame.depth, mask, frame.T_world_camera)


def object_frame_points(frame, segment, T_world_object) -> np.ndarray:
    """The target's points in `frame` (robot pixels removed), in the frame of an object at
    `T_world_object`."""
    T = np.linalg.inv(np.asarray(T_world_object, dtype=np.float64))
    return segment_points(frame, segment) @ T[:3, :3].T + T[:3, 3]


def _thin(points, leaf: float) -> np.ndarray:
    """One point per cubic cell of side `leaf` (the first in each), for a bounded target."""
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or not np.all(np.isfinite(points)):
        raise ValueError("surface_points: expected an Nx3 array of finite points")
    _, first = np.unique(np.floor(points / leaf).astype(np.int64), axis=0, return_index=True)
    return points[np.sort(first)]


def _rotation_angle(R: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


class InHandTracker:
    """Tracks the object held by one arm from a stream of frames.

    model: the object's `ObjectModel`; its observed surface S is the registration target.
    T_world_object / T_world_tool: the object's and the holding tool's poses when tracking starts
    (after the grasp: the model's pose and the tool's forward kinematics).
    update_model_every: when the object has turned by at least this angle (radians) since the last
    model update and the fit is good, the frame updates the model (a new viewpoint).
    surface_points: the registration target, Nx3 in the object frame. By default the voxel centres
    of S; better, the observed points themselves (`object_frame_points` of the views that built
    the model): voxel centres sit up to half a voxel off the surface, a bias ICP inherits.
    cloud_leaf: the target grows with the segments of new viewpoints, thinned to this spacing.
    """

    def __init__(
        self,
        model,
        T_world_object,
        T_world_tool,
        params=None,
        update_model_every: float = np.radians(30.0),
        surface_points=None,
        cloud_leaf: float = 0.003,
    ) -> None:
        self.model = model
        self.params = params if params is not None else _core.TrackerParams()
        if not update_model_every > 0:
            raise ValueError("update_model_every: expected a positive angle in radians")
        self.update_model_every = float(update_model_every)
        if not cloud_leaf > 0:
            raise ValueError("cloud_leaf: expected a positive spacing in metres")
        self.cloud_leaf = float(cloud_leaf)
        self._uses_voxels = surface_points is None
        self.surface_points = (
            model.observed_points() if surface_points is None else _thin(surface_points, cloud_leaf)
        )
        self._tracker = _core.Tracker(
            self.params, self.surface_points, np.asarray(T_world_object), np.asarray(T_world_tool)
        )
        self._last_update_pose = np.array(T_world_object, dtype=np.float64)
        self.results: list = []
        self.model_updates = 0

    @property
    def T_world_object(self) -> np.ndarray:
        return self._tracker.T_world_object

    @property
    def lost(self) -> bool:
        return bool(self.results) and self.results[-1].lost

    def reset(self, T_world_object, T_world_tool) -> None:
        """Starts over from a known pose (after a handoff, with the new holding tool)."""
        self._tracker.reset(np.asarray(T_world_object), np.asarray(T_world_tool))
        self._last_update_pose = np.array(T_world_object, dtype=np.float64)

    def track(self, frame, T_world_tool, segment, robot_points=None):
        """One frame and its `segment` (see segment_points): returns the `TrackingResult`; may
        update the model from a new viewpoint."""
        points = segment_points(frame, segment)
        result = self._tracker.track(points, np.asarray(T_world_tool), robot_points)
        self.results.append(result)
        if not result.lost:
            turned = _rotation_angle(
                self._last_update_pose[:3, :3].T @ result.T_world_object[:3, :3]
            )
            if turned >= self.update_model_every:
                self.update_model(frame, result.T_world_object, segment)
        return result

    def evaluate(self, frame, T_world_tool, segment, T_world_object, robot_points=None):
        """How well `segment` of `frame` fits the model with the object at `T_world_object` (a
        pose hypothesis, such as the grasp's prediction), by the measure `track` judges its fits
        with: a `TrackingResult` at that pose, without registration; the track is unchanged."""
        points = segment_points(frame, segment)
        return self._tracker.evaluate(
            points, np.asarray(T_world_tool), np.asarray(T_world_object), robot_points
        )

    def update_model(self, frame, T_world_object, segment) -> None:
        """Updates S and U from `frame` and its `segment` with the object at `T_world_object`;
        robot pixels never carve. The tracker then registers against the grown S."""
        self.model.update(
            frame.depth,
            np.asarray(segment.target_mask, dtype=bool),
            frame.intrinsics,
            frame.T_world_camera,
            np.asarray(T_world_object),
            occluder_mask=np.asarray(segment.robot_mask, dtype=bool),
        )
        if self._uses_voxels:
            self.surface_points = self.model.observed_points()
        else:
            new = object_frame_points(frame, segment, T_world_object)
            self.surface_points = _thin(np.vstack([self.surface_points, new]), self.cloud_leaf)
        self._tracker.set_model_points(self.surface_points)
        self._last_update_pose = np.array(T_world_object, dtype=np.float64)
        self.model_updates += 1
