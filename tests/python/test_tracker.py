"""Tracker bindings: a rendered box followed through a motion, and rejected input."""

import numpy as np
import pytest

import cplace
from cplace.objects import box_mesh, box_surface_points
from cplace.sim import look_at

HALF = np.array([0.03, 0.079, 0.105])


def pose(yaw, t):
    T = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    T[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    T[:3, 3] = t
    return T


CAMERA = cplace.CameraIntrinsics.from_vertical_fov(320, 240, 60.0)
# Above and in front of the object, as the scene camera is: it sees three faces.
T_WORLD_CAMERA = look_at([0.45, -0.6, 0.9], [0.0, 0.0, 0.3])


def observe(raster, mesh, T_world_object):
    depth, ids = raster.render(CAMERA, T_WORLD_CAMERA, [mesh], T_world_object[None])
    return cplace.back_project(CAMERA, depth, ids == 0, T_WORLD_CAMERA)


def held_box(tool):
    """A rasterizer with the box, the box's pose in the tool (hanging below it) and a tracker
    started with the box held so by `tool`."""
    raster = cplace.MeshRasterizer()
    mesh = raster.add_mesh(*box_mesh(HALF))
    T_tool_object = pose(0.0, [0, 0, -HALF[2]])
    tracker = cplace.Tracker(
        cplace.TrackerParams(), box_surface_points(HALF, 0.005), tool @ T_tool_object, tool
    )
    return raster, mesh, T_tool_object, tracker


def test_tracks_a_rendered_box_with_in_hand_rotation():
    raster, mesh, T_tool_object, tracker = held_box(pose(0.0, [0, 0, 0.4]))
    slip = np.eye(4)
    for i in range(1, 25):
        tool = pose(0.02 * i, [0.004 * i, 0.0, 0.4 + 0.002 * i])
        slip = slip @ pose(np.radians(0.3), [0.0005, 0, 0])  # 12 mm and 7° in all
        truth = tool @ slip @ T_tool_object
        result = tracker.track(observe(raster, mesh, truth), tool)
        assert not result.lost, (i, result)
    assert np.linalg.norm(result.T_world_object[:3, 3] - truth[:3, 3]) < 0.005
    rigid = tool @ T_tool_object
    assert np.linalg.norm(rigid[:3, 3] - truth[:3, 3]) > 0.01  # the tool pose alone is off
    np.testing.assert_allclose(tracker.T_world_object, result.T_world_object)
    assert 0.6 <= result.fitness <= 1.0 and result.inlier_rmse < 0.004


def test_occluded_frame_is_lost_and_keeps_the_pose():
    tool = pose(0.0, [0, 0, 0.4])
    start = tool @ pose(0.0, [0, 0, -HALF[2]])
    tracker = cplace.Tracker(cplace.TrackerParams(), box_surface_points(HALF, 0.005), start, tool)
    result = tracker.track(np.zeros((0, 3)), tool)
    assert result.lost and result.fitness == 0.0 and result.segment_points == 0
    np.testing.assert_allclose(result.T_world_object, start)


def test_params_defaults_and_repr():
    p = cplace.TrackerParams(refine_icp_max_distance=0.004)
    assert p.refine_icp_max_distance == 0.004 and p.point_to_plane
    assert "refine_icp_max_distance=0.004" in repr(p)
    np.testing.assert_allclose(p.roi_min, [-0.25, -0.25, -0.10])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(roi_min=[1, 1, 1]), "roi_min"),
        (dict(min_fitness=2.0), "min_fitness"),
        (dict(icp_max_iterations=0), "icp_max_iterations"),
        (dict(roi_max=[1, 2]), "roi_max"),
    ],
)
def test_params_reject_bad_values(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cplace.TrackerParams(**kwargs)


def test_tracker_rejects_bad_input():
    model = box_surface_points(HALF, 0.01)
    with pytest.raises(ValueError, match="model_points"):
        cplace.Tracker(cplace.TrackerParams(), model[:2], np.eye(4), np.eye(4))
    with pytest.raises(ValueError, match="T_world_tool"):
        cplace.Tracker(cplace.TrackerParams(), model, np.eye(4), np.zeros((4, 4)))
    tracker = cplace.Tracker(cplace.TrackerParams(), model, np.eye(4), np.eye(4))
    with pytest.raises(ValueError, match="scene_points"):
        tracker.track(np.zeros((5, 2)), np.eye(4))
    with pytest.raises(ValueError, match="robot_points"):
        tracker.track(np.zeros((5, 3)), np.eye(4), robot_points=np.full((1, 3), np.nan))
    with pytest.raises(ValueError, match="T_world_object"):
        tracker.evaluate(np.zeros((5, 3)), np.eye(4), np.zeros((4, 4)))
    with pytest.raises(ValueError, match="scene_points"):
        tracker.evaluate(np.zeros((5, 2)), np.eye(4), np.eye(4))


def test_evaluate_tells_a_slip_the_frame_shows_from_the_prediction():
    """A rendered box slipped 10 mm and 6 degrees in the tool: the track finds it, and the
    gripper's (stale) prediction fits the same frame measurably worse; the track is unchanged."""
    tool = pose(0.3, [0.05, 0.0, 0.45])
    raster, mesh, T_tool_object, tracker = held_box(tool)
    slip = np.eye(4)
    for _ in range(20):  # 0.5 mm and 0.3 degrees a frame
        slip = slip @ pose(np.radians(0.3), [0.0005, 0.0, 0.0])
        scene = observe(raster, mesh, tool @ slip @ T_tool_object)
        tracked = tracker.track(scene, tool)
    assert not tracked.lost
    T_track = tracker.T_world_object
    predicted = tracker.evaluate(scene, tool, tool @ T_tool_object)
    again = tracker.evaluate(scene, tool, tracked.T_world_object)
    assert again.fitness == pytest.approx(tracked.fitness)
    assert predicted.fitness < tracked.fitness - 0.2, (predicted, tracked)
    assert predicted.segment_points == tracked.segment_points
    np.testing.assert_array_equal(tracker.T_world_object, T_track)
