"""In-hand tracking in the simulated world (paper Sec. V): a rigid vacuum grasp followed through
200 frames, an induced slip that the tool's forward kinematics misses, and the plan adaptation
that turns an insertion into the rim into a success.

The simulator and the judge know the true pose; the test compares against it. The tracker sees
only camera frames, segmented without labels by the pipeline's `FrameSegmenter` (the first view
alone has the target's mask), and the robot's own joints and tool pose. The labels serve to check
the segments, never to make them."""

import itertools

import numpy as np
import pytest

import cplace
from cplace.config import from_dict
from cplace.pipeline import (
    FrameSegmenter,
    InHandTracker,
    Segment,
    adapt_to_tracking,
    corrected_configuration,
    object_frame_points,
    pose_error,
)
from cplace.sim import SENSOR_PRESETS, SimulatedRobot, World, WorldConfig
from cplace.sim.robot import resolved_urdf_path

DOWN = np.diag([1.0, -1.0, -1.0])  # tool z pointing down
HALF_HEIGHT = 0.105  # the cracker box standing on its 60 x 158 face


def pose(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def make_world():
    return World(
        from_dict(
            WorldConfig,
            {
                "object": {"name": "cracker_box"},
                "scene": {
                    "opening": "narrow",
                    "opening_yaw_deg": 90.0,  # 80 x 178 mm, its length along world y
                    "resting_face_normal": [0, 0, -1],
                    "initial_yaw_deg": 0.0,
                    "initial_xy": [0.47, 0.33],
                },
                # The tour below shows the box to the front-48 mount (a side view of the box
                # held from above); seen from straight above, the cup's arm hides its top.
                "camera": {**SENSOR_PRESETS["front-48"]},
                # A rigid seal: the errors below are the tracker's, not the bellows' swing.
                "vacuum": {"compliance": "rigid"},
            },
        )
    )


class Run:
    """A scripted pick with the vacuum, then tracking on every streamed frame."""

    def __init__(self, world):
        self.world = world
        frame = world.capture(rgb=False)
        self.model = cplace.ObjectModel.from_view(
            frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera,
            world.table_height,
        )  # fmt: skip
        T_true0 = world.judge.object_pose()
        # The judge's knowledge, for measuring errors only: the model frame in the true frame.
        self.T_true_model = np.linalg.inv(T_true0) @ self.model.T_world_object
        top = T_true0[:3, 3] + [0.0, 0.0, HALF_HEIGHT]
        world.move_to("left", world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.10]))))
        world.execute(
            "left", world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.002])))
        )
        assert world.suction(True)
        self.T_tool_object_planned = (
            np.linalg.inv(world.tool_pose("left")) @ self.model.T_world_object
        )
        # The first view's points are the registration target; new viewpoints (every 30° of turn)
        # update the shape and the target with the tracked pose.
        first = Segment(frame.target_mask, frame.robot_mask)
        self.tracker = InHandTracker(
            self.model, self.model.T_world_object, world.tool_pose("left"),
            surface_points=object_frame_points(frame, first, self.model.T_world_object),
        )  # fmt: skip
        robot = SimulatedRobot(world)
        self.segmenter = FrameSegmenter(
            cplace.RobotModel.from_urdf(robot.urdf_path()), robot.environment()
        )
        self.errors, self.fk_errors = [], []
        # Per frame: (the object's pixels by the labels, by the segmenter, in both).
        self.agreement = []

    def truth(self):
        return self.world.judge.object_pose() @ self.T_true_model

    def on_frame(self, frame):
        tool = self.world.tool_pose("left")
        joints = {arm: self.world.joint_positions(arm) for arm in ("left", "right")}
        # The region follows the last tracked pose moved with the tool (the executor's rule).
        if self.tracker.results and not self.tracker.lost:
            expected = tool @ np.linalg.inv(self.last_tool) @ self.tracker.T_world_object
        else:
            expected = tool @ self.T_tool_object_planned
        segment = self.segmenter.segment(frame.sensor_frame(), joints, expected, self.model)
        labelled = frame.target_mask & ~frame.robot_mask
        found = segment.target_mask & ~segment.robot_mask
        self.agreement.append((labelled.sum(), found.sum(), (labelled & found).sum()))
        result = self.tracker.track(frame.sensor_frame(), tool, segment)
        self.last_tool = tool
        assert not result.lost, result
        self.errors.append(pose_error(result.T_world_object, self.truth()))
        self.fk_errors.append(pose_error(tool @ self.T_tool_object_planned, self.truth()))

    def move(self, position, yaw=0.0, tilt=0.0):
        R = (
            rot_z(yaw)
            @ DOWN
            @ np.array(
                [[1, 0, 0], [0, np.cos(tilt), -np.sin(tilt)], [0, np.sin(tilt), np.cos(tilt)]]
            )
        )
        q = self.world.solve_ik("left", pose(R, position))
        assert q is not None, position
        self.world.move_to("left", q, on_frame=self.on_frame)


TOUR = [  # (position, yaw, tilt) of the tool: in front of the camera, turning the box
    ((0.47, 0.33, 1.10), 0.0, 0.0),
    ((0.50, 0.20, 1.15), 0.6, 0.0),
    ((0.45, 0.10, 1.10), -0.5, 0.25),
    ((0.55, 0.25, 1.05), 0.3, -0.2),
    ((0.48, 0.05, 1.12), -0.7, 0.0),
    ((0.52, 0.30, 1.08), 0.5, 0.2),
    ((0.47, 0.15, 1.15), 0.0, 0.0),
    ((0.50, 0.25, 1.10), -0.4, 0.15),
    ((0.45, 0.10, 1.12), 0.4, -0.15),
]


@pytest.fixture(scope="module")
def rigid_run():
    with make_world() as world:
        run = Run(world)
        for position, yaw, tilt in itertools.cycle(TOUR):
            run.move(position, yaw, tilt)
            if len(run.errors) >= 200:
                break
        yield run


def test_rigid_grasp_is_tracked_within_3mm_and_2deg_over_200_frames(rigid_run):
    errors = np.array(rigid_run.errors)
    assert len(errors) >= 200
    assert errors[:, 0].max() < 0.003, errors[:, 0].max()
    assert np.degrees(errors[:, 1].max()) < 2.0
    assert rigid_run.world.vacuum_drops == 0


def test_label_free_segments_agree_with_the_simulators_labels(rigid_run):
    """Over 200 frames of a carried, turning box, the segmenter's object pixels (region of
    interest minus the robot rendered at its joints minus the known cell) are the labelled
    ones to within 3 % of the object's pixels, missed or extra."""
    labelled, found, both = np.array(rigid_run.agreement, dtype=np.float64).T
    assert len(labelled) >= 200 and labelled.min() > 500
    missed = (labelled - both) / labelled
    extra = (found - both) / labelled
    assert missed.mean() < 0.03 and extra.mean() < 0.03, (missed.mean(), extra.mean())
    assert np.percentile(missed + extra, 95) < 0.06


@pytest.mark.parametrize("adapt", [True, False], ids=["adapted", "as-planned"])
def test_slip_is_tracked_where_the_tool_pose_is_off_and_adaptation_inserts_cleanly(adapt, tmp_path):
    with make_world() as world:
        run = Run(world)
        run.move((0.47, 0.33, 1.10))
        # The object slides 12 mm along the face and turns 6° in the cup: beyond what the plan
        # ignores, within what the pipeline's thresholds correct (AdaptationThresholds()).
        world.disturb_held_object(pose(rot_z(np.radians(6.0)), [0.012, 0.0, 0.0]))
        for position, yaw, tilt in TOUR[1:4]:
            run.move(position, yaw, tilt)
        tracked, fk = run.errors[-1], run.fk_errors[-1]
        assert tracked[0] < 0.005 and np.degrees(tracked[1]) < 3.0, tracked
        assert fk[0] > 0.010 and fk[0] > 3 * tracked[0], fk

        # Before the placement: the object's target is upright over the opening, as picked.
        opening = world.opening.T_world_opening
        T_goal_true = pose(np.eye(3), opening[:3, 3] + [0.0, 0.0, HALF_HEIGHT + 0.02])
        T_goal = T_goal_true @ run.T_true_model  # in the model's frame
        decision = adapt_to_tracking(
            world.tool_pose("left"), run.T_tool_object_planned, run.tracker.results[-1]
        )
        assert decision.kind == "correct", decision
        planned_tool = T_goal @ np.linalg.inv(run.T_tool_object_planned)
        adapted_tool = decision.tool_target(T_goal)
        # The corrected target puts the true object within 5 mm of its goal; the plan's does not.
        T_tool_true = np.linalg.inv(world.tool_pose("left")) @ world.judge.object_pose()
        assert pose_error(adapted_tool @ T_tool_true, T_goal_true)[0] < 0.005
        assert pose_error(planned_tool @ T_tool_true, T_goal_true)[0] > 0.010

        # The robot's own model re-solves the arm configuration for the corrected target.
        robot = cplace.RobotModel.from_urdf(str(resolved_urdf_path(tmp_path)))
        q_adapted = corrected_configuration(
            robot, "left", decision, T_goal, world.joint_positions("left")
        )
        assert q_adapted is not None
        np.testing.assert_allclose(robot.tip_pose("left", q_adapted), adapted_tool, atol=1e-3)

        def insert(tool_target, q):
            world.move_to("left", q)
            world.judge.reset_insertion()
            down = tool_target.copy()
            down[2, 3] -= 0.20  # straight down into the 26 cm deep receptacle
            world.execute("left", world.cartesian_path("left", down, step=0.005))
            world.suction(False)
            world.step(240)
            return world.judge.judge_placement()

        if adapt:
            outcome = insert(adapted_tool, q_adapted).outcome
        else:
            outcome = insert(planned_tool, world.solve_ik("left", planned_tool)).outcome
        # Adapted, the box goes straight in; as planned, it meets the rim.
        assert (outcome == "success") == adapt, outcome
