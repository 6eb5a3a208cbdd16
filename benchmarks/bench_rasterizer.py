"""Speed of MeshRasterizer at camera resolution: frames per second for scenes of many triangles.

Run: .venv/bin/python benchmarks/bench_rasterizer.py   (or `make bench`)
"""

import time

import numpy as np

import cplace


def uv_sphere(radius, rings, segments):
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    v = radius * np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1)
    v = v.reshape(-1, 3)
    faces = []
    for i in range(rings):
        for j in range(segments):
            a, b = i * segments + j, i * segments + (j + 1) % segments
            c, d = a + segments, b + segments
            faces += [[a, c, b], [b, c, d]]
    return v, np.array(faces)


def main():
    camera = cplace.CameraIntrinsics.from_vertical_fov(640, 480, 75.0)
    r = cplace.MeshRasterizer()
    for triangles_per_mesh, instances in [(2_000, 20), (10_000, 20)]:
        rings = int(np.sqrt(triangles_per_mesh / 2))
        mesh = r.add_mesh(*uv_sphere(0.06, rings, rings))
        rng = np.random.default_rng(0)
        poses = np.repeat(np.eye(4)[None], instances, axis=0)
        poses[:, :3, 3] = rng.uniform([-0.4, -0.3, 0.8], [0.4, 0.3, 1.4], (instances, 3))
        meshes = [mesh] * instances
        r.render(camera, np.eye(4), meshes, poses)
        n, start = 0, time.perf_counter()
        while time.perf_counter() - start < 2.0:
            r.render(camera, np.eye(4), meshes, poses)
            n += 1
        elapsed = (time.perf_counter() - start) / n
        total = instances * 2 * rings * rings
        print(
            f"640x480, {instances} instances, {total:,} triangles: "
            f"{elapsed * 1e3:.2f} ms/frame, {1 / elapsed:.0f} frames/s"
        )


if __name__ == "__main__":
    main()
