"""Tracker speed and accuracy at 640x480: time per frame (segmenting + both ICP steps) for
point-to-point and point-to-plane ICP, and, when Open3D is importable (`pip install open3d-cpu`,
a 105 MB wheel; in its own environment, added to PYTHONPATH, it leaves the project's alone),
Open3D's registration_icp on the same clouds with the same thresholds.

A cracker box (60 x 158 x 210 mm) hangs from the tool and moves through 60 frames in front of a
camera 1 m away; the frames are rendered with cplace.MeshRasterizer and back-projected whole
(307,200 pixels), so segmentation sees the full cloud. The object slips in the hand from frame 20.

Run: .venv/bin/python benchmarks/bench_tracker.py   (or `make bench`)
"""

import time

import numpy as np

import cplace
from cplace.objects import box_mesh, box_surface_points

HALF = np.array([0.03, 0.079, 0.105])


def rot(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def transform(R, t):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


def tool_pose(s):
    R = rot([0, 0, 1], 0.8 * s) @ rot([1, 0, 0], np.pi + 0.3 * s)
    return transform(R, [0.3 * s, 0.1 * np.sin(2 * s), 1.0 + 0.1 * s])


def frames(n=60):
    camera = cplace.CameraIntrinsics.from_vertical_fov(640, 480, 75.0)
    # The camera 1 m in front of the box, looking along +y (world z up).
    T_world_camera = transform(np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], float), [0, -1.0, 1])
    raster = cplace.MeshRasterizer()
    mesh = raster.add_mesh(*box_mesh(HALF))
    # A wall behind the object fills the rest of the frame, so segmentation sees every pixel.
    wall = raster.add_mesh(
        np.array([[-5, 0, -5], [5, 0, -5], [5, 0, 5], [-5, 0, 5]], float),
        np.array([[0, 1, 2], [0, 2, 3]]),
    )
    T_world_wall = transform(np.eye(3), [0, 1.0, 0])
    T_tool_object = transform(np.eye(3), [0, 0, HALF[2]])
    slip = np.eye(4)
    rng = np.random.default_rng(0)
    for i in range(n + 1):
        if i >= 20:
            slip = slip @ transform(rot([0, 0, 1], np.radians(0.2)), [0, 0.0005, 0])
        tool = tool_pose(i / n)
        truth = tool @ slip @ T_tool_object
        depth, _ = raster.render(
            camera, T_world_camera, [mesh, wall], np.stack([truth, T_world_wall])
        )
        depth = depth + (depth > 0) * rng.normal(0, 0.0005, depth.shape).astype(np.float32)
        yield cplace.back_project(camera, depth, None, T_world_camera), tool, truth


def errors(T, truth):
    dt = np.linalg.norm(T[:3, 3] - truth[:3, 3])
    c = (np.trace(T[:3, :3].T @ truth[:3, :3]) - 1) / 2
    return dt, np.degrees(np.arccos(np.clip(c, -1, 1)))


def run_cplace(data, point_to_plane):
    model = box_surface_points(HALF, 0.005)
    _, tool0, truth0 = data[0]
    params = cplace.TrackerParams(point_to_plane=point_to_plane)
    tracker = cplace.Tracker(params, model, truth0, tool0)
    times, err = [], []
    for points, tool, truth in data[1:]:
        start = time.perf_counter()
        r = tracker.track(points, tool)
        times.append(time.perf_counter() - start)
        err.append(errors(r.T_world_object, truth))
    return np.array(times), np.array(err)


def run_open3d(data, o3d):
    """The same three steps with Open3D's registration_icp on the segments cplace computes."""
    params = cplace.TrackerParams()
    model_np = box_surface_points(HALF, 0.005)
    model = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(model_np))
    _, tool_prev, pose = data[0]
    seg = cplace.Tracker(params, model_np, pose, tool_prev)
    previous = None
    criteria = o3d.pipelines.registration.ICPConvergenceCriteria(
        max_iteration=params.icp_max_iterations
    )
    p2l = o3d.pipelines.registration.TransformationEstimationPointToPlane()
    model.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(10))
    times, err = [], []
    for points, tool, truth in data[1:]:
        start = time.perf_counter()
        current = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(seg.segment(points, tool)))
        current = current.voxel_down_sample(params.downsample_leaf)
        current.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(10))
        delta = tool @ np.linalg.inv(tool_prev)
        pose = delta @ pose
        if previous is not None:
            expected = o3d.geometry.PointCloud(previous).transform(delta)
            r = o3d.pipelines.registration.registration_icp(
                expected, current, params.frame_icp_max_distance, np.eye(4), p2l, criteria
            )
            pose = r.transformation @ pose
        local = o3d.geometry.PointCloud(current).transform(np.linalg.inv(pose))
        r = o3d.pipelines.registration.registration_icp(
            local, model, params.refine_icp_max_distance, np.eye(4), p2l, criteria
        )
        pose = pose @ np.linalg.inv(r.transformation)
        times.append(time.perf_counter() - start)
        previous, tool_prev = current, tool
        err.append(errors(pose, truth))
    return np.array(times), np.array(err)


def report(name, times, err):
    print(
        f"{name:<28} median {np.median(times) * 1e3:6.2f} ms/frame  (max {times.max() * 1e3:.1f})"
        f"   error: max {err[:, 0].max() * 1e3:.2f} mm, {err[:, 1].max():.2f} deg;"
        f" final {err[-1, 0] * 1e3:.2f} mm, {err[-1, 1]:.2f} deg"
    )


def main():
    data = list(frames())
    print(f"{len(data) - 1} frames, {len(data[0][0]):,} scene points per frame")
    t_pt, e_pt = run_cplace(data, point_to_plane=False)
    report("cplace (PCL) point-to-point", t_pt, e_pt)
    t_pl, e_pl = run_cplace(data, point_to_plane=True)
    report("cplace (PCL) point-to-plane", t_pl, e_pl)
    try:
        import open3d as o3d
    except ImportError:
        print("open3d not installed (pip install open3d-cpu) to compare")
        return
    t_o3d, e_o3d = run_open3d(data, o3d)
    report("Open3D point-to-plane", t_o3d, e_o3d)
    print(f"time ratio cplace (point-to-plane) / Open3D: {np.median(t_pl) / np.median(t_o3d):.2f}")


if __name__ == "__main__":
    main()
