"""The command line as a person meets it: bad input in one line with exit status 2, the roadmap
cache shared by copies of the robot installed in different places, and progress that says what
is happening."""

from __future__ import annotations

import logging
import shutil
import subprocess
import sys

import pytest

import cplace
from cplace.cli import main
from cplace.progress import RoadmapProgressBars, show_progress
from cplace.sim import robot as sim_robot


def _error_line(capsys, argv: list[str]) -> str:
    """The last line main() wrote to stderr before exiting with status 2."""
    with pytest.raises(SystemExit) as exited:
        main(argv)
    assert exited.value.code == 2, argv
    return capsys.readouterr().err.strip().splitlines()[-1]


@pytest.mark.parametrize(
    ("argv", "names"),
    [
        (["demo", "--object-mesh", "/nope.obj"], ["--object-mesh", "no such file"]),
        (["demo", "--object-size", "-3"], ["--object-size", "expected a number above 0"]),
        (["demo", "--seed", "-1"], ["--seed", "expected an integer >= 0"]),
        (["bench", "--trials", "0"], ["--trials", "expected an integer >= 1"]),
        (["bench", "--workers", "two"], ["--workers", "expected an integer"]),
        (["demo", "--initial-yaw", "nan"], ["--initial-yaw", "finite"]),
        (["demo", "--config", "/nope.yaml"], ["--config", "no such file"]),
        (["bench", "--objects", "teapot"], ["--objects", "expected"]),
        (["demo", "--resting-face", "0,0"], ["--resting-face", "three numbers"]),
        (["study", "first-view", "--resolutions", "640"], ["--resolutions", "640x480"]),
    ],
)
def test_a_bad_option_is_one_line_naming_it_and_exit_status_2(capsys, tmp_path, argv, names):
    line = _error_line(capsys, [*argv, "--out", str(tmp_path / "out")])
    assert line.startswith(f"cplace {argv[0]}: error: "), line
    for name in names:
        assert name in line, line


def test_a_mesh_of_an_unknown_format_and_an_empty_report_folder_are_refused(capsys, tmp_path):
    text = tmp_path / "mesh.txt"
    text.write_text("not a mesh")
    line = _error_line(capsys, ["demo", "--object-mesh", str(text)])
    assert "--object-mesh" in line and ".obj" in line, line
    line = _error_line(capsys, ["report", str(tmp_path)])
    assert line.startswith("cplace report: error: dir:") and "trials.jsonl" in line, line


def test_the_traceback_comes_only_with_debug(tmp_path):
    def run(*args):
        return subprocess.run(
            [sys.executable, "-m", "cplace", *args], capture_output=True, text=True, check=False
        )

    quiet = run("report", str(tmp_path))
    assert quiet.returncode == 2
    assert "Traceback" not in quiet.stderr
    assert quiet.stderr.strip().splitlines()[-1].startswith("cplace report: error: dir:")
    for debug in (run("--debug", "report", str(tmp_path)), run("report", str(tmp_path), "--debug")):
        assert debug.returncode == 1
        assert "Traceback" in debug.stderr and "UsageError" in debug.stderr


def _planner(urdf, cache: str, nodes: int = 60):
    robot = cplace.RobotModel.from_urdf(str(urdf))
    params = cplace.PlannerParams(roadmap_nodes=nodes, cache_dir=cache)
    environment = cplace.Environment()
    return cplace.ManipulationPlanner(
        robot, environment, params, progress=RoadmapProgressBars(cache)
    )


def test_a_copy_installed_elsewhere_reuses_the_cached_roadmaps_and_says_so(
    tmp_path, monkeypatch, caplog
):
    """The robot's meshes of a second environment (another pybullet_data) in another folder: the
    resolved URDF names other files, the roadmaps come from the first copy's cache."""
    cache = str(tmp_path / "cache")
    first = sim_robot.resolved_urdf_path(tmp_path / "first")
    with show_progress(), caplog.at_level(logging.INFO, logger="cplace"):
        built = _planner(first, cache)
        assert [built.roadmap_loaded(a) for a in ("left", "right")] == [False, False]
        files = sorted(p.name for p in (tmp_path / "cache").iterdir())
        assert len(files) == 2
        assert any("milestones grown" in r.getMessage() for r in caplog.records)

        elsewhere = tmp_path / "other-env" / "pybullet_data" / "franka_panda" / "meshes"
        shutil.copytree(sim_robot.panda_mesh_dir(), elsewhere)
        monkeypatch.setattr(sim_robot, "panda_mesh_dir", lambda: elsewhere)
        second = sim_robot.resolved_urdf_path(tmp_path / "second")
        assert second.read_text() != first.read_text()
        caplog.clear()
        loaded = _planner(second, cache)
    assert [loaded.roadmap_loaded(a) for a in ("left", "right")] == [True, True]
    assert sorted(p.name for p in (tmp_path / "cache").iterdir()) == files
    for arm in ("left", "right"):
        assert (loaded.roadmap_nodes(arm) == built.roadmap_nodes(arm)).all()
    said = [r.getMessage() for r in caplog.records]
    assert sum("loaded from the cache" in line for line in said) == 2, said
    assert not any("grown" in line for line in said), said


def test_a_progress_callback_that_says_stop_cancels_the_build_and_caches_nothing(tmp_path):
    reports = []

    def stop(report):
        reports.append(report)
        return False

    robot = cplace.RobotModel.from_urdf(str(sim_robot.resolved_urdf_path(tmp_path)))
    params = cplace.PlannerParams(roadmap_nodes=100000, cache_dir=str(tmp_path / "cache"))
    with pytest.raises(RuntimeError, match="cancelled"):
        cplace.ManipulationPlanner(robot, cplace.Environment(), params, progress=stop)
    assert reports and not any(r.done for r in reports)
    assert not (tmp_path / "cache").exists() or not any((tmp_path / "cache").iterdir())
    with pytest.raises(TypeError, match="progress"):
        cplace.ManipulationPlanner(robot, cplace.Environment(), params, progress=3)
