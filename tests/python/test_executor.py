"""Execution on the simulated robot with its own sensing: corner stops of joint paths, the guarded
descent that ends at a contact felt by the wrist force/torque sensor, the pressed vacuum seal."""

import itertools
from contextlib import contextmanager
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
from test_sim_grippers import DOWN, pose, rot_z, upright

import cplace
from cplace.config import from_dict
from cplace.pipeline import ExecutionConfig, PipelineConfig, ProposedPipeline
from cplace.pipeline.adaptation import AdaptationDecision, pose_error
from cplace.pipeline.executor import (
    NO_SEAL,
    ContactDetector,
    Executor,
    Held,
    Step,
    data_sheet,
    handoff_touch,
    joint_states,
    straight_line,
)
from cplace.sim import SENSOR_PRESETS, SimulatedRobot, World, WorldConfig
from cplace.sim.motion import _runs_between_corners


def test_paths_are_cut_at_sharp_corners_only():
    square = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 2]], dtype=float)
    assert _runs_between_corners(square, 10.0) == [slice(0, 3), slice(2, 5), slice(4, 6)]
    gentle = np.array([[0, 0], [1, 0], [2, 0.05], [3, 0.1]], dtype=float)
    assert _runs_between_corners(gentle, 10.0) == [slice(0, 4)]
    repeated = np.array([[0, 0], [0, 0], [1, 0], [1, 0], [1, 1]], dtype=float)
    assert _runs_between_corners(repeated, 10.0) == [slice(0, 4), slice(3, 5)]


@contextmanager
def box_in_the_cup(scene=None, **mount):
    """The left arm holding the cracker box 10 cm above the table by the top face; the camera's
    view of the box on the table before the pick in `world.first_view`. `scene`: SceneConfig
    fields to change; `mount`: the camera's position and target instead of the front-48
    mount's."""
    # From the front-48 mount at 320 x 240 the held box shows its side; the 80 x 60 default of
    # these tests would show it as a few pixels beside the cup.
    camera = {**SENSOR_PRESETS["front-48"], "width": 320, "height": 240, **mount}
    camera["noise"] = {"enabled": False}
    with World(upright("cracker_box", [0.47, 0.33], scene=scene, camera=camera)) as world:
        robot = SimulatedRobot(world)
        kinematics = cplace.RobotModel.from_urdf(robot.urdf_path())
        world.picked_from = world.judge.object_pose()
        world.first_view = world.capture(rgb=False)
        top = world.picked_from[:3, 3] + [0.0, 0.0, 0.105]
        world.move_to("left", world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.05]))))
        # The cup stops 1 cm short of the face: the seal needs the cup pressed on.
        world.approach = world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.010])))
        world.execute("left", world.approach)
        assert not robot.suction(True)
        path = straight_line(kinematics, "left", robot.joint_positions("left"), 0.016)
        robot.execute("left", path, guard=lambda: robot.vacuum_holding, speed_scale=0.05)
        assert robot.vacuum_holding
        world.lift = world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.10])))
        world.execute("left", world.lift)
        yield world, robot, kinematics


@pytest.fixture
def holding():
    with box_in_the_cup() as held:
        yield held


def model_in_the_cup(world):
    """The model from a view with the object in the cup: the simulator's labels give its mask
    here (the test's set-up); the executor segments its own frames without them."""
    frame = world.capture(rgb=False)
    return cplace.ObjectModel.from_view(
        frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera, world.table_height
    )


def model_from_the_table(world):
    """The model from the first view (the box on the table, its mask the simulator's: the test's
    set-up), moved to where the box is now."""
    frame = world.first_view
    model = cplace.ObjectModel.from_view(
        frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera, world.table_height
    )
    moved = world.judge.object_pose() @ np.linalg.inv(world.picked_from)
    model.T_world_object = moved @ model.T_world_object
    return model


def test_a_guarded_descent_stops_at_the_contact_with_the_table(holding):
    world, robot, kinematics = holding
    bottom_before = world.judge.object_pose()[2, 3] - 0.105
    assert bottom_before > world.table_height + 0.08
    # Straight down 15 cm: 5 cm further than the table allows.
    path = straight_line(kinematics, "left", robot.joint_positions("left"), 0.15)
    contact = ContactDetector(robot, "left", threshold=5.0)
    result = robot.execute("left", path, guard=contact, speed_scale=0.05)
    assert result.stopped and contact.sensed
    bottom = world.judge.object_pose()[2, 3] - 0.105
    assert abs(bottom - world.table_height) < 0.01
    assert robot.vacuum_holding
    assert not [v for v in world.judge.violations if v.kind == "robot_environment"]


def test_moving_without_contact_is_not_a_contact(holding):
    _, robot, kinematics = holding
    path = straight_line(kinematics, "left", robot.joint_positions("left"), 0.05)
    contact = ContactDetector(robot, "left", threshold=5.0)
    result = robot.execute("left", path, guard=contact, speed_scale=0.05)
    assert not result.stopped and not contact.sensed
    with pytest.raises(ValueError, match="speed_scale"):
        robot.execute("left", path, speed_scale=0.0)


def test_the_wrist_weighs_the_held_object_and_a_heavy_load_is_carried_slowly(holding):
    world, robot, kinematics = holding
    config = ExecutionConfig()
    executor = Executor(robot, kinematics, None, config)
    executor.held = Held("left", None, np.eye(4))
    assert executor.object_load() is None  # nothing weighed yet
    assert executor._weigh("left", "lift")
    weight = world.judge.object_shape.mass * 9.81  # the cracker box, about 4 N
    assert executor.held.load == pytest.approx(weight, rel=0.05)
    assert executor.object_load().mass == pytest.approx(weight / 9.81, rel=0.05)
    assert not executor._weigh("left", "transfer")  # weighed: only viewpoints add readings
    assert not executor.heavy() and executor._carry_scale("left", True) is None
    heavy = Executor(robot, kinematics, None, ExecutionConfig(heavy_load=0.5 * weight))
    heavy.held = Held("left", None, np.eye(4), load=executor.held.load)
    assert heavy.heavy()
    assert heavy._carry_scale("left", True) == config.heavy_carry_speed
    assert heavy._carry_scale("left", False) is None  # moves without the object: full speed


def test_a_tracked_slip_is_replanned_and_fits_that_disagree_leave_the_grippers_word(holding):
    world, robot, kinematics = holding
    model = model_in_the_cup(world)
    executor = Executor(robot, kinematics, model, ExecutionConfig())
    slip = np.eye(4)
    slip[:3, 3] = [0.025, 0.0, 0.0]  # the plan expects the object 2.5 cm from where it is
    T_tool_object = np.linalg.inv(executor.tool_pose("left")) @ model.T_world_object
    executor.held = Held("left", None, T_tool_object)
    executor._start_tracking()  # the tracker starts at the true pose
    executor.held.T_tool_object = T_tool_object @ slip
    decision = executor.check_pose("insert")
    # The tracker finds the object where it is, 2.5 cm off the expectation, in frames that agree:
    # beyond a correction, whatever the sealed cup predicts.
    assert decision.kind == "replan"
    assert decision.translation_error == pytest.approx(0.025, abs=0.005)
    assert not executor.log.decisions[-1]["doubted"]
    assert executor.log.decisions[-1]["fits"] >= 2 and not executor.log.decisions[-1]["predicted"]

    # Fits that jump by 2 cm from frame to frame with the arm still are the tracker's error:
    # the gripper, which reports a hold, keeps its word.
    tracker = executor.held.tracker
    real = tracker.track
    jumps = iter(range(100))

    def jumping(frame, T_world_tool, segment, robot_points=None):
        result = real(frame, T_world_tool, segment, robot_points)
        return shifted(tracker, result, [0.02 * (next(jumps) % 2), 0.0, 0.0])

    tracker.track = jumping
    decision = executor.check_pose("insert")
    assert decision.kind == "keep" and executor.log.decisions[-1]["predicted"]
    # The hand's word stands only while its pads are as far apart as when they closed on the
    # object (the grasp is relabelled as the hand's to test the rule; nothing is handed over):
    # the same disagreeing fits are kept while the width is as made, and a tracking failure
    # when the pads moved by a centimetre (the object turned or slid between them).
    width = robot.finger_width()
    executor.held = replace(executor.held, arm="right", width=width)
    assert executor._gripper_holds()
    decision = executor.check_pose("insert")
    assert decision.kind == "keep" and executor.log.decisions[-1]["predicted"]
    executor.held = replace(executor.held, width=width - 0.01)
    assert executor._gripper_holds()
    assert executor.check_pose("insert").kind == "tracking_failure"


def shifted(tracker, result, offset):
    """The tracking `result` with its pose moved by `offset` (metres, world), in its place in the
    tracker's record."""
    T = np.array(result.T_world_object)
    T[:3, 3] += offset
    fake = SimpleNamespace(
        T_world_object=T, fitness=result.fitness, lost=result.lost,
        segment_points=result.segment_points,
    )  # fmt: skip
    tracker.results[-1] = fake
    return fake


def wrong_until_reset(tracker, offset):
    """Makes `tracker` fit every frame `offset` (metres, world) off the truth, consistently, until
    it is reset: a fit caught in a wrong minimum."""
    real_track, real_reset = tracker.track, tracker.reset
    wrong = [True]

    def track(frame, T_world_tool, segment, robot_points=None):
        result = real_track(frame, T_world_tool, segment, robot_points)
        return shifted(tracker, result, offset) if wrong[0] else result

    def reset(T_world_object, T_world_tool):
        wrong[0] = False
        real_reset(T_world_object, T_world_tool)

    tracker.track, tracker.reset = track, reset


@pytest.mark.parametrize("max_shift", [0.03, 1.0])
def test_fits_that_move_the_gripped_point_off_the_sealed_cup_are_fitted_again(holding, max_shift):
    """Fits that agree with one another but put the box 6 cm off the sealed cup (its gripped
    point with it) are a wrong fit: the tracker starts over from the cup's word and fits fresh
    frames, which find the box in the cup. Allowed a shift of a metre, the same fits are
    believed and re-planned on."""
    world, robot, kinematics = holding
    model = model_in_the_cup(world)
    executor = Executor(robot, kinematics, model, ExecutionConfig(max_grip_point_shift=max_shift))
    executor.held = Held(
        "left", None, np.linalg.inv(executor.tool_pose("left")) @ model.T_world_object
    )
    executor._start_tracking()
    wrong_until_reset(executor.held.tracker, np.array([0.0, 0.06, 0.0]))
    decision = executor.check_pose("insert")
    entry = executor.log.decisions[-1]
    if max_shift < 0.06:
        assert entry["doubted"] and not entry["predicted"] and entry["fits"] >= 2
        assert decision.kind == "keep"
        assert decision.translation_error < 0.004
    else:
        assert not entry["doubted"]
        assert decision.kind == "replan"
        assert decision.translation_error == pytest.approx(0.06, abs=0.005)


@pytest.mark.parametrize("slip", [False, True], ids=["held", "slipped"])
def test_a_streamed_update_is_not_written_at_a_stale_prediction(holding, slip):
    """A frame of the carry that shows the object turned far enough grows the model at the
    sealed cup's prediction, unless the prediction is stale: after a 12 mm, 6 degree slip in the
    cup, the tracker's fit explains the frame's segment clearly better than the prediction does
    (Tracker.evaluate), and the model is left as it was (written at the stale prediction, S
    would be smeared by the slip)."""
    world, robot, kinematics = holding
    model = model_in_the_cup(world)
    executor = Executor(robot, kinematics, model, ExecutionConfig())
    executor.held = Held(
        "left", None, np.linalg.inv(executor.tool_pose("left")) @ model.T_world_object
    )
    # The judge's knowledge, to check the fit only: the model's frame in the true object's.
    T_true_model = np.linalg.inv(world.judge.object_pose()) @ model.T_world_object
    executor._start_tracking()
    if slip:
        world.disturb_held_object(pose(rot_z(np.radians(6.0)), [0.012, 0.0, 0.0]))
    for _ in range(5):
        robot.wait(1.0 / 24.0)
        executor._track(robot.capture(), update=False)
    fit = executor.held.tracker.results[-1]
    assert not fit.lost
    predicted = executor.tool_pose("left") @ executor.held.T_tool_object
    if slip:  # the fit, not the cup, is right
        T_true = world.judge.object_pose() @ T_true_model
        assert pose_error(fit.T_world_object, T_true)[0] < 0.5 * pose_error(predicted, T_true)[0]
    executor._last_update_pose = predicted @ pose(rot_z(np.radians(90.0)), [0.0, 0.0, 0.0])
    before = (model.num_observed, model.num_unobserved)
    executor._track(robot.capture())
    assert executor.log.model_updates == (0 if slip else 1)
    assert executor.log.stale_predictions == (1 if slip else 0)
    if slip:
        assert (model.num_observed, model.num_unobserved) == before


def test_an_object_hidden_at_the_check_is_where_the_sealed_cup_says(holding):
    """Tracked well while the camera saw it, then hidden (no frame since shows it: the arm over a
    small object hides it from the camera), the box is where the cup holds it:
    the plan stands on the gripper's word. Hidden, with the seal gone, it is a tracking
    failure."""
    world, robot, kinematics = holding
    model = model_in_the_cup(world)
    executor = Executor(robot, kinematics, model, ExecutionConfig())
    executor.held = Held(
        "left", None, np.linalg.inv(executor.tool_pose("left")) @ model.T_world_object
    )
    executor._start_tracking()
    for _ in range(3):
        executor._track(robot.capture())
    assert not executor.held.tracker.results[-1].lost
    capture = robot.capture

    def nothing_seen(*args, **kwargs):  # no return in any pixel
        frame = capture(*args, **kwargs)
        return replace(frame, depth=np.zeros_like(frame.depth))

    robot.capture = nothing_seen
    # Hidden for longer than the track's window (the sphere for 3 s of its carry).
    for _ in range(executor.config.track_window_frames + 1):
        executor._track(robot.capture())
    decision = executor.check_pose("insert")
    entry = executor.log.decisions[-1]
    assert decision.kind == "keep" and entry["hidden"] and entry["predicted"]
    assert entry["fits"] == 0
    # Hidden from the grasp on (no frame ever showed it in the cup): the same.
    executor._start_tracking()
    for _ in range(3):
        executor._track(robot.capture())
    decision = executor.check_pose("insert")
    entry = executor.log.decisions[-1]
    assert decision.kind == "keep" and entry["hidden"] and entry["predicted"]
    robot.suction(False)
    decision = executor.check_pose("insert")
    assert decision.kind == "tracking_failure" and executor.log.decisions[-1]["hidden"]


def test_the_shape_displacement_ignores_turns_a_symmetric_shape_cannot_show():
    from cplace.pipeline import shape_displacement

    rng = np.random.default_rng(0)
    # A can: points on a cylinder of radius 3.3 cm and height 25 cm about the object's z.
    angle, z = rng.uniform(0, 2 * np.pi, 4000), rng.uniform(-0.125, 0.125, 4000)
    can = np.column_stack((0.033 * np.cos(angle), 0.033 * np.sin(angle), z))
    turned = pose(np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), [0, 0, 0])
    assert shape_displacement(np.eye(4), turned, can) < 0.004  # 90 degrees about its axis
    moved = pose(np.eye(3), [0.012, 0.0, 0.0])
    assert shape_displacement(np.eye(4), moved, can) == pytest.approx(0.012, abs=0.002)
    c, s = np.cos(np.radians(10)), np.sin(np.radians(10))
    tipped = pose(np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]), [0, 0, 0])
    assert shape_displacement(np.eye(4), tipped, can) > 0.008  # off its axis: the ends move
    with pytest.raises(ValueError, match="points"):
        shape_displacement(np.eye(4), moved, np.zeros((0, 3)))


def test_a_path_is_checked_at_the_states_the_arm_passes_between_its_waypoints():
    path = np.array([[0.0, 0.0], [0.3, -0.1], [0.3, -0.1], [0.0, 0.02]])
    states = joint_states(path, 0.05)
    # Every waypoint, in order, and between them steps of at most 0.05 rad on their segments.
    assert [i for i, q in enumerate(states) if any(np.allclose(q, w) for w in path)] == [
        0, 6, 7, 13
    ]  # fmt: skip
    assert np.max(np.abs(np.diff(states, axis=0))) <= 0.05 + 1e-12
    for a, b in itertools.pairwise(states[:7]):
        assert np.allclose(np.cross(np.r_[b - a, 0], np.r_[path[1] - path[0], 0]), 0)
    assert len(joint_states(path[:1], 0.05)) == 1


def test_after_the_lift_the_tool_turns_weighs_and_turns_back_to_locate_the_centre_of_mass(
    holding,
):
    """The cracker box on the cup, 10 cm over the table: the reading after the lift-off gives
    the line along gravity through its centre of mass, not the point (its height on the line is
    the model's centroid's). After the lift the tool turns, the wrist weighs again and the tool
    turns back: the two readings put the centre within 1 cm of the truth, the arm is back where
    it was and the seal holds. With the turn off, or for a load that is not heavy, the line
    only. (The box counts as heavy here; the model is the first view's: the turn is checked
    with it carried, as the pipeline's.)"""
    world, robot, kinematics = holding
    model = model_from_the_table(world)
    T_tool_object = np.linalg.inv(kinematics.tip_pose("left", robot.joint_positions("left")))
    T_tool_object = T_tool_object @ model.T_world_object
    planner = cplace.ManipulationPlanner(
        kinematics,
        robot.environment(),
        cplace.PlannerParams(roadmap_nodes=20),
        robot.environment(with_opening=False),
    )
    heavy = 2.0  # newtons: the box weighs about 4
    for config in (ExecutionConfig(weigh_tilt_deg=0.0, heavy_load=heavy), ExecutionConfig()):
        off = Executor(robot, kinematics, model, config)
        off.held, off.planner = Held("left", None, T_tool_object), planner
        assert off._weigh("left", "lift_off") and not off._weigh("left", "lift")
        assert [w["located"] for w in off.log.weighings] == [False]

    executor = Executor(robot, kinematics, model, ExecutionConfig(heavy_load=heavy))
    executor.held, executor.planner = Held("left", None, T_tool_object), planner
    q0 = robot.joint_positions("left")
    assert executor._weigh("left", "lift_off")
    assert executor._weigh("left", "lift")
    first, turned = executor.log.weighings
    assert not first["located"] and turned["located"] and turned["tilt"]
    T_world_object = executor.tool_pose("left") @ T_tool_object
    com = T_world_object[:3, :3] @ executor.object_load().center_of_mass + T_world_object[:3, 3]
    assert np.linalg.norm(com - world.scene.object_inertial_pose()[:3, 3]) < 0.01
    assert np.max(np.abs(robot.joint_positions("left") - q0)) < 0.01
    assert robot.vacuum_holding and world.vacuum_drops == 0
    assert not executor._weigh("left", "lift")  # located: the lift adds nothing more


def test_the_rest_of_a_plan_is_checked_against_the_seal_with_the_weighed_load(holding):
    """The box weighed after the lift; a carry that turns the cup's axis sideways would overload
    a seal of a third of the default's pull-off (the box's weight as shear, its centre 10 cm off
    the cup as a moment), while one that keeps the axis down would not."""
    world, robot, kinematics = holding
    # One reading gives the line through the centre of mass; the model's centroid the point.
    model = model_in_the_cup(world)
    executor = Executor(robot, kinematics, model, ExecutionConfig())
    executor.planner = SimpleNamespace(params=cplace.PlannerParams(seal={"holding_force": 10.0}))
    T_tool_object = np.linalg.inv(executor.tool_pose("left")) @ model.T_world_object
    executor.held = Held("left", None, T_tool_object)
    executor._weigh("left", "lift")
    q = robot.joint_positions("left")
    p = executor.tool_pose("left")[:3, 3]
    c, s = np.cos(np.pi / 2), np.sin(np.pi / 2)
    sideways = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]) @ DOWN
    q_side = world.solve_ik("left", pose(sideways, p))
    q_down = world.solve_ik("left", pose(DOWN, p + np.array([0.0, 0.1, 0.0])))
    plan = SimpleNamespace(T_right_tool_object=np.eye(4))

    def carry(q_to):
        return [Step("move", "left", "transfer", np.array([q, q_to]), True)]

    assert "seal would be overloaded" in executor.overload(carry(q_side), plan)
    assert executor.overload(carry(q_down), plan) == ""
    # Statically, the sideways carry uses 0.9 of that seal (no safety factor), the one down 0.4:
    # the first goes slowly (past `slow_carry_load`, 0.5), the second at the robot's speed.
    c = executor.config
    assert (
        c.min_carry_speed
        <= executor._carry_scale("left", True, carry(q_side)[0].path)
        < (c.heavy_carry_speed)
    )
    assert executor._carry_scale("left", True, carry(q_down)[0].path) is None
    # The less margin the static load leaves, the slower: the speed (and with it the arm's
    # accelerations, which load the seal on top) in proportion to the margin, down to a floor.
    shares, scales, params = [], [], executor.planner.params
    for force in (18.0, 14.0, 12.0, 10.5):
        executor.planner.params = cplace.PlannerParams(seal={"holding_force": force})
        path = carry(q_side)[0].path
        capacity = data_sheet(executor.planner.params.seal)
        shares.append(
            executor.path_utilization("left", path, T_tool_object, executor.object_load(), capacity)
        )
        scales.append(executor._carry_scale("left", True, path))
    assert shares == sorted(shares) and c.slow_carry_load < shares[0] and shares[-1] < 1.0
    assert scales == sorted(scales, reverse=True) and scales[0] <= c.heavy_carry_speed
    margins = [(1.0 - s) / (1.0 - c.slow_carry_load) for s in shares]
    for share, margin, scale in zip(shares, margins, scales, strict=True):
        assert scale == pytest.approx(max(c.min_carry_speed, c.heavy_carry_speed * margin)), share
    executor.planner.params = params
    # Without the object the same carry is no load; with the check off, nothing is weighed.
    assert (
        executor.overload([Step("move", "left", "transfer", np.array([q, q_side]), False)], plan)
        == ""
    )
    off = Executor(robot, kinematics, model, ExecutionConfig(weigh_load=False))
    off.held, off.planner = executor.held, executor.planner
    off._weigh("left", "lift")
    assert off.object_load() is None and off.overload(carry(q_side), plan) == ""


def test_a_load_is_set_down_where_it_was_picked(holding):
    """The lift-off and the approach reversed: the box stands where it stood, the cup off it and
    back at the pre-grasp pose."""
    world, robot, kinematics = holding
    model = model_in_the_cup(world)
    executor = Executor(robot, kinematics, model, ExecutionConfig())
    executor.held = Held(
        "left", None, np.linalg.inv(executor.tool_pose("left")) @ model.T_world_object
    )
    plan = SimpleNamespace(
        actions=[
            SimpleNamespace(type="move", label="approach", path=world.approach),
            SimpleNamespace(type="move", label="lift_off", path=world.lift),
        ]
    )
    assert executor.set_down(plan, 2)
    assert not robot.vacuum_holding and executor.held is None and executor.log.set_downs == 1
    T = world.judge.object_pose()
    assert T[2, 3] == pytest.approx(world.picked_from[2, 3], abs=0.004)
    assert np.linalg.norm(T[:2, 3] - world.picked_from[:2, 3]) < 0.01
    assert T[2, 2] > 0.999  # upright
    pregrasp = kinematics.tip_pose("left", world.approach[0])[:3, 3]
    assert np.linalg.norm(executor.tool_pose("left")[:3, 3] - pregrasp) < 0.01
    assert not executor.set_down(plan, 2)  # nothing held any more


@pytest.mark.parametrize("offset", [0.0, 0.085])
def test_the_wrist_stops_a_lift_the_seal_would_not_bear_and_sets_the_object_down(offset):
    """A 1.2 kg box lying on its widest face, held by the cup at the centre of its top face or
    8.5 cm from it: at the centre the lift goes through; off centre the weight's moment would
    break the seal once the far end leaves the table, and the wrist's guard stops the lift
    before, sets the box back down where it lay and takes the cup back to the pre-grasp pose."""
    config = from_dict(
        WorldConfig,
        {
            "object": {"name": "cracker_box", "mass": 1.2},
            "scene": {"resting_face_normal": [-1, 0, 0], "initial_yaw_deg": 90.0,
                      "initial_xy": [0.45, 0.30]},
            "camera": {"width": 80, "height": 60, "noise": {"enabled": False}},
        },
    )  # fmt: skip
    with World(config) as world:
        robot = SimulatedRobot(world)
        kinematics = cplace.RobotModel.from_urdf(robot.urdf_path())
        T0 = world.judge.object_pose()
        top = T0[:3, 3] + np.array([0.0, 0.0, 0.03]) + offset * T0[:3, 2]
        world.move_to("left", world.solve_ik("left", pose(DOWN, top + np.array([0, 0, 0.05]))))
        approach = world.cartesian_path("left", pose(DOWN, top + np.array([0, 0, 0.01])))
        world.execute("left", approach)
        robot.suction(True)
        press = straight_line(kinematics, "left", robot.joint_positions("left"), 0.016)
        robot.execute("left", press, guard=lambda: robot.vacuum_holding, speed_scale=0.05)
        assert robot.vacuum_holding
        tool = kinematics.tip_pose("left", robot.joint_positions("left"))
        lift_off = world.cartesian_path("left", tool @ pose(np.eye(3), [0, 0, -0.01]))
        lift = world.cartesian_path("left", tool @ pose(np.eye(3), [0, 0, -0.10]), step=0.005)
        # The robot's belief: the box 3 cm below the cup it pressed on, as its own tool pose
        # says (the guard needs none of it: it reads the wrist); the judge's pose only judges.
        T_belief = tool @ pose(np.eye(3), [0.0, 0.0, 0.03])
        model = SimpleNamespace(T_world_object=T_belief, num_conservative=0)
        executor = Executor(robot, kinematics, model, ExecutionConfig())
        executor.planner = SimpleNamespace(params=cplace.PlannerParams())
        grasp = SimpleNamespace(score=-offset)
        executor.held = Held("left", grasp, np.linalg.inv(tool) @ T_belief)
        executor.picked_from = T_belief
        plan = SimpleNamespace(
            mode="place",
            actions=[
                SimpleNamespace(type="move", arm="left", label=label, path=path,
                                carrying=label != "approach", grasp=None)
                for label, path in (("approach", approach), ("lift_off", lift_off),
                                    ("lift", lift))
            ],
        )  # fmt: skip
        report = executor.run(plan, start=1)
        assert world.vacuum.drops == 0  # the seal never broke
        if offset == 0.0:
            assert report.status == "done" and robot.vacuum_holding
            assert not executor.log.lift_guards
            return
        assert report.status == "pick_failure" and report.set_down, report
        assert "would not bear" in report.detail
        (guarded,) = executor.log.lift_guards
        assert guarded["utilization"] > ExecutionConfig().lift_guard
        assert not robot.vacuum_holding and executor.held is None
        T = world.judge.object_pose()
        assert np.linalg.norm(T[:3, 3] - T0[:3, 3]) < 0.01
        np.testing.assert_allclose(model.T_world_object, T_belief)  # believed back where picked
        assert abs(T[:3, 0] @ T0[:3, 0]) > 0.999  # still on the same face
        pregrasp = kinematics.tip_pose("left", approach[0])[:3, 3]
        assert np.linalg.norm(executor.tool_pose("left")[:3, 3] - pregrasp) < 0.01


# The hand's tool z along world +y (towards the held box), its fingers closing along world z.
TOWARDS_Y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def test_a_handoff_approach_that_meets_the_object_stops_and_goes_back_before_the_seal_breaks(
    holding,
):
    world, robot, kinematics = holding
    executor = Executor(robot, kinematics, None, ExecutionConfig())
    executor.held = Held("left", None, np.eye(4))
    centre = world.judge.object_pose()[:3, 3]
    # The hand 20 cm in front of the box, then a straight approach to 2 cm short of its centre:
    # the box is 6 cm thick or more, so the fingertips run into its face.
    world.move_to("right", world.solve_ik("right", pose(TOWARDS_Y, centre - [0, 0.20, 0])))
    start = robot.joint_positions("right")
    into = world.cartesian_path("right", pose(TOWARDS_Y, centre - [0, 0.02, 0]))
    before = world.judge.object_pose()
    assert executor._handoff_approach(SimpleNamespace(label="approach", arm="right"))
    assert not executor._handoff_approach(SimpleNamespace(label="approach", arm="left"))
    assert executor._approach_guarded("right", into, False)
    # The cup kept the box, which hardly moved, and the hand is back where the approach began.
    assert robot.vacuum_holding
    after = world.judge.object_pose()
    assert np.linalg.norm(after[:3, 3] - before[:3, 3]) < 0.01
    assert np.allclose(robot.joint_positions("right"), start, atol=0.01)
    # An approach that stops 5 cm short of any face gets there, feeling nothing.
    short = world.cartesian_path("right", pose(TOWARDS_Y, centre - [0, 0.15, 0]))
    assert not executor._approach_guarded("right", short, False)
    assert np.allclose(robot.joint_positions("right"), short[-1], atol=0.01)
    assert robot.vacuum_holding


def test_the_hand_touches_a_held_object_no_harder_than_the_seal_bears():
    # At a handoff the first pad to meet the object pushes it with both fingers' squeeze t (per
    # finger) along the hand's closing axis. The cup's axis z, the hand 5 cm along it with its
    # closing axis y: the push 2t across the cup (shear) and 0.05 * 2t about its x (moment).
    # A seal of 10 N (shear coefficient 0.8) and 1 N m: 2t / 8 + 0.1 t <= 0.97, t <= 2.771 N.
    seal = cplace.SealCapacity(holding_force=10.0, moment_capacity=1.0, safety_factor=1.0)
    hand = np.eye(4)
    hand[:3, 3] = (0.0, 0.0, 0.05)
    unloaded = cplace.GraspLoad(np.zeros(3), np.zeros(3))
    touch, before = handoff_touch(unloaded, np.eye(4), hand, seal, 0.97, 4.0, 1.0)
    assert touch == pytest.approx(0.97 / 0.35, abs=1e-6) and before == 0.0
    # The default cup (30 N): 2t / 24 + 0.1 t <= 0.97 holds at 4 N.
    default = cplace.SealCapacity(safety_factor=1.0)
    assert handoff_touch(unloaded, np.eye(4), hand, default, 0.97, 4.0, 1.0)[0] == 4.0
    # A load already on the seal leaves less: 3 N of shear along the push takes 3 / 8 of it
    # (the push against it relieves; the other direction counts): (3 + 2t) / 8 + 0.1 t <= 0.97.
    sheared = cplace.GraspLoad(np.array([0.0, 3.0, 0.0]), np.zeros(3))
    touch, before = handoff_touch(sheared, np.eye(4), hand, seal, 0.97, 4.0, 1.0)
    assert before == pytest.approx(3 / 8) and touch == pytest.approx((0.97 - 3 / 8) / 0.35)
    # A seal the load nearly overloads gets the least touch, not none.
    full = cplace.GraspLoad(np.array([0.0, 7.5, 0.0]), np.zeros(3))
    assert handoff_touch(full, np.eye(4), hand, seal, 0.97, 4.0, 1.0)[0] == 1.0
    with pytest.raises(ValueError, match="min_handoff_contact_force"):
        ExecutionConfig(min_handoff_contact_force=5.0).validate()


def model_turned_in_the_cup(world, kinematics):
    """The first view's model (see model_from_the_table), grown with three views of the held box
    turned about the cup's axis by a quarter each (the masks the simulator's: the test's
    set-up): S | U close about the box. Returns the model and the grasp T_tool_object."""
    model = model_from_the_table(world)
    T_tool = kinematics.tip_pose("left", world.robot.joint_positions("left"))
    grasp = np.linalg.inv(T_tool) @ model.T_world_object
    for turn in (0.5 * np.pi, np.pi, 1.5 * np.pi):
        world.move_to("left", world.solve_ik("left", pose(rot_z(turn) @ DOWN, T_tool[:3, 3])))
        frame = world.capture(rgb=False)
        T = kinematics.tip_pose("left", world.robot.joint_positions("left")) @ grasp
        model.update(
            frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera, T,
            occluder_mask=frame.robot_mask,
        )  # fmt: skip
    return model, grasp


@pytest.mark.parametrize("retry", [True, False])
def test_a_corrected_insertion_that_meets_the_rim_backs_out_and_goes_by_the_grippers_grasp(retry):
    """The box held over the opening, its long side along the opening's (1.5 cm to spare a side:
    the model's S | U, larger than the box by a few millimetres, fits with less than 1 cm),
    is lowered 12 cm into it. Before that, a wrong fit (a stand-in for the tracker's, which this
    set-up has not) puts the box 2.5 cm to the side of where it is, and the correction moves it
    by that much: the box meets the rim. The wrist feels it and the tool lets go of the contact
    at once (the seal holds); then it backs out and inserts again by the gripper's grasp, which
    goes in. Released at the contact instead (`retry_insertion` off), the box stays out."""
    with box_in_the_cup(scene={"opening_tolerance": 0.03}) as (world, robot, kinematics):
        model, grasp = model_turned_in_the_cup(world, kinematics)
        config = ExecutionConfig(retry_insertion=retry)
        executor = Executor(robot, kinematics, model, config)
        executor.planner = cplace.ManipulationPlanner(
            kinematics,
            robot.environment(),
            cplace.PlannerParams(roadmap_nodes=20),
            robot.environment(with_opening=False),
        )
        T_tool_box = np.linalg.inv(executor.tool_pose("left")) @ world.judge.object_pose()
        centre = world.scene.opening.T_world_opening[:3, 3]

        def tool_at(height):  # the box over the opening's centre, its bottom this high
            T_box = pose(rot_z(-0.5 * np.pi), centre + np.array([0, 0, 0.105 + height]))
            return T_box @ np.linalg.inv(T_tool_box)

        world.move_to("left", world.solve_ik("left", tool_at(0.10)))
        world.execute("left", world.cartesian_path("left", tool_at(0.03)))
        executor.held = Held("left", None, grasp)
        model.T_world_object = executor.tool_pose("left") @ grasp
        down = straight_line(kinematics, "left", robot.joint_positions("left"), 0.12)
        up = straight_line(kinematics, "left", down[-1], -0.06)
        plan = SimpleNamespace(
            mode="place",
            actions=[
                Step("insert", "left", "insert", down, True),
                Step("detach", "left", "release", np.zeros((0, 7)), False),
                Step("move", "left", "retreat", up, False),
            ],
        )
        aside = executor.tool_pose("left")[:3, :3].T @ [0.0, 0.025, 0.0]
        wrong = grasp.copy()
        wrong[:3, 3] += aside

        def wrong_fit(where):
            executor.log.decisions.append({"before": where, "kind": "correct"})
            return AdaptationDecision("correct", 0.025, 0.0, wrong)

        executor.check_pose = wrong_fit
        report = executor.run(plan)
        assert report.status == "done"
        assert [d["applied"] for d in executor.log.decisions] == [True]
        judgement = world.judge.judge_placement()
        first = judgement.contacts[0]
        assert (first.boundary, first.phase) == ("rim", "lowering")
        assert not judgement.violations
        if retry:
            [made] = executor.log.insertion_retries
            # Met 2.5 cm into the insertion (its bottom was 3 cm above the table), made again.
            assert made["met_at_m"] == pytest.approx(0.03, abs=0.008)
            assert made["applied"] and not made["contact_again"] and not report.insertion_contact
            assert judgement.inside and judgement.outcome == "marginal_success"
        else:
            assert not executor.log.insertion_retries and report.insertion_contact
            assert not judgement.inside and judgement.outcome == "placement_failure"


def test_a_cup_that_does_not_seal_goes_back_and_the_next_grasp_is_clear_of_its_patch():
    """The cup pressed on the cracker box's top edge, half of it over the side, does not seal:
    the executor says so with the object where it stood and the cup back at the pre-grasp pose,
    so that the task can be planned again; the pipeline's next grasps keep clear of that patch."""
    with World(upright("cracker_box", [0.47, 0.33])) as world:
        robot = SimulatedRobot(world)
        kinematics = cplace.RobotModel.from_urdf(robot.urdf_path())
        T0 = world.judge.object_pose()
        edge = T0[:3, 3] + np.array([0.03, 0.0, 0.105])  # the top face is 6 cm across x
        above = np.array([0.0, 0.0, 0.01])
        world.move_to("left", world.solve_ik("left", pose(DOWN, edge + 5 * above)))
        approach = world.cartesian_path("left", pose(DOWN, edge + above))
        pregrasp = robot.joint_positions("left")
        contact = np.array([0.03, 0.0, 0.105])  # object frame (the box's canonical one)
        grasp = cplace.Grasp("vacuum", np.linalg.inv(T0) @ pose(DOWN, edge), 0.0, 0.0, contact)
        executor = Executor(robot, kinematics, None, ExecutionConfig())
        plan = SimpleNamespace(
            mode="pick",
            actions=[
                Step("move", "left", "approach", np.vstack((pregrasp, approach)), False),
                Step("attach", "left", "attach", np.zeros((0, 7)), False, grasp),
            ],
        )
        report = executor.run(plan)
        assert report.status == "pick_failure" and report.detail == NO_SEAL and report.set_down
        assert executor.held is None and not robot.vacuum_holding
        [unsealed] = executor.log.unsealed
        assert np.allclose(unsealed["contact"], contact)
        assert np.allclose(robot.joint_positions("left"), pregrasp, atol=0.01)
        T = world.judge.object_pose()
        assert np.linalg.norm(T[:3, 3] - T0[:3, 3]) < 0.005 and T[2, 2] > 0.999
    # The pipeline's filter of the next grasps: a cup's diameter (3 cm) from the failed patch.
    pipeline = ProposedPipeline(PipelineConfig())
    run = SimpleNamespace(executor=executor)
    grasps = [
        cplace.Grasp("vacuum", np.eye(4), 0.0, 0.0, contact + offset)
        for offset in ([0, 0, 0], [-0.02, 0.02, 0], [0, 0.031, 0], [-0.03, -0.03, 0])
    ]
    kept = pipeline._clear_of_unsealed(run)(grasps)
    assert [g.contact.tolist() for g in kept] == [g.contact.tolist() for g in grasps[2:]]
