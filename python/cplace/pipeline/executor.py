"""Executing a plan on the robot (Sec. V): the actions in order, the held object tracked on the
camera stream, the tracked pose checked against the plan's before the handoff and before the
insertion, and the insertion a guarded move that ends at a sensed contact.

Only the robot's own sensing is used: joint positions (forward kinematics of its own model), the
vacuum's and the hand's state, the wrist force/torque sensor and the camera.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from .adaptation import AdaptationDecision, adapt_to_tracking, pose_error
from .config import ExecutionConfig
from .tracking import InHandTracker

FINGERS_EMPTY_WIDTH = 0.004  # the hand closed to below this width holds nothing, metres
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


@dataclass
class Held:
    """The object in a gripper: which arm, with which grasp, where the plan expects it in the
    tool frame, and the tracker following it."""

    arm: str
    grasp: object  # cplace.Grasp
    T_tool_object: np.ndarray
    tracker: InHandTracker | None = None
    load: float | None = None  # the object's weight felt by the wrist after the lift, newtons


@dataclass
class ExecutionReport:
    """How far a plan got.

    status: "done" (every action executed), "stopped" (`stop_after` reached), "replan" (tracking
    saw the object off the plan's pose before a handoff or an insertion: re-plan from here),
    "pick_failure", "handoff_failure", "tracking_failure".
    """

    status: Literal[
        "done", "stopped", "replan", "pick_failure", "handoff_failure", "tracking_failure"
    ]
    actions_done: int
    detail: str = ""
    decision: AdaptationDecision | None = None
    insertion_contact: bool = False


@dataclass
class ExecutionLog:
    """What execution measured, across plans."""

    tracking_frames: int = 0
    tracking_seconds: float = 0.0
    model_updates: int = 0  # during motion (from a new viewpoint); sensing actions not counted
    model_seconds: float = 0.0
    decisions: list[dict] = field(default_factory=list)
    actions: list[dict] = field(default_factory=list)  # label, type, arm, robot clock span
    wall_seconds: float = 0.0


class Executor:
    """Runs plans' actions on a robot interface (`cplace.sim.SimulatedRobot` or a real one).

    kinematics: the robot's own `cplace.RobotModel` (tool poses from measured joints).
    model: the object's `ObjectModel`, the tracker's registration target (grows with new views).
    on_frame: also receives every streamed frame (recording an animation).
    """

    def __init__(
        self,
        robot,
        kinematics,
        model,
        config: ExecutionConfig,
        on_frame: Callable | None = None,
    ) -> None:
        self.robot = robot
        self.kinematics = kinematics
        # Which arm carries the vacuum, as the robot's own description says.
        self.vacuum_arm = kinematics.arm_names[kinematics.arm_with_gripper("vacuum")]
        self.model = model
        self.config = config
        self.on_frame = on_frame
        self.held: Held | None = None
        self.log = ExecutionLog()
        # The tracker's estimate on every tracked frame: (frame time, T_world_object, fitness,
        # lost). Kept apart from the log (it goes into recordings, not into trial records).
        self.tracked: list[tuple[float, np.ndarray, float, bool]] = []
        self._unloaded = np.zeros(3)  # the wrist force before the cup sealed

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

    # --------------------------------------------------------------------------- tracking
    def _start_tracking(self) -> None:
        held = self.held
        T_tool = self.tool_pose(held.arm)
        T_object = T_tool @ held.T_tool_object
        if not self.config.track:
            return
        self._last_update_pose = T_object
        if held.tracker is None:
            params = self.config.tracker
            # The executor, not the tracker, decides when the model grows, and at which pose
            # (trusted_pose): a pose that is off would write wrong voxels into S.
            held.tracker = InHandTracker(
                self.model, T_object, T_tool, params, update_model_every=math.inf
            )
        else:
            held.tracker.reset(T_object, T_tool)

    def _track(self, frame, update: bool = True) -> None:
        """Tracks the held object on `frame`; when it has turned far enough since the model last
        grew (a new viewpoint during the motion), the frame updates the model at a trusted
        pose."""
        held = self.held
        if held is None or held.tracker is None:
            return
        T_tool = self.tool_pose(held.arm)
        start = time.perf_counter()
        result = held.tracker.track(frame, T_tool)
        self.log.tracking_seconds += time.perf_counter() - start
        self.log.tracking_frames += 1
        self.tracked.append(
            (frame.time, np.array(result.T_world_object), result.fitness, result.lost)
        )
        if not update or self.config.update_model_every_deg <= 0:
            return
        T_predicted = T_tool @ held.T_tool_object
        turned = pose_error(T_predicted, self._last_update_pose)[1]
        visible = int(np.count_nonzero(frame.target_mask)) >= MIN_VIEW_PIXELS
        if visible and turned >= math.radians(self.config.update_model_every_deg):
            T = self.trusted_pose(result, T_tool)
            if T is not None:
                start = time.perf_counter()
                held.tracker.update_model(frame, T)
                self.log.model_seconds += time.perf_counter() - start
                self.log.model_updates += 1
                self._last_update_pose = T_predicted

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
        with the plan's expectation. When no frame fits (the arm hides the object, say) but the
        track was good during the motion that brought it here, or the vacuum's seal holds (a
        rigid grasp), the gripper's prediction stands in ("keep", logged as predicted); a track
        lost for the whole motion of a hand grasp is a tracking failure."""
        held = self.held
        if held is None or held.tracker is None:
            return None
        tracker = held.tracker
        recent = len(tracker.results)
        result = None
        for attempt in range(self.config.checkpoint_frames):
            if attempt > 0:
                self.robot.wait(FRAME_PERIOD)  # the next frame of the stream, the arm still
            frame = self.robot.capture()
            self._track(frame)
            if self.on_frame is not None:
                self.on_frame(frame)
            if not tracker.results[-1].lost:
                result = tracker.results[-1]
                break
        predicted = False
        if result is None:
            window = tracker.results[max(0, recent - self.config.track_window_frames) : recent]
            if self._rigid_hold() or any(not r.lost for r in window):
                predicted = True
                decision = AdaptationDecision("keep", float("nan"), float("nan"))
            else:
                decision = adapt_to_tracking(self.tool_pose(held.arm), held.T_tool_object, None)
        else:
            decision = adapt_to_tracking(
                self.tool_pose(held.arm), held.T_tool_object, result, self.config.adaptation
            )
            if decision.kind == "replan" and self._rigid_hold():
                # A fit beyond any correction while the vacuum's seal holds: the rigid grasp is
                # the better estimate (a partial model fits new faces badly). A hand's grasp is
                # not rigid (the object turns between the pads under its weight): its slip is
                # re-planned.
                predicted = True
                decision = AdaptationDecision(
                    "keep", decision.translation_error, decision.rotation_error
                )
        self.log.decisions.append(
            {
                "before": where,
                "kind": decision.kind,
                "predicted": predicted,
                "translation_error_m": decision.translation_error,
                "rotation_error_deg": float(np.degrees(decision.rotation_error)),
            }
        )
        return decision

    def trusted_pose(self, result, T_tool=None):
        """The held object's pose to write voxels at (a wrong one would corrupt S and carve the
        true object out of U): while the gripper reports a hold, the grasp's prediction (the
        tool's pose and the grasp as last observed: measured at the attach, re-anchored to the
        tracked one at every re-plan), which is better than a fit to a partial model (measured:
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
        if np.count_nonzero(frame.target_mask) >= MIN_VIEW_PIXELS:
            if held.tracker is None:
                T = self.tool_pose(held.arm) @ held.T_tool_object
            else:
                self._track(frame, update=False)
                T = self.trusted_pose(held.tracker.results[-1])
        if T is None:
            self._locate()
            return False
        if held.tracker is not None:
            held.tracker.update_model(frame, T)  # the model, and the tracker's target with it
        else:
            self.model.update(
                frame.depth, frame.target_mask, frame.intrinsics, frame.T_world_camera, T,
                occluder_mask=frame.robot_mask,
            )  # fmt: skip
        return True

    def _rigid_hold(self) -> bool:
        """The vacuum's seal holds the object: a rigid grasp, whose prediction is exact."""
        return self.held is not None and self.held.arm == self.vacuum_arm and self._gripper_holds()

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

    def run(self, plan, stop_after: str | None = None, accept_corrections: bool = False):
        """Executes `plan`'s actions in order; with `stop_after`, stops after the first action
        of that label (the pick of a plan over S ends at "lift"). A tracked pose off the plan's
        stops it for a re-plan ("replan"), unless the error is small enough to correct and
        `accept_corrections` is set (no re-plans left): then it goes on."""
        start = time.perf_counter()
        try:
            report = self._run(plan, stop_after, accept_corrections)
            if report.status == "replan":
                # Re-planning starts from the grasp as tracking observed it.
                self.held.T_tool_object = np.asarray(report.decision.T_tool_object)
            self._locate()
            return report
        finally:
            self.log.wall_seconds += time.perf_counter() - start

    def _run(self, plan, stop_after: str | None, accept_corrections: bool) -> ExecutionReport:
        contact = False
        for i, action in enumerate(plan.actions):
            kind, arm = action.type, action.arm
            risky = kind == "insert" or (
                kind == "move" and action.label == "approach" and self.held is not None
            )
            if risky and self.held is not None:
                decision = self.check_pose(action.label)
                if decision is not None and decision.kind == "tracking_failure":
                    return ExecutionReport("tracking_failure", i, "lost the object", decision)
                tolerated = ("keep", "correct") if accept_corrections else ("keep",)
                if decision is not None and decision.kind not in tolerated:
                    return ExecutionReport("replan", i, action.label, decision)
            self.log.actions.append(
                {"label": action.label, "type": kind, "arm": arm, "start": self.robot.time}
            )
            if kind == "move":
                self.robot.execute(
                    arm, action.path, on_frame=self._stream(action.carrying),
                    speed_scale=self._carry_scale(arm, action.carrying),
                )  # fmt: skip
                self._weigh(arm)
            elif kind == "insert":
                contact = self._insert(arm, action.path)
            elif kind == "attach":
                unloaded = self.robot.wrist_wrench(arm)[:3]
                if not self.robot.suction(True) and not self._press(arm):
                    self.robot.suction(False)
                    return ExecutionReport("pick_failure", i, "the vacuum did not seal")
                # The grasp as made: the object stood still at the model's pose while the cup
                # sealed, so the measured tool pose gives it exactly (the plan's is the pose
                # the arm was sent to).
                T_tool_object = np.linalg.inv(self.tool_pose(arm)) @ self.model.T_world_object
                self.held = Held(arm, action.grasp, T_tool_object)
                self._unloaded = unloaded
                self._start_tracking()
            elif kind == "handoff":
                if self.robot.close_fingers() < FINGERS_EMPTY_WIDTH:
                    self.robot.open_fingers()
                    return ExecutionReport("handoff_failure", i, "the hand closed on nothing")
                self.robot.suction(False)
                tracker = self.held.tracker if self.held is not None else None
                self.held = Held(arm, action.grasp, np.asarray(plan.T_right_tool_object), tracker)
                self._start_tracking()
            elif kind == "detach":
                if arm == self.vacuum_arm:
                    self.robot.suction(False)
                else:
                    self.robot.open_fingers()
                self.held = None
            else:
                raise ValueError(f"plan: unknown action type {kind!r}")
            self.log.actions[-1]["end"] = self.robot.time
            on_vacuum = self.held is not None and self.held.arm == self.vacuum_arm
            if kind in ("move", "attach") and on_vacuum and not self.robot.vacuum_holding:
                return ExecutionReport("pick_failure", i + 1, "the vacuum lost the object")
            if stop_after is not None and action.label == stop_after:
                return ExecutionReport("stopped", i + 1, insertion_contact=contact)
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

    def _weigh(self, arm: str) -> None:
        """After the first motion with the object in the cup (the lift, still now): its weight
        is the change of the wrist force since before the seal."""
        held = self.held
        if held is not None and held.arm == arm == self.vacuum_arm and held.load is None:
            held.load = float(np.linalg.norm(self.robot.wrist_wrench(arm)[:3] - self._unloaded))

    def _carry_scale(self, arm: str, carrying: bool) -> float | None:
        """On the vacuum, a load not weighed yet (the lift) and a heavy load are carried slowly;
        otherwise the robot's own speed."""
        held = self.held
        if carrying and held is not None and held.arm == arm == self.vacuum_arm:
            if held.load is None or self.heavy():
                return self.config.heavy_carry_speed
        return None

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

    def _insert(self, arm: str, path) -> bool:
        """Straight down along the planned insertion until its end (the planner's release: as
        deep as the robot allows, see PlannerParams.max_release_height) or a contact sensed by
        the wrist force/torque sensor."""
        contact = ContactDetector(self.robot, arm, self.config.contact_force)
        self.robot.execute(
            arm, path, on_frame=self._stream(True), guard=contact,
            speed_scale=self._guarded_scale(arm, path),
        )  # fmt: skip
        return contact.sensed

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
