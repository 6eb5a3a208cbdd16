"""Recorded trials (`cplace bench --record`): one HDF5 file per trial, the paper's released data
(Sec. VI), and `cplace replay`, which turns one into pictures and a tracking plot.

Layout (version 1). Poses are 4x4 homogeneous transforms in the world frame, metres; depth is
float32 metres with 0 for no return; N is the number of frames streamed during execution (20 Hz
of simulated time while an arm moves, and the frames taken at the tracking checkpoints).

    /                     attrs: format="cplace-trial-recording", version=1, method, object,
                          opening, seed, outcome, mode (or ""), record (the TrialRecord as JSON)
    /task                 what the pipeline was given
        rgb               H x W x 3 uint8, the first view
        depth             H x W float32
        target_mask       H x W bool, the target's segment
        T_world_camera    4 x 4
        intrinsics        [fx, fy, cx, cy, width, height]
        table_height      scalar, metres
        opening           attrs: width, length, depth (metres); dataset T_world_opening (4 x 4)
    /frames               the stream during execution, at the stream's resolution (attr
                          intrinsics; camera.stream_scale of the task's; a frame taken at
                          full resolution, e.g. at a checkpoint, is stored resampled to it)
        time              N float64, simulated seconds
        rgb               N x H x W x 3 uint8
        depth             N x H x W uint16, millimetres (attr scale=0.001 m), 0 = no return,
                          as the Azure Kinect streams it (the noise is millimetres, float32
                          frames would be ten times larger)
        target_mask       N x H x W bool
        T_world_camera    N x 4 x 4
        joints/left|right N x 7, measured joint positions, radians
        tool/left|right   N x 4 x 4, the tool frames (vacuum cup face, hand TCP)
        vacuum_on         N bool (commanded); vacuum_holding N bool (the seal holds an object)
        fingers_closed    N bool (commanded); finger_width N float64, metres
    /tracker              the pipeline's in-hand tracker, per frame of /frames
        tracked           N bool, the frame was tracked (the object was being carried)
        T_world_object    N x 4 x 4, NaN where not tracked (the model's frame)
        fitness           N float64, NaN where not tracked
        lost              N bool
        T_world_model_first_view  4 x 4, the model's frame at the first view
    /truth                the simulator's side, for evaluation only (never the pipeline's input)
        T_world_object    N x 4 x 4, the true object pose per frame
        T_world_object_first_view  4 x 4
        vertices, triangles  the true object's surface mesh in its own frame (version 2)

Version 2 adds (a reader of version 1 finds them missing):

    /model                the pipeline's model as it grew, K snapshots (the first view, then
                          each sensing view), world frame
        time              K float64, the robot clock of the view
        observed, unobserved  concatenated voxel centres (n x 3), with observed_count and
                          unobserved_count (K) saying how many belong to each snapshot
        T_world_object    K x 4 x 4; box_pose K x 4 x 4 and box_extents K x 3 (B_O)
        resolution        scalar, the voxel edge, metres
    /plan                 the plans executed, action by action in order (P actions)
        label, type, arm  P strings; carrying P bool
        tool_path         concatenated planned tool positions (m x 3, world: the tool frame at
                          each waypoint), with tool_path_count (P)
        object_pose       P x 4 x 4, the object's planned pose at the end of the action (NaN when
                          it is not carried)
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from ..sim.robot import ARMS
from .trial import TrialObserver

FORMAT = "cplace-trial-recording"
VERSION = 2
DEPTH_SCALE = 0.001  # metres per unit of the streamed depth
_IMAGE_COMPRESSION = {"compression": "gzip", "compression_opts": 1, "shuffle": True}


def _h5py():
    try:
        import h5py
    except ImportError:
        raise RuntimeError("recording needs the h5py package (pip install h5py)") from None
    return h5py


class TrialRecorder(TrialObserver):
    """Writes one trial to an HDF5 file as it runs (frames are appended, not kept in memory).
    The file appears under its name only when complete (`write`); until then it is `.part`."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if self.path.suffix not in (".h5", ".hdf5"):
            raise ValueError(f"path: expected an .h5 or .hdf5 file name, got {str(path)!r}")
        self._partial = self.path.with_name(self.path.name + ".part")
        self._file = None
        self._world = None
        self._count = 0
        self._first_truth = None

    # ------------------------------------------------------------------ observer hooks
    def on_start(self, world) -> None:
        h5py = _h5py()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._world = world
        self._file = f = h5py.File(self._partial, "w")
        f.attrs["format"] = FORMAT
        f.attrs["version"] = VERSION
        frame = world.capture(rgb=True)
        task = f.create_group("task")
        task.create_dataset("rgb", data=frame.rgb, **_IMAGE_COMPRESSION)
        task.create_dataset("depth", data=frame.depth.astype(np.float32), **_IMAGE_COMPRESSION)
        task.create_dataset("target_mask", data=frame.target_mask, **_IMAGE_COMPRESSION)
        task.create_dataset("T_world_camera", data=frame.T_world_camera)
        k = frame.intrinsics
        task.create_dataset("intrinsics", data=[k.fx, k.fy, k.cx, k.cy, k.width, k.height])
        task.create_dataset("table_height", data=world.table_height)
        opening = task.create_group("opening")
        opening.create_dataset("T_world_opening", data=world.opening.T_world_opening)
        length, width = (float(v) for v in world.opening.size)
        opening.attrs.update(width=width, length=length, depth=float(world.opening.depth))
        k = world.sensor.stream_intrinsics
        h, w = k.height, k.width
        frames = f.create_group("frames")
        frames.attrs["intrinsics"] = [k.fx, k.fy, k.cx, k.cy, k.width, k.height]
        self._stream_intrinsics = k
        self._series = {}
        for name, shape, dtype, compress in (
            ("time", (), np.float64, False),
            ("rgb", (h, w, 3), np.uint8, True),
            ("depth", (h, w), np.uint16, True),
            ("target_mask", (h, w), bool, True),
            ("T_world_camera", (4, 4), np.float64, False),
            *((f"joints/{a}", (7,), np.float64, False) for a in ARMS),
            *((f"tool/{a}", (4, 4), np.float64, False) for a in ARMS),
            ("vacuum_on", (), bool, False),
            ("vacuum_holding", (), bool, False),
            ("fingers_closed", (), bool, False),
            ("finger_width", (), np.float64, False),
        ):
            options = dict(_IMAGE_COMPRESSION, chunks=(1, *shape)) if compress else {}
            self._series[name] = frames.create_dataset(
                name, shape=(0, *shape), maxshape=(None, *shape), dtype=dtype, **options
            )
        self._series["depth"].attrs["scale"] = DEPTH_SCALE
        self._truth = []
        self._first_truth = world.judge.object_pose()
        shape = world.judge.object_shape
        self._truth_mesh = (np.asarray(shape.surface_vertices), np.asarray(shape.surface_triangles))

    def on_frame(self, frame) -> None:
        world = self._world
        if world is None:
            return
        k = self._stream_intrinsics
        rgb = frame.rgb if frame.rgb is not None else world.render_rgb(intrinsics=frame.intrinsics)
        depth = frame.depth
        # The pipeline's frames carry no labels: the target's mask is the simulator's, from the
        # frame it captured last (the same moment).
        full = world.last_frame
        if full is not None and full.time == frame.time and full.depth.shape == depth.shape:
            mask = full.target_mask
        else:
            mask = np.zeros(depth.shape, dtype=bool)
        if depth.shape != (k.height, k.width):  # a full-resolution frame: nearest pixel
            rows = np.minimum(np.arange(k.height) * depth.shape[0] // k.height, depth.shape[0] - 1)
            cols = np.minimum(np.arange(k.width) * depth.shape[1] // k.width, depth.shape[1] - 1)
            depth, mask, rgb = (a[np.ix_(rows, cols)] for a in (depth, mask, rgb))
        values = {
            "time": frame.time,
            "rgb": rgb,
            "depth": np.clip(np.rint(depth / DEPTH_SCALE), 0, 65535).astype(np.uint16),
            "target_mask": mask,
            "T_world_camera": frame.T_world_camera,
            "vacuum_on": world.vacuum_on,
            "vacuum_holding": world.vacuum_holding,
            "fingers_closed": world.fingers_closed,
            "finger_width": world.finger_width(),
        }
        for a in ARMS:
            values[f"joints/{a}"] = world.joint_positions(a)
            values[f"tool/{a}"] = world.tool_pose(a)
        for name, data in self._series.items():
            data.resize(self._count + 1, axis=0)
            data[self._count] = values[name]
        # ---- the simulator's truth, kept apart for evaluation ----
        self._truth.append(world.judge.object_pose())
        self._count += 1

    def on_end(self, world) -> None:
        self._world = None

    # ------------------------------------------------------------------ completion
    def write(self, record, result) -> Path:
        """Adds the tracker's poses (from the pipeline's result), the truth and the trial record;
        closes the file and gives it its name. Returns the path."""
        f = self._file
        if f is None:
            raise RuntimeError("write: the recorder never saw the trial start")
        times = f["frames/time"][...]
        n = len(times)
        poses = np.full((n, 4, 4), np.nan)
        fitness = np.full(n, np.nan)
        lost = np.zeros(n, dtype=bool)
        tracked = np.zeros(n, dtype=bool)
        index = {float(t): i for i, t in enumerate(times)}
        for t, T, fit, was_lost in result.tracked:
            i = index.get(float(t))
            if i is not None:
                poses[i], fitness[i], lost[i], tracked[i] = T, fit, was_lost, True
        tracker = f.create_group("tracker")
        tracker.create_dataset("tracked", data=tracked)
        tracker.create_dataset("T_world_object", data=poses)
        tracker.create_dataset("fitness", data=fitness)
        tracker.create_dataset("lost", data=lost)
        first_model = result.first_model.T_world_object if result.first_model else np.eye(4)
        tracker.create_dataset("T_world_model_first_view", data=first_model)
        truth = f.create_group("truth")
        truth.create_dataset("T_world_object", data=np.array(self._truth).reshape(n, 4, 4))
        truth.create_dataset("T_world_object_first_view", data=self._first_truth)
        truth.create_dataset("vertices", data=self._truth_mesh[0])
        truth.create_dataset("triangles", data=self._truth_mesh[1])
        _write_model_history(f.create_group("model"), result)
        _write_plans(f.create_group("plan"), result.executed_plans)
        data = record.as_dict()
        for name in ("method", "object", "opening", "seed", "outcome"):
            f.attrs[name] = data[name]
        f.attrs["mode"] = data["mode"] or ""
        f.attrs["record"] = json.dumps(data, default=float)
        f.close()
        self._file = None
        os.replace(self._partial, self.path)
        return self.path


def _concatenated(group, name: str, arrays: list[np.ndarray], width: int = 3) -> None:
    """`name` (all rows of `arrays` stacked) and `name`_count (the rows of each)."""
    rows = [np.asarray(a, dtype=np.float64).reshape(-1, width) for a in arrays]
    group.create_dataset(name, data=np.vstack(rows) if rows else np.zeros((0, width)))
    group.create_dataset(f"{name}_count", data=np.array([len(r) for r in rows], dtype=np.int64))


def _write_model_history(group, result) -> None:
    history = result.model_history
    group.create_dataset("time", data=np.array([t for t, _ in history], dtype=np.float64))
    snapshots = [m for _, m in history]
    _concatenated(group, "observed", [m.observed for m in snapshots])
    _concatenated(group, "unobserved", [m.unobserved for m in snapshots])
    for name in ("T_world_object", "box_pose"):
        data = [getattr(m, name) for m in snapshots]
        group.create_dataset(name, data=np.array(data).reshape(len(snapshots), 4, 4))
    extents = np.array([m.box_extents for m in snapshots]).reshape(len(snapshots), 3)
    group.create_dataset("box_extents", data=extents)
    group.create_dataset("resolution", data=snapshots[0].resolution if snapshots else float("nan"))


def _write_plans(group, executed) -> None:
    """The executed actions of the plans: the planned tool path and the carried object's pose."""
    from .. import _core
    from ..sim import resolved_urdf_path
    from .pictures import T_tool_object, tool_poses

    kinematics = _core.RobotModel.from_urdf(str(resolved_urdf_path())) if executed else None
    labels, types, arms, carrying, paths, poses = [], [], [], [], [], []
    for plan, done in executed:
        for action in plan.actions[:done]:
            tips = tool_poses(kinematics, action)
            labels.append(action.label)
            types.append(action.type)
            arms.append(action.arm)
            carrying.append(bool(action.carrying))
            paths.append(np.array([T[:3, 3] for T in tips]).reshape(-1, 3))
            pose = np.full((4, 4), np.nan)
            if action.carrying and tips:
                pose = tips[-1] @ T_tool_object(plan, action.arm)
            poses.append(pose)
    for name, values in (("label", labels), ("type", types), ("arm", arms)):
        group.create_dataset(name, data=np.array(values, dtype="S"))
    group.create_dataset("carrying", data=np.array(carrying, dtype=bool))
    _concatenated(group, "tool_path", paths)
    group.create_dataset("object_pose", data=np.array(poses).reshape(len(poses), 4, 4))


def split_rows(group, name: str) -> list[np.ndarray]:
    """The arrays a `_concatenated` dataset holds, in order."""
    data, counts = group[name][...], group[f"{name}_count"][...]
    ends = np.cumsum(counts)
    return [data[e - c : e] for c, e in zip(counts, ends, strict=True)]


# ------------------------------------------------------------------------------ replay
def read_recording(path: str | Path):
    """Opens a recording for reading (an `h5py.File`), after checking its format."""
    h5py = _h5py()
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"path: no recording at {path}")
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise ValueError(f"path: {path} is not a cplace trial recording (not HDF5)") from None
    if f.attrs.get("format") != FORMAT:
        f.close()
        raise ValueError(f"path: {path} is not a cplace trial recording")
    if int(f.attrs["version"]) > VERSION:
        f.close()
        raise ValueError(f"path: {path} has layout version {f.attrs['version']}, newer than this")
    return f


def true_model_poses(f) -> np.ndarray:
    """N x 4 x 4: per frame, where the tracker's pose should be, the true object pose carried
    into the model's frame. That frame sits on the object where the first view put it:
    T_object_model = T_true^-1 T_model there."""
    T_object_model = (
        np.linalg.inv(f["truth/T_world_object_first_view"][...])
        @ f["tracker/T_world_model_first_view"][...]
    )
    return f["truth/T_world_object"][...] @ T_object_model


def tracking_errors(f) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, translation errors in metres, rotation errors in radians) of the tracked frames:
    the tracker's pose against `true_model_poses`."""
    tracked = f["tracker/tracked"][...]
    times = f["frames/time"][...][tracked]
    estimates = f["tracker/T_world_object"][...][tracked]
    truths = true_model_poses(f)[tracked]
    dt = np.linalg.norm(estimates[:, :3, 3] - truths[:, :3, 3], axis=1)
    relative = np.einsum("nji,njk->nik", truths[:, :3, :3], estimates[:, :3, :3])
    cos = (np.trace(relative, axis1=1, axis2=2) - 1.0) / 2.0
    return times, dt, np.arccos(np.clip(cos, -1.0, 1.0))


def replay(path: str | Path, out: str | Path, pictures: int = 12) -> dict[str, Path]:
    """Pictures of a recording: the task (first view, segment, opening), a sheet of `pictures`
    frames through the execution, and the tracked versus true pose over time."""
    from PIL import Image, ImageDraw

    from .. import _core
    from .._core import Opening
    from ..sim.camera import LABEL_TARGET, CameraFrame
    from ..sim.picture import scene_picture

    if not isinstance(pictures, int) or pictures < 1:
        raise ValueError(f"pictures: expected an integer >= 1, got {pictures!r}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    with read_recording(path) as f:
        task = f["task"]
        fx, fy, cx, cy, width, height = task["intrinsics"][...]
        intrinsics = _core.CameraIntrinsics(fx, fy, cx, cy, int(width), int(height))
        mask = task["target_mask"][...]
        frame = CameraFrame(
            time=0.0,
            intrinsics=intrinsics,
            T_world_camera=task["T_world_camera"][...],
            depth=task["depth"][...],
            labels=np.where(mask, LABEL_TARGET, 0).astype(np.int32),
            rgb=task["rgb"][...],
            gripper_labels={},
            robot_labels=(),
        )
        o = task["opening"]
        size = (o.attrs["length"], o.attrs["width"])
        opening = Opening(o["T_world_opening"][...], size, o.attrs["depth"])
        paths["task"] = out / "task.png"
        scene_picture(frame, opening).save(paths["task"])

        times = f["frames/time"][...]
        n = len(times)
        if n:
            chosen = np.unique(np.linspace(0, n - 1, min(pictures, n)).round().astype(int))
            tiles = []
            for i in chosen:
                tile = Image.fromarray(f["frames/rgb"][i]).resize((320, 240))
                ImageDraw.Draw(tile).text((6, 6), f"t = {times[i]:.2f} s", fill=(255, 255, 0))
                tiles.append(tile)
            columns = min(4, len(tiles))
            rows = math.ceil(len(tiles) / columns)
            sheet = Image.new("RGB", (320 * columns, 240 * rows))
            for j, tile in enumerate(tiles):
                sheet.paste(tile, (320 * (j % columns), 240 * (j // columns)))
            paths["frames"] = out / "frames.png"
            sheet.save(paths["frames"])
        paths["tracking"] = _tracking_plot(f, out / "tracking.png")
    return paths


def _tracking_plot(f, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tracked = f["tracker/tracked"][...]
    times = f["frames/time"][...]
    figure, axes = plt.subplots(2, 1, figsize=(8, 5.5), dpi=110, sharex=True)
    title = (
        f"{f.attrs['method']} · {f.attrs['object']} · {f.attrs['opening']} · seed "
        f"{f.attrs['seed']}: {f.attrs['outcome']}"
    )
    if tracked.any():
        truth = true_model_poses(f)
        estimate = f["tracker/T_world_object"][...]
        for k, (axis, colour) in enumerate(zip("xyz", ("tab:red", "tab:green", "tab:blue"),
                                               strict=True)):  # fmt: skip
            axes[0].plot(times, truth[:, k, 3], color=colour, lw=1.0, label=f"true {axis}")
            axes[0].plot(times, estimate[:, k, 3], color=colour, lw=0, marker=".", ms=3,
                         label=f"tracked {axis}")  # fmt: skip
        t, dt, dr = tracking_errors(f)
        lost = f["tracker/lost"][...][tracked]
        for keep, style, note in ((~lost, ".", ""), (lost, "x", ", frame lost")):
            axes[1].plot(t[keep], dt[keep] * 1000, style, ms=3, color="tab:purple",
                         label=f"translation (mm){note}")  # fmt: skip
            axes[1].plot(t[keep], np.degrees(dr[keep]), style, ms=3, color="tab:orange",
                         label=f"rotation (deg){note}")  # fmt: skip
        title += f"; error median {np.median(dt) * 1000:.1f} mm, {np.degrees(np.median(dr)):.1f}°"
    else:
        axes[0].text(0.5, 0.5, "no frame was tracked", ha="center", transform=axes[0].transAxes)
    axes[0].set_ylabel("object position (m)")
    axes[0].legend(fontsize=6, ncol=3)
    axes[1].set_ylabel("tracking error")
    axes[1].set_xlabel("simulated time (s)")
    axes[1].legend(fontsize=7)
    axes[0].set_title(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
    return path
