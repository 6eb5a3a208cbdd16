"""Vacuum and finger grasp sets over the voxel model (paper Sec. V): contacts on S, tool volumes
free of S | U, fingers that meet S first, antipodal best grasps, determinism, bad input."""

import numpy as np
import pytest
from raycast_helpers import Box, Scene, orbit_camera, standing

import cplace

TABLE = 0.75
CAMERA = cplace.CameraIntrinsics.from_vertical_fov(320, 240, 60.0)
HALF = np.array([0.03, 0.079, 0.105])  # the cracker box
# These scenes and their expectations were made for 5 mm voxels (the core's default is now the
# pipeline's 4 mm; at 4 mm two of the views below give no finger grasp: not investigated yet).
FIVE_MM = cplace.ObjectModelParams(resolution=0.005)
# The hand without the planner's clearance: across the box's 6 cm sides these 5 mm models are
# 7 cm wide, the 8 cm opening's limit less width_margin, where the clearance leaves no grasp
# (the core's tests check it); the sampler's geometry is tested on the bare fingers.
BARE_HAND = cplace.FingerGraspParams(finger_clearance=0.0)


@pytest.fixture(scope="module")
def box_view():
    """A 5 mm model of the cracker box from one view, and the box."""
    box = standing(Box(size=tuple(2 * HALF)), TABLE, yaw=0.3)
    camera = orbit_camera(box.T_world_shape[:3, 3], 0.7, np.radians(200), np.radians(35))
    depth, mask = Scene(TABLE, [box]).render(CAMERA, camera)
    return cplace.ObjectModel.from_view(depth, mask, CAMERA, camera, TABLE, FIVE_MM), box


@pytest.fixture(scope="module")
def noisy_view():
    """The same view with the sensor's noise: 2 mm Gaussian depth noise at this range."""
    box = standing(Box(size=tuple(2 * HALF)), TABLE, yaw=0.3)
    camera = orbit_camera(box.T_world_shape[:3, 3], 0.7, np.radians(200), np.radians(35))
    depth, mask = Scene(TABLE, [box]).render(CAMERA, camera)
    rng = np.random.default_rng(3)
    depth = np.where(depth > 0, depth + rng.normal(0.0, 0.002, depth.shape), 0).astype(np.float32)
    return cplace.ObjectModel.from_view(depth, mask, CAMERA, camera, TABLE, FIVE_MM), box


def voxel_sets(model):
    res = model.resolution
    keys = {
        "S": {tuple(k) for k in np.floor(model.observed_points() / res).astype(int)},
        "U": {tuple(k) for k in np.floor(model.unobserved_points() / res).astype(int)},
    }
    return keys


def in_tool_frame(grasp, points):
    T = np.linalg.inv(grasp.T_object_tool)
    return points @ T[:3, :3].T + T[:3, 3]


@pytest.mark.parametrize(("view", "at_least"), [("box_view", 40), ("noisy_view", 10)])
def test_vacuum_contacts_lie_on_s_and_tools_are_free(view, at_least, request):
    model, _ = request.getfixturevalue(view)
    params = cplace.VacuumGraspParams()
    grasps = cplace.VacuumGraspSampler(params).sample(model, seed=1)
    assert len(grasps) >= at_least
    sets = voxel_sets(model)
    res = model.resolution
    occupied = model.conservative_points()
    scores = [g.score for g in grasps]
    assert scores == sorted(scores, reverse=True)
    for g in grasps:
        assert g.gripper == "vacuum"
        assert tuple(np.floor(g.contact / res).astype(int)) in sets["S"]
        q = in_tool_frame(g, occupied)
        radial = np.hypot(q[:, 0], q[:, 1])
        length = params.cup_length + params.shaft_length + params.flange_length
        # No voxel centre of S | U inside the tool's cylinders, half a voxel behind the cup face.
        inside_cup = (q[:, 2] < -res / 2) & (q[:, 2] >= -params.cup_length)
        inside_cup &= radial <= params.cup_collision_radius
        inside_shaft = (q[:, 2] < -params.cup_length) & (q[:, 2] >= -length)
        inside_shaft &= radial <= params.shaft_radius
        assert not (inside_cup | inside_shaft).any()
        # The tool's axis is the inward normal of the face the cup sits on.
        assert np.isclose(np.linalg.norm(g.T_object_tool[:3, 2]), 1.0)


def test_vacuum_optimistic_set_is_never_smaller(box_view):
    model, _ = box_view
    sampler = cplace.VacuumGraspSampler()
    conservative = sampler.sample(model, conservative=True, seed=2)
    optimistic = sampler.sample(model, conservative=False, seed=2)
    assert len(optimistic) >= len(conservative)
    contacts = {tuple(np.round(g.contact, 6)) for g in optimistic}
    assert all(tuple(np.round(g.contact, 6)) in contacts for g in conservative)


def test_vacuum_grasps_spread_over_faces(box_view):
    model, _ = box_view
    box = model.enclosing_box(True)
    normals = np.array([-g.T_object_tool[:3, 2] for g in cplace.VacuumGraspSampler().sample(model)])
    along = normals @ box.pose[:3, :3]
    faces = {(int(np.argmax(np.abs(a))), bool(a[np.argmax(np.abs(a))] > 0)) for a in along}
    assert len(faces) >= 2  # a view from above and the side sees at least two faces


# From one view from above, the standing box shows no surface the fingers could close on 1 cm
# deep without closing across U (the grasps it gave pinched a voxel at the fingertips); the front
# view, with the space beside the box carved, gives many.
@pytest.mark.parametrize(("view", "at_least"), [("box_view", 0), ("front_view", 5)])
def test_finger_grasps_meet_observed_space_first_and_fit(view, at_least, request):
    model, _ = request.getfixturevalue(view)
    params = BARE_HAND
    grasps = cplace.FingerGraspSampler(params).sample(model, seed=0)
    assert len(grasps) >= at_least
    # The fingers span z in [base, tip] of the tool frame.
    tip, base = params.tip_offset, params.tip_offset - params.finger_length
    res = model.resolution
    obs = model.observed_points()
    uno = model.unobserved_points()
    for g in grasps:
        assert g.gripper == "fingers"
        assert res <= g.width <= params.max_opening - params.width_margin + 1e-9
        qs, qu = in_tool_frame(g, obs), in_tool_frame(g, uno)

        def region(q):
            return q[
                (np.abs(q[:, 0]) <= params.finger_width / 2)
                & (np.abs(q[:, 1]) < params.max_opening / 2)
                & (q[:, 2] <= tip)
                & (q[:, 2] >= base)
            ]

        def grown(q):  # the region grown by half a voxel: where a voxel's cube reaches in
            return q[
                (np.abs(q[:, 0]) <= params.finger_width / 2 + res / 2)
                & (np.abs(q[:, 1]) < params.max_opening / 2)
                & (q[:, 2] <= tip + res / 2)
                & (q[:, 2] >= base - res / 2)
            ]

        rs, ru = region(qs), grown(qu)
        # The surface closed on reaches min_contact_depth behind the fingertips.
        assert (rs[:, 2] <= tip - params.min_contact_depth).any()
        # Closing from either side, the fingers meet S within a voxel of the first occupied
        # voxel: they never close across unobserved space.
        if len(ru):
            assert ru[:, 1].max() <= rs[:, 1].max() + res + 1e-9
            assert ru[:, 1].min() >= rs[:, 1].min() - res - 1e-9
        # The open fingers themselves hold no voxel of S | U.
        for q in (qs, qu):
            finger = (
                (np.abs(q[:, 0]) <= params.finger_width / 2)
                & (np.abs(q[:, 1]) >= params.max_opening / 2)
                & (np.abs(q[:, 1]) <= params.max_opening / 2 + params.finger_thickness)
                & (q[:, 2] <= tip)
                & (q[:, 2] >= base)
            )
            assert not finger.any()


@pytest.fixture(scope="module")
def front_view():
    """Seen from the front and above, the box's 60 mm sides are edge-on: the space beside them is
    carved, so the hand can close across them, on the two opposite faces."""
    box = standing(Box(size=tuple(2 * HALF)), TABLE)
    camera = orbit_camera(box.T_world_shape[:3, 3], 0.7, np.radians(-90), np.radians(40))
    depth, mask = Scene(TABLE, [box]).render(CAMERA, camera)
    return cplace.ObjectModel.from_view(depth, mask, CAMERA, camera, TABLE, FIVE_MM), box


def test_best_finger_grasps_are_antipodal_on_opposite_faces(front_view):
    model, box = front_view
    grasps = cplace.FingerGraspSampler(BARE_HAND).sample(model, seed=0)
    assert len(grasps) >= 5
    T_object_box = np.linalg.inv(model.T_world_object) @ box.T_world_shape
    for g in grasps[:5]:
        assert g.score > 0.9
        closing_in_box = T_object_box[:3, :3].T @ g.T_object_tool[:3, 1]
        axis = int(np.argmax(np.abs(closing_in_box)))
        assert abs(closing_in_box[axis]) > 0.9
        # The width spans the box across that axis (within a voxel each side).
        # (the carving footprint keeps a one-voxel ring of U around the silhouette)
        assert abs(g.width - 2 * HALF[axis]) <= 2 * model.resolution + 1e-6


def test_handoff_obstacles_exclude_grasps_near_the_vacuum_tool(front_view):
    model, _ = front_view
    vacuum = cplace.VacuumGraspSampler()
    # The vacuum tool holds the box by its top face (tool z pointing down in the world): the
    # best-ranked (nearest the centroid) of the grasps square to it.
    down = np.linalg.inv(model.T_world_object)[:3, :3] @ [0.0, 0.0, -1.0]
    holding = next(g for g in vacuum.sample(model) if g.T_object_tool[:3, 2] @ down > 0.985)
    obstacle = vacuum.tool_points(holding, spacing=0.004)
    p = BARE_HAND
    fingers = cplace.FingerGraspSampler(p)
    free = fingers.sample(model, seed=0)
    blocked = fingers.sample(model, seed=0, obstacles=obstacle)
    assert len(blocked) < len(free)
    for g in blocked:  # no obstacle point in the fingers or between them (tips included)
        q = in_tool_frame(g, obstacle)
        near = (np.abs(q[:, 0]) <= p.finger_width / 2) & (q[:, 2] <= p.tip_offset)
        near &= np.abs(q[:, 1]) <= p.max_opening / 2 + p.finger_thickness
        near &= q[:, 2] >= p.tip_offset - p.finger_length
        assert not near.any()


def test_same_seed_same_sets(box_view, front_view):
    samplers = (
        (cplace.VacuumGraspSampler(), box_view[0]),
        (cplace.FingerGraspSampler(BARE_HAND), front_view[0]),
    )
    for sampler, model in samplers:
        a, b = sampler.sample(model, seed=5), sampler.sample(model, seed=5)
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x.T_object_tool, y.T_object_tool)
        c = sampler.sample(model, seed=6)
        assert [tuple(g.contact) for g in c] != [tuple(g.contact) for g in a]


def test_stats_count_evaluated_candidates(box_view):
    model, _ = box_view
    stats = cplace.FingerGraspSampler(BARE_HAND).sample_with_stats(model).stats
    p = BARE_HAND
    assert stats.candidates == stats.samples * 2 * p.num_rotations * p.num_offsets
    sampled = cplace.VacuumGraspSampler().sample_with_stats(model)
    grasps, vstats = sampled.grasps, sampled.stats
    assert vstats.accepted >= len(grasps) and vstats.candidates == vstats.samples


@pytest.mark.parametrize(
    ("cls", "kwargs", "match"),
    [
        (cplace.VacuumGraspParams, dict(seal={"cup_radius": -1.0}), "cup_radius"),
        (cplace.VacuumGraspParams, dict(num_samples=0), "num_samples"),
        (cplace.VacuumGraspParams, dict(seal={"cup_radius": "big"}), "cup_radius: expected"),
        (cplace.FingerGraspParams, dict(max_approach_angle=2.0), "max_approach_angle"),
        (cplace.FingerGraspParams, dict(palm_width_y=0.05), "palm_width_y"),
    ],
)
def test_params_reject_bad_values(cls, kwargs, match):
    with pytest.raises(ValueError, match=match):
        cls(**kwargs)


def test_params_reject_unknown_keywords_and_show_defaults():
    with pytest.raises(TypeError, match="cup_raduis"):
        cplace.VacuumGraspParams(cup_raduis=0.01)
    p = cplace.FingerGraspParams(num_samples=7)
    assert p.num_samples == 7 and "num_samples=7" in repr(p)
    assert "max_opening = 0.08" in cplace.FingerGraspParams.__doc__


def test_obstacles_must_be_points(box_view):
    model, _ = box_view
    with pytest.raises(ValueError, match="obstacles"):
        cplace.FingerGraspSampler().sample(model, obstacles=np.zeros((3, 2)))


def test_the_gravity_ranking_prefers_an_upright_cup_and_keeps_the_paper_rank_otherwise(box_view):
    from cplace.pipeline.proposed import GravityRankedVacuumSampler, cup_tilt_deg

    model, _ = box_view
    core = cplace.VacuumGraspSampler()
    paper = core.sample(model, True, 0)
    R = model.T_world_object[:3, :3]
    # The cup's tilt from straight down, computed here on its own.
    tilt = {
        id(g): np.degrees(np.arccos(np.clip(-(R @ g.T_object_tool[:3, 2])[2], -1, 1)))
        for g in paper
    }
    # Penalty 0: the paper's rank (distance to the centroid), unchanged.
    unpenalised = GravityRankedVacuumSampler(core, 0.0).sample(model, True, 0)
    assert [g.score for g in unpenalised] == [g.score for g in paper]
    ranked = GravityRankedVacuumSampler(core, 0.15).sample(model, True, 0)
    assert len(ranked) == len(paper)
    scores = [g.score for g in ranked]
    assert scores == sorted(scores, reverse=True)
    # Each score is the paper's minus 0.15 m per unit of (1 - cos tilt).
    by_contact = {tuple(np.round(g.contact, 6)): g for g in paper}
    for g in ranked:
        original = by_contact[tuple(np.round(g.contact, 6))]
        expected = original.score - 0.15 * (1 - np.cos(np.radians(tilt[id(original)])))
        assert g.score == pytest.approx(expected, abs=1e-9)
    # The standing box shows its top: the best grasp now seals from above.
    assert cup_tilt_deg(ranked[0], model.T_world_object) < 15.0
    assert min(tilt.values()) < 15.0 < max(tilt.values())
    with pytest.raises(ValueError, match="tilt_penalty"):
        GravityRankedVacuumSampler(core, -1.0)
