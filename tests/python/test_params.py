"""The core's parameter structs: one binding for all; the pipeline's configuration holds them."""

import copy
import math
import pickle

import numpy as np
import pytest
import yaml

import cplace
from cplace import _core
from cplace.config import from_dict, is_core_params, load_yaml, to_dict
from cplace.pipeline import AdaptationThresholds, PipelineConfig
from cplace.pipeline.config import default_roadmap_cache

PARAMS = sorted(
    (cls for cls in vars(_core).values() if is_core_params(cls)), key=lambda cls: cls.__name__
)


def test_every_parameter_struct_is_bound_the_same_way():
    names = {cls.__name__ for cls in PARAMS}
    assert names >= {
        "CollisionWorldParams", "FingerGraspParams", "IkParams", "MotionCheckParams",
        "ObjectModelParams", "PlacementParams", "PlannerParams", "RoadmapQueryParams",
        "TrackerParams", "VacuumGraspParams",
    }  # fmt: skip
    for cls in PARAMS:
        assert getattr(cplace, cls.__name__) is cls  # re-exported
        defaults = cls()
        fields = cls._fields
        assert fields and len(set(fields)) == len(fields)
        # The keyword constructor takes every field, and a struct built from its own fields is
        # the same struct.
        again = cls(**{name: getattr(defaults, name) for name in fields})
        assert again == defaults
        text = repr(defaults)
        assert text.startswith(cls.__name__ + "(")
        for name in fields:
            assert f"{name}=" in text, (cls.__name__, name)
            assert name in cls.__doc__
        assert pickle.loads(pickle.dumps(defaults)) == defaults
        assert copy.deepcopy(defaults) == defaults
        with pytest.raises(TypeError, match="no_such_field"):
            cls(no_such_field=1)


def test_every_field_is_writable_and_typed():
    for cls in PARAMS:
        p = cls()
        for name in cls._fields:
            value = getattr(p, name)
            if isinstance(value, bool):
                setattr(p, name, not value)
                assert getattr(p, name) is (not value)
                with pytest.raises(ValueError, match=name):
                    cls(**{name: 1})
            elif isinstance(value, int):
                setattr(p, name, value + 1)
                assert getattr(p, name) == value + 1
                with pytest.raises(ValueError, match=name):
                    cls(**{name: 0.5})
                with pytest.raises(ValueError, match=name):
                    cls(**{name: True})
            elif isinstance(value, float):
                setattr(p, name, value * 2)
                assert getattr(p, name) == value * 2
                with pytest.raises(ValueError, match=name):
                    cls(**{name: "x"})
            elif isinstance(value, str):
                setattr(p, name, value + "x")
                assert getattr(p, name) == value + "x"
                with pytest.raises(ValueError, match=name):
                    cls(**{name: 3})
            elif isinstance(value, np.ndarray):
                assert value.shape == (3,)
                with pytest.raises(ValueError, match=name):
                    cls(**{name: [1.0, 2.0]})
            else:
                assert is_core_params(type(value)), (cls.__name__, name)


def test_nested_structs_write_through_and_merge():
    p = cplace.PlannerParams()
    p.ik.seed = 7
    p.world.acm_samples = 12
    p.handoff_centre[2] = 1.3
    assert (p.ik.seed, p.world.acm_samples, p.handoff_centre[2]) == (7, 12, 1.3)
    # A mapping overrides only the fields it names: the planner keeps its own mesh padding.
    q = cplace.PlannerParams(world={"acm_samples": 300})
    assert q.world.acm_samples == 300
    assert q.world.mesh_padding == cplace.PlannerParams().world.mesh_padding == 0.004
    assert cplace.CollisionWorldParams().mesh_padding == 0.001  # the bare world: PyBullet's margin
    # An instance is taken whole.
    r = cplace.PlannerParams(world=cplace.CollisionWorldParams(acm_samples=5))
    assert (r.world.acm_samples, r.world.mesh_padding) == (5, 0.001)
    with pytest.raises(ValueError, match="world"):
        cplace.PlannerParams(world={"acm_samples": -1})
    with pytest.raises(ValueError, match="query"):
        cplace.PlannerParams(query={"check": {"max_joint_step": 0.0}})
    with pytest.raises(ValueError, match="ik"):
        cplace.PlannerParams(ik=3)


def test_the_pipeline_uses_the_defaults_a_user_gets_by_hand():
    config = PipelineConfig()
    assert config.perception == cplace.ObjectModelParams()
    assert config.placements == cplace.PlacementParams()
    assert config.grasps.vacuum == cplace.VacuumGraspParams()
    assert config.grasps.fingers == cplace.FingerGraspParams()
    assert config.execution.tracker == cplace.TrackerParams()
    assert config.execution.adaptation == AdaptationThresholds()
    # The one departure: where roadmaps are cached (the core, a library, caches nowhere).
    by_hand = cplace.PlannerParams()
    assert by_hand.cache_dir == ""
    assert config.planning.cache_dir == str(default_roadmap_cache())
    by_hand.cache_dir = config.planning.cache_dir
    assert config.planning == by_hand
    # The tuned values (issue 14) are the core's defaults.
    assert cplace.ObjectModelParams().resolution == 0.004
    assert cplace.PlannerParams().max_grasps == 100
    assert cplace.TrackerParams().min_fitness == 0.3
    t = AdaptationThresholds()
    assert (t.ignore_translation, t.correct_translation) == (0.004, 0.02)
    assert (t.ignore_rotation, t.correct_rotation) == (math.radians(2.0), math.radians(8.0))


def test_pipeline_configuration_round_trips_through_yaml(tmp_path):
    data = {
        "perception": {"resolution": 0.005},
        "planning": {"roadmap_nodes": 300, "cache_dir": "", "world": {"acm_samples": 10}},
        "grasps": {"vacuum": {"num_samples": 50}},
        "execution": {"tracker": {"min_fitness": 0.5, "roi_min": [-0.2, -0.2, -0.1]}},
    }
    config = from_dict(PipelineConfig, data)
    assert config.perception.resolution == 0.005
    assert config.planning.world.acm_samples == 10
    assert config.planning.world.mesh_padding == 0.004
    assert config.grasps.vacuum.num_samples == 50
    np.testing.assert_array_equal(config.execution.tracker.roi_min, [-0.2, -0.2, -0.1])
    path = tmp_path / "pipeline.yaml"
    path.write_text(yaml.safe_dump(to_dict(config)))
    assert load_yaml(PipelineConfig, path) == config


def test_bad_configuration_names_the_key_path():
    with pytest.raises(ValueError, match=r"perception: resolution"):
        from_dict(PipelineConfig, {"perception": {"resolution": -1.0}})
    with pytest.raises(ValueError, match=r"planning: unknown keys \['roadmap_cache'\]"):
        from_dict(PipelineConfig, {"planning": {"roadmap_cache": "/tmp"}})
    with pytest.raises(ValueError, match=r"planning.world: seed"):
        from_dict(PipelineConfig, {"planning": {"world": {"seed": -3}}})
    with pytest.raises(ValueError, match=r"execution.tracker: expected a mapping"):
        from_dict(PipelineConfig, {"execution": {"tracker": 0.3}})
    with pytest.raises(ValueError, match="max_actions"):
        from_dict(PipelineConfig, {"sensing": {"max_actions": -1}})
    with pytest.raises(ValueError, match="max_planned_views"):
        from_dict(PipelineConfig, {"sensing": {"max_planned_views": 0}})
    with pytest.raises(ValueError, match="max_grip_point_shift"):
        from_dict(PipelineConfig, {"execution": {"max_grip_point_shift": 0.0}})
    with pytest.raises(ValueError, match="stale_prediction_fitness_gap"):
        from_dict(PipelineConfig, {"execution": {"stale_prediction_fitness_gap": 1.5}})


def test_a_partial_mapping_keeps_the_pipelines_own_defaults():
    # Setting one planner field must not drop the pipeline's roadmap cache (the core's default
    # caches nowhere, and every trial would build its roadmaps again).
    config = from_dict(
        PipelineConfig, {"planning": {"max_release_height": 0.03, "query": {"time_limit": 3.0}}}
    )
    assert config.planning.cache_dir == str(default_roadmap_cache())
    assert config.planning.max_release_height == 0.03
    assert config.planning.query.time_limit == 3.0
    assert config.planning.query.check == cplace.PlannerParams().query.check
    assert from_dict(PipelineConfig, {"planning": {"cache_dir": ""}}).planning.cache_dir == ""
