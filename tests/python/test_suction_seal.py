"""The suction seal (issue 19): one model, judged on S by the grasp sampler and on the true
surface by the simulated cup, and the two agree on shapes of known geometry."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import cplace
from cplace import _core
from cplace.bench.seal import judged_grasps
from cplace.objects import load_mesh_object
from cplace.objects.irregular import (
    CODE_SHAPES,
    code_shape,
    development_set,
    load_object_set,
    write_object_set,
)
from cplace.sim.grippers import surface_under


def disc(f, radius=0.012, spacing=0.001):
    g = np.arange(-radius, radius + 1e-9, spacing)
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    return np.column_stack((x, y, f(x, y)))


def test_the_model_reads_a_cylinder_and_a_crease_as_the_cup_would():
    params = _core.SuctionSealParams()
    # A cylinder of radius 40 mm warps the rim by r^2 / 2R = 1.25 mm: within the lip's 2 mm.
    R = 0.04
    wide = _core.assess_seal(disc(lambda x, y: R - np.sqrt(R**2 - x**2)), params)
    assert wide.seals and wide.warp == pytest.approx(1.25e-3, rel=0.1)
    # One of 20 mm: 2.5 mm, which the lip cannot follow.
    R = 0.02
    narrow = _core.assess_seal(disc(lambda x, y: R - np.sqrt(np.maximum(R**2 - x**2, 0))), params)
    assert narrow.verdict == "warped"
    # A 40 degree crease across the face (a box's edge rounded off) is warped or rough.
    crease = _core.assess_seal(disc(lambda x, y: np.abs(x) * np.tan(np.radians(20))), params)
    assert not crease.seals and crease.verdict in ("warped", "rough")


def test_bad_input_to_the_seal_model_is_named():
    with pytest.raises(ValueError, match="surface"):
        _core.assess_seal(np.full((10, 3), np.nan))
    with pytest.raises(ValueError, match="noise"):
        _core.assess_seal(disc(lambda x, y: 0 * x), noise=-1.0)
    with pytest.raises(ValueError, match="lip_compliance"):
        _core.SuctionSealParams(lip_compliance=0.0)
    with pytest.raises(ValueError, match="seal_margin"):
        _core.VacuumGraspParams(seal_margin=0.01)
    with pytest.raises(ValueError, match="support_margin"):
        _core.assess_seal(disc(lambda x, y: 0 * x), support_margin=-0.001)
    with pytest.raises(ValueError, match="seal_edge_margin"):
        _core.VacuumGraspParams(seal_edge_margin=float("nan"))


def test_lines_meet_a_box_where_its_faces_are():
    vertices, triangles = cplace.objects.box_mesh((0.05, 0.05, 0.02))
    xy = np.array([[0.0, 0.0], [0.04, -0.03], [0.06, 0.0]])  # the last misses the box
    hits = surface_under(vertices + np.array([0, 0, 0.03]), triangles, xy, -0.1, 0.1)
    np.testing.assert_allclose(hits, [[0.0, 0.0, 0.01], [0.04, -0.03, 0.01]], atol=1e-12)


KNOWN = ("sphere", "cylinder", "torus", "box", "wedge")


def _sampled_and_sealed(shape, seed: int, top: int = 20):
    """The sampler's top vacuum grasps on the first view's S, each with the simulated cup's
    judgement of the true surface at the grasp's pose."""
    return judged_grasps(shape, seed, top)[1]


@pytest.mark.parametrize("name", KNOWN)
def test_the_grasps_the_sampler_promises_seal_on_the_true_surface(name):
    params = _core.VacuumGraspParams()
    judged = [j for seed in (0, 1) for j in _sampled_and_sealed(code_shape(name), seed)]
    assert len(judged) >= 20, f"{name}: only {len(judged)} vacuum grasps"
    disagreements = [a for _, a in judged if not a.seals]
    # The sampler judges 4 mm voxels with a margin for their uncertainty: what it promises and
    # the cup refuses is at most a borderline warp, never an edge, a tilt or a bulge.
    assert len(disagreements) <= 0.05 * len(judged), f"{name}: {disagreements}"
    for a in disagreements:
        assert a.verdict in ("warped", "rough"), f"{name}: the sampler and the cup disagree: {a}"
        assert a.warp <= params.seal.lip_compliance + params.seal_margin, f"{name}: {a}"


def test_a_tube_thinner_than_the_cup_tolerates_gets_no_vacuum_grasp():
    assert _sampled_and_sealed(code_shape("ring"), 0) == []


def test_the_development_set_round_trips_through_its_folder(tmp_path):
    shapes = development_set()
    assert len(shapes) >= 20
    sizes = [s.extents.max() for s in shapes]
    assert 0.08 <= min(sizes) and max(sizes) <= 0.25
    write_object_set(shapes[:3] + shapes[-2:], tmp_path)
    objects = load_object_set(tmp_path)
    assert [o.name for o in objects] == [s.name for s in shapes[:3] + shapes[-2:]]
    for obj, shape in zip(objects, shapes[:3] + shapes[-2:], strict=True):
        loaded = load_mesh_object(obj.mesh, obj.size, obj.mass, name=obj.name)
        # The parts come back (as groups of the OBJ file) with the volume, in the frame of their
        # minimum-volume box (the canonical frame), whose sides are the loaded extents.
        assert len(loaded.parts) == len(shape.parts)
        assert loaded.volume == pytest.approx(shape.volume, rel=1e-3)
        box = trimesh.bounds.oriented_bounds(np.vstack(shape.parts))[1]
        np.testing.assert_allclose(sorted(loaded.extents), sorted(box), atol=1e-5)


def test_an_object_set_folder_without_meshes_is_refused(tmp_path):
    with pytest.raises(ValueError, match="no meshes"):
        load_object_set(tmp_path)
    with pytest.raises(ValueError, match="folder"):
        load_object_set(tmp_path / "nope")


def test_code_shapes_are_named_as_listed():
    for name in CODE_SHAPES:
        assert code_shape(name).name == name
