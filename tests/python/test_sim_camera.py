"""The simulated RGB-D sensor: depth against known geometry, the two renderers against each other,
noise, the 20 Hz stream, and the arms' home configurations out of the view of the table."""

import numpy as np
import pytest

from cplace.config import from_dict
from cplace.sim import World, WorldConfig
from cplace.sim.camera import LABEL_TABLE, LABEL_TARGET, CameraFrame, DepthNoise
from cplace.sim.config import DepthNoiseConfig

SMALL = {"width": 200, "height": 150, "noise": {"enabled": False}}
BOX = {
    "object": {"name": "cracker_box"},
    "scene": {
        "resting_face_normal": [0, 0, -1],
        "initial_yaw_deg": 0.0,
        "initial_xy": [0.47, 0.33],
    },
    "camera": SMALL,
}


@pytest.fixture(scope="module")
def world():
    w = World(from_dict(WorldConfig, BOX))
    yield w
    w.close()


def plane_hits(world, z):
    """Per pixel: the ray's depth to the plane at height z and the world point it hits."""
    k, T = world.camera_intrinsics, world.T_world_camera
    v, u = np.indices(k.shape)
    rays = np.stack(((u - k.cx) / k.fx, (v - k.cy) / k.fy, np.ones(u.shape)), axis=-1)
    world_rays = rays @ T[:3, :3].T
    depth = (z - T[2, 3]) / world_rays[..., 2]
    return depth, T[:3, 3] + world_rays * depth[..., None]


def test_noise_free_depth_of_table_and_box_matches_the_geometry(world):
    depth, labels = world.render_truth_depth()
    scene = world.config.scene
    expected, hit = plane_hits(world, world.table_height)
    T_box = world.judge.object_pose()
    on_table = (
        (hit[..., 0] > scene.table_x[0] + 0.01)
        & (hit[..., 0] < scene.table_x[1] - 0.01)
        & (np.abs(hit[..., 1]) < scene.table_y[1] - 0.01)
        & (labels == LABEL_TABLE)
    )
    on_table &= ~world.opening.contains(hit.reshape(-1, 3), tolerance=0.01).reshape(hit.shape[:2])
    assert on_table.sum() > 3000
    assert np.abs(depth - expected)[on_table].max() < 1e-3
    # The box's top face: 210 mm above the table, 60 x 158 mm around the box's centre.
    top = T_box[2, 3] + 0.105
    assert top == pytest.approx(world.table_height + 0.21, abs=2e-3)
    expected, hit = plane_hits(world, top)
    local = hit[..., :2] - T_box[:2, 3]
    on_top = (np.abs(local[..., 0]) < 0.028) & (np.abs(local[..., 1]) < 0.077)
    assert on_top.sum() > 30
    assert np.all(labels[on_top] == LABEL_TARGET)
    assert np.abs(depth - expected)[on_top].max() < 1e-3


def test_rasterizer_and_pybullet_agree(world):
    from scipy.ndimage import binary_dilation, binary_erosion

    d1, l1 = world.render_truth_depth("rasterizer")
    d2, l2 = world.render_truth_depth("pybullet")
    # Away from silhouette edges (where the two renderers' pixel coverage rules differ) the
    # labels agree and so does depth: exactly for the environment and the object, to the
    # tessellation of the meshes for the robot.
    jump = np.zeros(d1.shape, dtype=bool)
    jump[1:] |= np.abs(np.diff(d1, axis=0)) > 0.01
    jump[:, 1:] |= np.abs(np.diff(d1, axis=1)) > 0.01
    near_jump = binary_dilation(jump)
    robot_errors = []
    for label in np.unique(l1):
        interior = binary_erosion(l1 == label) & ~near_jump
        if interior.sum() < 20:
            continue
        assert np.mean(l2[interior] == label) > 0.97, label
        error = np.abs(d1 - d2)[interior & (l2 == label)]
        if label < 99:
            assert np.percentile(error, 99) < 1e-3, label
        else:
            robot_errors.append(error)
    # The robot's links, pooled: a link seen edge-on shows a few pixels of its tessellation.
    assert robot_errors and np.median(np.concatenate(robot_errors)) < 3e-3


def test_frame_contents(world):
    frame = world.capture(rgb=True)
    assert isinstance(frame, CameraFrame)
    assert frame.depth.dtype == np.float32 and frame.depth.shape == (150, 200)
    assert frame.rgb.shape == (150, 200, 3) and frame.rgb.dtype == np.uint8
    assert frame.target_mask.sum() > 50
    assert frame.robot_mask.sum() > 0
    assert frame.gripper_mask("left").sum() > 0
    assert not np.any(frame.gripper_mask("left") & frame.target_mask)
    with pytest.raises(ValueError, match="arm"):
        frame.gripper_mask("middle")
    # The target's back-projected pixels lie on the true box.
    import cplace

    points = cplace.back_project(
        frame.intrinsics, frame.depth, frame.target_mask, frame.T_world_camera
    )
    T = world.judge.object_pose()
    local = (points - T[:3, 3]) @ T[:3, :3]
    assert np.all(np.abs(local) <= np.array([0.03, 0.079, 0.105]) + 1.5e-3)


def test_home_configurations_keep_the_arms_out_of_the_view_of_the_table(world):
    _, labels = world.render_truth_depth()
    scene = world.config.scene
    _, hit = plane_hits(world, world.table_height)
    over_table = (
        (hit[..., 0] > scene.table_x[0])
        & (hit[..., 0] < scene.table_x[1])
        & (hit[..., 1] > scene.table_y[0])
        & (hit[..., 1] < scene.table_y[1])
    )
    assert over_table.sum() > 5000
    assert np.all(labels[over_table] < 99)


def test_stream_at_20_hz_during_motion(world):
    frames = []
    q0 = world.joint_positions("left")  # the left arm's shoulder is in the default sensor's view
    goal = q0 + np.array([0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    result = world.execute("left", goal, on_frame=frames.append)
    times = np.array([f.time for f in frames])
    assert len(frames) == result.frames >= int(result.duration * 20) - 8
    assert np.allclose(np.diff(times), 0.05, atol=1e-9)
    assert not np.array_equal(frames[0].labels, frames[-1].labels)  # the arm moved in view
    # The stream is rendered at stream_scale of the single views' resolution.
    full, scale = world.camera_intrinsics, world.config.camera.stream_scale
    assert frames[0].depth.shape == (round(full.height * scale), round(full.width * scale))
    assert frames[0].intrinsics.fx == pytest.approx(full.fx * scale, rel=0.01)
    world.execute("left", q0)


def test_depth_noise_model():
    config = DepthNoiseConfig(
        sigma_base=0.001,
        sigma_per_square_metre=0.002,
        quantisation=0.001,
        edge_threshold=0.02,
        edge_dropout_probability=1.0,
    )
    depth = np.full((100, 100), 1.5, dtype=np.float32)
    depth[:, 50:] = 1.0  # a 0.5 m step: a discontinuity at columns 49 and 50
    noisy = DepthNoise(config, seed=3).apply(depth)
    assert np.array_equal(noisy, DepthNoise(config, seed=3).apply(depth))  # seeded
    assert np.all(noisy[:, 49:51] == 0)  # drop-outs at the discontinuity
    assert np.allclose(noisy[noisy > 0] / 0.001, np.round(noisy[noisy > 0] / 0.001), atol=1e-3)
    far, near = noisy[:, 5:45] - 1.5, noisy[:, 55:95] - 1.0
    assert np.std(far) == pytest.approx(0.001 + 0.002 * 1.5**2, rel=0.15)
    assert np.std(near) == pytest.approx(0.001 + 0.002 * 1.0, rel=0.15)
    off = DepthNoise(DepthNoiseConfig(enabled=False), seed=0).apply(depth)
    assert np.array_equal(off, depth)
    with pytest.raises(ValueError, match="edge_dropout_probability"):
        DepthNoise(DepthNoiseConfig(edge_dropout_probability=2.0), seed=0)


def test_resolutions_and_bad_camera_configuration():
    from cplace.sim.camera import intrinsics_from_config
    from cplace.sim.config import CameraConfig

    k = intrinsics_from_config(CameraConfig(width=1280, height=720))
    assert k.shape == (720, 1280) and k.fx == pytest.approx(640.0)
    with pytest.raises(ValueError, match="horizontal_fov_deg"):
        intrinsics_from_config(CameraConfig(horizontal_fov_deg=0.0))
    # The named mounts: the default is high-80, front-48 the earlier one, fields overridable.
    assert CameraConfig.preset("high-80") == CameraConfig()
    old = CameraConfig.preset("front-48", width=320, height=240)
    assert old.position == (1.10, 0.17, 1.45) and (old.width, old.height) == (320, 240)
    assert old.stream_scale == 1.0
    with pytest.raises(ValueError, match="sensor: expected one of"):
        CameraConfig.preset("kinect")
    with pytest.raises(ValueError, match=r"camera\.stream_scale"):
        CameraConfig(stream_scale=0.0)
    with pytest.raises(ValueError, match=r"camera\.frame_rate_hz"):
        World(from_dict(WorldConfig, {"camera": {**SMALL, "frame_rate_hz": 0.0}}))
