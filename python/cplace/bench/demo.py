"""`cplace demo`: one trial of the proposed pipeline with everything a person wants to see.

Writes under the output folder: summary.json (the trial record), first_view.png (the first view
with S and U drawn over it), hidden.png (the same with the true object's surface that the first
view did not see: where a mug's hidden handle was, and whether S | U covered it), grasps.png
(the grasps considered), plan.png (the chosen plans' key poses), final.png (the final state, from
the sensor and from above the task's region) and execution.gif (the execution, from the sensor).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from .. import _core
from ..progress import log
from ..sim import look_at, resolved_urdf_path
from . import pictures
from .trial import Observers, TrialConfig, TrialObserver, TrialRecord, run_trial


class Recorder(TrialObserver):
    """Keeps every `every`-th streamed frame as an RGB picture, and the final state."""

    def __init__(self, every: int = 5, animate: bool = True) -> None:
        self.every = max(1, int(every))
        self.animate = animate
        self.frames: list[np.ndarray] = []
        self.final: list[np.ndarray] = []
        # The true object's surface points at the start (the judge's side: for the pictures).
        self.truth_points: np.ndarray | None = None
        self.region: np.ndarray | None = None  # the task region's outline, world
        self._world = None
        self._count = 0

    def on_start(self, world) -> None:
        self._world = world
        self.truth_points = pictures.true_surface_points(world.judge)
        corners = np.asarray(world.task.corners_world())
        self.region = np.vstack([corners, corners[:1]])
        if self.animate:
            self.frames.append(world.render_rgb())

    def on_frame(self, frame) -> None:
        self._count += 1
        if self.animate and self._count % self.every == 0:
            self.frames.append(self._world.render_rgb())

    def on_end(self, world) -> None:
        self.final.append(world.render_rgb())
        # From above the task's region (the opening), looking down into it.
        centre = world.task.T_world_region[:3, 3]
        above = look_at(centre + np.array([0.30, -0.30, 0.45]), centre)
        close_up = Image.fromarray(world.render_rgb(above))
        self.final.append(np.asarray(pictures.contacts_picture(
            close_up, world.judge.contacts, world.sensor.intrinsics, above
        )))  # fmt: skip
        if self.animate:
            self.frames.append(self.final[0])
        self._world = None


def write_demo(
    config: TrialConfig, out: str | Path, animate: bool = True, rerun: str | Path | None = None
):
    """Runs the trial and writes its record and pictures under `out`; with `rerun`, also the
    trial's HDF5 recording (`out`/trial.h5) and, from it, a Rerun recording at `rerun` (.rrd).
    Returns (record, paths)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    recorder = Recorder(animate=animate)
    observer: TrialObserver = recorder
    if rerun is not None:
        from .record import TrialRecorder
        from .rerun_export import _rerun

        _rerun()  # the package is there before the trial runs, not after
        if Path(rerun).suffix != ".rrd":
            raise ValueError(f"rerun: expected an .rrd file name, got {str(rerun)!r}")
        hdf5 = TrialRecorder(out / "trial.h5")
        observer = Observers(recorder, hdf5)
    record, result = run_trial(config, observer=observer)
    log.info("writing the record and the pictures to %s", out)
    paths = {"summary": record.write_json(out / "summary.json")}
    if rerun is not None:
        from .rerun_export import write_rerun

        paths["recording"] = hdf5.write(record, result)
        log.info("writing the Rerun recording %s", rerun)
        paths["rerun"] = write_rerun(paths["recording"], rerun)
    frame, first = result.first_frame, result.first_model
    if frame is not None and frame.rgb is not None:
        paths["first_view"] = out / "first_view.png"
        pictures.model_overlay(frame, first).save(paths["first_view"])
        if recorder.truth_points is not None:
            paths["hidden"] = out / "hidden.png"
            voxel = config.pipeline.perception.resolution
            pictures.hidden_picture(frame, first, recorder.truth_points, voxel).save(
                paths["hidden"]
            )
        paths["grasps"] = out / "grasps.png"
        pictures.grasps_picture(frame, first, result.vacuum_grasps, result.finger_grasps).save(
            paths["grasps"]
        )
        if result.executed_plans and result.final_model is not None:
            kinematics = _core.RobotModel.from_urdf(str(resolved_urdf_path()))
            poses = pictures.key_poses(kinematics, result.executed_plans)
            paths["plan"] = out / "plan.png"
            pictures.plan_picture(frame, first, result.final_model, poses).save(paths["plan"])
            paths["scene3d"] = out / "scene3d.png"
            _scene_3d(frame, result, kinematics, poses, recorder.region).save(paths["scene3d"])
    if recorder.final:
        paths["final"] = out / "final.png"
        side_by_side(recorder.final).save(paths["final"])
    if recorder.frames:
        log.info("writing the animation (%d frames)", len(recorder.frames))
    gif = pictures.save_animation(recorder.frames, out / "execution.gif")
    if gif is not None:
        paths["animation"] = gif
    return record, paths


def _scene_3d(frame, result, kinematics, poses, region) -> Image.Image:
    """The first view beside a 3D view: the model at the end (S and U), the robot at the first
    view, the executed tool paths, B_O at the plans' key poses, the tracked object's path."""
    final = result.final_model
    T_object_box = final.T_object_box
    q = [kinematics.home(a) for a in ("left", "right")]  # where the arms wait at the first view
    tracked = np.array([T[:3, 3] for _, T, _, lost in result.tracked if not lost]).reshape(-1, 3)
    return pictures.scene_3d(
        frame.rgb, final.observed, final.unobserved,
        links=pictures.posed_links(pictures.link_meshes(), kinematics.link_poses(q)),
        paths=pictures.executed_tool_paths(kinematics, result.executed_plans),
        boxes=[(pictures.box_corners(T @ T_object_box, final.box_extents), name)
               for name, T in poses],
        trajectories=[(tracked, (90, 90, 90), "the tracked object")],
        outline=region,
        title=f"the model at the end (after {result.sensing_actions} sensing actions), "
        "tool paths, key poses",
    )  # fmt: skip


def side_by_side(images: list[np.ndarray]) -> Image.Image:
    pictures_ = [Image.fromarray(i) for i in images]
    canvas = Image.new("RGB", (sum(p.width for p in pictures_), max(p.height for p in pictures_)))
    x = 0
    for p in pictures_:
        canvas.paste(p, (x, 0))
        x += p.width
    return canvas


def summary_lines(record: TrialRecord) -> list[str]:
    return [
        f"{record.method} pipeline, {record.object}, opening '{record.opening}', seed "
        f"{record.seed}",
        f"  outcome          {record.outcome}" + (f" ({record.detail})" if record.detail else ""),
        f"  mode             {record.mode or '-'}",
        f"  planning time    {record.planning_time_s:.2f} s",
        f"  move time        {record.move_time_s:.1f} s (simulated)",
        f"  sensing actions  {record.sensing_actions}",
        f"  safety violations {record.safety_violations}",
        f"  wall time        {record.wall_time_s:.1f} s",
    ]
