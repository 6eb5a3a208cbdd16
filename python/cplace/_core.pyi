"""Type stub of the compiled core (cplace._core)."""

from typing import TypedDict

import numpy as np
import numpy.typing as npt

__version__: str

class LibraryInfo(TypedDict):
    name: str
    version: str
    purpose: str

class BuildInfo(TypedDict):
    version: str
    libraries: list[LibraryInfo]

def build_info() -> BuildInfo: ...

class CameraIntrinsics:
    def __init__(
        self, fx: float, fy: float, cx: float, cy: float, width: int, height: int
    ) -> None: ...
    @staticmethod
    def from_vertical_fov(width: int, height: int, vertical_fov_deg: float) -> CameraIntrinsics: ...
    @property
    def fx(self) -> float: ...
    @property
    def fy(self) -> float: ...
    @property
    def cx(self) -> float: ...
    @property
    def cy(self) -> float: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def K(self) -> npt.NDArray[np.float64]: ...
    @property
    def shape(self) -> tuple[int, int]: ...
    def contains(self, u: float, v: float) -> bool: ...

def back_project(
    intrinsics: CameraIntrinsics,
    depth: npt.ArrayLike,
    mask: npt.ArrayLike | None = None,
    T_world_camera: npt.ArrayLike | None = None,
) -> npt.NDArray[np.float64]: ...
def project_points(
    intrinsics: CameraIntrinsics,
    points: npt.ArrayLike,
    T_world_camera: npt.ArrayLike | None = None,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

class MeshRasterizer:
    """Depth and instance-id rendering of triangle meshes (CPU z-buffer)."""

    def __init__(self, near_clip: float = 0.01) -> None: ...
    def add_mesh(self, vertices: npt.ArrayLike, triangles: npt.ArrayLike) -> int: ...
    @property
    def num_meshes(self) -> int: ...
    @property
    def near_clip(self) -> float: ...
    def render(
        self,
        intrinsics: CameraIntrinsics,
        T_world_camera: npt.ArrayLike,
        meshes: npt.ArrayLike,
        poses: npt.ArrayLike,
        ids: npt.ArrayLike | None = None,
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.int32]]:
        """Renders instance i = (meshes[i], poses[i], ids[i]); returns (depth, ids)."""

class ObjectModelParams:
    """Parameters of the voxel object model (lengths in metres)."""

    resolution: float
    max_dim: float
    correspondence_threshold: float
    table_margin: float
    depth_margin: float
    carve_footprint: int
    dropout_fill: int
    def __init__(
        self,
        resolution: float = 0.005,
        max_dim: float = 0.30,
        correspondence_threshold: float = 0.0,
        table_margin: float = 0.002,
        depth_margin: float = 0.002,
        carve_footprint: int = 1,
        dropout_fill: int = 2,
    ) -> None: ...
    def validate(self) -> None: ...

class OrientedBox:
    @property
    def pose(self) -> npt.NDArray[np.float64]: ...
    @property
    def extents(self) -> npt.NDArray[np.float64]: ...
    @property
    def volume(self) -> float: ...
    def contains(self, points: npt.ArrayLike, tolerance: float = 0.0) -> npt.NDArray[np.bool_]: ...

class ViewUpdate:
    @property
    def points(self) -> int: ...
    @property
    def already_observed(self) -> int: ...
    @property
    def newly_observed(self) -> int: ...
    @property
    def unmatched(self) -> int: ...
    @property
    def carved(self) -> int: ...

class ObjectModel:
    """Voxel model of an unknown object: observed S and unobserved U (Sec. IV)."""

    @staticmethod
    def from_view(
        depth: npt.ArrayLike,
        mask: npt.ArrayLike,
        intrinsics: CameraIntrinsics,
        T_world_camera: npt.ArrayLike,
        table_height: float,
        params: ObjectModelParams = ...,
        occluder_mask: npt.ArrayLike | None = None,
    ) -> ObjectModel: ...
    def update(
        self,
        depth: npt.ArrayLike,
        mask: npt.ArrayLike,
        intrinsics: CameraIntrinsics,
        T_world_camera: npt.ArrayLike,
        T_world_object: npt.ArrayLike,
        occluder_mask: npt.ArrayLike | None = None,
    ) -> ViewUpdate: ...
    T_world_object: npt.NDArray[np.float64]
    @property
    def num_observed(self) -> int: ...
    @property
    def num_unobserved(self) -> int: ...
    @property
    def num_conservative(self) -> int: ...
    @property
    def resolution(self) -> float: ...
    @property
    def params(self) -> ObjectModelParams: ...
    def observed_points(self, frame: str = "object") -> npt.NDArray[np.float64]: ...
    def unobserved_points(self, frame: str = "object") -> npt.NDArray[np.float64]: ...
    def conservative_points(self, frame: str = "object") -> npt.NDArray[np.float64]: ...
    def surface_points(self, frame: str = "object") -> npt.NDArray[np.float64]: ...
    def enclosing_box(self, conservative: bool = True, frame: str = "object") -> OrientedBox: ...
    def __copy__(self) -> ObjectModel: ...
    def __deepcopy__(self, memo: dict) -> ObjectModel: ...

def next_best_view_scores(
    model: ObjectModel, candidate_T_camera_object: npt.ArrayLike, intrinsics: CameraIntrinsics
) -> npt.NDArray[np.float64]: ...
def next_best_view(
    model: ObjectModel, candidate_T_camera_object: npt.ArrayLike, intrinsics: CameraIntrinsics
) -> int: ...

# ---- in-hand tracking ----------------------------------------------------------------------

class TrackerParams:
    def __init__(
        self,
        roi_min: npt.ArrayLike = ...,
        roi_max: npt.ArrayLike = ...,
        robot_clearance: float = 0.008,
        downsample_leaf: float = 0.005,
        frame_icp_max_distance: float = 0.02,
        refine_icp_max_distance: float = 0.006,
        icp_max_iterations: int = 30,
        point_to_plane: bool = True,
        min_segment_points: int = 30,
        min_fitness: float = 0.6,
        max_inlier_rmse: float = 0.004,
        max_jump_translation: float = 0.02,
        max_jump_rotation: float = 0.2617993877991494,
    ) -> None: ...
    roi_min: npt.NDArray[np.float64]
    roi_max: npt.NDArray[np.float64]
    robot_clearance: float
    downsample_leaf: float
    frame_icp_max_distance: float
    refine_icp_max_distance: float
    icp_max_iterations: int
    point_to_plane: bool
    min_segment_points: int
    min_fitness: float
    max_inlier_rmse: float
    max_jump_translation: float
    max_jump_rotation: float

class TrackingResult:
    @property
    def T_world_object(self) -> npt.NDArray[np.float64]: ...
    fitness: float
    inlier_rmse: float
    segment_points: int
    lost: bool

class Tracker:
    def __init__(
        self,
        params: TrackerParams,
        model_points: npt.ArrayLike,
        T_world_object: npt.ArrayLike,
        T_world_tool: npt.ArrayLike,
    ) -> None: ...
    def set_model_points(self, model_points: npt.ArrayLike) -> None: ...
    def reset(self, T_world_object: npt.ArrayLike, T_world_tool: npt.ArrayLike) -> None: ...
    def segment(
        self,
        scene_points: npt.ArrayLike,
        T_world_tool: npt.ArrayLike,
        robot_points: npt.ArrayLike | None = None,
    ) -> npt.NDArray[np.float64]: ...
    def track(
        self,
        scene_points: npt.ArrayLike,
        T_world_tool: npt.ArrayLike,
        robot_points: npt.ArrayLike | None = None,
    ) -> TrackingResult: ...
    @property
    def params(self) -> TrackerParams: ...
    @property
    def T_world_object(self) -> npt.NDArray[np.float64]: ...

# ---- grasps and placements -----------------------------------------------------------------

class Grasp:
    def __init__(
        self,
        gripper: str,
        T_object_tool: npt.ArrayLike,
        score: float = 0.0,
        width: float = 0.0,
        contact: npt.ArrayLike = ...,
    ) -> None: ...
    @property
    def gripper(self) -> str: ...
    @property
    def T_object_tool(self) -> npt.NDArray[np.float64]: ...
    score: float
    width: float
    contact: npt.NDArray[np.float64]

class Opening:
    def __init__(
        self, T_world_opening: npt.ArrayLike, size: npt.ArrayLike, depth: float
    ) -> None: ...
    @property
    def T_world_opening(self) -> npt.NDArray[np.float64]: ...
    size: npt.NDArray[np.float64]
    depth: float

class Placement:
    def __init__(
        self, T_world_object: npt.ArrayLike, down_axis: int = 0, clearance: npt.ArrayLike = ...
    ) -> None: ...
    @property
    def T_world_object(self) -> npt.NDArray[np.float64]: ...
    down_axis: int
    clearance: npt.NDArray[np.float64]

class VacuumGraspParams:
    """Keyword arguments as the fields; see the class docstring for defaults."""

    def __init__(self, **kwargs: float | int) -> None: ...
    num_samples: int
    cup_radius: float
    planarity_tolerance: float
    normal_radius: float
    cup_collision_radius: float
    cup_length: float
    shaft_radius: float
    shaft_length: float
    flange_radius: float
    flange_length: float
    max_per_face: int

class FingerGraspParams:
    """Keyword arguments as the fields; see the class docstring for defaults."""

    def __init__(self, **kwargs: float | int) -> None: ...
    num_samples: int
    num_rotations: int
    max_approach_angle: float
    num_offsets: int
    frame_radius: float
    max_opening: float
    finger_width: float
    finger_thickness: float
    finger_length: float
    palm_width_x: float
    palm_width_y: float
    palm_depth: float
    push_margin: float
    width_margin: float

class GraspSamplingStats:
    samples: int
    candidates: int
    accepted: int

class VacuumGraspSampler:
    def __init__(self, params: VacuumGraspParams = ...) -> None: ...
    @property
    def params(self) -> VacuumGraspParams: ...
    def sample(
        self, model: ObjectModel, conservative: bool = True, seed: int = 0
    ) -> list[Grasp]: ...
    def sample_with_stats(
        self, model: ObjectModel, conservative: bool = True, seed: int = 0
    ) -> tuple[list[Grasp], GraspSamplingStats]: ...
    def tool_points(self, grasp: Grasp, spacing: float = 0.004) -> npt.NDArray[np.float64]: ...

class FingerGraspSampler:
    def __init__(self, params: FingerGraspParams = ...) -> None: ...
    @property
    def params(self) -> FingerGraspParams: ...
    def sample(
        self,
        model: ObjectModel,
        conservative: bool = True,
        seed: int = 0,
        obstacles: npt.ArrayLike | None = None,
    ) -> list[Grasp]: ...
    def sample_with_stats(
        self,
        model: ObjectModel,
        conservative: bool = True,
        seed: int = 0,
        obstacles: npt.ArrayLike | None = None,
    ) -> tuple[list[Grasp], GraspSamplingStats]: ...

class PlacementParams:
    def __init__(self, min_clearance: float = 0.0) -> None: ...
    min_clearance: float

class PlacementGenerator:
    def __init__(self, params: PlacementParams = ...) -> None: ...
    @property
    def params(self) -> PlacementParams: ...
    def generate(
        self, model: ObjectModel, opening: Opening, conservative: bool = True
    ) -> list[Placement]: ...
    def generate_for_box(
        self, pose: npt.ArrayLike, extents: npt.ArrayLike, opening: Opening
    ) -> list[Placement]: ...

# ---- robot model and collision world -------------------------------------------------------

class ArmSpec:
    def __init__(
        self,
        name: str,
        base_link: str,
        tip_link: str,
        gripper_links: list[str] = ...,
        home: npt.ArrayLike | None = None,
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def base_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    @property
    def gripper_links(self) -> list[str]: ...
    @property
    def home(self) -> npt.NDArray[np.float64]: ...

class IkParams:
    def __init__(
        self,
        max_attempts: int = 40,
        max_solutions: int = 4,
        min_solution_distance: float = 0.2,
        position_tolerance: float = ...,
        orientation_tolerance: float = ...,
        max_iterations: int = ...,
        seed: int = ...,
    ) -> None: ...
    max_attempts: int
    max_solutions: int
    min_solution_distance: float
    position_tolerance: float
    orientation_tolerance: float
    max_iterations: int
    seed: int

class RobotModel:
    @staticmethod
    def from_urdf(
        path: str, arms: list[ArmSpec] | None = None, T_world_root: npt.ArrayLike | None = None
    ) -> RobotModel: ...
    @staticmethod
    def dual_panda_arms() -> list[ArmSpec]: ...
    @property
    def urdf_path(self) -> str: ...
    @property
    def num_arms(self) -> int: ...
    @property
    def arm_names(self) -> list[str]: ...
    @property
    def link_names(self) -> list[str]: ...
    @property
    def T_world_root(self) -> npt.NDArray[np.float64]: ...
    def joint_names(self, arm: str | int) -> list[str]: ...
    def lower_limits(self, arm: str | int) -> npt.NDArray[np.float64]: ...
    def upper_limits(self, arm: str | int) -> npt.NDArray[np.float64]: ...
    def velocity_limits(self, arm: str | int) -> npt.NDArray[np.float64]: ...
    def home(self, arm: str | int) -> npt.NDArray[np.float64]: ...
    def tip_link(self, arm: str | int) -> str: ...
    def tip_pose(self, arm: str | int, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def link_poses(self, q: list[npt.ArrayLike]) -> dict[str, npt.NDArray[np.float64]]: ...
    def within_limits(self, arm: str | int, q: npt.ArrayLike) -> bool: ...
    def inverse_kinematics(
        self,
        arm: str | int,
        T_world_tip: npt.ArrayLike,
        params: IkParams = ...,
        seed: npt.ArrayLike | None = None,
    ) -> list[npt.NDArray[np.float64]]: ...
    @property
    def ik_solver_calls(self) -> int: ...

class EnvironmentBox:
    @property
    def name(self) -> str: ...
    @property
    def pose(self) -> npt.NDArray[np.float64]: ...
    @property
    def size(self) -> npt.NDArray[np.float64]: ...

class Environment:
    def __init__(self) -> None: ...
    def add_box(self, name: str, pose: npt.ArrayLike, size: npt.ArrayLike) -> None: ...
    @staticmethod
    def table_with_opening(
        T_world_table_top: npt.ArrayLike,
        table_size: npt.ArrayLike,
        thickness: float,
        opening: Opening,
        wall_thickness: float = 0.01,
    ) -> Environment: ...
    @property
    def boxes(self) -> list[EnvironmentBox]: ...
    def __len__(self) -> int: ...

class CollisionWorldParams:
    def __init__(
        self,
        acm_samples: int = ...,
        seed: int = ...,
        sample_pairs_between_arms: bool = ...,
        mesh_padding: float = 0.001,
    ) -> None: ...
    mesh_padding: float
    acm_samples: int
    seed: int
    sample_pairs_between_arms: bool

class CollisionWorld:
    def __init__(
        self,
        robot: RobotModel,
        environment: Environment = ...,
        params: CollisionWorldParams = ...,
    ) -> None: ...
    def in_collision(self, q: list[npt.ArrayLike]) -> bool: ...
    def colliding_pairs(self, q: list[npt.ArrayLike]) -> list[tuple[str, str]]: ...
    def min_distance(self, q: list[npt.ArrayLike]) -> float: ...
    def checked_link_pairs(self) -> list[tuple[str, str]]: ...
    def allowed_link_pairs(self) -> list[tuple[str, str]]: ...
    def collision_links(self) -> list[str]: ...
    @property
    def collision_checks(self) -> int: ...

# ---- planning ------------------------------------------------------------------------------

class PlanningObject:
    """The object as the planner sees it: a known box, or a voxel model's collision geometry."""

    @staticmethod
    def box(size: npt.ArrayLike, T_world_object: npt.ArrayLike) -> PlanningObject: ...
    @staticmethod
    def from_model(model: ObjectModel, observed_only: bool = False) -> PlanningObject: ...
    @property
    def T_world_object(self) -> npt.NDArray[np.float64]: ...

class PlannerParams:
    def __init__(
        self,
        roadmap_nodes: int = 5000,
        cache_dir: str = "",
        seed: int = 0,
        time_limit: float = 30.0,
        approach_distance: float = 0.06,
        lift_height: float = 0.10,
        max_grasps: int = 20,
        max_finger_grasps: int = 10,
        handoff_samples: int = 12,
        acm_samples: int = 1000,
        ik: IkParams = ...,
        mesh_padding: float = 0.001,
    ) -> None: ...
    @property
    def roadmap_nodes(self) -> int: ...
    @property
    def cache_dir(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def time_limit(self) -> float: ...
    @property
    def mesh_padding(self) -> float: ...

class Action:
    @property
    def type(self) -> str: ...  # "move", "attach", "detach", "handoff", "insert"
    @property
    def arm(self) -> str: ...
    @property
    def label(self) -> str: ...
    @property
    def path(self) -> npt.NDArray[np.float64]: ...  # (waypoints, joints)
    @property
    def grasp(self) -> Grasp: ...
    @property
    def carrying(self) -> bool: ...

class Plan:
    @property
    def mode(self) -> str: ...  # "place" or "hoff-place"
    @property
    def actions(self) -> list[Action]: ...
    @property
    def placement(self) -> Placement: ...
    @property
    def vacuum_grasp(self) -> Grasp: ...
    @property
    def finger_grasp(self) -> Grasp: ...
    @property
    def T_left_tip_object(self) -> npt.NDArray[np.float64]: ...
    @property
    def T_right_tip_object(self) -> npt.NDArray[np.float64]: ...

class PlanStats:
    @property
    def planning_time(self) -> float: ...
    @property
    def ik_calls(self) -> int: ...
    @property
    def collision_checks(self) -> int: ...
    @property
    def edges_invalidated(self) -> int: ...
    @property
    def roadmap_queries(self) -> int: ...
    @property
    def grasps_tried(self) -> int: ...
    @property
    def handoffs_tried(self) -> int: ...
    @property
    def rejections(self) -> dict[str, int]: ...

class PlanResult:
    @property
    def status(self) -> str: ...  # "solved", "no_solution", "not_solvable"
    @property
    def plan(self) -> Plan: ...
    @property
    def stats(self) -> PlanStats: ...

class ManipulationPlanner:
    def __init__(
        self,
        robot: RobotModel,
        environment: Environment,
        params: PlannerParams = ...,
        roadmap_environment: Environment | None = None,
    ) -> None: ...
    @property
    def params(self) -> PlannerParams: ...
    def plan(
        self,
        model: ObjectModel | PlanningObject,
        vacuum_grasps: list[Grasp],
        finger_grasps: list[Grasp],
        placements: list[Placement],
        q_left: npt.ArrayLike,
        q_right: npt.ArrayLike,
        conservative: bool = True,
    ) -> PlanResult: ...
    def plan_holding(
        self,
        model: ObjectModel | PlanningObject,
        held: Grasp,
        finger_grasps: list[Grasp],
        placements: list[Placement],
        q_left: npt.ArrayLike,
        q_right: npt.ArrayLike,
        conservative: bool = True,
    ) -> PlanResult: ...
    def plan_pick(
        self,
        model: ObjectModel | PlanningObject,
        vacuum_grasps: list[Grasp],
        q_left: npt.ArrayLike,
        q_right: npt.ArrayLike,
    ) -> PlanResult: ...
    def plan_move_holding(
        self,
        model: ObjectModel | PlanningObject,
        held: Grasp,
        T_world_object_goal: npt.ArrayLike,
        q_left: npt.ArrayLike,
        q_right: npt.ArrayLike,
    ) -> PlanResult: ...
    def verify(
        self,
        plan: Plan,
        model: ObjectModel | PlanningObject,
        q_left: npt.ArrayLike,
        q_right: npt.ArrayLike,
        conservative: bool = True,
        max_joint_step: float = ...,
        max_cartesian_step: float = ...,
        held_by: str | int | None = None,
    ) -> str: ...
    def colliding_pairs(
        self,
        q_left: npt.ArrayLike,
        q_right: npt.ArrayLike,
        model: ObjectModel | PlanningObject | None = None,
        attached_to: str | int | None = None,
        conservative: bool = True,
        check_environment: bool = True,
    ) -> list[tuple[str, str]]: ...
    def roadmap_nodes(self, arm: str | int) -> npt.NDArray[np.float64]: ...
    def roadmap_edges(self, arm: str | int) -> list[tuple[int, int]]: ...
    def roadmap_loaded(self, arm: str | int) -> bool: ...
    def roadmap_seconds(self, arm: str | int) -> float: ...
