"""Pinhole camera model: geometry, round trips, and every rejected input."""

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cplace


def rotation(axis, angle):
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def pose(axis=(0.2, -1.0, 0.4), angle=2.0, t=(0.5, -0.3, 1.4)):
    T = np.eye(4)
    T[:3, :3] = rotation(axis, angle)
    T[:3, 3] = t
    return T


@pytest.fixture
def camera():
    return cplace.CameraIntrinsics.from_vertical_fov(80, 60, 75.0)


def test_intrinsics_fields_matrix_and_repr():
    k = cplace.CameraIntrinsics(fx=500.0, fy=510.0, cx=319.5, cy=239.5, width=640, height=480)
    assert (k.fx, k.fy, k.cx, k.cy, k.width, k.height) == (500.0, 510.0, 319.5, 239.5, 640, 480)
    np.testing.assert_array_equal(k.K, [[500, 0, 319.5], [0, 510, 239.5], [0, 0, 1]])
    assert k.shape == (480, 640)
    assert "fx=500" in repr(k)
    assert pickle.loads(pickle.dumps(k)) == k


def test_back_project_plane_is_flat_and_spans_the_field_of_view(camera):
    depth = np.full(camera.shape, 2.0, dtype=np.float32)
    points = cplace.back_project(camera, depth)
    assert points.shape == (camera.width * camera.height, 3)
    np.testing.assert_allclose(points[:, 2], 2.0)
    # The image spans the vertical field of view: top and bottom pixel centres subtend 75° less
    # one pixel.
    half_height = 2.0 * np.tan(np.radians(75.0 / 2)) * (camera.height - 1) / camera.height
    assert points[:, 1].max() == pytest.approx(half_height, rel=1e-6)


def test_mask_selects_pixels_and_int_labels_are_not_truncated(camera):
    depth = np.ones(camera.shape, dtype=np.float32)
    mask = np.zeros(camera.shape, dtype=np.int32)
    mask[10, 20] = 256  # would become 0 if narrowed to uint8
    mask[30, 40] = -1
    points = cplace.back_project(camera, depth, mask)
    assert len(points) == 2
    pixels, _ = cplace.project_points(camera, points)
    np.testing.assert_allclose(pixels, [[20, 10], [40, 30]], atol=1e-9)


def test_invalid_depth_pixels_are_skipped(camera):
    depth = np.ones(camera.shape, dtype=np.float32)
    depth[0, :] = 0.0
    depth[1, :] = np.nan
    depth[2, :] = -1.0
    assert len(cplace.back_project(camera, depth)) == (camera.height - 3) * camera.width


@settings(max_examples=40, deadline=None)
@given(
    axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda a: np.linalg.norm(a) > 0.1),
    angle=st.floats(-np.pi, np.pi),
    t=st.tuples(*[st.floats(-2, 2)] * 3),
    seed=st.integers(0, 2**16),
)
def test_round_trip_world_frame(axis, angle, t, seed):
    camera = cplace.CameraIntrinsics.from_vertical_fov(32, 24, 60.0)
    rng = np.random.default_rng(seed)
    depth = rng.uniform(0.2, 5.0, camera.shape).astype(np.float32)
    T_world_camera = pose(axis, angle, t)
    world = cplace.back_project(camera, depth, None, T_world_camera)
    pixels, z = cplace.project_points(camera, world, T_world_camera)
    rows, cols = np.indices(camera.shape)
    np.testing.assert_allclose(pixels[:, 0], cols.ravel(), atol=1e-6)
    np.testing.assert_allclose(pixels[:, 1], rows.ravel(), atol=1e-6)
    np.testing.assert_allclose(z, depth.ravel(), rtol=1e-6)
    # The camera-frame cloud is the world cloud moved by the inverse pose.
    local = cplace.back_project(camera, depth)
    np.testing.assert_allclose(
        local @ T_world_camera[:3, :3].T + T_world_camera[:3, 3], world, atol=1e-9
    )


def test_points_behind_camera_have_nan_pixels(camera):
    pixels, z = cplace.project_points(camera, np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]))
    assert np.isnan(pixels[0]).all() and z[0] < 0
    np.testing.assert_allclose(pixels[1], [camera.cx, camera.cy])


def test_empty_point_set_projects_to_empty_arrays(camera):
    pixels, z = cplace.project_points(camera, np.zeros((0, 3)))
    assert pixels.shape == (0, 2) and z.shape == (0,)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(fx=0.0), "fx"),
        (dict(fy=-1.0), "fy"),
        (dict(cx=float("nan")), "cx"),
        (dict(cy=float("inf")), "cy"),
        (dict(width=0), "width"),
        (dict(height=-5), "height"),
    ],
)
def test_intrinsics_reject_bad_parameters(kwargs, name):
    args = dict(fx=500.0, fy=500.0, cx=320.0, cy=240.0, width=640, height=480) | kwargs
    with pytest.raises(ValueError, match=name):
        cplace.CameraIntrinsics(**args)


def test_from_vertical_fov_rejects_bad_angle():
    with pytest.raises(ValueError, match="vertical_fov_deg"):
        cplace.CameraIntrinsics.from_vertical_fov(640, 480, 0.0)


def not_rotation():
    T = np.eye(4)
    T[0, 1] = 0.3
    return T


def last_row_wrong():
    T = np.eye(4)
    T[3, 2] = 1.0
    return T


def non_finite():
    T = np.eye(4)
    T[1, 3] = np.inf
    return T


@pytest.mark.parametrize(
    ("depth", "mask", "T", "match"),
    [
        (np.ones((60, 79), np.float32), None, None, "depth.*60x80"),
        (np.ones((60, 80, 1), np.float32), None, None, "depth.*shape"),
        (np.ones(4800, np.float32), None, None, "depth.*shape"),
        (np.array([["a"] * 80] * 60), None, None, "depth.*dtype"),
        (None, None, None, "depth.*None"),
        ("not an array", None, None, "depth"),
        (np.ones((60, 80), np.float32), np.ones((61, 80), bool), None, "mask.*60x80"),
        (np.ones((60, 80), np.float32), np.ones((60, 80), np.float32), None, "mask.*dtype"),
        (np.ones((60, 80), np.float32), np.ones(4800, bool), None, "mask.*shape"),
        (np.ones((60, 80), np.float32), None, np.eye(3), "T_world_camera.*4x4"),
        (np.ones((60, 80), np.float32), None, non_finite(), "T_world_camera.*finite"),
        (np.ones((60, 80), np.float32), None, not_rotation(), "T_world_camera.*rotation"),
        (np.ones((60, 80), np.float32), None, last_row_wrong(), "T_world_camera.*last row"),
    ],
)
def test_back_project_rejects_bad_input(camera, depth, mask, T, match):
    with pytest.raises(ValueError, match=match):
        cplace.back_project(camera, depth, mask, T)


@pytest.mark.parametrize(
    ("points", "T", "match"),
    [
        (np.zeros((5, 2)), None, "points.*Nx3"),
        (np.zeros(3), None, "points.*Nx3"),
        (np.array([[0.0, np.nan, 1.0]]), None, "points.*finite"),
        (np.zeros((2, 3)), np.zeros((4, 4)), "T_world_camera"),
    ],
)
def test_project_points_rejects_bad_input(camera, points, T, match):
    with pytest.raises(ValueError, match=match):
        cplace.project_points(camera, points, T)
