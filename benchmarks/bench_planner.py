"""Manipulation planning: PRM* roadmap build time (5,000 nodes per arm by default) and load time
from the cache (target <= 1 s), then planning time over seeded scenarios with the five YCB-sized
objects, each modelled from a single view and from four views (near-complete knowledge), with
the samplers' grasps and the generator's placements (target with warm roadmaps, one core: median
<= 0.5 s, 95th percentile <= 2 s). Every solved plan is re-checked densely (1 cm / 1 degree).

Run: .venv/bin/python benchmarks/bench_planner.py [--nodes N] [--poses P]   (or `make bench`)
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import cplace
from cplace.objects import builtin_object
from cplace.sim import look_at
from cplace.sim.robot import resolved_urdf_path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
from planning_fixtures import TABLE_TOP, environment, opening

OBJECTS = ["chips_can", "cracker_box", "sugar_box", "mustard_bottle", "bleach_cleanser"]
CAMERAS = [(1.3, 0.3, 1.45), (0.45, -0.5, 1.4), (0.45, 1.0, 1.4), (-0.1, 0.25, 1.6)]


def rendered_view(raster, meshes, poses, eye, target):
    camera = cplace.CameraIntrinsics.from_vertical_fov(640, 480, 60.0)
    T_world_camera = look_at(np.array(eye), target)
    depth, ids = raster.render(camera, T_world_camera, meshes, np.stack(poses))
    return depth, ids == 0, camera, T_world_camera


def object_model(name, rng, views):
    """The object standing at a random place and yaw on the left of the table, modelled from the
    first `views` cameras."""
    shape = builtin_object(name)
    raster = cplace.MeshRasterizer()
    mesh = raster.add_mesh(shape.surface_vertices, shape.surface_triangles)
    table = raster.add_mesh(
        np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], float),
        np.array([[0, 1, 2], [0, 2, 3]]),
    )
    yaw = rng.uniform(-np.pi, np.pi)
    T_world_object = np.eye(4)
    T_world_object[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    T_world_object[:3, 3] = [
        rng.uniform(0.38, 0.50),
        rng.uniform(0.18, 0.32),
        TABLE_TOP - shape.surface_vertices[:, 2].min(),
    ]
    T_world_table = np.eye(4)
    T_world_table[2, 3] = TABLE_TOP
    poses = [T_world_object, T_world_table]
    target = T_world_object[:3, 3]
    depth, mask, camera, T_wc = rendered_view(raster, [mesh, table], poses, CAMERAS[0], target)
    model = cplace.ObjectModel.from_view(depth, mask, camera, T_wc, TABLE_TOP)
    for eye in CAMERAS[1:views]:
        depth, mask, camera, T_wc = rendered_view(raster, [mesh, table], poses, eye, target)
        model.update(depth, mask, camera, T_wc, model.T_world_object)
    return model


def scripted_box(rng):
    """A 5 x 5 x 10 cm box known completely at a random place and yaw, a vacuum grasp on its top
    face and finger grasps around its other end (as in test_manipulation_planner.py)."""
    size = np.array([0.05, 0.05, 0.10])
    yaw = rng.uniform(-np.pi, np.pi)
    T = np.eye(4)
    T[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    T[:3, 3] = [rng.uniform(0.38, 0.50), rng.uniform(0.18, 0.32), TABLE_TOP + size[2] / 2]
    top = np.eye(4)
    top[:3, :3] = np.diag([1.0, -1.0, -1.0])
    top[2, 3] = size[2] / 2
    fingers = []
    for k in range(4):
        G = np.eye(4)
        a = k * np.pi / 2
        G[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
        G[2, 3] = -0.035
        fingers.append(cplace.Grasp("fingers", G, 1.0, size[0]))
    return cplace.PlanningObject.box(size, T), [cplace.Grasp("vacuum", top, 1.0)], fingers, size


def percentile(values, q):
    return float(np.percentile(np.asarray(values), q)) if values else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=5000, help="roadmap nodes per arm")
    parser.add_argument("--poses", type=int, default=2, help="poses per object and knowledge")
    parser.add_argument("--cache-dir", default="", help="roadmap cache (default: a fresh one)")
    args = parser.parse_args()

    scratch = tempfile.TemporaryDirectory()
    cache = args.cache_dir or str(Path(scratch.name) / "roadmaps")
    robot = cplace.RobotModel.from_urdf(str(resolved_urdf_path(scratch.name)))
    params = cplace.PlannerParams(
        roadmap_nodes=args.nodes, cache_dir=cache, seed=0, time_limit=10, max_grasps=60
    )
    start = time.perf_counter()
    planner = cplace.ManipulationPlanner(robot, environment(), params)
    built = time.perf_counter() - start
    start = time.perf_counter()
    warm = cplace.ManipulationPlanner(robot, environment(), params)
    loaded = time.perf_counter() - start
    for arm in robot.arm_names:
        how = "loaded" if planner.roadmap_loaded(arm) else "built"
        print(
            f"roadmap {arm}: {len(planner.roadmap_nodes(arm))} nodes,"
            f" {len(planner.roadmap_edges(arm))} edges,"
            f" {how} in {planner.roadmap_seconds(arm):.1f} s;"
            f" reloaded in {warm.roadmap_seconds(arm):.3f} s"
        )
    print(f"planner construction: {built:.1f} s (build), {loaded:.2f} s (from the cache)")

    vacuum, fingers = cplace.VacuumGraspSampler(), cplace.FingerGraspSampler()
    generator = cplace.PlacementGenerator()
    hole = opening()
    rng = np.random.default_rng(0)
    times, rows = [], []
    print(
        f"{'object':<16}{'views':>5} {'over':>4} {'status':>12} {'mode':>11} {'s':>7}"
        f" {'grasps':>6} {'dense':>6}"
    )
    for name in OBJECTS:
        for views in (1, 4):
            for _ in range(args.poses):
                model = object_model(name, rng, views)
                # Conservative (S and U) first; when none of its placements fits, optimistic (S).
                t = 0.0
                for conservative in (True, False):
                    result = warm.plan(
                        model,
                        vacuum.sample(model, conservative),
                        fingers.sample(model, conservative),
                        generator.generate(model, hole, conservative),
                        robot.home("left"),
                        robot.home("right"),
                        conservative=conservative,
                    )
                    t += result.stats.planning_time
                    if result.status != cplace.PlanStatus.NOT_SOLVABLE:
                        break
                dense = ""
                if result.solved:
                    q = (robot.home("left"), robot.home("right"))
                    dense = warm.verify(result.plan, model, *q, conservative=conservative)
                times.append(t)
                rows.append((str(result.status), result.plan.mode, dense))
                print(
                    f"{name:<16}{views:>5} {'S+U' if conservative else 'S':>4}"
                    f" {result.status!s:>12}"
                    f" {result.plan.mode or '-':>11}"
                    f" {t:>7.3f} {result.stats.grasps_tried:>6} {'ok' if not dense else 'FAIL':>6}"
                )
    summary("sampled grasps on view-based models", times, rows)

    times, rows = [], []
    print("scripted box, complete knowledge; placements with the vacuum face up (place) or down")
    for seed in range(2 * args.poses * len(OBJECTS)):
        box, vacuum_grasps, finger_grasps, size = scripted_box(np.random.default_rng(100 + seed))
        face_down = seed % 2 == 1
        placements = [
            p
            for p in generator.generate_for_box(np.eye(4), size, hole)
            if (p.T_world_object[2, 2] < -0.9) == face_down
        ]
        q = (robot.home("left"), robot.home("right"))
        result = warm.plan(box, vacuum_grasps, finger_grasps, placements, *q)
        dense = warm.verify(result.plan, box, *q) if result.solved else ""
        times.append(result.stats.planning_time)
        rows.append((str(result.status), result.plan.mode, dense))
    summary("scripted box", times, rows)


def summary(title, times, rows):
    print(f"== {title}")
    solved = [r for r in rows if r[0] == "solved"]
    print(
        f"{len(rows)} scenarios: {len(solved)} solved"
        f" ({sum(r[1] == 'place' for r in solved)} place,"
        f" {sum(r[1] == 'hoff-place' for r in solved)} hoff-place),"
        f" {sum(r[0] == 'no_solution' for r in rows)} no_solution,"
        f" {sum(r[0] == 'not_solvable' for r in rows)} not_solvable;"
        f" dense re-check failures: {sum(bool(r[2]) for r in solved)}"
    )
    print(
        f"planning time: median {np.median(times):.3f} s, 95th percentile"
        f" {percentile(times, 95):.3f} s, max {max(times):.3f} s (targets 0.5 s / 2 s)"
    )


if __name__ == "__main__":
    main()
