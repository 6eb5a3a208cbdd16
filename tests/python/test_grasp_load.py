"""The static load of a held object's weight on the suction seal and on the finger grip, against
hand computations; and the bound the pipeline plans with before anything has weighed the object."""

import numpy as np
import pytest

import cplace

G = 9.81


def tool_at(z_axis, y_axis, origin) -> np.ndarray:
    """A tool frame with the given z (into the object) and y axes at `origin`."""
    z, y = np.asarray(z_axis, float), np.asarray(y_axis, float)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    T[:3, 3] = origin
    return T


def test_a_cup_on_top_carries_the_weight_as_a_pull():
    # A 1 kg box hanging from a cup on its top face, the centre of mass 5 cm below the cup.
    T_cup = tool_at((0, 0, -1), (0, 1, 0), (0.4, 0.1, 1.0))
    load = cplace.grasp_load(T_cup, (0.4, 0.1, 0.95), 1.0)
    assert load.pull == pytest.approx(G)
    assert load.shear == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(load.moment, 0.0, atol=1e-12)
    assert cplace.seal_utilization(load) == pytest.approx(1.5 * G / 30.0)


def test_a_cup_on_a_side_face_carries_shear_and_the_moment_of_the_weight():
    # The same box held by a cup on a side face (axis horizontal), its centre 3 cm deep and 2 cm
    # below the cup: shear = the weight; moment = weight x 3 cm (the lever across the weight).
    T_cup = tool_at((1, 0, 0), (0, 1, 0), (0.4, 0.1, 1.0))
    load = cplace.grasp_load(T_cup, (0.43, 0.1, 0.98), 1.0)
    assert load.pull == 0.0
    assert load.shear == pytest.approx(G)
    assert np.linalg.norm(load.moment) == pytest.approx(G * 0.03)
    expected = 1.5 * (G / (0.8 * 30.0) + G * 0.03 / 1.0)
    assert cplace.seal_utilization(load) == pytest.approx(expected)
    assert cplace.seal_utilization(load) > 1.0  # 1 kg on its side is more than the seal bears
    stronger = cplace.SealCapacity(holding_force=60.0, moment_capacity=2.0)
    assert cplace.seal_utilization(load, stronger) == pytest.approx(expected / 2)


def test_the_grip_bears_the_weight_by_friction_and_twist_by_torsional_friction():
    # Fingers closing along world y, approaching along world x: the weight lies in the pads'
    # plane. Centred, it is borne by friction alone; 4 cm out along the approach, it also twists
    # the object about the closing axis.
    T_hand = tool_at((1, 0, 0), (0, 1, 0), (0.4, 0.1, 1.0))
    grip = cplace.GripCapacity()
    centred = cplace.grasp_load(T_hand, (0.4, 0.1, 1.0), 0.5)
    friction = 2 * grip.friction * grip.grip_force
    assert cplace.grip_utilization(centred) == pytest.approx(1.5 * 0.5 * G / friction)
    out = cplace.grasp_load(T_hand, (0.44, 0.1, 1.0), 0.5)
    assert abs(out.moment[1]) == pytest.approx(0.5 * G * 0.04)  # twist about the closing axis
    twist = 0.5 * G * 0.04 / (friction * grip.pad_radius)
    assert cplace.grip_utilization(out) == pytest.approx(1.5 * (0.5 * G / friction + twist))
    # Out along the closing axis instead: a moment about an axis in the pads' plane.
    side = cplace.grasp_load(T_hand, (0.4, 0.14, 1.0), 0.5)
    tilt = 0.5 * G * 0.04 / (2 * grip.grip_force * grip.pad_radius)
    assert cplace.grip_utilization(side) == pytest.approx(1.5 * (0.5 * G / friction + tilt))


def test_an_unknown_mass_loads_nothing_and_bad_input_names_the_argument():
    assert cplace.seal_utilization(cplace.grasp_load(np.eye(4), (0, 0, 0.1), 0.0)) == 0.0
    with pytest.raises(ValueError, match="mass"):
        cplace.grasp_load(np.eye(4), (0, 0, 0), -1.0)
    with pytest.raises(ValueError, match="T_world_tool"):
        cplace.grasp_load(np.zeros((4, 4)), (0, 0, 0), 1.0)
    with pytest.raises(ValueError, match="safety_factor"):
        cplace.SealCapacity(safety_factor=0.5)
    with pytest.raises(ValueError, match="pad_radius"):
        cplace.GripCapacity(pad_radius=0.0)
    box = cplace.PlanningObject.box((0.1, 0.1, 0.1), np.eye(4))
    with pytest.raises(ValueError, match=r"load\.mass"):
        box.load = cplace.ObjectLoad(mass=-0.1)
    with pytest.raises(ValueError, match="seal"):
        cplace.PlannerParams(seal={"holding_force": -1.0})


def test_the_bound_fills_the_conservative_volume():
    """A model of a box seen from above: the bound's mass is the density times S u U's volume,
    and its centre of mass S u U's centroid (which lies inside the true box's footprint)."""
    model = cplace.ObjectModel.from_view(*_box_view())
    bound = cplace.load_bound(model, 1000.0)
    points = model.conservative_points()
    assert bound.mass == pytest.approx(1000.0 * len(points) * model.resolution**3)
    np.testing.assert_allclose(bound.center_of_mass, points.mean(axis=0))
    with pytest.raises(ValueError, match="density"):
        cplace.load_bound(model, 0.0)


def _box_view():
    """Depth and mask of a 10 x 8 x 6 cm box on a table at z = 0.7, seen from 60 cm above."""
    from cplace.sim import look_at

    size, table = np.array([0.10, 0.08, 0.06]), 0.7
    h = size / 2
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
    faces = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1]]
    faces += [[2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    raster = cplace.MeshRasterizer()
    box = raster.add_mesh(corners, np.array(faces))
    floor = raster.add_mesh(
        np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], float),
        np.array([[0, 1, 2], [0, 2, 3]]),
    )
    T_box = np.eye(4)
    T_box[:3, 3] = (0.5, 0.0, table + h[2])
    T_floor = np.eye(4)
    T_floor[2, 3] = table
    camera = cplace.CameraIntrinsics.from_vertical_fov(640, 480, 60.0)
    T_camera = look_at(np.array([0.3, 0.0, table + 0.6]), T_box[:3, 3])
    depth, ids = raster.render(camera, T_camera, [box, floor], np.stack([T_box, T_floor]))
    return depth, ids == 0, camera, T_camera, table


@pytest.mark.parametrize("fallback", [1.0, 1.2, 1.5])
def test_a_weighed_load_is_planned_with_the_margin_then_a_reduced_one_then_none(fallback):
    """The pipeline's plans from the hand with a load the wrist weighed: the planner's safety
    factor (1.5) first, then `fallback_safety_factor` (the mass it tells the planner scaled so
    that every share of the seal's capacity is the one with that factor), then the rated
    capacity (factor 1); never the load unchecked. A factor not below the one before it has no
    tier of its own."""
    from types import SimpleNamespace

    from cplace.pipeline import ExecutionConfig, PipelineConfig, ProposedPipeline

    model = cplace.ObjectModel.from_view(*_box_view())
    config = PipelineConfig(execution=ExecutionConfig(fallback_safety_factor=fallback))
    pipeline = ProposedPipeline(config)
    load = cplace.ObjectLoad(mass=1.2, center_of_mass=(0.0, 0.01, 0.02))
    tiers = list(pipeline._beliefs(model, SimpleNamespace(object_load=lambda: load), "from"))
    kinds = [kind for _, kind in tiers]
    expected = {
        1.0: ["from", "from, reduced margin"],
        1.2: ["from", "from, reduced margin", "from, no margin"],
        1.5: ["from", "from, no margin"],
    }[fallback]
    assert kinds == expected
    seal = config.planning.seal
    cup = tool_at((0.6, 0.0, -0.8), (0.0, 1.0, 0.0), (0.5, 0.0, 1.0))
    com = (0.5, 0.03, 0.93)
    factors = {"from": seal.safety_factor, "from, reduced margin": fallback,
               "from, no margin": 1.0}  # fmt: skip
    for belief, kind in tiers:
        reference = with_factor(seal, factors[kind])
        np.testing.assert_allclose(belief.load.center_of_mass, load.center_of_mass)
        assert cplace.seal_utilization(
            cplace.grasp_load(cup, com, belief.load.mass), seal
        ) == pytest.approx(cplace.seal_utilization(cplace.grasp_load(cup, com, 1.2), reference))


def with_factor(seal, factor):
    return cplace.SealCapacity(
        holding_force=seal.holding_force, shear_coefficient=seal.shear_coefficient,
        moment_capacity=seal.moment_capacity, safety_factor=factor,
    )  # fmt: skip
