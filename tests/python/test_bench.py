"""The benchmark runner (issue 9): trials in worker processes and on Ray agree with each other,
an interrupted run resumes without re-running finished trials, the tables and the figure follow
from the records, and a recorded trial holds what its layout promises.

Trials plan on the test suite's 1500-node roadmaps (see test_pipeline.py).
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from cplace import _core
from cplace.bench import BenchSpec, TrialConfig, read_records, run_bench
from cplace.bench.record import read_recording, replay, tracking_errors
from cplace.bench.report import (
    OUTCOME_COLOURS,
    ceiling_table,
    checks_table,
    summary_markdown,
    table_i,
    table_ii,
    wilson_interval,
    write_report,
)
from cplace.cli import main
from cplace.config import from_dict
from cplace.sim import resolved_urdf_path

ROADMAP_CACHE = Path(__file__).resolve().parents[2] / "build" / "test-cache" / "roadmaps"
BASE = from_dict(
    TrialConfig,
    {"pipeline": {"planning": {"roadmap_nodes": 1500, "cache_dir": str(ROADMAP_CACHE)}}},
)
# Fields of a trial that do not depend on the machine's speed.
SAME = ("method", "object", "opening", "seed", "outcome", "mode", "sensing_actions",
        "safety_violations", "move_time_s", "insertion_contact")  # fmt: skip


def spec(**changes) -> BenchSpec:
    fields = {"objects": ("sugar_box",), "openings": ("wide",), "trials": 2, "base": BASE}
    return BenchSpec(**{**fields, **changes})


def same(record: dict) -> tuple:
    return tuple(record[k] for k in SAME)


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    """Two trials in two worker processes."""
    out = tmp_path_factory.mktemp("bench") / "local"
    return run_bench(spec(), out, workers=2, progress=False)


# ------------------------------------------------------------------------------ the runner
def test_worker_processes_write_one_record_per_trial(local_run):
    assert not local_run.failed
    records = read_records(local_run.out)
    assert [(r["object"], r["seed"]) for r in sorted(records, key=lambda r: r["seed"])] == [
        ("sugar_box", 0),
        ("sugar_box", 1),
    ]
    for record in records:
        assert record["method"] == "proposed" and record["opening"] == "wide"
        # The record carries its whole configuration, which round-trips.
        config = from_dict(TrialConfig, record["config"])
        assert config.world.seed == record["seed"]
        assert config.pipeline.planning.roadmap_nodes == 1500
    assert (local_run.out / "summary.md").is_file()
    assert (local_run.out / "outcomes.png").is_file()


def test_an_interrupted_run_resumes_without_rerunning_finished_trials(local_run, tmp_path):
    out = tmp_path / "resumed"
    shutil.copytree(local_run.out, out)
    lines = (out / "trials.jsonl").read_text().splitlines()
    kept, lost = json.loads(lines[0]), json.loads(lines[1])
    # Interrupted while writing the second record.
    (out / "trials.jsonl").write_text(lines[0] + "\n" + lines[1][: len(lines[1]) // 2])
    run = run_bench(spec(), out, workers=1, progress=False)
    assert [k.seed for k in run.ran] == [lost["seed"]]
    assert [k.seed for k in run.skipped] == [kept["seed"]]
    records = read_records(out)
    assert len(records) == 2
    assert records[0] == kept  # untouched
    assert same(records[1]) == same(lost)  # the same trial again, in another process

    # Nothing left to do: a third call runs nothing and rewrites the same report.
    again = run_bench(spec(), out, workers=2, progress=False)
    assert again.ran == [] and len(again.skipped) == 2
    # The environment of the runs that added trials: once, since it did not change.
    import numpy

    from cplace import build_info

    runs = json.loads((out / "environment.json").read_text())
    assert len(runs) == 1
    assert runs[0]["packages"]["numpy"] == numpy.__version__
    assert runs[0]["cplace"] == build_info()
    assert len(runs[0]["roadmaps"]) == 2  # one per arm, in the cache
    for name, size in runs[0]["roadmaps"].items():
        assert (ROADMAP_CACHE / name).stat().st_size == size
    # Another environment (here: one with another numpy) adds an entry.
    runs[0]["packages"]["numpy"] = "0.0"
    (out / "environment.json").write_text(json.dumps(runs))
    (out / "trials.jsonl").write_text(lines[0] + "\n")
    run_bench(spec(), out, workers=1, progress=False)
    runs = json.loads((out / "environment.json").read_text())
    assert [r["packages"]["numpy"] for r in runs] == ["0.0", numpy.__version__]


def test_a_folder_refuses_trials_of_another_configuration(local_run, tmp_path):
    out = tmp_path / "other"
    shutil.copytree(local_run.out, out)
    other = from_dict(TrialConfig, {"pipeline": {"planning": {"roadmap_nodes": 1400}}})
    with pytest.raises(ValueError, match="different configuration"):
        run_bench(spec(base=other), out, progress=False)
    assert len(read_records(out)) == 2
    # Where the roadmaps are cached is not part of the configuration (another machine's cache).
    elsewhere = from_dict(TrialConfig, {"pipeline": {"planning": {
        "roadmap_nodes": 1500, "cache_dir": str(tmp_path / "cache")}}})  # fmt: skip
    assert run_bench(spec(base=elsewhere), out, progress=False).ran == []


def test_bad_arguments_are_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="methods"):
        spec(methods=("magic",))
    with pytest.raises(ValueError, match="objects"):
        spec(objects=("teapot",))
    with pytest.raises(ValueError, match="openings"):
        spec(openings=("round",))
    with pytest.raises(ValueError, match="trials"):
        spec(trials=0)
    with pytest.raises(ValueError, match="seed"):
        spec(seed=-1)
    with pytest.raises(ValueError, match="objects"):
        spec(objects="sugar_box")  # a string, not a sequence of names
    with pytest.raises(ValueError, match="workers"):
        run_bench(spec(), tmp_path, workers=0)
    with pytest.raises(ValueError, match="backend"):
        run_bench(spec(), tmp_path, backend="slurm")
    with pytest.raises(ValueError, match="address"):
        run_bench(spec(), tmp_path, address="127.0.0.1:6379")
    with pytest.raises(SystemExit) as exited:
        main(["bench", "--objects", "teapot", "--out", str(tmp_path)])
    assert exited.value.code == 2
    with pytest.raises(FileNotFoundError, match="path"):
        read_records(tmp_path / "nowhere")


def test_a_folder_of_meshes_is_a_set_of_objects_for_the_benchmark(tmp_path):
    from cplace.bench.runner import TrialKey
    from cplace.cli import UsageError, _bench_objects
    from cplace.objects.irregular import code_shape, load_object_set, write_object_set

    write_object_set([code_shape("wedge"), code_shape("torus")], tmp_path / "set")
    names, meshes = _bench_objects(f"sugar_box,{tmp_path / 'set'}")
    assert names == ["sugar_box", "wedge", "torus"] and len(meshes) == 2
    s = spec(objects=tuple(names), meshes=tuple(meshes))
    config = s.config(TrialKey("proposed", "torus", "wide", 3))["world"]["object"]
    torus = load_object_set(tmp_path / "set")[1]
    assert (config["name"], config["mesh"], config["size"], config["mass"]) == (
        "torus", str(torus.mesh), torus.size, torus.mass,
    )  # fmt: skip
    assert s.config(TrialKey("proposed", "sugar_box", "wide", 3))["world"]["object"]["mesh"] is None
    assert s.base_dict()["meshes"][0]["name"] == "wedge"
    with pytest.raises(ValueError, match="objects"):
        spec(objects=("torus",))  # not without its mesh
    with pytest.raises(ValueError, match="built-in"):
        spec(meshes=(replace(meshes[0], name="sugar_box"),))
    with pytest.raises(UsageError, match="--objects"):
        _bench_objects(str(tmp_path / "empty.obj"))


def test_a_malformed_line_inside_the_records_is_an_error(tmp_path):
    path = tmp_path / "trials.jsonl"
    path.write_text('{"seed": 0}\nnot json\n{"seed": 1}\n')
    with pytest.raises(ValueError, match="line 2"):
        read_records(path)


# ------------------------------------------------------------------------------ the report
def fake(method, name, outcome, mode=None, planning=1.0, move=10.0, sensing=0, seed=0,
         paper=None, release=None):  # fmt: skip
    record = {
        "method": method, "object": name, "opening": "wide", "seed": seed, "outcome": outcome,
        "mode": mode, "planning_time_s": planning, "move_time_s": move,
        "sensing_actions": sensing, "safety_violations": 0, "wall_time_s": 20.0,
        "paper_outcome": paper or outcome, "release_height_m": release,
    }  # fmt: skip
    return record


def test_the_tables_follow_from_the_records(tmp_path):
    records = [
        fake("proposed", "sugar_box", "success", "place", 1.0, 6.0, 0, release=0.01),
        # Grazed in the fall: marginal by the strict S, a success by the paper's.
        fake(
            "proposed",
            "sugar_box",
            "marginal_success",
            "sense-place",
            3.0,
            8.0,
            1,
            paper="success",
            release=0.05,
        ),
        fake("proposed", "chips_can", "success", "sense-place", 5.0, 10.0, 2, release=0.02),
        fake("proposed", "chips_can", "pick_failure"),
        fake("baseline", "sugar_box", "no_solution"),
        fake("baseline", "sugar_box", "success", "sense-place", 2.0, 12.0, 4, release=0.16),
        fake("baseline", "chips_can", "no_solution"),
        fake("baseline", "chips_can", "placement_failure", "sense-place"),
    ]
    rows = {line.split("|")[1].strip(): line for line in table_i(records)[2:] if "|" in line}
    # Columns: baseline S, paper S, S+MS, then proposed S, paper S, S+MS.
    cells = lambda row: [c.strip().split(" [")[0] for c in rows[row].split("|")[3:-1]]  # noqa: E731
    assert cells("sugar_box") == ["50.00", "50.00", "50.00", "50.00", "100.00", "100.00"]
    # Each share with its 95 % Wilson interval: 1 of 2 is [9.5, 90.5] %, 2 of 2 [34.2, 100.0] %.
    assert rows["sugar_box"].split("|")[3].strip() == "50.00 [9.5, 90.5]"
    assert rows["sugar_box"].split("|")[-2].strip() == "100.00 [34.2, 100.0]"
    # 5 of 10: the textbook interval [23.7, 76.3] %; none and all stay inside [0, 1].
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] <= 1.0
    with pytest.raises(ValueError, match="successes"):
        wilson_interval(3, 2)
    assert cells("chips_can") == ["0.00", "0.00", "0.00", "50.00", "50.00", "50.00"]
    assert cells("**Overall**") == ["25.00", "25.00", "25.00", "50.00", "75.00", "75.00"]
    quality = {
        tuple(c.strip() for c in line.split("|")[1:3]): [c.strip() for c in line.split("|")[3:-1]]
        for line in table_ii(records)[2:]
    }
    # Successful trials only: the proposed pipeline's sense-place trials are sensing 1 and 2,
    # released 5 and 2 cm above the floor.
    assert quality[("Proposed", "sense-place")] == [
        "2",
        "3.5",
        "4.00 ± 1.41",
        "9.00 ± 1.41",
        "1.50 ± 0.71",
    ]
    assert quality[("Proposed", "**overall**")][:2] == ["3", "2.0"]
    assert quality[("Baseline (BL)", "**overall**")] == ["1", "16.0", "2.00 ± 0.00",
                                                         "12.00 ± 0.00", "4.00 ± 0.00"]  # fmt: skip
    # First-view solvability: of the proposed pipeline's 3 successes, 1 took no sensing action.
    summary = summary_markdown(records)
    assert "Proposed 1 of 3 (33.33 [6.1, 79.2] %)" in summary
    paths = write_report(tmp_path, records)
    assert paths["summary"].read_text() == summary
    for figure in ("failures", "planning_times"):
        with Image.open(paths[figure]) as image:
            assert image.size[0] > 200 and image.size[1] > 200
    with Image.open(paths["outcomes"]) as image:
        picture = np.asarray(image.convert("RGB"))
    for outcome in ("success", "no_solution", "pick_failure"):
        colour = np.array([int(OUTCOME_COLOURS[outcome][i : i + 2], 16) for i in (1, 3, 5)])
        assert np.any(np.all(np.abs(picture.astype(int) - colour) <= 2, axis=-1)), outcome
    with pytest.raises(ValueError, match="records"):
        summary_markdown([])


def test_the_checks_table_gives_the_judges_view_per_method():
    def check(kind, tracking, offset):
        return {"before": "insert", "kind": kind, "tracking_error_m": tracking,
                "true_offset_m": offset}  # fmt: skip

    with_checks = fake("proposed", "sugar_box", "success", "place")
    with_checks["checks"] = [check("correct", 0.002, 0.010), check("keep", 0.004, 0.001)]
    other = fake("proposed", "chips_can", "marginal_success", "place")
    other["checks"] = [check("tracking_failure", None, 0.020)]
    baseline = fake("baseline", "chips_can", "no_solution")  # no checks: a row of dashes
    lines = checks_table([with_checks, other, baseline])
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
            for line in lines[2:]}  # fmt: skip
    # Tracking errors 2 and 4 mm (the failure had no fit); true offsets 1, 10 and 20 mm.
    assert rows["Proposed"] == ["3", "1 / 1 / 0 / 1", "3.0 / 4.0", "10.0 / 20.0"]
    assert rows["Baseline (BL)"] == ["0", "0 / 0 / 0 / 0", "-", "-"]
    assert "## Adaptation checks" in summary_markdown([with_checks, other, baseline])
    # Records without checks (older ones, or no check made) add no section.
    assert checks_table([baseline]) == []
    assert "## Adaptation checks" not in summary_markdown([baseline])


def test_the_ceiling_gives_each_method_as_a_share_of_what_the_oracle_placed():
    records = [
        fake("oracle", "sugar_box", "success", "place", seed=0),
        fake("oracle", "sugar_box", "marginal_success", "hoff-place", seed=1),
        fake("oracle", "chips_can", "no_solution", seed=0),
        fake("proposed", "sugar_box", "success", "place", seed=0),
        fake("proposed", "sugar_box", "pick_failure", seed=1),
        fake("proposed", "chips_can", "success", "place", seed=0),  # beyond the oracle's
        fake("proposed", "chips_can", "success", "place", seed=5),  # no oracle trial: not counted
        fake("baseline", "sugar_box", "success", "place", seed=1),
    ]
    records[2]["detail"] = "no plan with the true shape"
    lines = ceiling_table(records)
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
            for line in lines[2:] if line.startswith("| ")}  # fmt: skip
    # Columns: tasks, S+MS, the oracle's S+MS on those tasks, the share.
    assert rows["Proposed"] == ["3", "2", "2", "100.00"]
    assert rows["Baseline (BL)"] == ["1", "1", "1", "100.00"]
    assert rows["Oracle (truth)"] == ["3", "2", "2", "100.00"]
    assert "Tasks the oracle did not place: 1 of 3." in lines
    assert "- chips_can wide 0: no_solution (no plan with the true shape)" in lines
    assert "## The ceiling: the oracle" in summary_markdown(records)
    # Without oracle trials, no section (the committed summaries read as before).
    assert ceiling_table(records[3:]) == []
    assert "## The ceiling" not in summary_markdown(records[3:])


def test_records_from_before_the_phases_are_reported_as_such():
    old = fake("proposed", "sugar_box", "success", "place")
    del old["paper_outcome"], old["release_height_m"]
    new = fake("proposed", "sugar_box", "marginal_success", "place", paper="success",
               release=0.02)  # fmt: skip
    lines = table_i([old, new])
    overall = next(line for line in lines if "**Overall**" in line)
    # Neither S is guessed for the old record; S+MS means the same in both.
    assert [c.strip() for c in overall.split("|")[3:-1]] == ["n/a", "n/a", "100.00 [34.2, 100.0]"]
    assert any("1 of 2 records were written before" in line for line in lines)
    quality = next(line for line in table_ii([old, new]) if "overall" in line)
    assert quality.split("|")[4].strip() == "n/a"


def test_cplace_report_re_renders_the_folder(local_run, tmp_path, capsys):
    out = tmp_path / "again"
    shutil.copytree(local_run.out, out)
    (out / "summary.md").unlink()
    (out / "outcomes.png").unlink()
    assert main(["report", str(out)]) == 0
    assert (out / "summary.md").read_text() == (local_run.out / "summary.md").read_text()
    assert (out / "outcomes.png").is_file()
    assert "Table I" in capsys.readouterr().out


# ------------------------------------------------------------------------------ Ray, recording
@pytest.fixture(scope="module")
def ray_recorded_run(tmp_path_factory):
    """Seed 0 on a local Ray instance started here, recorded."""
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        out = tmp_path_factory.mktemp("bench") / "ray"
        run = run_bench(spec(trials=1, record=True), out, backend="ray", progress=False)
    finally:
        ray.shutdown()
    return run


def test_ray_runs_the_same_trials_as_local_workers(local_run, ray_recorded_run):
    assert not ray_recorded_run.failed
    (remote,) = read_records(ray_recorded_run.out)
    (local,) = [r for r in read_records(local_run.out) if r["seed"] == 0]
    # Recording (RGB frames, an observer writing them) does not change the trial either.
    assert same(remote) == same(local)


@pytest.fixture(scope="module")
def ray_cluster_run(tmp_path_factory):
    """A Ray head started as a cluster user starts one (`ray start --head`, on the loopback
    address), its node with a roadmap cache of its own that is empty ($CPLACE_CACHE), and one
    trial run on it from here, where the roadmaps are cached (the parent's default cache)."""
    pytest.importorskip("ray")
    ray_cli = str(Path(sys.executable).with_name("ray"))
    node_cache = tmp_path_factory.mktemp("node-cache")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    node_env = {**os.environ, "CPLACE_CACHE": str(node_cache)}
    subprocess.run(
        [ray_cli, "start", "--head", "--node-ip-address=127.0.0.1", f"--port={port}",
         "--num-cpus=1", "--include-dashboard=false", "--disable-usage-stats"],
        env=node_env, check=True, capture_output=True, timeout=180,
    )  # fmt: skip
    here = pytest.MonkeyPatch()
    here.setenv("CPLACE_CACHE", str(ROADMAP_CACHE.parent))  # BASE's cache is the default here
    try:
        out = tmp_path_factory.mktemp("bench") / "cluster"
        run = run_bench(
            spec(trials=1), out, backend="ray", address=f"127.0.0.1:{port}", progress=False
        )
    finally:
        here.undo()
        subprocess.run([ray_cli, "stop", "--force"], env=node_env, capture_output=True,
                       timeout=180)  # fmt: skip
    return run, node_cache / "roadmaps"


def test_a_ray_node_with_an_empty_cache_gets_the_roadmaps_through_the_object_store(
    local_run, ray_cluster_run
):
    run, node_cache = ray_cluster_run
    assert not run.failed, run.failed
    (remote,) = read_records(run.out)
    (local,) = [r for r in read_records(local_run.out) if r["seed"] == 0]
    assert same(remote) == same(local)
    # The node's cache now holds the parent's roadmaps, byte for byte, and the trial loaded
    # them from there: shipped, not grown again.
    shipped = sorted(node_cache.glob("roadmap-*.ompl"))
    assert len(shipped) == 2
    for path in shipped:
        assert path.read_bytes() == (ROADMAP_CACHE / path.name).read_bytes()
    assert not list(node_cache.glob("*.tmp"))
    log = (run.out / "logs" / "proposed-sugar_box-wide-0.log").read_text()
    assert log.count(f"loaded from the cache {node_cache}") == 2, log


def test_a_recording_holds_the_task_the_stream_and_the_tracker(ray_recorded_run, tmp_path):
    (record,) = read_records(ray_recorded_run.out)
    (path,) = sorted((ray_recorded_run.out / "records").glob("*.h5"))
    assert path.name == "proposed-sugar_box-wide-0.h5"
    kinematics = _core.RobotModel.from_urdf(str(resolved_urdf_path()))
    with read_recording(path) as f:
        assert f.attrs["outcome"] == record["outcome"]
        assert json.loads(f.attrs["record"])["move_time_s"] == record["move_time_s"]
        h, w = f["task/depth"].shape
        assert f["task/rgb"].shape == (h, w, 3) and f["task/target_mask"][...].any()
        times = f["frames/time"][...]
        n = len(times)
        assert n > 20 and np.all(np.diff(times) > 0)
        # The stream runs at 20 Hz of simulated time while an arm moves.
        assert np.median(np.diff(times)) == pytest.approx(0.05, abs=0.01)
        # The stream at its own resolution (half the task's by default).
        hs, ws = (int(v) for v in f["frames"].attrs["intrinsics"][5:3:-1])
        assert f["frames/rgb"].shape == (n, hs, ws, 3) and f["frames/depth"].shape == (n, hs, ws)
        scale = record["config"]["world"]["camera"]["stream_scale"]
        assert (hs, ws) == (round(h * scale), round(w * scale))
        # Depth in millimetres: the streamed table is where the first view saw it (the task's
        # view at the stream's pixels).
        task = f["task/depth"][...][np.ix_(np.arange(hs) * h // hs, np.arange(ws) * w // ws)]
        first = f["frames/depth"][0] * f["frames/depth"].attrs["scale"]
        both = (task > 0) & (first > 0)
        assert both.sum() > 1000
        assert np.median(np.abs(first[both] - task[both])) < 0.005
        # The tool frames are the forward kinematics of the joint states.
        for arm in ("left", "right"):
            for i in (0, n // 2, n - 1):
                T = kinematics.tip_pose(arm, f[f"frames/joints/{arm}"][i])
                assert np.allclose(T, f[f"frames/tool/{arm}"][i], atol=2e-3)
        # A seal only holds while the vacuum is on.
        assert not np.any(f["frames/vacuum_holding"][...] & ~f["frames/vacuum_on"][...])
        # The tracker followed the object while it was carried: against the truth, the median
        # error of the tracked frames is a few millimetres and degrees.
        tracked = f["tracker/tracked"][...]
        assert tracked.sum() > 10
        assert np.all(np.isnan(f["tracker/T_world_object"][...][~tracked]))
        _, dt, dr = tracking_errors(f)
        assert np.median(dt) < 0.02 and np.degrees(np.median(dr)) < 8.0
    paths = replay(path, tmp_path / "replay", pictures=6)
    assert set(paths) == {"task", "frames", "tracking"}
    for picture in paths.values():
        with Image.open(picture) as image:
            assert image.size[0] > 300
    with pytest.raises(ValueError, match="not a cplace trial recording"):
        replay(ray_recorded_run.out / "bench.json", tmp_path)


def test_the_first_view_study_places_its_sensors_and_tabulates_the_shares(tmp_path):
    """The study's sensors look at its target from the asked elevation; its table and figure
    count the planned tasks per sensor, object and opening class (rows as `_plan_task` writes)."""
    from cplace.bench.study import TARGET, StudySensor, study_figure, study_table

    for elevation in (48.0, 80.0):
        camera = StudySensor(elevation, 640, 480).camera()
        direction = np.asarray(camera["position"]) - np.asarray(TARGET)
        assert np.degrees(np.arcsin(direction[2] / np.linalg.norm(direction))) == pytest.approx(
            elevation
        )
        assert np.linalg.norm(direction) == pytest.approx(0.9)
    with pytest.raises(ValueError, match="elevation"):
        StudySensor(90.0, 640, 480)
    rows = [
        {
            "elevation_deg": e,
            "width": 640,
            "height": 480,
            "object": o,
            "opening": p,
            "seed": s,
            "solved": e > 60 and (p == "wide" or s == 0),
        }
        for e in (48.0, 80.0)
        for o in ("cracker_box", "sugar_box")
        for p in ("wide", "narrow")
        for s in (0, 1)
    ]
    table = study_table(rows)
    assert "| 48 deg 640x480 | 0/2 | 0/2 | 0/2 | 0/2 | 0 % |" in table
    assert "| 80 deg 640x480 | 2/2 | 1/2 | 2/2 | 1/2 | 75 % |" in table
    study_figure(rows, tmp_path / "study.png")
    assert (tmp_path / "study.png").stat().st_size > 1000


def test_the_study_command_refuses_bad_arguments_by_name(tmp_path, capsys):
    from cplace.cli import main

    for args, word in [
        (["--resolutions", "640"], "--resolutions"),
        (["--elevations", "high"], "--elevations"),
        (["--elevations", "95"], "elevation"),
        (["--seeds", "0"], "--seeds"),
        (["--objects", "teapot"], "--objects"),
    ]:
        with pytest.raises(SystemExit) as exited:
            main(["study", "first-view", *args, "--out", str(tmp_path)])
        assert exited.value.code == 2
        assert word in capsys.readouterr().err.strip().splitlines()[-1]
