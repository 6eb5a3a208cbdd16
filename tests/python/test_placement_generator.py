"""Placements (paper Sec. V): with complete knowledge of the five YCB objects, the number of
feasible placements in the wide and narrow openings equals the count from their dimensions."""

import itertools

import numpy as np
import pytest

import cplace
from cplace.objects import builtin_object
from cplace.sim import look_at
from cplace.sim.openings import opening_size, receptacle_depth

FLOATING = -2.0  # table height far below the object: views from every side


def fibonacci_directions(n):
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5**0.5) * i
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], 1)


def complete_model(name):
    """S = the visible surface and U = the interior, from 26 views all around the object."""
    shape = builtin_object(name)
    raster = cplace.MeshRasterizer()
    mesh = raster.add_mesh(shape.surface_vertices, shape.surface_triangles)
    # A room around the scene, so that every ray returns a depth and carves the space it crosses.
    room_v = np.array([[x, y, z] for z in (-3, 3) for y in (-3, 3) for x in (-3, 3)], float)
    room_f = np.array(
        [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
         [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    )  # fmt: skip
    room = raster.add_mesh(room_v, room_f)
    camera = cplace.CameraIntrinsics.from_vertical_fov(240, 180, 50.0)
    T_world_object = np.eye(4)
    T_world_object[:3, 3] = [0.0, 0.0, 1.0]
    centre = T_world_object[:3, 3] + shape.surface_vertices.mean(axis=0)
    model = None
    for direction in fibonacci_directions(26):
        up = (1.0, 0.0, 0.0) if abs(direction[2]) > 0.95 else (0.0, 0.0, 1.0)
        T_world_camera = look_at(centre + 0.8 * direction, centre, up)
        poses = np.stack([T_world_object, np.eye(4)])
        depth, ids = raster.render(camera, T_world_camera, [mesh, room], poses)
        if model is None:
            model = cplace.ObjectModel.from_view(depth, ids == 0, camera, T_world_camera, FLOATING)
            T_model_object = np.linalg.inv(T_world_object) @ model.T_world_object
        else:
            model.update(depth, ids == 0, camera, T_world_camera, T_world_object @ T_model_object)
    return model, shape


def analytic_count(dimensions, size, depth):
    """Axis-aligned rotations of a box with these dimensions that fit size[0] x size[1] x depth."""
    count = 0
    for perm in itertools.permutations(range(3)):
        e = np.asarray(dimensions)[list(perm)]
        if e[0] <= size[0] and e[1] <= size[1] and e[2] <= depth:
            count += 4  # each fitting permutation: 4 sign choices keep det = +1 (2 yaws x 2 flips)
    return count


NAMES = ["chips_can", "cracker_box", "sugar_box", "mustard_bottle", "bleach_cleanser"]


@pytest.fixture(scope="module", params=NAMES)
def complete(request):
    return complete_model(request.param)


@pytest.mark.parametrize("kind", ["wide", "narrow"])
def test_feasible_placements_match_the_dimensions(complete, kind):
    model, shape = complete
    dims = np.sort(shape.extents)
    assert model.num_unobserved > 0  # the interior stays unobserved
    size = opening_size(dims, kind)
    depth = receptacle_depth(dims)
    T_world_opening = np.eye(4)
    T_world_opening[:3, 3] = [0.6, 0.0, 0.75]
    opening = cplace.Opening(T_world_opening, np.array(size), depth)
    placements = cplace.PlacementGenerator().generate(model, opening)
    assert len(placements) == analytic_count(dims, size, depth), model.enclosing_box(True)
    box = model.enclosing_box(True)
    for p in placements:
        # The enclosing box, moved to the target, lies inside the receptacle.
        corners = np.array(list(itertools.product(*[(-e / 2, e / 2) for e in box.extents])))
        world = (p.T_world_object @ box.pose @ np.c_[corners, np.ones(8)].T).T[:, :3]
        local = world - T_world_opening[:3, 3]
        assert (np.abs(local[:, 0]) <= size[0] / 2 + 1e-9).all()
        assert (np.abs(local[:, 1]) <= size[1] / 2 + 1e-9).all()
        assert (local[:, 2] <= 1e-9).all() and (local[:, 2] >= -depth - 1e-9).all()
        assert (p.clearance >= -1e-9).all()
        assert 0 <= p.down_axis < 6


def test_admitted_down_axes_per_opening_class():
    # Cracker box: wide admits standing on b or c (4 directions), narrow only on c (2 directions).
    model, shape = complete_model("cracker_box")
    dims = np.sort(shape.extents)
    for kind, directions in (("wide", 4), ("narrow", 2)):
        opening = cplace.Opening(np.eye(4), np.array(opening_size(dims, kind)), 0.3)
        down = {p.down_axis for p in cplace.PlacementGenerator().generate(model, opening)}
        assert len(down) == directions


def test_the_24_rotations_are_distinct_proper_rotations():
    big = cplace.Opening(np.eye(4), np.array([1.0, 1.0]), 1.0)
    placements = cplace.PlacementGenerator().generate_for_box(np.eye(4), [0.3, 0.2, 0.1], big)
    assert len(placements) == 24
    rotations = {tuple(np.round(p.T_world_object[:3, :3]).astype(int).ravel()) for p in placements}
    assert len(rotations) == 24
    for p in placements:
        assert np.isclose(np.linalg.det(p.T_world_object[:3, :3]), 1.0)


def test_nothing_fits_a_small_opening():
    small = cplace.Opening(np.eye(4), np.array([0.05, 0.05]), 0.5)
    assert cplace.PlacementGenerator().generate_for_box(np.eye(4), [0.3, 0.2, 0.1], small) == []


def test_min_clearance_is_validated_and_applied():
    with pytest.raises(ValueError, match="min_clearance"):
        cplace.PlacementParams(min_clearance=-0.01)
    snug = cplace.Opening(np.eye(4), np.array([0.11, 0.11]), 0.2)
    cube = (np.eye(4), [0.1, 0.1, 0.1])
    assert len(cplace.PlacementGenerator().generate_for_box(*cube, snug)) == 24
    strict = cplace.PlacementGenerator(cplace.PlacementParams(min_clearance=0.01))
    assert strict.generate_for_box(*cube, snug) == []
