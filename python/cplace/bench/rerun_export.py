"""A recorded trial (`cplace.bench.record`, HDF5) as a Rerun recording (.rrd), for a 3D viewer:
``rerun run.rrd``. Needs the optional ``rerun-sdk`` package (``pip install 'cplace[viz]'``).

Everything is on the ``sim_time`` timeline (simulated seconds), in the world frame (z up, metres):

    world/cell/table, world/cell/opening   the table top and the opening's rim (static)
    world/first_view                       the first view: pinhole, rgb, depth, the target mask
    world/camera                           the streamed camera: its pose per frame, pinhole,
      /rgb, /depth                         and each frame's colour and depth
    world/robot/<link>                     each link's collision mesh, posed per frame from the
                                           measured joint states
    world/model/S, world/model/U, world/model/B_O
                                           the model's observed and unobserved voxels and its
                                           enclosing box, at the first view and each sensing view
    world/plan/tool_paths                  the planned tool path of every executed action (static)
    world/plan/key_poses                   B_O at the end of each carrying action, as planned
    world/executed/tool_paths              the tools' measured paths (static);
    world/executed/<arm>                   each tool's measured pose per frame
    world/tracked/object                   the tracker's pose per tracked frame, with B_O on it
    truth/object                           the simulator's true pose per frame, with the true
                                           mesh on it: the judge's side, apart from the world
    plots/tracking_error_mm                the tracked against the true pose, per tracked frame
    trial                                  the record: outcome, mode, times (static text)

A recording of layout version 1 has no model, plans or true mesh: those entities are left out.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..sim.robot import ARMS

TIMELINE = "sim_time"
COLOURS = {
    "S": (40, 200, 90),
    "U": (255, 150, 30),
    "B_O": (80, 140, 255),
    "left": (60, 120, 255),
    "right": (255, 80, 80),
    "tracked": (80, 140, 255),
    "truth": (230, 230, 230),
}


def _rerun():
    try:
        import rerun as rr
    except ImportError:
        raise RuntimeError(
            "a Rerun recording needs the rerun-sdk package (pip install 'cplace[viz]')"
        ) from None
    return rr


def _quaternions(T: np.ndarray) -> np.ndarray:
    """xyzw quaternions of the rotations of n 4x4 poses."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(np.asarray(T)[..., :3, :3]).as_quat()


def _transform(rr, T: np.ndarray):
    T = np.asarray(T)
    return rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3])


def _boxes(rr, poses: np.ndarray, extents, colour, labels=None):
    """Boxes3D of boxes of `extents` (one, or one per pose) at 4x4 `poses` (their centres)."""
    poses = np.asarray(poses).reshape(-1, 4, 4)
    extents = np.broadcast_to(np.asarray(extents, dtype=np.float64), (len(poses), 3))
    return rr.Boxes3D(
        centers=poses[:, :3, 3], half_sizes=extents / 2, quaternions=_quaternions(poses),
        colors=colour, labels=labels,
    )  # fmt: skip


def _voxels(rr, centres: np.ndarray, resolution: float, colour):
    centres = np.asarray(centres).reshape(-1, 3)
    return rr.Boxes3D(
        centers=centres, half_sizes=np.full_like(centres, resolution / 2), colors=colour
    )


def _png_depth(rr, depth: np.ndarray, scale: float):
    """A uint16 depth image (units of `scale` metres) as a lossless 16-bit PNG: a third of the
    raw bytes (the stream would otherwise make most of the recording)."""
    import io

    from PIL import Image

    buffer = io.BytesIO()
    image = Image.fromarray(np.ascontiguousarray(depth, dtype=np.uint16))
    image.save(buffer, format="PNG", compress_level=1)
    return rr.EncodedDepthImage(buffer.getvalue(), media_type="image/png", meter=1.0 / scale)


def _pinhole(rr, intrinsics) -> object:
    fx, fy, cx, cy, width, height = (float(v) for v in intrinsics)
    return rr.Pinhole(
        focal_length=[fx, fy], principal_point=[cx, cy], resolution=[width, height],
        camera_xyz=rr.ViewCoordinates.RDF, image_plane_distance=0.1,
    )  # fmt: skip


def _robot_meshes(rr, rec) -> dict[str, None]:
    """Each link's collision geometry, logged once in its own frame; the links' names."""
    from .pictures import link_meshes

    meshes = link_meshes()
    for link, (vertices, triangles) in meshes.items():
        rec.log(
            f"world/robot/{link}/mesh",
            rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles,
                      albedo_factor=(200, 200, 210, 255)),
            static=True,
        )  # fmt: skip
    return dict.fromkeys(meshes)


def write_rerun(recording: str | Path, path: str | Path) -> Path:
    """Writes the trial recorded in `recording` (an HDF5 file of `cplace bench --record`) to the
    Rerun recording `path` (.rrd); returns `path`."""
    rr = _rerun()
    from .. import _core
    from ..sim.robot import resolved_urdf_path
    from .record import read_recording, split_rows, true_model_poses

    path = Path(path)
    if path.suffix != ".rrd":
        raise ValueError(f"path: expected an .rrd file name, got {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    with read_recording(recording) as f:
        rec = rr.RecordingStream("cplace", recording_id=f"{Path(recording).stem}")
        rec.save(path)
        record = json.loads(f.attrs["record"])
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log("trial", rr.TextDocument(_summary(record), media_type="text/markdown"),
                static=True)  # fmt: skip
        _log_task(rr, rec, f["task"])
        links = _robot_meshes(rr, rec)
        kinematics = _core.RobotModel.from_urdf(str(resolved_urdf_path()))

        frames = f["frames"]
        times = frames["time"][...]
        rec.log("world/camera", _pinhole(rr, frames.attrs["intrinsics"]), static=True)
        joints = {a: frames[f"joints/{a}"][...] for a in ARMS}
        tools = {a: frames[f"tool/{a}"][...] for a in ARMS}
        depth_scale = float(frames["depth"].attrs.get("scale", 0.001))
        truth = f["truth/T_world_object"][...]
        for i, t in enumerate(times):
            rec.set_time(TIMELINE, duration=float(t))
            rec.log("world/camera", _transform(rr, frames["T_world_camera"][i]))
            rec.log("world/camera/rgb", rr.Image(frames["rgb"][i]).compress(jpeg_quality=85))
            rec.log("world/camera/depth", _png_depth(rr, frames["depth"][i], depth_scale))
            poses = kinematics.link_poses([joints[a][i] for a in ARMS])
            for link in links:
                rec.log(f"world/robot/{link}", _transform(rr, poses[link]))
            for a in ARMS:
                rec.log(f"world/executed/{a}", _transform(rr, tools[a][i]))
            rec.log("truth/object", _transform(rr, truth[i]))
        for a in ARMS:
            rec.log(f"world/executed/{a}", rr.TransformAxes3D(0.05), static=True)
        rec.log(
            "world/executed/tool_paths",
            rr.LineStrips3D([tools[a][:, :3, 3] for a in ARMS], labels=list(ARMS),
                            colors=[COLOURS[a] for a in ARMS]),
            static=True,
        )  # fmt: skip
        _log_tracker(rr, rec, f)
        if "vertices" in f["truth"]:
            rec.log(
                "truth/object/mesh",
                rr.Mesh3D(vertex_positions=f["truth/vertices"][...],
                          triangle_indices=f["truth/triangles"][...],
                          albedo_factor=(*COLOURS["truth"], 120)),
                static=True,
            )  # fmt: skip
        if "model" in f:
            _log_model(rr, rec, f["model"], split_rows)
        if "plan" in f and "model" in f and len(f["model/time"]):
            _log_plans(rr, rec, f["plan"], f["model"], split_rows)
        if f["tracker/tracked"][...].any():
            tracked = f["tracker/tracked"][...]
            errors = np.linalg.norm(
                f["tracker/T_world_object"][...][tracked][:, :3, 3]
                - true_model_poses(f)[tracked][:, :3, 3],
                axis=1,
            )
            for t, e in zip(times[tracked], errors, strict=True):
                rec.set_time(TIMELINE, duration=float(t))
                rec.log("plots/tracking_error_mm", rr.Scalars(1000.0 * e))
        rec.flush()
        rec.disconnect()
    return path


def _summary(record: dict) -> str:
    keys = ("method", "object", "opening", "seed", "task", "outcome", "mode", "detail",
            "sensing_actions", "planning_time_s", "move_time_s", "safety_violations",
            "release_height_m")  # fmt: skip
    rows = "\n".join(f"| {k} | {record.get(k, '')} |" for k in keys if k in record)
    return f"# cplace trial\n\n| | |\n|---|---|\n{rows}\n"


def _log_task(rr, rec, task) -> None:
    rec.log("world/first_view", _transform(rr, task["T_world_camera"][...]), static=True)
    rec.log("world/first_view", _pinhole(rr, task["intrinsics"][...]), static=True)
    rec.log("world/first_view/rgb", rr.Image(task["rgb"][...]).compress(jpeg_quality=90),
            static=True)  # fmt: skip
    rec.log("world/first_view/depth", rr.DepthImage(task["depth"][...], meter=1.0), static=True)
    rec.log("world/first_view/target_mask",
            rr.SegmentationImage(task["target_mask"][...].astype(np.uint8)),
            static=True)  # fmt: skip
    opening = task["opening"]
    T = opening["T_world_opening"][...]
    length, width = float(opening.attrs["length"]), float(opening.attrs["width"])
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]]) * [length / 2, width / 2]
    rim = np.c_[corners, np.zeros(len(corners))] @ T[:3, :3].T + T[:3, 3]
    rec.log("world/cell/opening", rr.LineStrips3D([rim], colors=(255, 255, 0), labels="opening"),
            static=True)  # fmt: skip
    height = float(task["table_height"][...])
    rec.log(
        "world/cell/table",
        rr.Boxes3D(centers=[[T[0, 3], T[1, 3], height]], half_sizes=[[0.4, 0.6, 0.0]],
                   colors=(150, 120, 90)),
        static=True,
    )  # fmt: skip


def _log_model(rr, rec, model, split_rows) -> None:
    resolution = float(model["resolution"][...])
    observed, unobserved = split_rows(model, "observed"), split_rows(model, "unobserved")
    for k, t in enumerate(model["time"][...]):
        rec.set_time(TIMELINE, duration=float(t))
        rec.log("world/model/S", _voxels(rr, observed[k], resolution, COLOURS["S"]))
        rec.log("world/model/U", _voxels(rr, unobserved[k], resolution, COLOURS["U"]))
        rec.log("world/model/B_O", _boxes(rr, model["box_pose"][k], model["box_extents"][k],
                                          COLOURS["B_O"], labels="B_O"))  # fmt: skip


def _log_plans(rr, rec, plan, model, split_rows) -> None:
    paths = split_rows(plan, "tool_path")
    arms = [a.decode() for a in plan["arm"][...]]
    labels = [a.decode() for a in plan["label"][...]]
    keep = [i for i, p in enumerate(paths) if len(p) > 1]
    if keep:
        rec.log(
            "world/plan/tool_paths",
            rr.LineStrips3D([paths[i] for i in keep], labels=[labels[i] for i in keep],
                            colors=[COLOURS.get(arms[i], (255, 255, 255)) for i in keep]),
            static=True,
        )  # fmt: skip
    # B_O of the last snapshot, carried at each planned end pose of a carrying action.
    T_object_box = _last_T_object_box(model)
    poses = plan["object_pose"][...]
    carried = [i for i in range(len(poses)) if plan["carrying"][i] and np.isfinite(poses[i]).all()]
    if carried:
        rec.log(
            "world/plan/key_poses",
            _boxes(rr, np.array([poses[i] @ T_object_box for i in carried]),
                   model["box_extents"][-1], (200, 80, 255), labels=[labels[i] for i in carried]),
            static=True,
        )  # fmt: skip


def _last_T_object_box(model) -> np.ndarray:
    """B_O in the model's frame, from the recording's last model snapshot."""
    return np.linalg.inv(model["T_world_object"][-1]) @ model["box_pose"][-1]


def _log_tracker(rr, rec, f) -> None:
    tracked = f["tracker/tracked"][...]
    if not tracked.any():
        return
    times = f["frames/time"][...]
    poses = f["tracker/T_world_object"][...]
    for i in np.flatnonzero(tracked):
        rec.set_time(TIMELINE, duration=float(times[i]))
        rec.log("world/tracked/object", _transform(rr, poses[i]))
    if "model" in f and len(f["model/time"]):
        m = f["model"]
        T_object_box = _last_T_object_box(m)
        rec.log("world/tracked/object/B_O", _boxes(rr, T_object_box, m["box_extents"][-1],
                                                   COLOURS["tracked"]), static=True)  # fmt: skip
    rec.log("world/tracked/object", rr.TransformAxes3D(0.05), static=True)


# ------------------------------------------------------------------------------ reading back
def _read(store, entity: str, component: str, index: str | None = TIMELINE):
    """(times in seconds or None, values) of one component of `entity`, read with Rerun's
    dataframe API; values are per row, the row's batch as a list."""
    table = store.reader(index=index, contents=entity).to_arrow_table()
    name = f"/{entity.lstrip('/')}:{component}"
    if name not in table.column_names:
        return None, []
    values = table.column(name).to_pylist()
    if index is None:
        return None, values
    times = np.array(table.column(index).to_pylist(), dtype="timedelta64[ns]")
    keep = [i for i, v in enumerate(values) if v is not None]
    return times[keep] / np.timedelta64(1, "s"), [values[i] for i in keep]


def _poses_at(store, entity: str, t: float | None = None):
    """The 4x4 poses of a Transform3D entity (all of them, or the last at or before `t`)."""
    times, translations = _read(store, entity, "Transform3D:translation")
    _, matrices = _read(store, entity, "Transform3D:mat3x3")
    poses = []
    for p, m in zip(translations, matrices, strict=True):
        T = np.eye(4)
        T[:3, 3] = p[0]
        T[:3, :3] = np.asarray(m[0]).reshape(3, 3).T  # Rerun's Mat3x3 is column-major
        poses.append(T)
    if t is None:
        return times, np.array(poses).reshape(-1, 4, 4)
    i = max(0, int(np.searchsorted(times, t, side="right")) - 1)
    return poses[i]


def _box_corners_of(centres, half_sizes, quaternions) -> list[np.ndarray]:
    from scipy.spatial.transform import Rotation

    from .pictures import box_corners

    out = []
    for c, h, q in zip(centres, half_sizes, quaternions, strict=True):
        T = np.eye(4)
        T[:3, :3] = Rotation.from_quat(q).as_matrix()
        T[:3, 3] = c
        out.append(box_corners(T, 2 * np.asarray(h)))
    return out


def preview(recording: str | Path, path: str | Path, at: float | None = None) -> Path:
    """A picture of a Rerun recording made by `write_rerun`, drawn from its data as read back
    with Rerun's dataframe API (for where Rerun's viewer cannot run): the camera's frame at
    simulated time `at` (default: the middle of the tracked carry) beside a 3D view of S and U
    then, the robot's links then, the planned tool paths and key poses, and the tracked and true
    object paths. Returns `path`."""
    import io

    from PIL import Image

    from . import pictures

    rr = _rerun()
    store = rr.chunk.RrdReader(recording).stream().collect()
    tracked_times, tracked = _poses_at(store, "world/tracked/object")
    if at is None:
        at = float(np.median(tracked_times)) if len(tracked_times) else 0.0
    times, blobs = _read(store, "world/camera/rgb", "EncodedImage:blob")
    rgb = None
    if blobs:
        i = max(0, int(np.searchsorted(times, at, side="right")) - 1)
        rgb = np.asarray(Image.open(io.BytesIO(bytes(blobs[i][0]))).convert("RGB"))
    model_times, observed = _read(store, "world/model/S", "Boxes3D:centers")
    _, unobserved = _read(store, "world/model/U", "Boxes3D:centers")
    k = max(0, int(np.searchsorted(model_times, at, side="right")) - 1) if observed else None
    links = []
    for link, (vertices, triangles) in pictures.link_meshes().items():
        T = _poses_at(store, f"world/robot/{link}", at)
        links.append((vertices @ T[:3, :3].T + T[:3, 3], triangles))
    _, strips = _read(store, "world/plan/tool_paths", "LineStrips3D:strips", index=None)
    _, strip_colours = _read(store, "world/plan/tool_paths", "LineStrips3D:colors", index=None)
    paths = []
    if strips:
        for strip, colour in zip(strips[0], strip_colours[0], strict=True):
            rgba = int(colour).to_bytes(4, "big")
            paths.append((np.asarray(strip), tuple(rgba[:3]), ""))
    boxes = []
    _, centres = _read(store, "world/plan/key_poses", "Boxes3D:centers", index=None)
    if centres:
        _, half = _read(store, "world/plan/key_poses", "Boxes3D:half_sizes", index=None)
        _, quats = _read(store, "world/plan/key_poses", "Boxes3D:quaternions", index=None)
        _, names = _read(store, "world/plan/key_poses", "Boxes3D:labels", index=None)
        corners = _box_corners_of(centres[0], half[0], quats[0])
        boxes = list(zip(corners, names[0] if names else [""] * len(corners), strict=True))
    _, truth = _poses_at(store, "truth/object")
    _, rim = _read(store, "world/cell/opening", "LineStrips3D:strips", index=None)
    picture = pictures.scene_3d(
        rgb,
        np.asarray(observed[k]) if k is not None else np.zeros((0, 3)),
        np.asarray(unobserved[k]) if k is not None and unobserved else np.zeros((0, 3)),
        links=links, paths=paths, boxes=boxes,
        trajectories=[(tracked[:, :3, 3], (90, 90, 90), "tracked object (model frame)"),
                      (truth[:, :3, 3], (200, 0, 200), "truth/object")],
        outline=np.asarray(rim[0][0]) if rim else None,
        title=f"{Path(recording).name} at sim_time {at:.2f} s",
    )  # fmt: skip
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    picture.save(path)
    return path
