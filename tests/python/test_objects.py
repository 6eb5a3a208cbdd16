"""Object library: YCB sizes and masses, canonical frames, stable poses (checked in physics)."""

import numpy as np
import pybullet as pb
import pytest
import trimesh

from cplace.objects import (
    BUILTIN_OBJECTS,
    YCB_DIMENSIONS,
    builtin_object,
    load_mesh_object,
    stable_poses,
)


@pytest.mark.parametrize("name", sorted(YCB_DIMENSIONS))
def test_ycb_objects_have_published_sizes_and_masses(name):
    shape = builtin_object(name)
    dims, mass = YCB_DIMENSIONS[name]
    assert np.allclose(shape.canonical_dimensions, dims, atol=1e-3)
    assert shape.mass == pytest.approx(mass)


def test_bottles_and_can_are_not_boxes():
    # A box fills its bounding box; the round and shouldered objects do not.
    for name in ("chips_can", "mustard_bottle", "bleach_cleanser", "mug"):
        shape = builtin_object(name)
        assert shape.volume < 0.9 * np.prod(shape.extents), name
    for name in ("cracker_box", "sugar_box"):
        shape = builtin_object(name)
        assert shape.volume == pytest.approx(np.prod(shape.extents), rel=1e-6)


def test_canonical_frame_is_centred_on_the_bounding_box():
    for name in BUILTIN_OBJECTS:
        shape = builtin_object(name)
        points = np.vstack(shape.parts)
        assert np.allclose(points.min(axis=0) + points.max(axis=0), 0.0, atol=1e-9), name


def test_mug_handle_is_the_only_difference():
    with_handle, without = builtin_object("mug"), builtin_object("mug_no_handle")
    assert with_handle.extents[0] == pytest.approx(0.117, abs=1e-3)
    assert without.extents[0] == pytest.approx(0.080, abs=1e-3)
    assert with_handle.extents[2] == pytest.approx(without.extents[2])


def test_mass_override_and_rejections():
    assert builtin_object("sugar_box", mass=2.5).mass == 2.5
    with pytest.raises(ValueError, match="name: expected one of"):
        builtin_object("teapot")
    with pytest.raises(ValueError, match="mass"):
        builtin_object("sugar_box", mass=-1.0)


def test_box_stable_poses_are_its_six_faces():
    poses = stable_poses(builtin_object("cracker_box"))
    assert len(poses) == 6
    assert sum(p.probability for p in poses) == pytest.approx(1.0)
    # Resting on a big face is likelier than standing on the smallest one.
    heights = {round(p.com_height, 4): p.probability for p in poses}
    assert heights[0.03] > heights[0.105]
    normals = np.array([p.support_normal for p in poses])
    assert np.allclose(np.abs(normals).sum(axis=1), 1.0)


def _settles(shape, pose, steps=120):
    client = pb.connect(pb.DIRECT)
    try:
        pb.setGravity(0, 0, -9.81, physicsClientId=client)
        plane = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[1, 1, 0.01], physicsClientId=client
        )
        pb.createMultiBody(0, plane, basePosition=[0, 0, -0.01], physicsClientId=client)
        import tempfile

        from cplace.sim.scene import parts_obj_text

        with tempfile.NamedTemporaryFile("w", suffix=".obj", delete=False) as f:
            f.write(parts_obj_text(shape))
        col = pb.createCollisionShape(pb.GEOM_MESH, fileName=f.name, physicsClientId=client)
        T = pose.T_support_object.copy()
        T[2, 3] += 0.0005
        from scipy.spatial.transform import Rotation

        body = pb.createMultiBody(
            shape.mass,
            col,
            basePosition=T[:3, 3],
            baseOrientation=Rotation.from_matrix(T[:3, :3]).as_quat(),
            baseInertialFramePosition=shape.center_of_mass,
            physicsClientId=client,
        )
        start = np.array(pb.getBasePositionAndOrientation(body, physicsClientId=client)[1])
        for _ in range(steps):
            pb.stepSimulation(physicsClientId=client)
        end = np.array(pb.getBasePositionAndOrientation(body, physicsClientId=client)[1])
        return np.degrees(2 * np.arccos(min(1.0, abs(np.dot(start, end)))))
    finally:
        pb.disconnect(client)


@pytest.mark.parametrize("name", sorted(BUILTIN_OBJECTS))
def test_every_object_has_stable_poses_that_stay_put_in_physics(name):
    shape = builtin_object(name)
    poses = stable_poses(shape)
    assert poses, name
    for pose in poses[:3]:
        # The support face is on the plane and the centre of mass above it.
        support = pose.T_support_object
        hull = shape.hull_vertices @ support[:3, :3].T + support[:3, 3]
        assert hull[:, 2].min() == pytest.approx(0.0, abs=1e-9)
        com = support[:3, :3] @ shape.center_of_mass + support[:3, 3]
        assert np.allclose(com[:2], 0.0, atol=1e-9)
        assert _settles(shape, pose) < 3.0, (name, pose.support_normal)


def test_a_face_with_the_centre_of_mass_outside_is_not_a_stable_pose():
    # A parallelepiped leaning far over: its centre of mass lies beyond its base (and top).
    base = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0.1, 0.1, 0]], dtype=float)
    top = base + np.array([0.25, 0.0, 0.1])
    from cplace.objects import ObjectShape

    poses = stable_poses(ObjectShape.from_parts("leaning", [np.vstack((base, top))], 0.1))
    normals = np.array([p.support_normal for p in poses])
    assert len(poses) >= 2
    assert np.all(np.abs(normals[:, 2]) < 0.99)  # neither the base nor the top
    assert np.all(np.abs(normals[:, 1]) < 0.99) or np.any(np.abs(normals[:, 2]) > 0.1)


@pytest.mark.parametrize("suffix", [".obj", ".stl", ".ply"])
def test_user_mesh_is_scaled_to_its_largest_extent(tmp_path, suffix):
    mesh = trimesh.creation.box(extents=(2.0, 1.0, 4.0))
    mesh.apply_transform(trimesh.transformations.rotation_matrix(0.4, (1, 2, 3)))
    path = tmp_path / f"thing{suffix}"
    mesh.export(path)
    shape = load_mesh_object(path, size=0.2, mass=0.7)
    assert shape.canonical_dimensions == pytest.approx((0.05, 0.1, 0.2), abs=1e-4)
    assert shape.extents == pytest.approx((0.05, 0.1, 0.2), abs=1e-4)  # axes sorted a, b, c
    assert shape.mass == 0.7
    assert len(stable_poses(shape)) == 6


def test_user_mesh_rejections(tmp_path):
    with pytest.raises(ValueError, match="path: expected a mesh file"):
        load_mesh_object(tmp_path / "x.txt", 0.1)
    with pytest.raises(ValueError, match="path: no such file"):
        load_mesh_object(tmp_path / "missing.obj", 0.1)
    good = tmp_path / "b.obj"
    trimesh.creation.box().export(good)
    with pytest.raises(ValueError, match="size"):
        load_mesh_object(good, 0.0)
    bad = tmp_path / "bad.obj"
    bad.write_text("this is not a mesh\n")
    with pytest.raises(ValueError, match="path"):
        load_mesh_object(bad, 0.1)
