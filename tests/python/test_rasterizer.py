"""MeshRasterizer: rendered depth agrees with the geometry, ids segment instances, bad input."""

import numpy as np
import pytest

import cplace
from cplace.objects import box_mesh
from cplace.sim import look_at


def pose(t, yaw=0.0):
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = t
    return T


@pytest.fixture
def scene():
    r = cplace.MeshRasterizer()
    half = np.array([0.08, 0.05, 0.1])
    handle = r.add_mesh(*box_mesh(half))
    return r, handle, half


def distance_to_box_surface(points, half):
    q = np.abs(points) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(q.max(axis=1), 0.0)
    return np.abs(outside + inside)


def test_back_projected_rendering_lies_on_the_surface(scene):
    r, handle, half = scene
    camera = cplace.CameraIntrinsics.from_vertical_fov(160, 120, 60.0)
    T_world_camera = look_at(np.array([0.6, -0.5, 0.7]), [0, 0, 0])
    T_world_box = pose([0.02, 0.01, 0.0], yaw=0.4)
    depth, ids = r.render(camera, T_world_camera, [handle], T_world_box[None], [5])
    assert depth.dtype == np.float32 and ids.dtype == np.int32
    assert set(np.unique(ids)) == {-1, 5}
    np.testing.assert_array_equal(depth > 0, ids == 5)
    world = cplace.back_project(camera, depth, ids == 5, T_world_camera)
    in_box = (world - T_world_box[:3, 3]) @ T_world_box[:3, :3]
    assert len(in_box) > 300
    assert distance_to_box_surface(in_box, half).max() < 2e-5
    # Seen from this corner, exactly three faces are visible.
    visible_faces = {tuple(np.sign(p) * (np.abs(np.abs(p) - half) < 1e-4)) for p in in_box}
    assert len({f for f in visible_faces if np.count_nonzero(f) == 1}) == 3


def test_ids_follow_the_nearest_instance(scene):
    r, handle, _ = scene
    camera = cplace.CameraIntrinsics.from_vertical_fov(64, 48, 60.0)
    T_world_camera = look_at(np.array([0.0, -2.0, 0.0]), [0, 0, 0])
    poses = np.stack([pose([0, 0, 0]), pose([0, -1, 0])])
    _, ids = r.render(camera, T_world_camera, [handle, handle], poses)
    assert ids[24, 32] == 1  # default ids are instance indices; instance 1 is nearer
    _, ids = r.render(camera, T_world_camera, [handle], poses[:1])
    assert ids[24, 32] == 0


def test_empty_scene_renders_nothing(scene):
    r, _, _ = scene
    camera = cplace.CameraIntrinsics.from_vertical_fov(8, 6, 60.0)
    depth, ids = r.render(camera, np.eye(4), [], np.zeros((0, 4, 4)))
    assert depth.shape == (6, 8) and not depth.any() and (ids == -1).all()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(meshes=[7]), "meshes\\[0\\]: unknown mesh handle"),
        (dict(meshes=[0, 0]), "meshes: expected a sequence of 1"),
        (dict(poses=np.eye(4)), "poses: expected a Kx4x4"),
        (dict(poses=np.full((1, 4, 4), np.nan)), "poses\\[0\\].*finite"),
        (dict(ids=[1.5]), "ids"),
        (dict(T_world_camera=np.zeros((4, 4))), "T_world_camera"),
    ],
)
def test_render_rejects_bad_input(scene, kwargs, match):
    r, handle, _ = scene
    camera = cplace.CameraIntrinsics.from_vertical_fov(8, 6, 60.0)
    args = dict(
        intrinsics=camera, T_world_camera=np.eye(4), meshes=[handle], poses=pose([0, 0, 1])[None]
    )
    with pytest.raises(ValueError, match=match):
        r.render(**(args | kwargs))


@pytest.mark.parametrize(
    ("vertices", "triangles", "match"),
    [
        (np.zeros((3, 2)), [[0, 1, 2]], "vertices"),
        (np.zeros((3, 3)), [[0, 1, 3]], "triangles: expected vertex indices"),
        (np.zeros((3, 3)), [[0, 1, -1]], "triangles: expected non-negative"),
        (np.zeros((3, 3)), np.zeros((1, 3)), "triangles.*integer"),
    ],
)
def test_add_mesh_rejects_bad_input(vertices, triangles, match):
    with pytest.raises(ValueError, match=match):
        cplace.MeshRasterizer().add_mesh(vertices, np.asarray(triangles))


def test_near_clip_must_be_positive():
    with pytest.raises(ValueError, match="near_clip"):
        cplace.MeshRasterizer(near_clip=-1.0)
