"""Executing a plan on the robot (Sec. V): the actions in order, the held object tracked on the
camera stream, the tracked pose checked against the plan's before the handoff and before the
insertion, and the insertion a guarded move that ends at a sensed contact.

Only the robot's own sensing is used: joint positions (forward kinematics of its own model), the
vacuum's and the hand's state, the wrist force/torque sensor and the camera, whose frames carry
no segmentation: every frame is segmented here (`FrameSegmenter`: the region of interest around
the held object, minus the robot's own body rendered at its measured joints and the known cell).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from .. import _core
from ..progress import log
from .adaptation import AdaptationDecision, adapt_to_tracking, pose_error, shape_displacement
from .config import ExecutionConfig
from .load import GRAVITY, MIN_MASS, WristLoadEstimator, rotation_about
from .segmentation import FrameSegmenter, Segment
from .tracking import InHandTracker

# The hand closed to below this width holds nothing, metres: closed on nothing, the pads stop
# 0.05 mm apart; at 4 mm a thin part of an irregular object, pressed by both pads at 42-53 N
# 1.7 mm apart (blob_020 of the development set), was taken for an empty hand.
FINGERS_EMPTY_WIDTH = 0.001
# The detail of the "replan" after a handoff's approach felt the object (_approach_guarded).
APPROACH_MET_OBJECT = "the hand's approach met the object"
NO_SEAL = "the vacuum did not seal"
# The hand's pads moved apart or together by more than this since they closed: the object turned
# or slid between them (the grasp is no longer as made), metres.
FIRM_WIDTH_CHANGE = 0.002
CORRECTION_STEP = 0.002  # the tool's step along a correction's straight lines, metres
FRAME_PERIOD = 0.05  # seconds between frames of the 20 Hz stream
MIN_VIEW_PIXELS = 100  # a frame that shows less of the object does not update the model


def straight_line(kinematics, arm: str, q0, distance: float, step: float = 0.002, direction=None):
    """Joint waypoints (without `q0`) moving the arm's tool `distance` metres along its own z axis,
    or along the world `direction`, orientation fixed (the core's `RobotModel.cartesian_path`);
    None when a step fails."""
    q = np.asarray(q0, dtype=np.float64)
    T0 = kinematics.tip_pose(arm, q)
    axis = T0[:3, 2] if direction is None else np.asarray(direction, dtype=np.float64)
    T_goal = T0.copy()
    T_goal[:3, 3] = T0[:3, 3] + axis / np.linalg.norm(axis) * distance
    path = kinematics.cartesian_path(arm, q, T_goal, step)
    return path[1:] if len(path) else None


def joint_states(path, max_step: float) -> np.ndarray:
    """The states a joint path passes through as the arm follows it (linearly in joint space
    between waypoints): its waypoints and, between them, states at most `max_step` radians apart
    in each joint (the planner's `Search::bears_along`)."""
    path = np.atleast_2d(np.asarray(path, dtype=np.float64))
    out = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = max(1, math.ceil(float(np.max(np.abs(b - a))) / max_step))
        out.append(a + np.outer(np.arange(1, n + 1) / n, b - a))
    return np.concatenate(out)


class ContactDetector:
    """A guard that senses contact with the wrist force/torque sensor during a slow straight
    move: the reading is averaged over the motion's first `ignore_time` seconds (the start-up
    transient of the arm's acceleration) as the baseline; contact is a force more than
    `threshold` newtons off the baseline on `samples` consecutive steps."""

    def __init__(self, robot, arm: str, threshold: float, ignore_time: float = 0.1, samples=3):
        self.robot, self.arm, self.threshold = robot, arm, float(threshold)
        self.ignore_time, self.samples = float(ignore_time), int(samples)
        self.start = robot.time
        self._sum, self._count, self._over = np.zeros(3), 0, 0
        self.sensed = False

    def __call__(self) -> bool:
        force = self.robot.wrist_wrench(self.arm)[:3]
        if self.robot.time - self.start <= self.ignore_time or self._count == 0:
            self._sum += force
            self._count += 1
            return False
        deviation = float(np.linalg.norm(force - self._sum / self._count))
        self._over = self._over + 1 if deviation > self.threshold else 0
        self.sensed = self.sensed or self._over >= self.samples
        return self.sensed


def data_sheet(seal) -> _core.SealCapacity:
    """The seal's capacity as the cup's data sheet gives it: `seal` (`cplace.SealCapacity`)
    with its safety factor set to 1."""
    return _core.SealCapacity(
        holding_force=seal.holding_force, shear_coefficient=seal.shear_coefficient,
        moment_capacity=seal.moment_capacity, safety_factor=1.0,
    )  # fmt: skip


def handoff_touch(
    load, T_world_cup, T_world_hand, capacity, limit: float, most: float, least: float
) -> tuple[float, float]:
    """(the squeeze a finger, newtons, with which a hand at `T_world_hand` first closes on an
    object a cup at `T_world_cup` holds; the seal's share of `capacity` before the touch). The
    first pad to meet the object pushes it along the hand's closing axis (its y) with both
    fingers' squeeze until the object gives way on the bellows; with `load` on the cup already
    (`cplace.GraspLoad`, cup frame), the push must keep the seal within `limit` of `capacity`,
    in either direction. The largest such squeeze up to `most`, but not below `least`."""
    R = T_world_cup[:3, :3].T
    lever = T_world_hand[:3, 3] - T_world_cup[:3, 3]
    axis = T_world_hand[:3, 1]
    force, moment = np.asarray(load.force), np.asarray(load.moment)

    def used(squeeze: float) -> float:
        shares = []
        for side in (1.0, -1.0):
            push = side * 2.0 * squeeze * axis  # both fingers' squeeze through one pad
            pushed = _core.GraspLoad(force + R @ push, moment + R @ np.cross(lever, push))
            shares.append(_core.seal_utilization(pushed, capacity))
        return max(shares)

    if used(most) <= limit:
        return most, used(0.0)
    low, high = 0.0, most  # the share grows with the squeeze (it is convex in it)
    for _ in range(30):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if used(mid) <= limit else (low, mid)
    return max(least, low), used(0.0)


class SealGuard:
    """A guard on the lift of an object on the vacuum cup: the wrist's reading, less the
    gripper's own weight, is the load the object puts on the seal as it leaves the table (a
    grasp far from the centre of mass tips it on the bellows, and its far end rests on the table
    until the lift takes all of it). Past `limit` of the seal's capacity (`capacity`, the cup's
    data sheet: its safety factor set to 1) on `samples` consecutive physics steps, the lift
    stops while the table still bears part of the object, before the seal breaks."""

    def __init__(self, executor: Executor, arm: str, capacity, limit: float, samples: int = 3):
        self.executor, self.arm, self.limit, self.samples = executor, arm, float(limit), samples
        self.capacity = data_sheet(capacity)
        self.peak, self._over, self.tripped = 0.0, 0, False

    def __call__(self) -> bool:
        e = self.executor
        load = e.weigher.load_on_tool(e.robot.wrist_wrench(self.arm), e.tool_pose(self.arm))
        used = _core.seal_utilization(load, self.capacity)
        self.peak = max(self.peak, used)
        self._over = self._over + 1 if used > self.limit else 0
        self.tripped = self.tripped or self._over >= self.samples
        return self.tripped


WEIGH_INTERVAL = 0.01  # seconds between the wrist readings averaged into one
WEIGH_TILT_AXES = 8  # horizontal axes the tool may turn about to weigh at a second orientation
WEIGH_TILT_STEP_DEG = 2.0  # the turn's steps (each one solved by the arm's IK), degrees


@dataclass(frozen=True)
class Step:
    """An action of a plan as the executor runs it: the plan's own, or one re-made by a local
    correction (the same fields as `cplace.Action`)."""

    type: str
    arm: str
    label: str
    path: np.ndarray
    carrying: bool
    grasp: object = None

    @staticmethod
    def of(action) -> Step:
        return Step(action.type, action.arm, action.label, np.asarray(action.path),
                    action.carrying, action.grasp)  # fmt: skip


@dataclass
class Held:
    """The object in a gripper: which arm, with which grasp, where the plan expects it in the
    tool frame, and the tracker following it."""

    arm: str
    grasp: object  # cplace.Grasp
    T_tool_object: np.ndarray
    tracker: InHandTracker | None = None
    load: float | None = None  # the object's weight felt by the wrist after the lift, newtons
    width: float | None = None  # the hand's: how far apart its pads closed on the object, metres


@dataclass
class ExecutionReport:
    """How far a plan got.

    status: "done" (every action executed), "stopped" (`stop_after` reached), "replan" (tracking
    saw the object off the plan's pose before a handoff or an insertion, the wrist weighed a
    load the rest of the plan would overload the seal or the grip with, or a handoff's approach
    met the object (detail APPROACH_MET_OBJECT): re-plan from here),
    "pick_failure", "handoff_failure", "tracking_failure".
    """

    status: Literal[
        "done", "stopped", "replan", "pick_failure", "handoff_failure", "tracking_failure"
    ]
    actions_done: int
    detail: str = ""
    decision: AdaptationDecision | None = None
    insertion_contact: bool = False
    overload: bool = False  # a "replan" for the load the wrist weighed, not for tracking
    # A "pick_failure" after which the object stands on the table where it was picked and the
    # arm is at the pre-grasp pose: the seal guard stopped the lift and set the object back down
    # (ExecutionConfig.lift_guard), or the cup did not seal (detail NO_SEAL).
    set_down: bool = False


@dataclass
class ExecutionLog:
    """What execution measured, across plans."""

    tracking_frames: int = 0
    tracking_seconds: float = 0.0
    segmentation_seconds: float = 0.0  # label-free segmentation of the tracked frames
    model_updates: int = 0  # during motion (from a new viewpoint); sensing actions not counted
    # Frames that would have grown the model at a stale grasp prediction (_stale_prediction).
    stale_predictions: int = 0
    model_seconds: float = 0.0
    decisions: list[dict] = field(default_factory=list)
    actions: list[dict] = field(default_factory=list)  # label, type, arm, robot clock span
    # The wrist's weighings: robot clock, mass, centre of mass (object frame), located or not.
    weighings: list[dict] = field(default_factory=list)
    set_downs: int = 0  # the object put back where it was picked, for a re-grasp
    # Each pick whose cup did not seal: robot clock and the grasp's contact (object frame).
    unsealed: list[dict] = field(default_factory=list)
    # Each lift the seal guard stopped: robot clock, the action, the grasp's score and the
    # share of the seal's capacity (its data sheet's) the wrist measured.
    lift_guards: list[dict] = field(default_factory=list)
    # Each re-check of a plan's rest against the weighed load: robot clock, the highest share of
    # a capacity (safety factor included), which gripper and on which action.
    load_checks: list[dict] = field(default_factory=list)
    # Each insertion retried after a corrected insertion met the cell: robot clock, how far
    # into the insertion the contact came, metres, whether the retry was made (its correction
    # in reach and free) and whether it met the cell again.
    insertion_retries: list[dict] = field(default_factory=list)
    wall_seconds: float = 0.0


class Executor:
    """Runs plans' actions on a robot interface (`cplace.sim.SimulatedRobot` or a real one).

    kinematics: the robot's own `cplace.RobotModel` (tool poses from measured joints).
    model: the object's `ObjectModel`, the tracker's registration target (grows with new views).
    on_frame: also receives every streamed frame (recording an animation).
    segmenter: segments the frames (by default a `FrameSegmenter` of the robot's description and
    `robot.environment()`, with `config.segmentation`).
    """

    def __init__(
        self,
        robot,
        kinematics,
        model,
        config: ExecutionConfig,
        on_frame: Callable | None = None,
        segmenter: FrameSegmenter | None = None,
    ) -> None:
        self.robot = robot
        self.kinematics = kinematics
        self.segmenter = segmenter or FrameSegmenter(
            kinematics, robot.environment(), config.segmentation
        )
        # Which arm carries the vacuum, as the robot's own description says.
        self.vacuum_arm = kinematics.arm_names[kinematics.arm_with_gripper("vacuum")]
        self.model = model
        self.config = config
        self.on_frame = on_frame
        self.held: Held | None = None
        # The planner whose collision model checks local corrections (set by the pipeline);
        # without one, a correction is re-planned instead.
        self.planner = None
        self.log = ExecutionLog()
        # The tracker's estimate on every tracked frame: (frame time, T_world_object, fitness,
        # lost). Kept apart from the log (it goes into recordings, not into trial records).
        self.tracked: list[tuple[float, np.ndarray, float, bool]] = []
        # What the wrist weighs of the object on the vacuum (readings after the lift and at
        # viewpoints).
        self.weigher = WristLoadEstimator(kinematics, self.vacuum_arm)
        self.load = None  # the last weighed load (cplace.ObjectLoad, object frame)
        self.picked_from: np.ndarray | None = None  # the object's pose when the cup took it
        self._last_tool: np.ndarray | None = None  # the holding tool at the last tracked frame

    # ------------------------------------------------------------------------------ poses
    def tool_pose(self, arm: str) -> np.ndarray:
        return self.kinematics.tip_pose(arm, self.robot.joint_positions(arm))

    def object_pose(self) -> np.ndarray:
        """The held object's pose as the robot believes it now: the grasp's prediction while the
        gripper holds, else the tracked pose (see trusted_pose). The belief is kept in
        one place, the model's pose (`model.T_world_object`), which the executor alone moves
        while the object is in a gripper (after every plan it runs and at every view); planners
        and pipelines read it there."""
        if self.held is None:
            raise RuntimeError("object_pose: no object is held")
        tracker = self.held.tracker
        pose = self.trusted_pose(tracker.results[-1] if tracker and tracker.results else None)
        return pose if pose is not None else self.tool_pose(self.held.arm) @ self.held.T_tool_object

    def _locate(self) -> None:
        """The model's pose becomes the believed pose of the held object (see object_pose)."""
        if self.held is not None:
            self.model.T_world_object = self.object_pose()

    # ----------------------------------------------------------------------- segmentation
    def segment(self, frame, T_tool: np.ndarray | None = None) -> Segment:
        """The held object's pixels in `frame`, without labels: the region of interest around
        the model at the pose the robot expects (the tracker's estimate moved with the tool
        since its last frame, else the grasp's prediction), minus the robot's body at its
        measured joints and the known cell. `T_tool`: the holding tool's pose now, when the
        caller has it."""
        held = self.held
        if held is None:
            raise RuntimeError("segment: no object is held")
        T_tool = self.tool_pose(held.arm) if T_tool is None else T_tool
        tracker = held.tracker
        if tracker is not None and self._last_tool is not None:
            T_object = T_tool @ np.linalg.inv(self._last_tool) @ tracker.T_world_object
        else:
            T_object = T_tool @ held.T_tool_object
        joints = {arm: self.robot.joint_positions(arm) for arm in self.kinematics.arm_names}
        start = time.perf_counter()
        segment = self.segmenter.segment(frame, joints, T_object, self.model)
        self.log.segmentation_seconds += time.perf_counter() - start
        return segment

    # --------------------------------------------------------------------------- tracking
    def _start_tracking(self) -> None:
        held = self.held
        T_tool = self.tool_pose(held.arm)
        T_object = T_tool @ held.T_tool_object
        if not self.config.track:
            return
        self._last_update_pose = T_object
        self._last_tool = T_tool  # the tool when the tracker's estimate was last set
        if held.tracker is None:
            params = self.config.tracker
            # The executor, not the tracker, decides when the model grows, and at which pose
            # (trusted_pose): a pose that is off would write wrong voxels into S.
            held.tracker = InHandTracker(
                self.model, T_object, T_tool, params, update_model_every=math.inf
            )
        else:
            held.tracker.reset(T_object, T_tool)

    def _track(self, frame, update: bool = True, segment: Segment | None = None) -> None:
        """Tracks the held object on `frame`; when it has turned far enough since the model last
        grew (a new viewpoint during the motion), the frame updates the model at a trusted
        pose."""
        held = self.held
        if held is None or held.tracker is None:
            return
        T_tool = self.tool_pose(held.arm)
        segment = segment if segment is not None else self.segment(frame, T_tool)
        start = time.perf_counter()
        result = held.tracker.track(frame, T_tool, segment)
        self.log.tracking_seconds += time.perf_counter() - start
        self._last_tool = T_tool
        self.log.tracking_frames += 1
        self.tracked.append(
            (frame.time, np.array(result.T_world_object), result.fitness, result.lost)
        )
        if not update or self.config.update_model_every_deg <= 0:
            return
        T_predicted = T_tool @ held.T_tool_object
        turned = pose_error(T_predicted, self._last_update_pose)[1]
        visible = int(np.count_nonzero(segment.target_mask)) >= MIN_VIEW_PIXELS
        if visible and turned >= math.radians(self.config.update_model_every_deg):
            T = self.trusted_pose(result, T_tool)
            if T is not None and self._stale_prediction(frame, segment, result, T_tool, T):
                self.log.stale_predictions += 1
                T = None
            if T is not None:
                start = time.perf_counter()
                held.tracker.update_model(frame, T, segment)
                self.log.model_seconds += time.perf_counter() - start
                self.log.model_updates += 1
                self._last_update_pose = T_predicted

    def _stale_prediction(self, frame, segment, result, T_tool, T) -> bool:
        """Whether the pose `T` that a streamed frame would grow the model at, the grasp's
        prediction, is stale: the tracker's good fit of the frame (`result`) explains clearly
        more of its segment than `T` does (`stale_prediction_fitness_gap`). Then the object has
        moved in the hand where the frame can see it, and fusing the frame at `T` would grow S by
        the slip. A fit that only slides along what the segment cannot constrain (the chips
        can's turn about its axis, a box along its faces) fits no better than the prediction,
        and the frame grows the model as before (measured: a rule on the fit's displacement from
        the prediction halved the benchmark's streamed updates by such slides, and placed
        fewer)."""
        gap = self.config.stale_prediction_fitness_gap
        if gap >= 1.0 or result.lost or not self._gripper_holds():
            return False
        predicted = self.held.tracker.evaluate(frame, T_tool, segment, T)
        return predicted.fitness < result.fitness - gap

    def _stream(self, carrying: bool):
        if not (carrying and self.held is not None and self.held.tracker is not None):
            return self.on_frame

        def on_frame(frame) -> None:
            self._track(frame)
            if self.on_frame is not None:
                self.on_frame(frame)

        return on_frame

    def check_pose(self, where: str) -> AdaptationDecision | None:
        """Before a risky action: frames now (the arm is still), tracked, and the pose compared
        with the plan's expectation (`adapt_to_tracking` on the displacement of S | U: keep,
        correct or re-plan).

        Who is right, the tracker or the gripper? The gripper's prediction (the tool's pose
        and the grasp) assumes a rigid grasp, which neither the bellows cup nor the fingers are;
        the tracker is wrong when its fit is (a wrong fit to a partial model). The evidence is
        the tracker's own consistency: the frames at the check are taken with the arm still, so
        the object does not move between them; fits of those frames that agree with one
        another (S | U moves by at most `ignore_translation` between them) are believed,
        whatever the gripper says, unless they move the object's gripped point off the tool of
        a firm grasp (`_holdable`): then the tracker starts over from the gripper's prediction
        and fits fresh frames ("doubted"). Fits that disagree, or no fit at all, are not
        believed: then the gripper's word stands ("keep", logged as predicted) while the track
        was good during the motion here, or the object is hidden (no frame of the check shows
        it, and the last that did was tracked well), or the fits were doubted, else it is a
        tracking failure. The gripper's word is that of a firm grasp (`_firm`): the sealed cup,
        or the hand whose pads are as far apart as when they closed (before the hand was coupled
        and squeezed with its full force, a 36 mm slip in its pads, kept, put a sugar box on the
        rim: 2 safety violations)."""
        held = self.held
        if held is None or held.tracker is None:
            return None
        tracker = held.tracker
        recent = len(tracker.results)
        thresholds = self.config.adaptation
        T_tool = self.tool_pose(held.arm)
        fits, frame = self._fits_at_rest(tracker, wait_first=False)
        # Agreement is judged as the decision is: by how far S | U moves between the fits (a
        # turn that maps the shape onto itself, which the tracker cannot see, does not count).
        shape = self._shape_points()
        consistent = self._fits_agree_all(fits, shape, thresholds)
        doubted = False
        if consistent and self._firm() and not self._holdable(fits[-1].T_world_object, T_tool):
            # A firm grasp holds the object's gripped point at the tool: fits that move it away
            # are a wrong fit, however well the frames agree (a bleach bottle's: 62 mm and 93
            # degrees off, 8 mm by the judge, and its re-plan found nothing). The tracker starts
            # over from the gripper's prediction and fits fresh frames.
            doubted = True
            tracker.reset(T_tool @ held.T_tool_object, T_tool)
            recent = len(tracker.results)
            fits, frame = self._fits_at_rest(tracker, wait_first=True)
            consistent = self._fits_agree_all(fits, shape, thresholds) and self._holdable(
                fits[-1].T_world_object, T_tool
            )
        predicted = False
        # Hidden: no frame of the check shows the object (the arm over it hides it from the
        # camera: a 10 cm sphere under the cup over the opening showed no pixel), and the last
        # frame that did was tracked well, or none did since the grasp (a wide mug under the
        # cup, hidden from the lift on). Nothing says it moved.
        few = self.config.tracker.min_segment_points
        last_seen = next((r for r in reversed(tracker.results) if r.segment_points >= few), None)
        hidden = all(r.segment_points < few for r in tracker.results[recent:]) and (
            last_seen is None or not last_seen.lost
        )
        if fits and consistent:
            decision = adapt_to_tracking(T_tool, held.T_tool_object, fits[-1], thresholds, shape)
        else:
            window = tracker.results[max(0, recent - self.config.track_window_frames) : recent]
            if self._firm() and (hidden or doubted or any(not r.lost for r in window)):
                predicted = True
                decision = AdaptationDecision("keep", float("nan"), float("nan"))
            else:
                decision = adapt_to_tracking(T_tool, held.T_tool_object, None)
        self.log.decisions.append(
            {
                "before": where,
                "kind": decision.kind,
                "predicted": predicted,
                "hidden": hidden,
                "doubted": doubted,
                "fits": len(fits),
                "translation_error_m": decision.translation_error,
                "rotation_error_deg": float(np.degrees(decision.rotation_error)),
                # What the check saw and expected, at the time of its last frame (the benchmark's
                # judge compares them with the truth afterwards).
                "time_s": None if frame is None else float(frame.time),
                "T_world_object_tracked": fits[-1].T_world_object.tolist() if fits else None,
                "T_world_object_expected": (T_tool @ held.T_tool_object).tolist(),
            }
        )
        return decision

    def _fits_at_rest(self, tracker, wait_first: bool) -> tuple[list, object]:
        """Frames of the stream with the arm still, each tracked, until two fits or
        `checkpoint_frames` frames (`wait_first`: the first one a frame period later): (the fits
        that were not lost, the last frame)."""
        fits, frame = [], None
        for attempt in range(self.config.checkpoint_frames):
            if attempt > 0 or wait_first:
                self.robot.wait(FRAME_PERIOD)  # the next frame of the stream, the arm still
            frame = self.robot.capture()
            self._track(frame)
            if self.on_frame is not None:
                self.on_frame(frame)
            if not tracker.results[-1].lost:
                fits.append(tracker.results[-1])
            if len(fits) >= 2:
                break
        return fits, frame

    def _fits_agree_all(self, fits: list, shape, thresholds) -> bool:
        """There are fits, and each agrees with the last (`_fits_agree`)."""
        return bool(fits) and all(
            self._fits_agree(f.T_world_object, fits[-1].T_world_object, shape, thresholds)
            for f in fits
        )

    def _holdable(self, T_world_object, T_tool) -> bool:
        """Whether the held object at `T_world_object` keeps its gripped point (the point of the
        object at the tool's centre, by the grasp as last observed) within
        `max_grip_point_shift` of the tool at `T_tool`: what a firm grasp allows (the cup's
        bellows tilt the object about its face, the hand's pads let it turn between them)."""
        T_object_tool = np.linalg.inv(self.held.T_tool_object)
        gripped = np.asarray(T_world_object) @ T_object_tool[:, 3]
        shift = float(np.linalg.norm(gripped[:3] - np.asarray(T_tool)[:3, 3]))
        return shift <= self.config.max_grip_point_shift

    @staticmethod
    def _fits_agree(T_a, T_b, shape, thresholds) -> bool:
        """Two fits of still frames agree: S | U moves by at most `ignore_translation` between
        them (without a shape, the pose moves by at most the `ignore_*` thresholds)."""
        if shape is not None:
            return shape_displacement(T_a, T_b, shape) <= thresholds.ignore_translation
        dt, dr = pose_error(T_a, T_b)
        return dt <= thresholds.ignore_translation and dr <= thresholds.ignore_rotation

    def _measured(self, arm: str) -> np.ndarray:
        """The arm's measured joint positions, clipped to its limits (a controller at a limit
        overshoots it by a hair, which the planner's checks reject)."""
        k = self.kinematics
        return np.clip(self.robot.joint_positions(arm), k.lower_limits(arm), k.upper_limits(arm))

    def _shape_points(self) -> np.ndarray | None:
        """S | U in the object frame, at most 2000 points (evenly thinned), for the adaptation's
        shape displacement; None without a model."""
        if self.model is None:
            return None
        points = self.model.conservative_points("object")
        if len(points) == 0:
            return None
        return points[:: max(1, len(points) // 2000)]

    # --------------------------------------------------------------------- local correction
    def correct(self, steps: list, i: int, decision: AdaptationDecision):
        """The local correction before step `i` (Sec. V): the holding arm moves so that the
        object, held as tracking observed it, is where the plan expects it now; the straight
        moves of that arm that follow (the insertion, the retreat after the release or the
        handoff) are re-made from the corrected configuration with the same displacement of the
        tool. Returns (the correction's joint path, the steps from `i` on, how much shorter the
        re-made insertion is than the planned one, metres), or None when the correction is out
        of reach or collides (then re-plan): every re-made path is checked once with the
        planner's collision model (see _free_prefix)."""
        held = self.held
        if held is None or self.planner is None or decision.T_tool_object is None:
            return None
        arm = held.arm
        q_now = self._measured(arm)
        T_tool = self.tool_pose(arm)
        T_object_expected = T_tool @ held.T_tool_object
        T_goal = T_object_expected @ np.linalg.inv(decision.T_tool_object)
        fix = self.kinematics.cartesian_path(arm, q_now, T_goal, CORRECTION_STEP)
        if not len(fix):
            return None
        q = np.asarray(fix[-1])
        if pose_error(self.kinematics.tip_pose(arm, q), T_goal)[0] > 0.002:
            return None
        correction = Step("move", arm, "correction", np.asarray(fix), True, held.grasp)
        made = list(steps[i:])
        q_planned = q_now
        shortened = 0.0
        # The straight moves of this arm that follow, up to its next roadmap move (which starts
        # from the plan's configuration: the arm rejoins the plan there).
        for k, step in enumerate(made):
            if step.arm != arm or step.type not in ("move", "insert") or not len(step.path):
                continue
            if step.label not in ("insert", "retreat"):
                break
            start = self.kinematics.tip_pose(arm, q_planned)
            end = self.kinematics.tip_pose(arm, step.path[-1])
            target = self.kinematics.tip_pose(arm, q)
            target[:3, 3] += end[:3, 3] - start[:3, 3]
            line = self.kinematics.cartesian_path(arm, q, target, CORRECTION_STEP)
            if (
                not len(line)
                or pose_error(self.kinematics.tip_pose(arm, line[-1]), target)[0] > 0.002
            ):
                return None
            line = np.asarray(line[1:])
            carried = step.label == "insert"
            if carried:
                # As deep as the robot allows from here (the planner's rule): the insertion ends
                # `insertion_clearance` before the first waypoint that would collide (ended at
                # it, a top-held cup's tool touched the table: the arm lags by millimetres).
                free = self._free_prefix(line, decision.T_tool_object, carried)
                if free < len(line):
                    back = self.planner.params.insertion_clearance / CORRECTION_STEP
                    free = max(0, free - math.ceil(back))
                line = line[:free]
                if not len(line):
                    return None
                reached = self.kinematics.tip_pose(arm, line[-1])[:3, 3] - target[:3, 3]
                shortened = float(np.linalg.norm(reached))
            elif self._free_prefix(line, decision.T_tool_object, carried) < len(line):
                return None
            made[k] = replace(step, path=line)
            q_planned, q = step.path[-1], line[-1]
        if self._free_prefix(correction.path, decision.T_tool_object, True) < len(correction.path):
            return None
        return correction.path[1:], made, shortened

    def _free_prefix(self, path: np.ndarray, T_tool_object, carried: bool) -> int:
        """How many waypoints of the holding arm's `path` are collision-free from the start, the
        other arm where it is: with the object (S | U) carried at `T_tool_object`, or (a
        retreat after the release or the handoff) the robot against the cell and itself."""
        held = self.held
        other = "right" if held.arm == "left" else "left"
        q_other = self._measured(other)
        saved = self.model.T_world_object
        try:
            for k, q in enumerate(np.asarray(path)):
                q_left, q_right = (q, q_other) if held.arm == "left" else (q_other, q)
                if carried:
                    self.model.T_world_object = (
                        self.kinematics.tip_pose(held.arm, q) @ T_tool_object
                    )
                    hit = self.planner.colliding_pairs(q_left, q_right, self.model, held.arm)
                else:
                    hit = self.planner.colliding_pairs(q_left, q_right)
                if hit:
                    return k
        finally:
            self.model.T_world_object = saved
        return len(path)

    def trusted_pose(self, result, T_tool=None):
        """The held object's pose to write voxels at (a wrong one would corrupt S and carve the
        true object out of U): while the gripper reports a hold, the grasp's prediction (the
        tool's pose and the grasp as last observed: measured at the attach, re-anchored to the
        tracked one at every correction and re-plan), which is better than a fit to a partial
        model between checks (measured:
        writing a hand-held box at its tracked poses lost its track); else the tracked pose if
        its fit is good; else None. Whether the object slipped is check_pose's question.
        `T_tool`: the holding tool's pose now, when the caller has it."""
        held = self.held
        if self._gripper_holds():
            return (self.tool_pose(held.arm) if T_tool is None else T_tool) @ held.T_tool_object
        if result is not None and not result.lost:
            return result.T_world_object
        return None

    def observe(self, frame) -> bool:
        """A frame at a viewpoint: the held object tracked on it and, at a trusted pose (see
        trusted_pose), S and U updated from it (the robot's pixels never carve); the model's
        pose becomes that pose. False, with the model left at the believed pose, when the
        object hardly shows or its pose is in doubt."""
        held = self.held
        if held is None:
            raise RuntimeError("observe: no object is held")
        T = None
        segment = self.segment(frame)
        if np.count_nonzero(segment.target_mask) >= MIN_VIEW_PIXELS:
            if held.tracker is None:
                T = self.tool_pose(held.arm) @ held.T_tool_object
            else:
                self._track(frame, update=False, segment=segment)
                T = self.trusted_pose(held.tracker.results[-1])
        if T is None:
            self._locate()
            return False
        if held.tracker is not None:
            # The model, and the tracker's target with it.
            held.tracker.update_model(frame, T, segment)
        else:
            self.model.update(
                frame.depth, segment.target_mask, frame.intrinsics, frame.T_world_camera, T,
                occluder_mask=segment.robot_mask,
            )  # fmt: skip
        return True

    def _grasp_as_seen(self) -> None:
        """After a handoff, the hand's grasp as still frames show it. The hand's squeeze
        centres the object between its coupled pads, and the object, let go by the cup, turns
        about the pads' axis under its weight: it moves in the hand from where the cup held it
        (measured: a sugar box held at its end, 8.4 mm, the tracker 1.9 mm from the truth).
        Where the frames agree on a pose within the correction band (`check_pose` keeps or
        corrects, on fits, not on the gripper's word), that is the grasp as made; a larger move
        is not the squeeze's, and the check before the next risky action decides about it."""
        held = self.held
        decision = self.check_pose("grasp")
        if decision is None or decision.kind not in ("keep", "correct"):
            return
        entry = self.log.decisions[-1]
        entry["applied"] = not entry["predicted"]
        if entry["applied"]:
            held.T_tool_object = np.asarray(decision.T_tool_object)

    def _firm(self) -> bool:
        """The grasp is as it was made, by the gripper's own sensing: the vacuum cup's seal
        holds, or the hand's pads are as far apart as when they closed on the object. The hand
        squeezes with its full force through coupled fingers and the planner keeps its load
        within the grip's capacity: measured, a 1 kg box held 3 cm off centre moved under
        1 mm and 0.3 degrees in a fast carry (at the URDF's 20 N with free fingers it slid
        19 mm and turned 24 degrees, and the tracker, not the hand, was to be believed)."""
        if not self._gripper_holds():
            return False
        held = self.held
        if held.arm == self.vacuum_arm:
            return True  # the seal holds
        width = self.robot.finger_width()
        return held.width is not None and abs(width - held.width) <= FIRM_WIDTH_CHANGE

    def _gripper_holds(self) -> bool:
        """The holding gripper's own sensing: the vacuum's seal, or the hand not closed on
        nothing."""
        if self.held is None:
            return False
        if self.held.arm == self.vacuum_arm:
            return bool(self.robot.vacuum_holding)
        return self.robot.finger_width() >= FINGERS_EMPTY_WIDTH

    # ------------------------------------------------------------------------- execution
    def adopt(self, plan) -> None:
        """A plan made with the object in the hand (plan_holding) expects it where it was
        tracked when planning: that becomes the expectation the tracker is checked against."""
        if self.held is not None:
            side = plan.T_left_tool_object if self.held.arm == "left" else plan.T_right_tool_object
            self.held.T_tool_object = np.asarray(side)

    def run(
        self,
        plan,
        stop_after: str | None = None,
        accept_corrections: bool = False,
        start: int = 0,
        check_load: bool = False,
    ):
        """Executes `plan`'s actions in order from action `start`; with `stop_after`, stops
        after the first action of that label (the pick of a plan over S ends at "lift"). A
        tracked pose off the plan's stops it for a re-plan ("replan"), unless the error is small
        enough to correct and `accept_corrections` is set (no re-plans left): then it goes on.
        With `check_load`, a weighing (after the lift, at a viewpoint) that says the rest of the
        plan would overload the seal or the grip stops it too ("replan", `overload` set)."""
        wall = time.perf_counter()
        labels = [a.label or a.type for a in plan.actions[start:]]
        if stop_after is not None and stop_after in labels:
            labels = labels[: labels.index(stop_after) + 1]
        log.info("executing %s: %s", plan.mode, ", ".join(dict.fromkeys(labels)))
        try:
            report = self._run(plan, stop_after, accept_corrections, start, check_load)
            log.info(
                "  %s after %d of %d actions%s", report.status, report.actions_done,
                len(plan.actions), f": {report.detail}" if report.detail else "",
            )  # fmt: skip
            if report.status == "replan" and report.decision is not None:
                # Re-planning starts from the grasp as tracking observed it.
                self.held.T_tool_object = np.asarray(report.decision.T_tool_object)
            self._locate()
            return report
        finally:
            self.log.wall_seconds += time.perf_counter() - wall

    def _run(
        self, plan, stop_after: str | None, accept_corrections: bool, start: int, check_load: bool
    ) -> ExecutionReport:
        contact = False
        steps = [Step.of(a) for a in plan.actions]
        if not 0 <= start <= len(steps):
            raise ValueError(f"start: expected an action index 0 to {len(steps)}, got {start}")
        i = start
        # The grasp the held object had before a correction re-made the next insertion: if that
        # insertion meets the cell, the correction was wrong and the retry goes by this one.
        uncorrected = None
        while i < len(steps):
            action = steps[i]
            kind, arm = action.type, action.arm
            risky = kind == "insert" or (kind == "move" and self._handoff_approach(action))
            if risky and self.held is not None and self.config.adapt:
                decision = self.check_pose(action.label)
                if decision is not None and decision.kind == "tracking_failure":
                    return ExecutionReport("tracking_failure", i, "lost the object", decision)
                if decision is not None and decision.kind == "correct":
                    corrected = self.correct(steps, i, decision)
                    if corrected is not None:
                        # A correction whose insertion stops well above the planned one (the
                        # object or the tool turned, and meets the rim sooner) lets the object
                        # fall further than planned: a re-plan may find a deeper one.
                        shortened = corrected[2]
                        self.log.decisions[-1]["insertion_shortened_m"] = shortened
                        if shortened > self.config.max_insertion_loss and not accept_corrections:
                            corrected = None
                    self.log.decisions[-1]["applied"] = corrected is not None
                    if corrected is not None:
                        fix, steps[i:], _ = corrected
                        if len(fix):
                            self.robot.execute(
                                self.held.arm, fix, on_frame=self._stream(True),
                                speed_scale=self._guarded_scale(self.held.arm, fix),
                            )  # fmt: skip
                        # The object is where the plan expects it, held as observed.
                        if kind == "insert":
                            uncorrected = self.held.T_tool_object
                        self.held.T_tool_object = np.asarray(decision.T_tool_object)
                        action = steps[i]
                        kind, arm = action.type, action.arm
                    elif not accept_corrections:
                        return ExecutionReport("replan", i, action.label, decision)
                elif decision is not None and decision.kind == "replan":
                    return ExecutionReport("replan", i, action.label, decision)
            self.log.actions.append(
                {"label": action.label, "type": kind, "arm": arm, "start": self.robot.time}
            )
            if kind == "move" and self._handoff_approach(action):
                if self._approach_guarded(arm, action.path, action.carrying):
                    self.log.actions[-1]["end"] = self.robot.time
                    return ExecutionReport("replan", i, APPROACH_MET_OBJECT)
            elif kind == "move":
                guard = self._lift_guard(arm, action.label)
                self.robot.execute(
                    arm, action.path, on_frame=self._stream(action.carrying),
                    speed_scale=self._carry_scale(arm, action.carrying, action.path),
                    guard=guard,
                )  # fmt: skip
                if guard is not None and guard.tripped:
                    return self._stop_lift(steps, i, guard)
                if self._weigh(arm, action.label) and check_load:
                    overload = self.overload(steps[i + 1 :], plan)
                    if overload:
                        self.log.actions[-1]["end"] = self.robot.time
                        return ExecutionReport("replan", i + 1, overload, overload=True)
            elif kind == "insert":
                begin = self._measured(arm)
                contact = self._insert(arm, action.path, begin)
                if (
                    contact
                    and uncorrected is not None
                    and self.config.retry_insertion
                    and self._gripper_holds()
                ):
                    retry = self._retry_insertion(steps, i, begin, uncorrected)
                    if retry is not None:
                        steps[i:] = retry
                        action = steps[i]
                        contact = self._insert(arm, action.path, self._measured(arm))
                    self.log.insertion_retries[-1]["contact_again"] = contact
                uncorrected = None
            elif kind == "attach":
                width = None
                if arm == self.vacuum_arm:
                    if not self.robot.suction(True) and not self._press(arm):
                        self.robot.suction(False)
                        return self._unsealed(steps, i, action.grasp)
                else:  # a hand pick (mode "hand-place"): the hand closes on the object
                    width = self.robot.close_fingers()
                    if width < FINGERS_EMPTY_WIDTH:
                        self.robot.open_fingers()
                        return ExecutionReport("pick_failure", i, "the hand closed on nothing")
                # The grasp as made: the object stood still at the model's pose while the
                # gripper took it, so the measured tool pose gives it (the plan's is the pose
                # the arm was sent to).
                T_tool_object = np.linalg.inv(self.tool_pose(arm)) @ self.model.T_world_object
                self.held = Held(arm, action.grasp, T_tool_object, width=width)
                self.picked_from = np.array(self.model.T_world_object)
                self.weigher.clear()
                self._start_tracking()
            elif kind == "handoff":
                # To contact gently (the first pad would push the object off the cup with the
                # hand's full squeeze), then the cup lets go and the hand squeezes.
                touch = self.handoff_touch(arm)
                if self.robot.close_fingers(force=touch) < FINGERS_EMPTY_WIDTH:
                    self.robot.open_fingers()
                    return ExecutionReport("handoff_failure", i, "the hand closed on nothing")
                # The grasp as made: the object, still on the cup, is where the cup's grasp
                # puts it (the plan's is where the object was expected when it was planned);
                # the squeeze then moves it a little (_grasp_as_seen).
                T_object = self.object_pose()  # a handoff follows a pick: the cup holds it
                self.robot.suction(False)
                width = self.robot.close_fingers()
                if width < FINGERS_EMPTY_WIDTH:
                    self.held = None
                    return ExecutionReport("handoff_failure", i, "the hand let the object fall")
                T_tool_object = np.linalg.inv(self.tool_pose(arm)) @ T_object
                self.held = Held(arm, action.grasp, T_tool_object, self.held.tracker, width=width)
                self._start_tracking()
                if self.config.adapt:
                    self._grasp_as_seen()
            elif kind == "detach":
                if arm == self.vacuum_arm:
                    self.robot.suction(False)
                else:
                    self.robot.open_fingers()
                self.held = None
            else:
                raise ValueError(f"plan: unknown action type {kind!r}")
            self.log.actions[-1]["end"] = self.robot.time
            if kind in ("move", "attach") and self.held is not None and not self._gripper_holds():
                lost = "vacuum" if self.held.arm == self.vacuum_arm else "hand"
                return ExecutionReport("pick_failure", i + 1, f"the {lost} lost the object")
            if stop_after is not None and action.label == stop_after:
                return ExecutionReport("stopped", i + 1, insertion_contact=contact)
            i += 1
        if self.held is None:  # released: let the object come to rest before anyone looks
            self.robot.wait(self.config.settle_time)
        return ExecutionReport("done", len(plan.actions), insertion_contact=contact)

    def heavy(self) -> bool:
        """The vacuum holds a load above `heavy_load` (as weighed after the lift)."""
        held = self.held
        return (
            held is not None
            and held.arm == self.vacuum_arm
            and held.load is not None
            and held.load >= self.config.heavy_load
        )

    def _weigh(self, arm: str, label: str) -> bool:
        """After the first motion with the object in the cup (the lift-off) and at a viewpoint,
        the arm still: a wrist reading for the load's estimate (the first gives the weight and
        the line through the centre of mass, one at another orientation the point); after the
        lift, while the point is not located and the load is heavy (`heavy_load`: the seal's
        margin is small, and where the centre lies decides what it bears), one at a turn of the
        tool (_weigh_tilted). Whether it took one."""
        held = self.held
        if held is None or not held.arm == arm == self.vacuum_arm:
            return False
        if held.load is not None and label == "lift":
            estimate = self.weigher.estimate()
            located = estimate is None or estimate.located
            return not located and self.heavy() and self._weigh_tilted(arm, estimate)
        if held.load is not None and label != "to_view":
            return False
        self._read_wrist(arm)
        held.load = self.load.mass * float(np.linalg.norm(GRAVITY))
        return True

    def _read_wrist(self, arm: str, tilt: str = "") -> None:
        """One weighing with the arm still: the wrist's readings averaged into the estimator,
        the load estimated again and logged (`tilt`: the turn it was taken at, if any)."""
        self.robot.wait(self.config.weigh_settle_time)
        readings = []
        for k in range(self.config.weigh_samples):
            if k:
                self.robot.wait(WEIGH_INTERVAL)
            readings.append(self.robot.wrist_wrench(arm))
        self.weigher.add(np.mean(readings, axis=0), self.tool_pose(arm))
        self.load, located = self._estimate_load()
        self.log.weighings.append(
            {"time": self.robot.time, "mass_kg": self.load.mass,
             "center_of_mass": [float(c) for c in self.load.center_of_mass],
             "located": located, **({"tilt": tilt} if tilt else {})}
        )  # fmt: skip

    def _weigh_tilted(self, arm: str, estimate) -> bool:
        """The readings at one orientation (the lift's) give the weight and the line along
        gravity through the centre of mass, not the point on it: the tool turns by
        `weigh_tilt_deg` about a horizontal axis through its origin (the cup's face), the wrist
        weighs again and the tool turns back, and the two readings locate the point (issue 18).

        Of eight horizontal axes, the turns are tried in the order of the seal's load they
        would cause at worst (the centre anywhere on the line inside S | U; the cup's data
        sheet, no safety factor), those above `lift_guard` not at all; the first whose path
        the planner's model finds collision-free (S | U carried) is made, slowly and guarded as
        the lift is. Whether it weighed at the turn."""
        angle = math.radians(self.config.weigh_tilt_deg)
        held, model = self.held, self.model
        if angle <= 0 or self.planner is None or model is None or not model.num_conservative:
            return False
        if estimate.mass < MIN_MASS:  # `estimate`: the weigher's, from the readings so far
            return False
        q0 = self._measured(arm)
        T0 = self.kinematics.tip_pose(arm, q0)
        T_held = T0 @ np.asarray(held.T_tool_object)
        # The measured line (vertical, world frame) and where S | U bounds the centre on it.
        com = (T0 @ np.append(estimate.com_tool, 1.0))[:3]
        heights = (T_held[:3, :3] @ model.conservative_points().T + T_held[:3, 3:])[2]
        ends = [com + np.array([0.0, 0.0, h - com[2]]) for h in (heights.min(), heights.max())]
        capacity = data_sheet(self.planner.params.seal)
        turns = []
        for k in range(WEIGH_TILT_AXES):
            phi = 2.0 * math.pi * k / WEIGH_TILT_AXES
            axis = np.array([math.cos(phi), math.sin(phi), 0.0])
            R = rotation_about(axis, angle)
            T1 = T0.copy()
            T1[:3, :3] = R @ T0[:3, :3]
            worst = max(
                _core.seal_utilization(
                    _core.grasp_load(T1, T0[:3, 3] + R @ (p - T0[:3, 3]), estimate.mass),
                    capacity,
                )
                for p in ends
            )
            if worst <= self.config.lift_guard:
                turns.append((worst, k, axis))
        for _, k, axis in sorted(turns, key=lambda t: t[:2]):
            path = self._turn_path(arm, q0, axis, angle)
            if path is None or self._free_prefix(path, held.T_tool_object, True) < len(path):
                continue
            guard = SealGuard(self, arm, self.planner.params.seal, self.config.lift_guard)
            scale = self.config.heavy_carry_speed
            self.robot.execute(arm, path[1:], on_frame=self._stream(True),
                               speed_scale=scale, guard=guard)  # fmt: skip
            if not guard.tripped:
                self._read_wrist(arm, tilt=f"{self.config.weigh_tilt_deg:g} deg about axis {k}")
            back = np.vstack([self._measured(arm), path[::-1]])
            self.robot.execute(arm, back[1:], on_frame=self._stream(True), speed_scale=scale)
            return not guard.tripped
        return False

    def _turn_path(self, arm: str, q0, axis, angle: float) -> np.ndarray | None:
        """Joint waypoints from `q0` turning the tool in place by `angle` (radians) about the
        world `axis` through its origin, in steps of at most `WEIGH_TILT_STEP_DEG` (q0 first);
        None when the arm cannot follow."""
        T0 = self.kinematics.tip_pose(arm, q0)
        n = max(1, math.ceil(math.degrees(abs(angle)) / WEIGH_TILT_STEP_DEG))
        path = [np.asarray(q0, dtype=np.float64)]
        for i in range(1, n + 1):
            T = T0.copy()
            T[:3, :3] = rotation_about(axis, angle * i / n) @ T0[:3, :3]
            step = self.kinematics.cartesian_path(arm, path[-1], T, CORRECTION_STEP)
            if not len(step):
                return None
            path.append(step[-1])
        return np.array(path)

    def _estimate_load(self):
        """The load from the wrist's readings with the current grasp (`cplace.ObjectLoad`,
        centre of mass in the object frame) and whether readings at two orientations located
        its centre of mass; with one orientation only, the point on the measured line nearest
        the model's centroid (S | U)."""
        T_tool_object = np.asarray(self.held.T_tool_object)
        prior = None
        if self.model is not None and self.model.num_conservative:
            centroid = self.model.conservative_points().mean(axis=0)
            prior = (T_tool_object @ np.append(centroid, 1.0))[:3]
        estimate = self.weigher.estimate(prior)
        com = (np.linalg.inv(T_tool_object) @ np.append(estimate.com_tool, 1.0))[:3]
        load = _core.ObjectLoad(
            mass=max(0.0, estimate.mass), center_of_mass=np.nan_to_num(com, nan=0.0)
        )
        return load, estimate.located

    def object_load(self):
        """The object's load as last weighed (`cplace.ObjectLoad`, object frame: it holds
        through a handoff and a re-grasp), or None before the wrist has weighed it or with
        `ExecutionConfig.weigh_load` off."""
        return self.load if self.config.weigh_load else None

    def overload(self, steps: list, plan) -> str:
        """Whether the rest of a plan (`steps`) would overload the seal or the grip with the
        object's load as weighed: '' when not, else what and where (the highest share of a
        capacity, safety factor included; logged in `log.load_checks`)."""
        load, planner = self.object_load(), self.planner
        if load is None or planner is None:
            return ""
        T_tool_object = {self.vacuum_arm: np.asarray(self.held.T_tool_object)}
        worst = (0.0, "", "")
        for step in steps:
            if step.type == "handoff":
                T_tool_object[step.arm] = np.asarray(plan.T_right_tool_object)
            T_held = T_tool_object.get(step.arm)
            if step.type not in ("move", "insert") or not step.carrying or T_held is None:
                continue
            seal = step.arm == self.vacuum_arm
            used = self.path_utilization(step.arm, step.path, T_held, load)
            worst = max(worst, (used, "seal" if seal else "grip", step.label))
        used, what, where = worst
        self.log.load_checks.append({"time": self.robot.time, "utilization": used,
                                     "gripper": what, "action": where})  # fmt: skip
        if used <= 1.0:
            return ""
        return (
            f"the {what} would be overloaded ({used:.2f} of its capacity) on {where}: "
            f"{load.mass:.2f} kg weighed"
        )

    def path_utilization(self, arm: str, path, T_tool_object, load, capacity=None) -> float:
        """The highest share of its gripper's capacity (the seal's on the vacuum arm, the grip's
        on the other) that `load` (`cplace.ObjectLoad`, object frame) held at `T_tool_object`
        uses at the states `arm` passes through along `path` (`joint_states`); `capacity`: the
        planner's (its safety factor included) unless given."""
        params = self.planner.params
        seal = arm == self.vacuum_arm
        if capacity is None:
            capacity = params.seal if seal else params.grip
        utilization = _core.seal_utilization if seal else _core.grip_utilization
        worst = 0.0
        for q in joint_states(path, params.load_check_step):
            T_tool = self.kinematics.tip_pose(arm, q)
            com = (T_tool @ T_tool_object @ np.append(load.center_of_mass, 1.0))[:3]
            worst = max(worst, utilization(_core.grasp_load(T_tool, com, load.mass), capacity))
        return worst

    def _carry_scale(self, arm: str, carrying: bool, path=None) -> float | None:
        """On the vacuum, a load not weighed yet (the lift), a heavy load and one that `path`
        would load the seal with past `slow_carry_load` of its capacity (the data sheet's,
        statically: the carry's accelerations add to it) are carried slowly, the more slowly
        the less margin the static load leaves (`min_carry_speed`); otherwise the robot's own
        speed."""
        held = self.held
        if not (carrying and held is not None and held.arm == arm == self.vacuum_arm):
            return None
        c = self.config
        if held.load is None:
            return c.heavy_carry_speed
        load = self.object_load()
        if path is not None and load is not None and self.planner is not None:
            capacity = data_sheet(self.planner.params.seal)
            share = self.path_utilization(arm, path, np.asarray(held.T_tool_object), load, capacity)
            if share > c.slow_carry_load:
                margin = (1.0 - share) / (1.0 - c.slow_carry_load) if c.slow_carry_load < 1 else 0
                scale = max(c.min_carry_speed, c.heavy_carry_speed * min(1.0, margin))
                log.info("  carried at %.2f of the speed limits: %.2f of the seal's capacity "
                         "statically", scale, share)  # fmt: skip
                return scale
        return c.heavy_carry_speed if self.heavy() else None

    def handoff_touch(self, arm: str) -> float:
        """The squeeze a finger with which `arm`'s hand first closes on the object the cup holds
        (see `handoff_touch`): the load is the cup's wrist's reading now, the seal's limit the
        lift guard's share of its data-sheet capacity (1 when unguarded)."""
        c, cup = self.config, self.vacuum_arm
        if self.planner is None or self.held is None or self.held.arm != cup:
            return c.handoff_contact_force
        T_cup = self.tool_pose(cup)
        touch, before = handoff_touch(
            self.weigher.load_on_tool(self.robot.wrist_wrench(cup), T_cup), T_cup,
            self.tool_pose(arm), data_sheet(self.planner.params.seal), min(c.lift_guard, 1.0),
            c.handoff_contact_force, c.min_handoff_contact_force,
        )  # fmt: skip
        if touch < c.handoff_contact_force:
            log.info(
                "  handoff: the hand touches at %.1f N a finger (the seal at %.2f of its "
                "capacity before the touch)", touch, before,
            )  # fmt: skip
        return touch

    def _press(self, arm: str) -> bool:
        """The vacuum on, the cup pressed on along its axis until it seals or the wrist senses
        the push (the grasp pose is only as exact as the voxels); whether it holds."""
        path = straight_line(
            self.kinematics, arm, self.robot.joint_positions(arm), self.config.press_distance
        )
        if path is None:
            return False
        contact = ContactDetector(self.robot, arm, self.config.contact_force)

        def guard() -> bool:
            return self.robot.vacuum_holding or contact()

        self.robot.execute(arm, path, guard=guard, speed_scale=self._guarded_scale(arm, path))
        return self.robot.vacuum_holding

    def _lift_guard(self, arm: str, label: str) -> SealGuard | None:
        """The seal guard for the lift-off and the lift of an object on the vacuum, with the
        planner's seal model (`ExecutionConfig.lift_guard`); None for other moves."""
        held, limit = self.held, self.config.lift_guard
        if (
            label not in ("lift_off", "lift")
            or held is None
            or held.arm != arm
            or arm != self.vacuum_arm
            or self.planner is None
            or not np.isfinite(limit)
        ):
            return None
        return SealGuard(self, arm, self.planner.params.seal, limit)

    def _stop_lift(self, steps: list, i: int, guard: SealGuard) -> ExecutionReport:
        """The seal guard stopped the lift (action `i`): the object set back down along the
        lift reversed (slowly), the vacuum off, the approach reversed."""
        held = self.held
        arm = held.arm
        self.log.actions[-1]["end"] = self.robot.time
        self.log.lift_guards.append(
            {"time": self.robot.time, "action": steps[i].label,
             "grasp_score": getattr(held.grasp, "score", None),
             "utilization": guard.peak}
        )  # fmt: skip
        detail = (
            f"the seal would not bear the object ({guard.peak:.2f} of its capacity in the "
            f"{steps[i].label.replace('_', '-')}): set back down"
        )
        lifted = [st for st in steps[: i + 1] if st.label in ("lift_off", "lift")]
        q_now = np.asarray(self.robot.joint_positions(arm))
        path = np.vstack([st.path for st in lifted])
        reached = int(np.argmin(np.linalg.norm(path - q_now, axis=1)))
        approach = next((st.path for st in steps[:i] if st.label == "approach"), None)
        # The lift reversed puts the object back where the cup took it (the table bore part of
        # it all along).
        if not self._put_back(arm, path[: reached + 1][::-1], approach, self.picked_from):
            return ExecutionReport("pick_failure", i, "the vacuum lost the object")
        return ExecutionReport("pick_failure", i, detail, set_down=True)

    def _unsealed(self, steps: list, i: int, grasp) -> ExecutionReport:
        """The cup, pressed on at action `i` (the attach), did not seal: the vacuum's own sensor
        says so, and the object still stands where the model has it (the cup touched it with at
        most the guarded push). The cup goes back along its approach to the pre-grasp pose, and
        the report lets the task be planned again from the table with another grasp
        (`set_down`, detail NO_SEAL). Logged in `log.unsealed`."""
        arm = steps[i].arm
        approach = next(
            (st.path for st in steps[:i][::-1] if st.label == "approach" and st.arm == arm), None
        )
        self.log.unsealed.append(
            {
                "time": float(self.robot.time),
                "contact": None if grasp is None else np.asarray(grasp.contact).tolist(),
            }
        )
        if approach is None or not len(approach):
            return ExecutionReport("pick_failure", i, NO_SEAL)
        self._back_out(arm, approach, approach[0], carrying=False)
        return ExecutionReport("pick_failure", i, NO_SEAL, set_down=True)

    def _put_back(self, arm: str, down, approach, T_world_object=None) -> bool:
        """The object on the vacuum lowered onto the table along the joint path `down` (slowly,
        until the wrist feels the table take its weight: a bottle that hung tilted on the
        bellows met the table with its low edge first, and lowered on to where the cup had
        taken it, it levered the seal open), the vacuum off, the cup back along `approach`
        reversed (when given). The model's pose becomes `T_world_object`, or the believed pose
        when it came down. Whether it was still held when it came down (if not, nothing else
        moves)."""
        landed = ContactDetector(self.robot, arm, self.config.contact_force)
        self.robot.execute(arm, down, on_frame=self._stream(True), guard=landed,
                           speed_scale=self._guarded_scale(arm, down))  # fmt: skip
        if not self.robot.vacuum_holding:
            return False
        self._locate()
        if T_world_object is not None:
            self.model.T_world_object = np.array(T_world_object)
        self.robot.suction(False)
        self.held = None
        self.robot.wait(self.config.settle_time)
        if approach is not None:
            self.robot.execute(arm, np.asarray(approach)[::-1])  # back to the pre-grasp pose
        self.log.set_downs += 1
        return True

    def set_down(self, plan, actions_done: int) -> bool:
        """Right after the lift-off (where the first weighing stops a plan), puts the object on
        the vacuum back where it was picked: the executed lift-off of `plan` reversed (slowly),
        the vacuum off, the approach reversed. Whether the object was still held and is now down
        (the model keeps the pose tracking gave it)."""
        done = plan.actions[:actions_done]
        paths = {a.label: np.asarray(a.path) for a in done if a.type == "move"}
        held = self.held
        last = done[-1].label if len(done) else None
        if (
            held is None
            or held.arm != self.vacuum_arm
            or last != "lift_off"
            or "approach" not in paths
        ):
            return False
        return self._put_back(held.arm, paths["lift_off"][::-1], paths["approach"])

    def _insert(self, arm: str, path, begin) -> bool:
        """Straight down along the planned insertion until its end (the planner's release: as
        deep as the robot allows, see PlannerParams.max_release_height) or a contact sensed by
        the wrist force/torque sensor: one physics step over `contact_force` (the rim's first
        step read 55-87 N), after which the tool lets go of the contact (`_relieve`). Whether
        it met something. `begin`: the arm's configuration where the insertion starts."""
        contact = ContactDetector(self.robot, arm, self.config.contact_force, samples=1)
        self.robot.execute(
            arm, path, on_frame=self._stream(True), guard=contact,
            speed_scale=self._guarded_scale(arm, path),
        )  # fmt: skip
        if contact.sensed:
            self._relieve(arm, begin, carrying=True)
        return contact.sensed

    def _relieve(self, arm: str, begin, carrying: bool) -> None:
        """The reflex after a guarded move stopped at a contact: the tool goes straight back
        `contact_relief` towards where the move began, at once. Held where it stopped, the arm
        (position-controlled, stiff) kept pressing: the cracker box's insertion stopped at the
        rim's first 87 N (one physics step), held 1.5 times the seal's capacity, and the seal
        broke 30 ms later."""
        tip = self.kinematics.tip_pose(arm, self.robot.joint_positions(arm))
        away = self.kinematics.tip_pose(arm, begin)[:3, 3] - tip[:3, 3]
        norm = float(np.linalg.norm(away))
        if norm <= 1e-6:
            return
        target = tip.copy()
        target[:3, 3] += away * min(1.0, self.config.contact_relief / norm)
        line = self.kinematics.cartesian_path(arm, self._measured(arm), target, CORRECTION_STEP)
        if len(line) > 1:
            self.robot.execute(
                arm, np.asarray(line[1:]), on_frame=self._stream(carrying), speed_scale=1.0
            )

    def _retry_insertion(self, steps: list, i: int, begin, uncorrected):
        """An insertion that a correction re-made met the cell (the wrist felt it): the two
        hypotheses of where the object is in the hand were the tracker's, which the correction
        followed and the contact refutes, and the gripper's, which the plan was made with. The
        arm backs out along its insertion to where it began and inserts again by the gripper's:
        the correction that puts the object, held as before the first one, where the plan
        expects it. Released at the contact instead (the paper's rule), an object that met the
        rim stayed on it, and the vacuum tool's shaft touched it on the retreat. Returns the
        re-made steps from `i` on, or None when that correction is out of reach or collides
        (the insertion then goes as it went). Logged in `log.insertion_retries`."""
        held = self.held
        arm = held.arm
        stopped = self.tool_pose(arm)[:3, 3]
        self._back_out(arm, steps[i].path, begin, carrying=True)
        entry = {
            "time_s": float(self.robot.time),
            "met_at_m": float(np.linalg.norm(stopped - self.tool_pose(arm)[:3, 3])),
            "applied": False,
        }
        self.log.insertion_retries.append(entry)
        by_gripper = AdaptationDecision("correct", float("nan"), float("nan"), uncorrected)
        corrected = self.correct(steps, i, by_gripper)
        if corrected is None:
            return None
        fix, made, _ = corrected
        if len(fix):
            self.robot.execute(
                arm, fix, on_frame=self._stream(True), speed_scale=self._guarded_scale(arm, fix)
            )
        held.T_tool_object = np.asarray(uncorrected)
        entry["applied"] = True
        return made

    def _back_out(self, arm: str, path, begin, carrying: bool) -> None:
        """After a guarded move along `path` stopped at a contact: back along it, slowly, to
        `begin` (the configuration it started from, within the limits: `_measured`)."""
        path = np.asarray(path)
        reached = int(np.argmin(np.linalg.norm(path - self.robot.joint_positions(arm), axis=1)))
        back = np.vstack((path[:reached][::-1], begin))
        self.robot.execute(
            arm, back, on_frame=self._stream(carrying), speed_scale=self._guarded_scale(arm, back)
        )

    def _handoff_approach(self, action) -> bool:
        """Whether `action` is a gripper's approach to the object another gripper holds."""
        held = self.held
        return action.label == "approach" and held is not None and action.arm != held.arm

    def _approach_guarded(self, arm: str, path, carrying: bool) -> bool:
        """A handoff's approach: slowly, guarded by the approaching arm's wrist force/torque
        sensor. The hand's fingers pass the object with millimetres to spare, and a finger that
        meets it, driven at full speed, pushes it off the cup (the bleach bottle's seal broke at
        56 N within 16 ms). On a contact the hand stops and goes back to where the approach
        began; True then (the plan is not what the object allows), False when it got there.
        One step over the threshold is the contact: a fingertip meeting a held box read 0.7 N,
        then 25 N, and 92 N two steps later, by when the seal had let go."""
        contact = ContactDetector(self.robot, arm, self.config.contact_force, samples=1)
        start = self._measured(arm)
        self.robot.execute(
            arm, path, on_frame=self._stream(carrying), guard=contact,
            speed_scale=self._guarded_scale(arm, path),
        )  # fmt: skip
        if not contact.sensed:
            return False
        self._relieve(arm, start, carrying)
        self._back_out(arm, path, start, carrying)
        return True

    def _guarded_scale(self, arm: str, path) -> float:
        """The fraction of the velocity limits at which the tool moves along `path` no faster
        than the guarded speed (a contact is felt before it is a collision)."""
        path = np.vstack((self.robot.joint_positions(arm), np.asarray(path)))
        vmax = np.asarray(self.kinematics.velocity_limits(arm))
        at_full_speed = float(np.sum(np.max(np.abs(np.diff(path, axis=0)) / vmax, axis=1)))
        tips = np.array([self.kinematics.tip_pose(arm, q)[:3, 3] for q in path])
        length = float(np.sum(np.linalg.norm(np.diff(tips, axis=0), axis=1)))
        if length <= 0 or at_full_speed <= 0:
            return 1.0
        return float(np.clip(at_full_speed * self.config.guarded_speed / length, 1e-3, 1.0))
