"""Grasp and placement sets over 5 mm single-view models of the five YCB-sized objects (640x480):
time to evaluate the vacuum and finger candidates (target: >= 300 vacuum and >= 500 finger
candidates in <= 100 ms together on one core), and the sizes of the returned sets.

Run: .venv/bin/python benchmarks/bench_grasps.py   (or `make bench`)
"""

import time

import numpy as np

import cplace
from cplace.objects import builtin_object
from cplace.sim import look_at

TABLE = 0.75


def single_view(name):
    shape = builtin_object(name)
    raster = cplace.MeshRasterizer()
    mesh = raster.add_mesh(shape.surface_vertices, shape.surface_triangles)
    table = raster.add_mesh(
        np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], float),
        np.array([[0, 1, 2], [0, 2, 3]]),
    )
    T_world_object = np.eye(4)
    T_world_object[:3, 3] = [0.6, 0.0, TABLE - shape.surface_vertices[:, 2].min()]
    T_world_table = np.eye(4)
    T_world_table[2, 3] = TABLE
    camera = cplace.CameraIntrinsics.from_vertical_fov(640, 480, 60.0)
    T_world_camera = look_at(np.array([1.3, 0.3, 1.45]), T_world_object[:3, 3])
    depth, ids = raster.render(
        camera, T_world_camera, [mesh, table], np.stack([T_world_object, T_world_table])
    )
    return cplace.ObjectModel.from_view(depth, ids == 0, camera, T_world_camera, TABLE)


def best_of(f, repeats=5):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = f()
        times.append(time.perf_counter() - start)
    return min(times), result


def main():
    vacuum, fingers = cplace.VacuumGraspSampler(), cplace.FingerGraspSampler()
    placements = cplace.PlacementGenerator()
    print(
        f"{'object':<16}{'|S|':>6}{'|U|':>8}  {'vacuum ms':>9} {'eval':>5} {'kept':>5}"
        f"  {'finger ms':>9} {'eval':>5} {'kept':>5}  {'total ms':>8}  {'opt. kept v/f':>13}"
    )
    for name in ["chips_can", "cracker_box", "sugar_box", "mustard_bottle", "bleach_cleanser"]:
        model = single_view(name)
        tv, rv = best_of(lambda m=model: vacuum.sample_with_stats(m))
        tf, rf = best_of(lambda m=model: fingers.sample_with_stats(m))
        (gv, sv), (gf, sf) = (rv.grasps, rv.stats), (rf.grasps, rf.stats)
        ov, of = len(vacuum.sample(model, False)), len(fingers.sample(model, False))
        print(
            f"{name:<16}{model.num_observed:>6}{model.num_unobserved:>8}  {tv * 1e3:>9.1f}"
            f" {sv.candidates:>5} {len(gv):>5}  {tf * 1e3:>9.1f} {sf.candidates:>5} {len(gf):>5}"
            f"  {(tv + tf) * 1e3:>8.1f}  {ov:>6}/{of:<6}"
        )
    opening = cplace.Opening(np.eye(4), np.array([0.08, 0.23]), 0.3)
    tp, result = best_of(lambda: placements.generate(model, opening, False))
    print(f"placements over S of the last model: {len(result)} in {tp * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
