"""A trial's Rerun recording, read back with Rerun's own dataframe API: the entities the viewer
shows, with as many rows as the trial had frames, tracked frames and model snapshots."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from test_pipeline import trial_config

from cplace.bench.demo import write_demo
from cplace.bench.record import read_recording, tracking_errors
from cplace.bench.rerun_export import _poses_at, preview
from cplace.cli import main

rr = pytest.importorskip("rerun")
pytest.importorskip("datafusion")

TEMPORAL = [
    "/world/camera", "/world/camera/rgb", "/world/camera/depth", "/truth/object",
    "/world/robot/left_panda_link4", "/world/robot/right_panda_hand", "/world/executed/left",
]  # fmt: skip
STATIC = [
    "/world/first_view/rgb", "/world/first_view/depth", "/world/first_view/target_mask",
    "/world/cell/opening", "/world/plan/tool_paths", "/world/plan/key_poses",
    "/world/executed/tool_paths", "/truth/object/mesh", "/world/tracked/object/B_O",
    "/world/robot/left_panda_link4/mesh", "/trial",
]  # fmt: skip


def _rows(store, entity: str, index: str | None = "sim_time") -> int:
    return store.reader(index=index, contents=entity).to_arrow_table().num_rows


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("rerun")
    record, paths = write_demo(
        trial_config("sugar_box", "wide", 0), out / "demo", animate=False, rerun=out / "run.rrd"
    )
    return record, paths, out


def test_a_trial_recording_has_every_entity_with_the_trials_frame_counts(demo):
    record, paths, _ = demo
    store = rr.chunk.RrdReader(paths["rerun"]).stream().collect()
    with read_recording(paths["recording"]) as f:
        frames = len(f["frames/time"])
        tracked = int(f["tracker/tracked"][...].sum())
        snapshots = len(f["model/time"])
        actions = len(f["plan/label"])
    assert frames > 20
    for entity in TEMPORAL:
        assert _rows(store, entity) == frames, entity
    assert tracked == record.execution["tracking_frames"] > 0
    assert _rows(store, "/world/tracked/object") == tracked
    assert _rows(store, "/plots/tracking_error_mm") == tracked
    # The model at the first view and after each sensing view that merged.
    assert snapshots == 1 + record.sensing_actions
    for entity in ("/world/model/S", "/world/model/U", "/world/model/B_O"):
        assert _rows(store, entity) == snapshots, entity
    for entity in STATIC:
        assert _rows(store, entity, index=None) == 1, entity
    # The planned tool paths: one strip per executed action that moves, each tool's path.
    plan = store.reader(index=None, contents="/world/plan/tool_paths").to_arrow_table()
    strips = plan.column("/world/plan/tool_paths:LineStrips3D:strips")[0].as_py()
    assert 0 < len(strips) <= actions


def test_the_tracked_and_true_poses_are_the_recordings_at_their_frames_times(demo):
    """The tracker's poses and the truth, under their own entities, at the times of the frames
    they belong to; the tracker within a centimetre of the truth (the model's frame)."""
    _, paths, _ = demo
    store = rr.chunk.RrdReader(paths["rerun"]).stream().collect()
    position = "Transform3D:translation"

    def series(entity):
        table = store.reader(index="sim_time", contents=entity).to_arrow_table()
        times = np.array(table.column("sim_time").to_pylist(), dtype="timedelta64[ns]")
        values = [v[0] for v in table.column(f"{entity}:{position}").to_pylist()]
        return times / np.timedelta64(1, "s"), np.array(values)

    with read_recording(paths["recording"]) as f:
        times = f["frames/time"][...]
        tracked = f["tracker/tracked"][...]
        tracker = f["tracker/T_world_object"][...][tracked][:, :3, 3]
        truth = f["truth/T_world_object"][...][:, :3, 3]
        _, dt, _ = tracking_errors(f)
    t, p = series("/world/tracked/object")
    np.testing.assert_allclose(t, times[tracked], atol=1e-6)
    np.testing.assert_allclose(p, tracker, atol=1e-5)
    t, p = series("/truth/object")
    np.testing.assert_allclose(t, times, atol=1e-6)
    np.testing.assert_allclose(p, truth, atol=1e-5)
    # Whole poses, rotations included, as the picture of a recording reads them back.
    _, poses = _poses_at(store, "truth/object")
    with read_recording(paths["recording"]) as f:
        np.testing.assert_allclose(poses, f["truth/T_world_object"][...], atol=1e-5)
    assert np.median(dt) < 0.01


def test_replay_writes_the_same_recording_from_the_hdf5_file(demo, tmp_path):
    _, paths, _ = demo
    rrd = tmp_path / "replay.rrd"
    assert main(["replay", str(paths["recording"]), "--rerun", str(rrd), "--out",
                 str(tmp_path / "replay")]) == 0  # fmt: skip
    first = rr.chunk.RrdReader(paths["rerun"]).stream().collect()
    again = rr.chunk.RrdReader(rrd).stream().collect()
    for entity in [*TEMPORAL, "/world/tracked/object", "/world/model/S"]:
        assert _rows(again, entity) == _rows(first, entity), entity
    picture = preview(rrd, tmp_path / "preview.png")
    with Image.open(picture) as image:
        assert image.width > 1000 and len(np.unique(np.asarray(image.convert("L")))) > 50
    with pytest.raises(ValueError, match="rrd"):
        write_demo(trial_config("sugar_box"), tmp_path / "x", rerun=tmp_path / "run.txt")
