"""Object-model benchmark (issue 4). Runs the C++ benchmark (build + update of the five YCB-sized
objects from 640x480 views, OctoMap insertPointCloud on the same cloud, 12 next-best-view
candidates, octree vs BVH collision geometry), then times the same work through the Python API for
the cracker box, so that the cost of crossing the binding is visible.

Targets: build + update <= 10 ms per object on one core; 12 NBV candidates <= 20 ms.
Run: .venv/bin/python benchmarks/bench_object_model.py   (or `make bench`, which builds first)
"""

import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import cplace

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
from raycast_helpers import Box, Scene, orbit_camera, standing  # noqa: E402

TABLE = 0.75


def median_ms(work, repeats=15):
    times = []
    for _ in range(repeats):
        start = time.process_time()
        work()
        times.append(1e3 * (time.process_time() - start))
    return float(np.median(times))


def python_api():
    k = cplace.CameraIntrinsics.from_vertical_fov(640, 480, 45.0)
    box = standing(Box(size=(0.06, 0.158, 0.21)), TABLE, yaw=0.4)
    scene = Scene(TABLE, [box])
    centre = box.T_world_shape[:3, 3]
    first, second = orbit_camera(centre, 0.8, 0.0, 0.6), orbit_camera(centre, 0.8, 2.6, 0.45)
    d1, m1 = scene.render(k, first)
    d2, m2 = scene.render(k, second)
    model = cplace.ObjectModel.from_view(d1, m1, k, first, TABLE)
    build = median_ms(lambda: cplace.ObjectModel.from_view(d1, m1, k, first, TABLE))

    def build_and_update():
        m = cplace.ObjectModel.from_view(d1, m1, k, first, TABLE)
        m.update(d2, m2, k, second, m.T_world_object)

    both = median_ms(build_and_update)
    candidates = []
    for step in range(12):
        a = step * np.pi / 6
        turn = np.eye(4)
        turn[:3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
        turn[:3, 3] = centre - turn[:3, :3] @ centre
        candidates.append(np.linalg.inv(first) @ turn @ model.T_world_object)
    candidates = np.array(candidates)
    nbv = median_ms(lambda: cplace.next_best_view_scores(model, candidates, k))
    box_ms = median_ms(lambda: model.enclosing_box(), repeats=5)
    print("\nPython API, cracker box, 640x480 (median process CPU time):")
    print(f"  from_view {build:.2f} ms; from_view + update {both:.2f} ms")
    print(f"  next_best_view_scores, 12 candidates {nbv:.2f} ms")
    print(f"  enclosing_box (S u U, {model.num_conservative} voxels) {box_ms:.2f} ms")


def main():
    binary = ROOT / "build" / "release" / "object_model_benchmark"
    if not binary.exists():
        sys.exit(f"{binary} not found: run `make cpp-build` (or `make bench`) first")
    subprocess.run([str(binary)], check=True)
    python_api()


if __name__ == "__main__":
    main()
