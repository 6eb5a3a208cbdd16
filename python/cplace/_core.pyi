"""
cplace's C++ core: geometry, perception and planning (private; import cplace).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Action', 'ArmSpec', 'CameraIntrinsics', 'CollisionWorld', 'CollisionWorldParams', 'Environment', 'EnvironmentBox', 'FingerGraspParams', 'FingerGraspSampler', 'Grasp', 'GraspLoad', 'GraspSamplingResult', 'GraspSamplingStats', 'GripCapacity', 'IkParams', 'ManipulationPlanner', 'MeshRasterizer', 'MotionCheckParams', 'ObjectLoad', 'ObjectModel', 'ObjectModelParams', 'Opening', 'OrientationConstraint', 'OrientedBox', 'Placement', 'PlacementGenerator', 'PlacementParams', 'PlacementTask', 'Plan', 'PlanResult', 'PlanStats', 'PlanStatus', 'PlannerParams', 'PlanningObject', 'RoadmapProgress', 'RoadmapQueryParams', 'RobotModel', 'SealAssessment', 'SealCapacity', 'SuctionSealParams', 'Tracker', 'TrackerParams', 'TrackingResult', 'VacuumGraspParams', 'VacuumGraspSampler', 'ViewUpdate', 'assess_seal', 'back_project', 'build_info', 'grasp_load', 'grip_utilization', 'load_bound', 'next_best_view', 'next_best_view_scores', 'project_points', 'seal_utilization']
class CameraIntrinsics:
    """
    Pinhole camera intrinsics (OpenCV convention: x right, y down, z forward; pixel (u, v) = (column, row)).
    """
    __hash__: typing.ClassVar[None] = None
    @staticmethod
    def from_vertical_fov(width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex, vertical_fov_deg: typing.SupportsFloat | typing.SupportsIndex) -> CameraIntrinsics:
        """
        Square pixels, principal point at the image centre, the given vertical field of view in degrees.
        """
    def __eq__(self, arg0: CameraIntrinsics) -> bool:
        ...
    def __getstate__(self) -> tuple[float, float, float, float, int, int]:
        ...
    def __init__(self, fx: typing.SupportsFloat | typing.SupportsIndex, fy: typing.SupportsFloat | typing.SupportsIndex, cx: typing.SupportsFloat | typing.SupportsIndex, cy: typing.SupportsFloat | typing.SupportsIndex, width: typing.SupportsInt | typing.SupportsIndex, height: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def contains(self, u: typing.SupportsFloat | typing.SupportsIndex, v: typing.SupportsFloat | typing.SupportsIndex) -> bool:
        """
        True when (u, v) falls on a pixel of the image.
        """
    @property
    def K(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        the 3x3 intrinsic matrix
        """
    @property
    def cx(self) -> float:
        """
        principal point u, pixels
        """
    @property
    def cy(self) -> float:
        """
        principal point v, pixels
        """
    @property
    def fx(self) -> float:
        """
        focal length along u, pixels
        """
    @property
    def fy(self) -> float:
        """
        focal length along v, pixels
        """
    @property
    def height(self) -> int:
        """
        image height, pixels
        """
    @property
    def shape(self) -> tuple[int, int]:
        """
        (height, width) of the images this camera makes
        """
    @property
    def width(self) -> int:
        """
        image width, pixels
        """
class ObjectModelParams:
    """
    Parameters of the voxel object model (lengths in metres).
    
    Keyword arguments (defaults):
      resolution = 0.004: edge length of a voxel
      max_dim = 0.3: D_max: no voxel of the model lies this far from the origin
      correspondence_threshold = 0.0: delta_c of the update; 0 selects one voxel (resolution)
      table_margin = 0.002: U voxel centres lie at least this far above the table
      depth_margin = 0.002: carve a voxel only this far in front of the measured depth
      carve_footprint = 1: carve only in front of every pixel within this many pixels (silhouette dilation)
      dropout_fill = 2: a pixel without a return carves in front of the nearest valid depth within this many pixels, less a voxel (0: never)
      table_band = 0.01: a first-view pixel whose point lies within this height of the table plane sees the table and carves down to the plane (0: off)
      keep_connected = True: remove U voxels not connected to S through S u U after every view
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('resolution', 'max_dim', 'correspondence_threshold', 'table_margin', 'depth_margin', 'carve_footprint', 'dropout_fill', 'table_band', 'keep_connected')
    def __copy__(self) -> ObjectModelParams:
        ...
    def __deepcopy__(self, arg0: dict) -> ObjectModelParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, resolution: float = 0.004, max_dim: float = 0.3, correspondence_threshold: float = 0.0, table_margin: float = 0.002, depth_margin: float = 0.002, carve_footprint: int = 1, dropout_fill: int = 2, table_band: float = 0.01, keep_connected: bool = True) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def carve_footprint(self) -> int:
        """
        carve only in front of every pixel within this many pixels (silhouette dilation)
        """
    @carve_footprint.setter
    def carve_footprint(self, arg1: typing.Any) -> None:
        ...
    @property
    def correspondence_threshold(self) -> float:
        """
        delta_c of the update; 0 selects one voxel (resolution)
        """
    @correspondence_threshold.setter
    def correspondence_threshold(self, arg1: typing.Any) -> None:
        ...
    @property
    def depth_margin(self) -> float:
        """
        carve a voxel only this far in front of the measured depth
        """
    @depth_margin.setter
    def depth_margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def dropout_fill(self) -> int:
        """
        a pixel without a return carves in front of the nearest valid depth within this many pixels, less a voxel (0: never)
        """
    @dropout_fill.setter
    def dropout_fill(self, arg1: typing.Any) -> None:
        ...
    @property
    def keep_connected(self) -> bool:
        """
        remove U voxels not connected to S through S u U after every view
        """
    @keep_connected.setter
    def keep_connected(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_dim(self) -> float:
        """
        D_max: no voxel of the model lies this far from the origin
        """
    @max_dim.setter
    def max_dim(self, arg1: typing.Any) -> None:
        ...
    @property
    def resolution(self) -> float:
        """
        edge length of a voxel
        """
    @resolution.setter
    def resolution(self, arg1: typing.Any) -> None:
        ...
    @property
    def table_band(self) -> float:
        """
        a first-view pixel whose point lies within this height of the table plane sees the table and carves down to the plane (0: off)
        """
    @table_band.setter
    def table_band(self, arg1: typing.Any) -> None:
        ...
    @property
    def table_margin(self) -> float:
        """
        U voxel centres lie at least this far above the table
        """
    @table_margin.setter
    def table_margin(self, arg1: typing.Any) -> None:
        ...
class OrientedBox:
    """
    A box: pose (4x4, box to frame) and full side lengths, largest first.
    """
    def __repr__(self) -> str:
        ...
    def contains(self, points: typing.Any, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, 1]"]:
        """
        For Nx3 points, whether each lies in the box grown by tolerance.
        """
    @property
    def extents(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        side lengths (3,), sorted descending
        """
    @property
    def pose(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        4x4 box pose
        """
    @property
    def volume(self) -> float:
        ...
class ViewUpdate:
    """
    What ObjectModel.update did.
    """
    def __repr__(self) -> str:
        ...
    @property
    def already_observed(self) -> int:
        """
        points within delta_c of S
        """
    @property
    def carved(self) -> int:
        """
        U voxels shown to be empty
        """
    @property
    def disconnected(self) -> int:
        """
        U voxels removed as not connected to S
        """
    @property
    def newly_observed(self) -> int:
        """
        U voxels moved to S
        """
    @property
    def points(self) -> int:
        """
        masked points with a valid depth
        """
    @property
    def unmatched(self) -> int:
        """
        points near neither S nor U
        """
class ObjectModel:
    """
    Voxel model of an unknown object (Sec. IV): observed S and unobserved U, disjoint hash
    sets of voxels in the object frame. S u U is the conservative estimate, S the optimistic.
    """
    @staticmethod
    def from_view(depth: typing.Any, mask: typing.Any, intrinsics: CameraIntrinsics, T_world_camera: typing.Any, table_height: typing.Any, params: ObjectModelParams = ..., occluder_mask: typing.Any = None) -> ObjectModel:
        """
        Builds the model from a first view: HxW depth (metres), HxW target mask, the camera's
        intrinsics and pose (4x4, camera to world), the world z of the table. Pixels of
        occluder_mask (robot, gripper) never carve.
        """
    def __copy__(self) -> ObjectModel:
        ...
    def __deepcopy__(self, memo: dict) -> ObjectModel:
        ...
    def __repr__(self) -> str:
        ...
    def conservative_points(self, frame: str = 'object') -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Nx3 centres of the voxels of S u U (S first).
        """
    def enclosing_box(self, conservative: bool = True, frame: str = 'object') -> OrientedBox:
        """
        Minimum-volume box enclosing the voxel cubes of S u U (or of S).
        """
    def observed_points(self, frame: str = 'object') -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Nx3 centres of the voxels of S, frame "object" or "world".
        """
    def surface_points(self, frame: str = 'object') -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Nx3 centres of the boundary voxels of S u U: the cloud to register new views to.
        """
    def unobserved_points(self, frame: str = 'object') -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Nx3 centres of the voxels of U.
        """
    def update(self, depth: typing.Any, mask: typing.Any, intrinsics: CameraIntrinsics, T_world_camera: typing.Any, T_world_object: typing.Any, occluder_mask: typing.Any = None) -> ViewUpdate:
        """
        Updates S and U with a new view in which the object is at T_world_object (which
        becomes the model's pose). Returns a ViewUpdate.
        """
    def upright_box(self, conservative: bool = True, frame: str = 'object') -> OrientedBox:
        """
        The same set's smallest box with an axis along the first view's table normal.
        """
    @property
    def T_world_object(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        4x4 pose of the object frame in the world
        """
    @T_world_object.setter
    def T_world_object(self, arg1: typing.Any) -> None:
        ...
    @property
    def num_conservative(self) -> int:
        """
        |S u U|
        """
    @property
    def num_observed(self) -> int:
        """
        |S|
        """
    @property
    def num_unobserved(self) -> int:
        """
        |U|
        """
    @property
    def params(self) -> ObjectModelParams:
        ...
    @property
    def resolution(self) -> float:
        """
        voxel edge, metres
        """
    @property
    def support_normal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        the first view's table normal (world up then), object frame
        """
class MeshRasterizer:
    """
    Depth and instance-id rendering of triangle meshes (CPU z-buffer).
    Register meshes once with add_mesh, then render any number of
    posed instances of them per frame.
    """
    def __init__(self, near_clip: typing.SupportsFloat | typing.SupportsIndex = 0.01) -> None:
        """
        near_clip: geometry nearer than this (metres) to the camera is clipped away.
        """
    def add_mesh(self, vertices: typing.Any, triangles: typing.Any) -> int:
        """
        Registers a mesh (Nx3 vertices in its own frame, Mx3 vertex indices); returns its handle.
        """
    def render(self, intrinsics: CameraIntrinsics, T_world_camera: typing.Any, meshes: typing.Any, poses: typing.Any, ids: typing.Any = None) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float32], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, n]"]]:
        """
        Renders instance i = (meshes[i], poses[i] (4x4, mesh to world), ids[i]) from a camera
        at T_world_camera. Returns (depth HxW float32, camera-frame z in metres, 0 = nothing;
        ids HxW int32, -1 = nothing). ids default to the instance index.
        """
    @property
    def near_clip(self) -> float:
        ...
    @property
    def num_meshes(self) -> int:
        ...
class TrackerParams:
    """
    Settings of the in-hand tracker (lengths in metres, angles in radians).
    
    Keyword arguments (defaults):
      roi_min = (-0.25, -0.25, -0.1): region of interest: box corner in the holding tool's frame
      roi_max = (0.25, 0.25, 0.4): region of interest: box corner in the holding tool's frame
      robot_clearance = 0.008: scene points this close to the robot's own geometry are not the object
      downsample_leaf = 0.005: voxel-grid leaf applied to segments before registration (0: none)
      frame_icp_max_distance = 0.02: step 2: correspondence distance of the frame-to-frame ICP
      refine_icp_max_distance = 0.006: step 3: strict correspondence distance of the model-to-segment refinement
      icp_max_iterations = 30: iteration cap of each ICP run
      icp_damping = 0.02: point-to-plane ICP's prior on each run's motion, per correspondence (0: none)
      point_to_plane = True: point-to-plane (True) or point-to-point (False) ICP
      min_segment_points = 30: fewer segment points and the frame cannot be tracked
      min_fitness = 0.3: share of segment points near the model below which the object is lost
      max_inlier_rmse = 0.004: inlier RMSE above which it is lost
      max_jump_translation = 0.02: a fit this far from the gripper's prediction in one frame is implausible
      max_jump_rotation = 0.2617993877991494: a fit turned this far from the gripper's prediction in one frame is implausible
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('roi_min', 'roi_max', 'robot_clearance', 'downsample_leaf', 'frame_icp_max_distance', 'refine_icp_max_distance', 'icp_max_iterations', 'icp_damping', 'point_to_plane', 'min_segment_points', 'min_fitness', 'max_inlier_rmse', 'max_jump_translation', 'max_jump_rotation')
    def __copy__(self) -> TrackerParams:
        ...
    def __deepcopy__(self, arg0: dict) -> TrackerParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, roi_min: tuple[float, float, float] | numpy.ndarray[typing.Any, numpy.dtype[typing.Any]] = ..., roi_max: tuple[float, float, float] | numpy.ndarray[typing.Any, numpy.dtype[typing.Any]] = ..., robot_clearance: float = 0.008, downsample_leaf: float = 0.005, frame_icp_max_distance: float = 0.02, refine_icp_max_distance: float = 0.006, icp_max_iterations: int = 30, icp_damping: float = 0.02, point_to_plane: bool = True, min_segment_points: int = 30, min_fitness: float = 0.3, max_inlier_rmse: float = 0.004, max_jump_translation: float = 0.02, max_jump_rotation: float = 0.2617993877991494) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def downsample_leaf(self) -> float:
        """
        voxel-grid leaf applied to segments before registration (0: none)
        """
    @downsample_leaf.setter
    def downsample_leaf(self, arg1: typing.Any) -> None:
        ...
    @property
    def frame_icp_max_distance(self) -> float:
        """
        step 2: correspondence distance of the frame-to-frame ICP
        """
    @frame_icp_max_distance.setter
    def frame_icp_max_distance(self, arg1: typing.Any) -> None:
        ...
    @property
    def icp_damping(self) -> float:
        """
        point-to-plane ICP's prior on each run's motion, per correspondence (0: none)
        """
    @icp_damping.setter
    def icp_damping(self, arg1: typing.Any) -> None:
        ...
    @property
    def icp_max_iterations(self) -> int:
        """
        iteration cap of each ICP run
        """
    @icp_max_iterations.setter
    def icp_max_iterations(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_inlier_rmse(self) -> float:
        """
        inlier RMSE above which it is lost
        """
    @max_inlier_rmse.setter
    def max_inlier_rmse(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_jump_rotation(self) -> float:
        """
        a fit turned this far from the gripper's prediction in one frame is implausible
        """
    @max_jump_rotation.setter
    def max_jump_rotation(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_jump_translation(self) -> float:
        """
        a fit this far from the gripper's prediction in one frame is implausible
        """
    @max_jump_translation.setter
    def max_jump_translation(self, arg1: typing.Any) -> None:
        ...
    @property
    def min_fitness(self) -> float:
        """
        share of segment points near the model below which the object is lost
        """
    @min_fitness.setter
    def min_fitness(self, arg1: typing.Any) -> None:
        ...
    @property
    def min_segment_points(self) -> int:
        """
        fewer segment points and the frame cannot be tracked
        """
    @min_segment_points.setter
    def min_segment_points(self, arg1: typing.Any) -> None:
        ...
    @property
    def point_to_plane(self) -> bool:
        """
        point-to-plane (True) or point-to-point (False) ICP
        """
    @point_to_plane.setter
    def point_to_plane(self, arg1: typing.Any) -> None:
        ...
    @property
    def refine_icp_max_distance(self) -> float:
        """
        step 3: strict correspondence distance of the model-to-segment refinement
        """
    @refine_icp_max_distance.setter
    def refine_icp_max_distance(self, arg1: typing.Any) -> None:
        ...
    @property
    def robot_clearance(self) -> float:
        """
        scene points this close to the robot's own geometry are not the object
        """
    @robot_clearance.setter
    def robot_clearance(self, arg1: typing.Any) -> None:
        ...
    @property
    def roi_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        region of interest: box corner in the holding tool's frame
        """
    @roi_max.setter
    def roi_max(self, arg1: typing.Any) -> None:
        ...
    @property
    def roi_min(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        region of interest: box corner in the holding tool's frame
        """
    @roi_min.setter
    def roi_min(self, arg1: typing.Any) -> None:
        ...
class TrackingResult:
    """
    The tracker's outcome for one frame.
    """
    def __repr__(self) -> str:
        ...
    @property
    def T_world_object(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        tracked pose (the rigid-grasp prediction when lost)
        """
    @property
    def fitness(self) -> float:
        ...
    @property
    def inlier_rmse(self) -> float:
        ...
    @property
    def lost(self) -> bool:
        ...
    @property
    def segment_points(self) -> int:
        ...
class Tracker:
    """
    In-hand pose tracking of a held object with PCL ICP (paper Sec. V).
    """
    def __init__(self, params: TrackerParams, model_points: typing.Any, T_world_object: typing.Any, T_world_tool: typing.Any) -> None:
        ...
    def evaluate(self, scene_points: typing.Any, T_world_tool: typing.Any, T_world_object: typing.Any, robot_points: typing.Any = None) -> TrackingResult:
        """
        The fit of the frame's segment to the model with the object at T_world_object (a
        hypothesis such as the gripper's prediction), by track's measure and without
        registration; the tracker's state is unchanged. Returns a TrackingResult.
        """
    def reset(self, T_world_object: typing.Any, T_world_tool: typing.Any) -> None:
        ...
    def segment(self, scene_points: typing.Any, T_world_tool: typing.Any, robot_points: typing.Any = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    def set_model_points(self, model_points: typing.Any) -> None:
        ...
    def track(self, scene_points: typing.Any, T_world_tool: typing.Any, robot_points: typing.Any = None) -> TrackingResult:
        """
        Processes one frame: world-frame scene points (e.g. the target mask's), the tool pose,
        and optionally robot geometry points to exclude. Returns a TrackingResult.
        """
    @property
    def T_world_object(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def params(self) -> TrackerParams:
        ...
class Grasp:
    """
    A grasp: the tool frame's pose in the object frame and a score.
    """
    def __init__(self, gripper: str, T_object_tool: typing.Any, score: typing.SupportsFloat | typing.SupportsIndex = 0.0, width: typing.SupportsFloat | typing.SupportsIndex = 0.0, contact: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ...) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def T_object_tool(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def contact(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def gripper(self) -> str:
        ...
    @property
    def score(self) -> float:
        ...
    @property
    def width(self) -> float:
        ...
class Opening:
    """
    The opening in the table: origin at its centre in the table's top surface, z up, sides along x and y.
    """
    def __init__(self, T_world_opening: typing.Any, size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], depth: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def contains(self, points_world: typing.Any, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, 1]"]:
        """
        Per point (Nx3, world): inside the receptacle's volume (footprint, table top down to the floor), grown by tolerance.
        """
    def corners_world(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        The four corners on the table top (4x3, world), counter-clockwise from +x+y.
        """
    @property
    def T_world_opening(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def depth(self) -> float:
        """
        receptacle depth below the table top, metres
        """
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        side lengths along x and y, metres
        """
class OrientationConstraint:
    """
    The object's orientation at its placement: the object frame's world rotation within
    `tolerance` (radians) of R_world_object, or with free_yaw any turn of it about the world
    vertical (only which way of the object points up is fixed).
    """
    @staticmethod
    def relative(R_world_object_initial: typing.Any, R_world_turn: typing.Any, free_yaw: bool = False, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.17453292519943295) -> OrientationConstraint:
        """
        R_world_turn (a world-frame turn) applied to the object's initial orientation: upside
        down is a half turn about a horizontal axis with free_yaw.
        """
    def __init__(self, R_world_object: typing.Any, free_yaw: bool = False, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.17453292519943295) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def error(self, R_world_object: typing.Any) -> float:
        """
        Radians from this rotation to the nearest allowed one.
        """
    def satisfied(self, R_world_object: typing.Any) -> bool:
        ...
    @property
    def R_world_object(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @property
    def free_yaw(self) -> bool:
        ...
    @property
    def tolerance(self) -> float:
        """
        radians
        """
class PlacementTask:
    """
    Where the object must end and how it must be turned: an opening (kind 'opening', the
    paper's task), a region of the table top ('table') or a slot between two walls on it
    ('slot'), each entered from above; with an optional OrientationConstraint.
    """
    @staticmethod
    def in_slot(T_world_region: typing.Any, size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], height: typing.SupportsFloat | typing.SupportsIndex) -> PlacementTask:
        """
        A slot on the table top between two walls `height` tall along its y sides.
        """
    @staticmethod
    def into_opening(opening: Opening) -> PlacementTask:
        ...
    @staticmethod
    def on_table(T_world_region: typing.Any, size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> PlacementTask:
        """
        A rectangle of the table top: T_world_region at its centre in the table's top
        surface (z up), size its sides (x, y) in metres.
        """
    def __repr__(self) -> str:
        ...
    def contains(self, points_world: typing.Any, tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, 1]"]:
        """
        Per point (Nx3, world): inside the region's volume grown by tolerance.
        """
    def corners_world(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        The footprint's four corners on the table top (4x3, world), counter-clockwise from +x+y (an opening's: its own).
        """
    def with_orientation(self, orientation: OrientationConstraint | None) -> PlacementTask:
        """
        A copy with this orientation constraint (None: none).
        """
    @property
    def T_world_region(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The region's frame (the opening's for an opening).
        """
    @property
    def kind(self) -> str:
        ...
    @property
    def opening(self) -> typing.Any:
        ...
    @property
    def orientation(self) -> OrientationConstraint | None:
        ...
    @property
    def region_size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Footprint (x, y) and height (z; an opening's: its depth), metres.
        """
class Placement:
    """
    A candidate target pose of the object in the receptacle.
    """
    def __init__(self, T_world_object: typing.Any, down_axis: typing.SupportsInt | typing.SupportsIndex = 0, clearance: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., floor_clearance: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def T_world_object(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def clearance(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def down_axis(self) -> int:
        ...
    @property
    def floor_clearance(self) -> float:
        """
        how far below T_world_object the object rests (an opening's floor), metres
        """
class SuctionSealParams:
    """
    What the bellows suction cup needs to seal on a surface (metres, radians): the one model of the grasp sampler (on S) and the simulated cup (on the true surface).
    
    Keyword arguments (defaults):
      cup_radius = 0.01: the lip's radius
      lip_compliance = 0.002: largest peak-to-peak warp of the rim off a plane that the lip follows
      cup_depth = 0.004: largest bulge of the surface into the cup
      max_tilt = 0.2617993877991494: surface normal against the cup's axis, radians
      roughness = 0.0005: largest RMS departure from a smooth patch
      sectors = 8: rim sectors that must each rest on the surface
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('cup_radius', 'lip_compliance', 'cup_depth', 'max_tilt', 'roughness', 'sectors')
    def __copy__(self) -> SuctionSealParams:
        ...
    def __deepcopy__(self, arg0: dict) -> SuctionSealParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, cup_radius: float = 0.01, lip_compliance: float = 0.002, cup_depth: float = 0.004, max_tilt: float = 0.2617993877991494, roughness: float = 0.0005, sectors: int = 8) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def cup_depth(self) -> float:
        """
        largest bulge of the surface into the cup
        """
    @cup_depth.setter
    def cup_depth(self, arg1: typing.Any) -> None:
        ...
    @property
    def cup_radius(self) -> float:
        """
        the lip's radius
        """
    @cup_radius.setter
    def cup_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def lip_compliance(self) -> float:
        """
        largest peak-to-peak warp of the rim off a plane that the lip follows
        """
    @lip_compliance.setter
    def lip_compliance(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_tilt(self) -> float:
        """
        surface normal against the cup's axis, radians
        """
    @max_tilt.setter
    def max_tilt(self, arg1: typing.Any) -> None:
        ...
    @property
    def roughness(self) -> float:
        """
        largest RMS departure from a smooth patch
        """
    @roughness.setter
    def roughness(self, arg1: typing.Any) -> None:
        ...
    @property
    def sectors(self) -> int:
        """
        rim sectors that must each rest on the surface
        """
    @sectors.setter
    def sectors(self, arg1: typing.Any) -> None:
        ...
class SealAssessment:
    """
    A surface judged under the suction cup: the verdict and its measures.
    """
    def __repr__(self) -> str:
        ...
    @property
    def bulge(self) -> float:
        """
        metres into the cup
        """
    @property
    def height(self) -> float:
        """
        the surface on the axis (cup frame z)
        """
    @property
    def normal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        outward surface normal (cup frame)
        """
    @property
    def roughness(self) -> float:
        """
        metres, RMS residual of the fit
        """
    @property
    def seals(self) -> bool:
        ...
    @property
    def supported_sectors(self) -> int:
        ...
    @property
    def tilt(self) -> float:
        """
        radians
        """
    @property
    def verdict(self) -> str:
        """
        'seals', or the first criterion that fails: 'unsupported', 'tilted', 'warped', 'bulging', 'rough'
        """
    @property
    def warp(self) -> float:
        """
        metres, peak to peak around the rim
        """
class VacuumGraspParams:
    """
    Settings of the vacuum grasp sampler (metres).
    
    Keyword arguments (defaults):
      num_samples = 400: contact points drawn from S
      seal = SuctionSealParams(cup_radius=0.01, lip_compliance=0.002, cup_depth=0.004, max_tilt=0.2617993877991494, roughness=0.0005, sectors=8): what the cup needs to seal, judged on S
      surface_noise = 0.0005: RMS error of S's voxel centres besides their quantization
      seal_margin = 0.001: how far within the cup's warp and bulge tolerances S must stay
      seal_fit_radius = 0.015: how far from the cup's axis S is fitted
      seal_edge_margin = 0.006: how much further out than on the true surface the rim band finds S
      normal_radius = 0.012: neighbourhood for the normal (PCA)
      cup_collision_radius = 0.011: cup radius
      cup_length = 0.01: cup length
      shaft_radius = 0.01: shaft radius
      shaft_length = 0.12: shaft length
      flange_radius = 0.03: flange radius
      flange_length = 0.01: flange length
      tool_clearance_angle = 0.17453292519943295: half-angle of the cone by which S u U clears the shaft and flange (radians)
      max_per_face = 80: cap per face of the enclosing box
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('num_samples', 'seal', 'surface_noise', 'seal_margin', 'seal_fit_radius', 'seal_edge_margin', 'normal_radius', 'cup_collision_radius', 'cup_length', 'shaft_radius', 'shaft_length', 'flange_radius', 'flange_length', 'tool_clearance_angle', 'max_per_face')
    def __copy__(self) -> VacuumGraspParams:
        ...
    def __deepcopy__(self, arg0: dict) -> VacuumGraspParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, num_samples: int = 400, seal: SuctionSealParams | dict = ..., surface_noise: float = 0.0005, seal_margin: float = 0.001, seal_fit_radius: float = 0.015, seal_edge_margin: float = 0.006, normal_radius: float = 0.012, cup_collision_radius: float = 0.011, cup_length: float = 0.01, shaft_radius: float = 0.01, shaft_length: float = 0.12, flange_radius: float = 0.03, flange_length: float = 0.01, tool_clearance_angle: float = 0.17453292519943295, max_per_face: int = 80) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def cup_collision_radius(self) -> float:
        """
        cup radius
        """
    @cup_collision_radius.setter
    def cup_collision_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def cup_length(self) -> float:
        """
        cup length
        """
    @cup_length.setter
    def cup_length(self, arg1: typing.Any) -> None:
        ...
    @property
    def flange_length(self) -> float:
        """
        flange length
        """
    @flange_length.setter
    def flange_length(self, arg1: typing.Any) -> None:
        ...
    @property
    def flange_radius(self) -> float:
        """
        flange radius
        """
    @flange_radius.setter
    def flange_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_per_face(self) -> int:
        """
        cap per face of the enclosing box
        """
    @max_per_face.setter
    def max_per_face(self, arg1: typing.Any) -> None:
        ...
    @property
    def normal_radius(self) -> float:
        """
        neighbourhood for the normal (PCA)
        """
    @normal_radius.setter
    def normal_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def num_samples(self) -> int:
        """
        contact points drawn from S
        """
    @num_samples.setter
    def num_samples(self, arg1: typing.Any) -> None:
        ...
    @property
    def seal(self) -> SuctionSealParams:
        """
        what the cup needs to seal, judged on S
        """
    @seal.setter
    def seal(self, arg1: typing.Any) -> None:
        ...
    @property
    def seal_edge_margin(self) -> float:
        """
        how much further out than on the true surface the rim band finds S
        """
    @seal_edge_margin.setter
    def seal_edge_margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def seal_fit_radius(self) -> float:
        """
        how far from the cup's axis S is fitted
        """
    @seal_fit_radius.setter
    def seal_fit_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def seal_margin(self) -> float:
        """
        how far within the cup's warp and bulge tolerances S must stay
        """
    @seal_margin.setter
    def seal_margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def shaft_length(self) -> float:
        """
        shaft length
        """
    @shaft_length.setter
    def shaft_length(self, arg1: typing.Any) -> None:
        ...
    @property
    def shaft_radius(self) -> float:
        """
        shaft radius
        """
    @shaft_radius.setter
    def shaft_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def surface_noise(self) -> float:
        """
        RMS error of S's voxel centres besides their quantization
        """
    @surface_noise.setter
    def surface_noise(self, arg1: typing.Any) -> None:
        ...
    @property
    def tool_clearance_angle(self) -> float:
        """
        half-angle of the cone by which S u U clears the shaft and flange (radians)
        """
    @tool_clearance_angle.setter
    def tool_clearance_angle(self, arg1: typing.Any) -> None:
        ...
class FingerGraspParams:
    """
    Settings of the GPD-style finger grasp sampler (metres, radians).
    
    Keyword arguments (defaults):
      num_samples = 40: sample points drawn from S
      num_rotations = 7: approach directions per sample
      max_approach_angle = 1.5707963267948966: largest tilt from -normal
      num_offsets = 7: finger placements per approach
      frame_radius = 0.02: neighbourhood of the local frame
      max_opening = 0.08: largest opening of the hand
      finger_width = 0.02: finger extent along x
      finger_thickness = 0.012: finger extent along y
      finger_length = 0.054: finger extent along z
      tip_offset = 0.009: fingertips' reach beyond the TCP
      palm_width_x = 0.06: palm extent along x
      palm_width_y = 0.21: palm extent along y
      palm_depth = 0.06: palm extent along z
      push_margin = 0.006: clearance kept by the push
      width_margin = 0.01: opening left unused by a grasp
      finger_clearance = 0.004: the open fingers' clearance from S | U beside them
      min_contact_depth = 0.01: the grasped surface's least depth behind the fingertips
      min_contact_area = 0.0: each pad's least contact patch over S | U (m^2)
      max_contact_angle = 0.5235987755982988: antipodal test over S | U: the pads' contact surfaces' largest tilt (pi/2: off)
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('num_samples', 'num_rotations', 'max_approach_angle', 'num_offsets', 'frame_radius', 'max_opening', 'finger_width', 'finger_thickness', 'finger_length', 'tip_offset', 'palm_width_x', 'palm_width_y', 'palm_depth', 'push_margin', 'width_margin', 'finger_clearance', 'min_contact_depth', 'min_contact_area', 'max_contact_angle')
    def __copy__(self) -> FingerGraspParams:
        ...
    def __deepcopy__(self, arg0: dict) -> FingerGraspParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, num_samples: int = 40, num_rotations: int = 7, max_approach_angle: float = 1.5707963267948966, num_offsets: int = 7, frame_radius: float = 0.02, max_opening: float = 0.08, finger_width: float = 0.02, finger_thickness: float = 0.012, finger_length: float = 0.054, tip_offset: float = 0.009, palm_width_x: float = 0.06, palm_width_y: float = 0.21, palm_depth: float = 0.06, push_margin: float = 0.006, width_margin: float = 0.01, finger_clearance: float = 0.004, min_contact_depth: float = 0.01, min_contact_area: float = 0.0, max_contact_angle: float = 0.5235987755982988) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def finger_clearance(self) -> float:
        """
        the open fingers' clearance from S | U beside them
        """
    @finger_clearance.setter
    def finger_clearance(self, arg1: typing.Any) -> None:
        ...
    @property
    def finger_length(self) -> float:
        """
        finger extent along z
        """
    @finger_length.setter
    def finger_length(self, arg1: typing.Any) -> None:
        ...
    @property
    def finger_thickness(self) -> float:
        """
        finger extent along y
        """
    @finger_thickness.setter
    def finger_thickness(self, arg1: typing.Any) -> None:
        ...
    @property
    def finger_width(self) -> float:
        """
        finger extent along x
        """
    @finger_width.setter
    def finger_width(self, arg1: typing.Any) -> None:
        ...
    @property
    def frame_radius(self) -> float:
        """
        neighbourhood of the local frame
        """
    @frame_radius.setter
    def frame_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_approach_angle(self) -> float:
        """
        largest tilt from -normal
        """
    @max_approach_angle.setter
    def max_approach_angle(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_contact_angle(self) -> float:
        """
        antipodal test over S | U: the pads' contact surfaces' largest tilt (pi/2: off)
        """
    @max_contact_angle.setter
    def max_contact_angle(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_opening(self) -> float:
        """
        largest opening of the hand
        """
    @max_opening.setter
    def max_opening(self, arg1: typing.Any) -> None:
        ...
    @property
    def min_contact_area(self) -> float:
        """
        each pad's least contact patch over S | U (m^2)
        """
    @min_contact_area.setter
    def min_contact_area(self, arg1: typing.Any) -> None:
        ...
    @property
    def min_contact_depth(self) -> float:
        """
        the grasped surface's least depth behind the fingertips
        """
    @min_contact_depth.setter
    def min_contact_depth(self, arg1: typing.Any) -> None:
        ...
    @property
    def num_offsets(self) -> int:
        """
        finger placements per approach
        """
    @num_offsets.setter
    def num_offsets(self, arg1: typing.Any) -> None:
        ...
    @property
    def num_rotations(self) -> int:
        """
        approach directions per sample
        """
    @num_rotations.setter
    def num_rotations(self, arg1: typing.Any) -> None:
        ...
    @property
    def num_samples(self) -> int:
        """
        sample points drawn from S
        """
    @num_samples.setter
    def num_samples(self, arg1: typing.Any) -> None:
        ...
    @property
    def palm_depth(self) -> float:
        """
        palm extent along z
        """
    @palm_depth.setter
    def palm_depth(self, arg1: typing.Any) -> None:
        ...
    @property
    def palm_width_x(self) -> float:
        """
        palm extent along x
        """
    @palm_width_x.setter
    def palm_width_x(self, arg1: typing.Any) -> None:
        ...
    @property
    def palm_width_y(self) -> float:
        """
        palm extent along y
        """
    @palm_width_y.setter
    def palm_width_y(self, arg1: typing.Any) -> None:
        ...
    @property
    def push_margin(self) -> float:
        """
        clearance kept by the push
        """
    @push_margin.setter
    def push_margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def tip_offset(self) -> float:
        """
        fingertips' reach beyond the TCP
        """
    @tip_offset.setter
    def tip_offset(self, arg1: typing.Any) -> None:
        ...
    @property
    def width_margin(self) -> float:
        """
        opening left unused by a grasp
        """
    @width_margin.setter
    def width_margin(self, arg1: typing.Any) -> None:
        ...
class GraspSamplingStats:
    """
    What a sampling run evaluated.
    """
    def __repr__(self) -> str:
        ...
    @property
    def accepted(self) -> int:
        ...
    @property
    def candidates(self) -> int:
        ...
    @property
    def from_inside(self) -> int:
        ...
    @property
    def off_cone(self) -> int:
        ...
    @property
    def samples(self) -> int:
        ...
    @property
    def small_contact(self) -> int:
        ...
class GraspSamplingResult:
    """
    The grasps of a sampling run, best first, and its statistics.
    """
    def __repr__(self) -> str:
        ...
    @property
    def grasps(self) -> list[Grasp]:
        ...
    @property
    def stats(self) -> GraspSamplingStats:
        ...
class VacuumGraspSampler:
    """
    Vacuum grasps over S, free of S u U (paper Sec. V).
    """
    def __init__(self, params: VacuumGraspParams = ...) -> None:
        ...
    def sample(self, model: ObjectModel, conservative: bool = True, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> list[Grasp]:
        """
        Grasps in descending score (score = -distance from the contact to the centroid).
        """
    def sample_with_stats(self, model: ObjectModel, conservative: bool = True, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> GraspSamplingResult:
        ...
    def tool_points(self, grasp: Grasp, spacing: typing.SupportsFloat | typing.SupportsIndex = 0.004) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        Points on the tool's volume (object frame): obstacles for a handoff grasp.
        """
    @property
    def params(self) -> VacuumGraspParams:
        ...
class FingerGraspSampler:
    """
    GPD-style finger grasps, free of S u U (paper Sec. V).
    """
    def __init__(self, params: FingerGraspParams = ...) -> None:
        ...
    def sample(self, model: ObjectModel, conservative: bool = True, seed: typing.SupportsInt | typing.SupportsIndex = 0, obstacles: typing.Any = None) -> list[Grasp]:
        """
        Grasps in descending antipodal score; obstacles: Nx3 points (object frame) to avoid.
        """
    def sample_with_stats(self, model: ObjectModel, conservative: bool = True, seed: typing.SupportsInt | typing.SupportsIndex = 0, obstacles: typing.Any = None) -> GraspSamplingResult:
        ...
    @property
    def params(self) -> FingerGraspParams:
        ...
class PlacementParams:
    """
    Settings of the placement generator (metres).
    
    Keyword arguments (defaults):
      min_clearance = 0.0: room required on every side
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('min_clearance')
    def __copy__(self) -> PlacementParams:
        ...
    def __deepcopy__(self, arg0: dict) -> PlacementParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, min_clearance: float = 0.0) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def min_clearance(self) -> float:
        """
        room required on every side
        """
    @min_clearance.setter
    def min_clearance(self, arg1: typing.Any) -> None:
        ...
class PlacementGenerator:
    """
    B_O placed at the centre of B_place in the 24 axis-aligned rotations; those that fit (paper Sec. V).
    """
    def __init__(self, params: PlacementParams = ...) -> None:
        ...
    @typing.overload
    def generate(self, model: ObjectModel, opening: Opening, conservative: bool = True) -> list[Placement]:
        """
        Candidate placements over S u U (conservative) or S.
        """
    @typing.overload
    def generate(self, model: ObjectModel, task: PlacementTask, conservative: bool = True) -> list[Placement]:
        """
        Candidate placements for a task (an opening, a table region, a slot; with its
        orientation constraint) over S u U (conservative) or S.
        """
    @typing.overload
    def generate_for_box(self, pose: typing.Any, extents: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], opening: Opening) -> list[Placement]:
        """
        Candidate placements for an enclosing box given by its pose (4x4, box to object) and
        side lengths.
        """
    @typing.overload
    def generate_for_box(self, pose: typing.Any, extents: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], task: PlacementTask) -> list[Placement]:
        ...
    @property
    def params(self) -> PlacementParams:
        ...
class ArmSpec:
    """
    One arm: the URDF chain from base_link to tip_link.
    """
    def __init__(self, name: str, base_link: str, tip_link: str, contact_links: collections.abc.Sequence[str] = [], home: typing.Any = None, gripper: str = '', joints: collections.abc.Sequence[str] = []) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def base_link(self) -> str:
        ...
    @property
    def contact_links(self) -> list[str]:
        """
        links that may touch the object while it is grasped
        """
    @property
    def gripper(self) -> str:
        """
        'vacuum', 'fingers' or ''
        """
    @property
    def gripper_links(self) -> list[str]:
        """
        every link of the gripper
        """
    @property
    def home(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def joints(self) -> list[str]:
        """
        the chain's moving joints (when listed)
        """
    @property
    def name(self) -> str:
        ...
    @property
    def tip_link(self) -> str:
        """
        the tool frame: grasps are its poses
        """
class IkParams:
    """
    Inverse kinematics: damped least squares with seeded random restarts.
    
    Keyword arguments (defaults):
      max_attempts = 40: solver starts (the given seed first, then random configurations)
      max_solutions = 4: stop after this many distinct solutions
      min_solution_distance = 0.2: two solutions are distinct when some joint differs by more, radians
      position_tolerance = 0.0001: accepted tool position error, m
      orientation_tolerance = 0.001: accepted tool orientation error, radians
      max_iterations = 300: iterations of one solve
      seed = 0: seed of the random restarts
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('max_attempts', 'max_solutions', 'min_solution_distance', 'position_tolerance', 'orientation_tolerance', 'max_iterations', 'seed')
    def __copy__(self) -> IkParams:
        ...
    def __deepcopy__(self, arg0: dict) -> IkParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, max_attempts: int = 40, max_solutions: int = 4, min_solution_distance: float = 0.2, position_tolerance: float = 0.0001, orientation_tolerance: float = 0.001, max_iterations: int = 300, seed: int = 0) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def max_attempts(self) -> int:
        """
        solver starts (the given seed first, then random configurations)
        """
    @max_attempts.setter
    def max_attempts(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        iterations of one solve
        """
    @max_iterations.setter
    def max_iterations(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_solutions(self) -> int:
        """
        stop after this many distinct solutions
        """
    @max_solutions.setter
    def max_solutions(self, arg1: typing.Any) -> None:
        ...
    @property
    def min_solution_distance(self) -> float:
        """
        two solutions are distinct when some joint differs by more, radians
        """
    @min_solution_distance.setter
    def min_solution_distance(self, arg1: typing.Any) -> None:
        ...
    @property
    def orientation_tolerance(self) -> float:
        """
        accepted tool orientation error, radians
        """
    @orientation_tolerance.setter
    def orientation_tolerance(self, arg1: typing.Any) -> None:
        ...
    @property
    def position_tolerance(self) -> float:
        """
        accepted tool position error, m
        """
    @position_tolerance.setter
    def position_tolerance(self, arg1: typing.Any) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        seed of the random restarts
        """
    @seed.setter
    def seed(self, arg1: typing.Any) -> None:
        ...
class RobotModel:
    """
    The robot from its URDF (urdfdom), one kinematic chain per arm.
    """
    @staticmethod
    def arms_from_file(path: str) -> list[ArmSpec]:
        """
        The arms of a robot description file (see python/cplace/data/dual_panda.arms).
        """
    @staticmethod
    def arms_path(urdf_path: str) -> str:
        """
        The robot description beside a URDF: the same path with the extension .arms.
        """
    @staticmethod
    def from_urdf(path: str, arms: collections.abc.Sequence[ArmSpec] | None = None, T_world_root: typing.Any = None) -> RobotModel:
        """
        Reads the URDF with `arms`, by default those of the robot description beside it
        (RobotModel.arms_path(path)). T_world_root places the URDF's root link (default I).
        """
    def __repr__(self) -> str:
        ...
    def arm_with_gripper(self, gripper: str) -> int:
        """
        Index of the arm that carries the gripper ('vacuum', 'fingers').
        """
    def cartesian_path(self, arm: typing.Any, q0: typing.Any, T_world_tip_goal: typing.Any, step: typing.SupportsFloat | typing.SupportsIndex = 0.005, params: IkParams = ..., max_joint_jump: typing.SupportsFloat | typing.SupportsIndex = 0.2) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Joint path (K x dof, q0 first) moving the tip on a straight line to T_world_tip_goal
        (orientation by slerp), steps of at most `step` metres and 2 degrees, each by IK
        seeded with the previous configuration; 0 rows when a step fails or jumps by more
        than max_joint_jump radians.
        """
    def home(self, arm: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def inverse_kinematics(self, arm: typing.Any, T_world_tip: typing.Any, params: IkParams = ..., seed: typing.Any = None) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        Distinct joint solutions (within limits) putting the tip at T_world_tip; nearest to
        seed first. Empty when none was found.
        """
    def joint_names(self, arm: typing.Any) -> list[str]:
        ...
    def link_poses(self, q: typing.Any) -> dict:
        """
        World pose of every link, {name: 4x4}, with q one joint array per arm.
        """
    def lower_limits(self, arm: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def tip_link(self, arm: typing.Any) -> str:
        ...
    def tip_pose(self, arm: typing.Any, q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        World pose (4x4) of the arm's tip link at q.
        """
    def upper_limits(self, arm: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def velocity_limits(self, arm: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def within_limits(self, arm: typing.Any, q: typing.Any) -> bool:
        ...
    @property
    def T_world_root(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def arm_names(self) -> list[str]:
        ...
    @property
    def geometry_digest(self) -> str:
        """
        The URDF text with each mesh file name replaced by a hash of the file's content (the robot, wherever its files lie): part of the roadmap cache key.
        """
    @property
    def ik_solver_calls(self) -> int:
        ...
    @property
    def link_names(self) -> list[str]:
        ...
    @property
    def num_arms(self) -> int:
        ...
    @property
    def urdf_path(self) -> str:
        ...
class EnvironmentBox:
    """
    A solid box of the static environment.
    """
    def __repr__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def pose(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        4x4 pose of the box centre in the world
        """
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        full side lengths, metres
        """
class Environment:
    """
    Static obstacles: boxes in the world.
    """
    @staticmethod
    def table(T_world_table_top: typing.Any, table_size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], thickness: typing.SupportsFloat | typing.SupportsIndex) -> Environment:
        """
        A solid table (one box, 'table'): the cell without an opening.
        """
    @staticmethod
    def table_with_opening(T_world_table_top: typing.Any, table_size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], thickness: typing.SupportsFloat | typing.SupportsIndex, opening: Opening, wall_thickness: typing.SupportsFloat | typing.SupportsIndex = 0.01) -> Environment:
        """
        A table top (centre of its top surface at T_world_table_top) with the opening cut out
        as four slabs, and a receptacle (walls and floor) under the opening.
        """
    def __init__(self) -> None:
        ...
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    def add_box(self, name: str, pose: typing.Any, size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        """
        Adds a box (pose: 4x4 of its centre; size: full sides).
        """
    @property
    def boxes(self) -> list[EnvironmentBox]:
        ...
class CollisionWorldParams:
    """
    Settings of the collision world.
    
    Keyword arguments (defaults):
      acm_samples = 1000: random configurations sampled to find link pairs that never collide (0: none)
      seed = 0: seed of that sampling
      sample_pairs_between_arms = False: whether the sampling may disable pairs other than two links of the same arm
      mesh_padding = 0.001: link meshes grow by this distance, m
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('acm_samples', 'seed', 'sample_pairs_between_arms', 'mesh_padding')
    def __copy__(self) -> CollisionWorldParams:
        ...
    def __deepcopy__(self, arg0: dict) -> CollisionWorldParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, acm_samples: int = 1000, seed: int = 0, sample_pairs_between_arms: bool = False, mesh_padding: float = 0.001) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def acm_samples(self) -> int:
        """
        random configurations sampled to find link pairs that never collide (0: none)
        """
    @acm_samples.setter
    def acm_samples(self, arg1: typing.Any) -> None:
        ...
    @property
    def mesh_padding(self) -> float:
        """
        link meshes grow by this distance, m
        """
    @mesh_padding.setter
    def mesh_padding(self, arg1: typing.Any) -> None:
        ...
    @property
    def sample_pairs_between_arms(self) -> bool:
        """
        whether the sampling may disable pairs other than two links of the same arm
        """
    @sample_pairs_between_arms.setter
    def sample_pairs_between_arms(self, arg1: typing.Any) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        seed of that sampling
        """
    @seed.setter
    def seed(self, arg1: typing.Any) -> None:
        ...
class CollisionWorld:
    """
    FCL collision checking of both arms, the environment and the object; link meshes as their convex hulls (as PyBullet).
    """
    def __init__(self, robot: RobotModel, environment: Environment = ..., params: CollisionWorldParams = ...) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def allowed_link_pairs(self) -> list[tuple[str, str]]:
        ...
    def checked_link_pairs(self) -> list[tuple[str, str]]:
        ...
    def colliding_pairs(self, q: typing.Any) -> list[tuple[str, str]]:
        """
        The checked pairs in collision ('link:<name>', 'env:<name>').
        """
    def collision_links(self) -> list[str]:
        ...
    def in_collision(self, q: typing.Any) -> bool:
        """
        True when a checked pair collides; q: one joint array per arm.
        """
    def min_distance(self, q: typing.Any) -> float:
        """
        Smallest distance over the checked pairs, metres (0 in collision).
        """
    def tip_in_collision(self, arm: typing.Any, T_world_tip: typing.Any) -> bool:
        """
        True when a link that moves rigidly with the arm's tip (the gripper) collides with the environment, the tip at T_world_tip (4x4): no configuration needed; the rest of the arm is not checked.
        """
    def tips_collide(self, a: typing.Any, T_world_tip_a: typing.Any, b: typing.Any, T_world_tip_b: typing.Any) -> bool:
        """
        True when the two arms' grippers (the links rigid with each tip) meet, the tips at T_world_tip_a and T_world_tip_b (4x4): no configuration needed (a handoff's cup and hand, both holding the object, meet wherever the exchange is made).
        """
    @property
    def collision_checks(self) -> int:
        ...
class MotionCheckParams:
    """
    Density of the collision checks along a motion.
    
    Keyword arguments (defaults):
      max_joint_step = 0.017453292519943295: no joint moves more than this between checked states, radians
      max_cartesian_step = 0.01: no point of the tool or the carried object moves more than this, m
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('max_joint_step', 'max_cartesian_step')
    def __copy__(self) -> MotionCheckParams:
        ...
    def __deepcopy__(self, arg0: dict) -> MotionCheckParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, max_joint_step: float = 0.017453292519943295, max_cartesian_step: float = 0.01) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def max_cartesian_step(self) -> float:
        """
        no point of the tool or the carried object moves more than this, m
        """
    @max_cartesian_step.setter
    def max_cartesian_step(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_joint_step(self) -> float:
        """
        no joint moves more than this between checked states, radians
        """
    @max_joint_step.setter
    def max_joint_step(self, arg1: typing.Any) -> None:
        ...
class RoadmapQueryParams:
    """
    Limits of one roadmap query.
    
    Keyword arguments (defaults):
      connect_k = 10: roadmap nodes the start and goal connect to
      max_searches = 200: shortest-path searches, each after invalidating a colliding edge
      time_limit = 5.0: seconds before giving up
      check = MotionCheckParams(max_joint_step=0.017453292519943295, max_cartesian_step=0.01): density of the edge checks
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('connect_k', 'max_searches', 'time_limit', 'check')
    def __copy__(self) -> RoadmapQueryParams:
        ...
    def __deepcopy__(self, arg0: dict) -> RoadmapQueryParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, connect_k: int = 10, max_searches: int = 200, time_limit: float = 5.0, check: MotionCheckParams | dict = ...) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def check(self) -> MotionCheckParams:
        """
        density of the edge checks
        """
    @check.setter
    def check(self, arg1: typing.Any) -> None:
        ...
    @property
    def connect_k(self) -> int:
        """
        roadmap nodes the start and goal connect to
        """
    @connect_k.setter
    def connect_k(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_searches(self) -> int:
        """
        shortest-path searches, each after invalidating a colliding edge
        """
    @max_searches.setter
    def max_searches(self, arg1: typing.Any) -> None:
        ...
    @property
    def time_limit(self) -> float:
        """
        seconds before giving up
        """
    @time_limit.setter
    def time_limit(self, arg1: typing.Any) -> None:
        ...
class SealCapacity:
    """
    What the suction seal bears: pull, shear and moment, combined linearly (newtons, N m).
    
    Keyword arguments (defaults):
      holding_force = 30.0: pull-off force along the cup's axis, N
      shear_coefficient = 0.8: shear capacity = this x holding_force
      moment_capacity = 1.0: moment about the cup's face, N m
      safety_factor = 1.5: the static load is multiplied by this (>= 1) before it is compared
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('holding_force', 'shear_coefficient', 'moment_capacity', 'safety_factor')
    def __copy__(self) -> SealCapacity:
        ...
    def __deepcopy__(self, arg0: dict) -> SealCapacity:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, holding_force: float = 30.0, shear_coefficient: float = 0.8, moment_capacity: float = 1.0, safety_factor: float = 1.5) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def holding_force(self) -> float:
        """
        pull-off force along the cup's axis, N
        """
    @holding_force.setter
    def holding_force(self, arg1: typing.Any) -> None:
        ...
    @property
    def moment_capacity(self) -> float:
        """
        moment about the cup's face, N m
        """
    @moment_capacity.setter
    def moment_capacity(self, arg1: typing.Any) -> None:
        ...
    @property
    def safety_factor(self) -> float:
        """
        the static load is multiplied by this (>= 1) before it is compared
        """
    @safety_factor.setter
    def safety_factor(self, arg1: typing.Any) -> None:
        ...
    @property
    def shear_coefficient(self) -> float:
        """
        shear capacity = this x holding_force
        """
    @shear_coefficient.setter
    def shear_coefficient(self, arg1: typing.Any) -> None:
        ...
class GripCapacity:
    """
    What the two-finger grip bears: the pads' friction against the weight in their plane and their torsional friction against its twist about the closing axis.
    
    Keyword arguments (defaults):
      grip_force = 70.0: each finger's squeeze, N (the Panda hand's continuous grasping force)
      friction = 0.5: friction coefficient of the pads on the object (a design value for unknown objects)
      pad_radius = 0.018: half a pad's contact patch (effective): its torsional friction is friction x grip_force x this, the moment its pressure bears grip_force x this, m
      safety_factor = 1.5: the static load is multiplied by this (>= 1) before it is compared
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('grip_force', 'friction', 'pad_radius', 'safety_factor')
    def __copy__(self) -> GripCapacity:
        ...
    def __deepcopy__(self, arg0: dict) -> GripCapacity:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, grip_force: float = 70.0, friction: float = 0.5, pad_radius: float = 0.018, safety_factor: float = 1.5) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def friction(self) -> float:
        """
        friction coefficient of the pads on the object (a design value for unknown objects)
        """
    @friction.setter
    def friction(self, arg1: typing.Any) -> None:
        ...
    @property
    def grip_force(self) -> float:
        """
        each finger's squeeze, N (the Panda hand's continuous grasping force)
        """
    @grip_force.setter
    def grip_force(self, arg1: typing.Any) -> None:
        ...
    @property
    def pad_radius(self) -> float:
        """
        half a pad's contact patch (effective): its torsional friction is friction x grip_force x this, the moment its pressure bears grip_force x this, m
        """
    @pad_radius.setter
    def pad_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def safety_factor(self) -> float:
        """
        the static load is multiplied by this (>= 1) before it is compared
        """
    @safety_factor.setter
    def safety_factor(self, arg1: typing.Any) -> None:
        ...
class ObjectLoad:
    """
    The object's weight as the planner knows it (mass 0: unknown, not checked).
    
    Keyword arguments (defaults):
      mass = 0.0: kilograms
      center_of_mass = (0.0, 0.0, 0.0): object frame, metres
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('mass', 'center_of_mass')
    def __copy__(self) -> ObjectLoad:
        ...
    def __deepcopy__(self, arg0: dict) -> ObjectLoad:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, mass: float = 0.0, center_of_mass: tuple[float, float, float] | numpy.ndarray[typing.Any, numpy.dtype[typing.Any]] = ...) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def center_of_mass(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        object frame, metres
        """
    @center_of_mass.setter
    def center_of_mass(self, arg1: typing.Any) -> None:
        ...
    @property
    def mass(self) -> float:
        """
        kilograms
        """
    @mass.setter
    def mass(self, arg1: typing.Any) -> None:
        ...
class GraspLoad:
    """
    The static load of the object's weight on a grasp, at the tool frame's origin, in the tool frame (newtons, N m).
    """
    def __init__(self, force: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], moment: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        """
        A load as measured (a wrist's reading less the gripper's own weight): the force on the tool and the moment about its origin, in the tool frame.
        """
    def __repr__(self) -> str:
        ...
    @property
    def force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def moment(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def pull(self) -> float:
        """
        along the tool's +z (a pull off the seal), N; 0 when pressed on
        """
    @property
    def shear(self) -> float:
        """
        across the tool's z, N
        """
class PlannerParams:
    """
    Settings of the manipulation planner (metres, seconds).
    
    Keyword arguments (defaults):
      roadmap_nodes = 5000: milestones of each arm's PRM* roadmap
      cache_dir = '': roadmap cache folder ('' = build every time)
      seed = 0: seed of roadmaps, IK restarts and handoff samples
      time_limit = 30.0: the search gives up after this long
      approach_distance = 0.06: straight approach to a grasp and retreat from it, along the tool's z
      lift_height = 0.1: straight-up lift after a pick
      support_clearance = 0.005: contact with the support is ignored this close above it during the lift
      release_height = 0.01: height above the target pose at which the object is released
      preplace_clearance = 0.02: clearance above the table top where the straight-down insertion starts
      insertion_depth = 0.03: a shortened insertion must bring the object's lowest point this far below the top
      insertion_clearance = 0.003: a shortened insertion ends this far above the first colliding pose
      max_release_height = inf: the release sought: the object at most this far above its placement when let go (higher solutions are kept while none meets it; inf: the first solution)
      release_search_placements = 300: with a higher solution in hand, the search tries this many more placements
      max_grasps = 100: vacuum grasps tried, best first
      max_finger_grasps = 10: finger grasps tried per handoff pose
      handoff_samples = 12: object poses sampled for handoffs per vacuum grasp
      hand_picks = True: with no vacuum plan over S u U, the right hand picks and places ('hand-place')
      handoff_centre = (0.45, 0.0, 1.1): centre of the box of handoff positions
      handoff_half_extent = (0.1, 0.1, 0.1): half-extents of the box of handoff positions
      cartesian_step = 0.005: step of the straight-line motions
      ik = IkParams(max_attempts=40, max_solutions=4, min_solution_distance=0.2, position_tolerance=0.0001, orientation_tolerance=0.001, max_iterations=300, seed=0): inverse kinematics
      query = RoadmapQueryParams(connect_k=10, max_searches=200, time_limit=5.0, check=MotionCheckParams(max_joint_step=0.017453292519943295, max_cartesian_step=0.01)): limits of each roadmap query
      world = CollisionWorldParams(acm_samples=1000, seed=0, sample_pairs_between_arms=False, mesh_padding=0.004): the collision world (mesh padding, allowed collisions)
      roadmap_build_resolution = 0.05: joint-space step of the edge checks while a roadmap is grown, radians
      seal = SealCapacity(holding_force=30.0, shear_coefficient=0.8, moment_capacity=1.0, safety_factor=1.5): what the suction seal bears (every carried configuration)
      grip = GripCapacity(grip_force=70.0, friction=0.5, pad_radius=0.018, safety_factor=1.5): what the finger grip bears (every carried configuration)
      load_check_step = 0.05: largest joint step between the states where a carried path's load is checked, rad
    """
    __hash__: typing.ClassVar[None] = None
    _fields: typing.ClassVar[tuple] = ('roadmap_nodes', 'cache_dir', 'seed', 'time_limit', 'approach_distance', 'lift_height', 'support_clearance', 'release_height', 'preplace_clearance', 'insertion_depth', 'insertion_clearance', 'max_release_height', 'release_search_placements', 'max_grasps', 'max_finger_grasps', 'handoff_samples', 'hand_picks', 'handoff_centre', 'handoff_half_extent', 'cartesian_step', 'ik', 'query', 'world', 'roadmap_build_resolution', 'seal', 'grip', 'load_check_step')
    def __copy__(self) -> PlannerParams:
        ...
    def __deepcopy__(self, arg0: dict) -> PlannerParams:
        ...
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, roadmap_nodes: int = 5000, cache_dir: str = '', seed: int = 0, time_limit: float = 30.0, approach_distance: float = 0.06, lift_height: float = 0.1, support_clearance: float = 0.005, release_height: float = 0.01, preplace_clearance: float = 0.02, insertion_depth: float = 0.03, insertion_clearance: float = 0.003, max_release_height: float = ..., release_search_placements: int = 300, max_grasps: int = 100, max_finger_grasps: int = 10, handoff_samples: int = 12, hand_picks: bool = True, handoff_centre: tuple[float, float, float] | numpy.ndarray[typing.Any, numpy.dtype[typing.Any]] = ..., handoff_half_extent: tuple[float, float, float] | numpy.ndarray[typing.Any, numpy.dtype[typing.Any]] = ..., cartesian_step: float = 0.005, ik: IkParams | dict = ..., query: RoadmapQueryParams | dict = ..., world: CollisionWorldParams | dict = ..., roadmap_build_resolution: float = 0.05, seal: SealCapacity | dict = ..., grip: GripCapacity | dict = ..., load_check_step: float = 0.05) -> None:
        """
        Every field by keyword; the rest keep their defaults (nested settings: an instance, or a mapping of the fields to change).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def validate(self) -> None:
        """
        Raises ValueError naming the first field out of range.
        """
    @property
    def approach_distance(self) -> float:
        """
        straight approach to a grasp and retreat from it, along the tool's z
        """
    @approach_distance.setter
    def approach_distance(self, arg1: typing.Any) -> None:
        ...
    @property
    def cache_dir(self) -> str:
        """
        roadmap cache folder ('' = build every time)
        """
    @cache_dir.setter
    def cache_dir(self, arg1: typing.Any) -> None:
        ...
    @property
    def cartesian_step(self) -> float:
        """
        step of the straight-line motions
        """
    @cartesian_step.setter
    def cartesian_step(self, arg1: typing.Any) -> None:
        ...
    @property
    def grip(self) -> GripCapacity:
        """
        what the finger grip bears (every carried configuration)
        """
    @grip.setter
    def grip(self, arg1: typing.Any) -> None:
        ...
    @property
    def hand_picks(self) -> bool:
        """
        with no vacuum plan over S u U, the right hand picks and places ('hand-place')
        """
    @hand_picks.setter
    def hand_picks(self, arg1: typing.Any) -> None:
        ...
    @property
    def handoff_centre(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        centre of the box of handoff positions
        """
    @handoff_centre.setter
    def handoff_centre(self, arg1: typing.Any) -> None:
        ...
    @property
    def handoff_half_extent(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        half-extents of the box of handoff positions
        """
    @handoff_half_extent.setter
    def handoff_half_extent(self, arg1: typing.Any) -> None:
        ...
    @property
    def handoff_samples(self) -> int:
        """
        object poses sampled for handoffs per vacuum grasp
        """
    @handoff_samples.setter
    def handoff_samples(self, arg1: typing.Any) -> None:
        ...
    @property
    def ik(self) -> IkParams:
        """
        inverse kinematics
        """
    @ik.setter
    def ik(self, arg1: typing.Any) -> None:
        ...
    @property
    def insertion_clearance(self) -> float:
        """
        a shortened insertion ends this far above the first colliding pose
        """
    @insertion_clearance.setter
    def insertion_clearance(self, arg1: typing.Any) -> None:
        ...
    @property
    def insertion_depth(self) -> float:
        """
        a shortened insertion must bring the object's lowest point this far below the top
        """
    @insertion_depth.setter
    def insertion_depth(self, arg1: typing.Any) -> None:
        ...
    @property
    def lift_height(self) -> float:
        """
        straight-up lift after a pick
        """
    @lift_height.setter
    def lift_height(self, arg1: typing.Any) -> None:
        ...
    @property
    def load_check_step(self) -> float:
        """
        largest joint step between the states where a carried path's load is checked, rad
        """
    @load_check_step.setter
    def load_check_step(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_finger_grasps(self) -> int:
        """
        finger grasps tried per handoff pose
        """
    @max_finger_grasps.setter
    def max_finger_grasps(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_grasps(self) -> int:
        """
        vacuum grasps tried, best first
        """
    @max_grasps.setter
    def max_grasps(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_release_height(self) -> float:
        """
        the release sought: the object at most this far above its placement when let go (higher solutions are kept while none meets it; inf: the first solution)
        """
    @max_release_height.setter
    def max_release_height(self, arg1: typing.Any) -> None:
        ...
    @property
    def preplace_clearance(self) -> float:
        """
        clearance above the table top where the straight-down insertion starts
        """
    @preplace_clearance.setter
    def preplace_clearance(self, arg1: typing.Any) -> None:
        ...
    @property
    def query(self) -> RoadmapQueryParams:
        """
        limits of each roadmap query
        """
    @query.setter
    def query(self, arg1: typing.Any) -> None:
        ...
    @property
    def release_height(self) -> float:
        """
        height above the target pose at which the object is released
        """
    @release_height.setter
    def release_height(self, arg1: typing.Any) -> None:
        ...
    @property
    def release_search_placements(self) -> int:
        """
        with a higher solution in hand, the search tries this many more placements
        """
    @release_search_placements.setter
    def release_search_placements(self, arg1: typing.Any) -> None:
        ...
    @property
    def roadmap_build_resolution(self) -> float:
        """
        joint-space step of the edge checks while a roadmap is grown, radians
        """
    @roadmap_build_resolution.setter
    def roadmap_build_resolution(self, arg1: typing.Any) -> None:
        ...
    @property
    def roadmap_nodes(self) -> int:
        """
        milestones of each arm's PRM* roadmap
        """
    @roadmap_nodes.setter
    def roadmap_nodes(self, arg1: typing.Any) -> None:
        ...
    @property
    def seal(self) -> SealCapacity:
        """
        what the suction seal bears (every carried configuration)
        """
    @seal.setter
    def seal(self, arg1: typing.Any) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        seed of roadmaps, IK restarts and handoff samples
        """
    @seed.setter
    def seed(self, arg1: typing.Any) -> None:
        ...
    @property
    def support_clearance(self) -> float:
        """
        contact with the support is ignored this close above it during the lift
        """
    @support_clearance.setter
    def support_clearance(self, arg1: typing.Any) -> None:
        ...
    @property
    def time_limit(self) -> float:
        """
        the search gives up after this long
        """
    @time_limit.setter
    def time_limit(self, arg1: typing.Any) -> None:
        ...
    @property
    def world(self) -> CollisionWorldParams:
        """
        the collision world (mesh padding, allowed collisions)
        """
    @world.setter
    def world(self, arg1: typing.Any) -> None:
        ...
class PlanningObject:
    """
    The object for the planner: geometry of S ∪ U and of S, and pose.
    """
    @staticmethod
    def box(size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], T_world_object: typing.Any) -> PlanningObject:
        """
        A box of full sides `size`, completely known.
        """
    @staticmethod
    def from_model(model: ObjectModel, conservative: bool = True) -> PlanningObject:
        """
        The model's geometry: S u U and S; conservative=False: S stands for the whole
        object (no U).
        """
    @property
    def T_world_object(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def load(self) -> ObjectLoad:
        """
        the object's weight and centre of mass as known (mass 0: loads not checked)
        """
    @load.setter
    def load(self, arg1: ObjectLoad) -> None:
        ...
class Action:
    """
    One step of a plan.
    """
    def __repr__(self) -> str:
        ...
    @property
    def arm(self) -> str:
        ...
    @property
    def carrying(self) -> bool:
        ...
    @property
    def grasp(self) -> Grasp:
        ...
    @property
    def label(self) -> str:
        ...
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def type(self) -> str:
        ...
class Plan:
    """
    A pick-place or pick-handoff-place plan.
    """
    def __repr__(self) -> str:
        ...
    @property
    def T_left_tool_object(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the object in the left tip's frame while the left arm carries it
        """
    @property
    def T_right_tool_object(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the object in the right tip's frame after the handoff (hoff-place)
        """
    @property
    def actions(self) -> list[Action]:
        ...
    @property
    def finger_grasp(self) -> Grasp:
        ...
    @property
    def mode(self) -> str:
        ...
    @property
    def placement(self) -> Placement:
        ...
    @property
    def release_height(self) -> float:
        """
        the object's lowest point above its placement when let go, metres
        """
    @property
    def vacuum_grasp(self) -> Grasp:
        ...
class PlanStats:
    """
    Statistics of a plan call.
    """
    def __repr__(self) -> str:
        ...
    @property
    def collision_checks(self) -> int:
        ...
    @property
    def edges_invalidated(self) -> int:
        ...
    @property
    def grasps_tried(self) -> int:
        ...
    @property
    def handoffs_tried(self) -> int:
        ...
    @property
    def high_releases(self) -> int:
        """
        solutions found that released above max_release_height
        """
    @property
    def ik_calls(self) -> int:
        ...
    @property
    def nodes_invalidated(self) -> int:
        ...
    @property
    def placements_tried(self) -> int:
        """
        calls of the place stage
        """
    @property
    def planning_time(self) -> float:
        ...
    @property
    def rejections(self) -> dict[str, int]:
        """
        Candidates given up, by the stage that rejected them.
        """
    @property
    def roadmap_queries(self) -> int:
        ...
class PlanStatus:
    """
    How a planning call ended; str() gives its name.
    
    Members:
    
      SOLVED : a plan was found
    
      NO_SOLUTION : the time limit or the candidates ran out
    
      NOT_SOLVABLE : nothing to plan for (no placement fits the object's estimate)
    """
    NOT_SOLVABLE: typing.ClassVar[PlanStatus]
    NO_SOLUTION: typing.ClassVar[PlanStatus]
    SOLVED: typing.ClassVar[PlanStatus]
    __members__: typing.ClassVar[dict[str, PlanStatus]]
    @typing.overload
    def __eq__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @typing.overload
    def __str__(self) -> str:
        ...
    @typing.overload
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PlanResult:
    """
    How a planning call ended, the plan and the statistics.
    """
    def __repr__(self) -> str:
        ...
    @property
    def plan(self) -> Plan:
        ...
    @property
    def solved(self) -> bool:
        """
        status is PlanStatus.SOLVED
        """
    @property
    def stats(self) -> PlanStats:
        ...
    @property
    def status(self) -> PlanStatus:
        ...
class RoadmapProgress:
    """
    How far the build of one arm's roadmap is.
    """
    def __repr__(self) -> str:
        ...
    @property
    def arm(self) -> int:
        """
        arm index (0 left, 1 right)
        """
    @property
    def done(self) -> bool:
        """
        the last report of this build
        """
    @property
    def loaded(self) -> bool:
        """
        read from the cache, not grown
        """
    @property
    def milestones(self) -> int:
        """
        grown so far
        """
    @property
    def seconds(self) -> float:
        """
        since the build or load started
        """
    @property
    def target(self) -> int:
        """
        milestones to grow
        """
class ManipulationPlanner:
    """
    Pick-place and pick-handoff-place search on PRM* roadmaps.
    """
    def __init__(self, robot: RobotModel, environment: Environment, params: PlannerParams = ..., roadmap_environment: Environment = None, progress: typing.Any = None) -> None:
        """
        Builds (or loads) both arms' roadmaps at the same time. roadmap_environment: the environment the roadmaps are built in (default: environment), e.g. the cell without the opening so that one cached roadmap serves every opening; queries check every edge against `environment` itself. progress: called on this thread with each RoadmapProgress (about 4 a second per arm while growing, and once per arm when done); returning False, raising, or Ctrl-C cancels the build, which then caches nothing.
        """
    def colliding_pairs(self, q_left: typing.Any, q_right: typing.Any, model: typing.Any = None, attached_to: typing.Any = None, conservative: bool = True, check_environment: bool = True) -> list[tuple[str, str]]:
        """
        The checked pairs in collision at (q_left, q_right), with the object (S | U, or S) standing at its pose or carried by `attached_to` (where it is now): why a candidate was rejected.
        """
    def plan(self, model: typing.Any, vacuum_grasps: collections.abc.Sequence[Grasp], finger_grasps: collections.abc.Sequence[Grasp], placements: collections.abc.Sequence[Placement], q_left: typing.Any, q_right: typing.Any, conservative: bool = True, hand_pick_grasps: collections.abc.Sequence[Grasp] | None = None) -> PlanResult:
        ...
    def plan_holding(self, model: typing.Any, held: Grasp, finger_grasps: collections.abc.Sequence[Grasp], placements: collections.abc.Sequence[Placement], q_left: typing.Any, q_right: typing.Any, conservative: bool = True) -> PlanResult:
        """
        Plans the rest of the task with the object held with `held` (a vacuum grasp: the left arm places or hands off; a finger grasp: the right arm places); the model's pose is the object's pose in the hand now.
        """
    def plan_move_holding(self, model: typing.Any, held: Grasp, T_world_object_goal: typing.Any, q_left: typing.Any, q_right: typing.Any) -> PlanResult:
        """
        A roadmap motion of the arm holding the object with `held` that brings it to `T_world_object_goal` (a sensing viewpoint), checked over S | U.
        """
    def plan_pick(self, model: typing.Any, vacuum_grasps: collections.abc.Sequence[Grasp], q_left: typing.Any, q_right: typing.Any) -> PlanResult:
        """
        A task-agnostic pick: the first vacuum grasp (best first) the left arm can reach, approach, attach and lift, with no regard for the placement (mode 'pick').
        """
    def roadmap_cache_file(self, arm: typing.Any) -> str:
        """
        The roadmap's file in the cache ('' without a cache directory).
        """
    def roadmap_edges(self, arm: typing.Any) -> list[tuple[int, int]]:
        ...
    def roadmap_loaded(self, arm: typing.Any) -> bool:
        ...
    def roadmap_nodes(self, arm: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def roadmap_seconds(self, arm: typing.Any) -> float:
        ...
    def verify(self, plan: Plan, model: typing.Any, q_left: typing.Any, q_right: typing.Any, conservative: bool = True, max_joint_step: typing.SupportsFloat | typing.SupportsIndex = 0.017453292519943295, max_cartesian_step: typing.SupportsFloat | typing.SupportsIndex = 0.01, held_by: typing.Any = None) -> str:
        """
        Re-checks every path densely with the object attached; '' when collision-free. held_by: the arm holding the object at the start (plans of plan_holding).
        """
    @property
    def params(self) -> PlannerParams:
        ...
def assess_seal(surface: typing.Any, params: SuctionSealParams = ..., noise: typing.SupportsFloat | typing.SupportsIndex = 0.0, spacing: typing.SupportsFloat | typing.SupportsIndex = 0.0, fit_radius: typing.SupportsFloat | typing.SupportsIndex = 0.0, support_margin: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> SealAssessment:
    """
    Judges the surface sampled by `surface` (Nx3 points in the cup's frame: origin at the face's centre, +z the axis into the surface) under the cup; `noise` is the points' RMS error, allowed on top of the roughness; `spacing` how far apart they lie (0: dense); `fit_radius` how far from the axis they are fitted (0: the lip's radius); `support_margin` how far out the rim band that must hold points moves.
    """
def back_project(intrinsics: CameraIntrinsics, depth: typing.Any, mask: typing.Any = None, T_world_camera: typing.Any = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
    """
    Back-projects the valid pixels of an HxW depth image (metres; 0 or NaN = no return),
    restricted to a mask when given, to an Nx3 cloud in the camera frame, or in the world
    frame when T_world_camera (4x4, camera to world) is given.
    """
def build_info() -> dict:
    """
    The cplace version and the libraries this build was compiled against, with their versions.
    """
def grasp_load(T_world_tool: typing.Any, com_world: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], mass: typing.SupportsFloat | typing.SupportsIndex) -> GraspLoad:
    """
    The load of `mass` kg, centre of mass at `com_world`, on a tool at `T_world_tool`.
    """
def grip_utilization(load: GraspLoad, capacity: GripCapacity = ...) -> float:
    """
    The share of the grip's capacity the load uses, safety factor included (<= 1: holds).
    """
def load_bound(model: ObjectModel, density: typing.SupportsFloat | typing.SupportsIndex) -> ObjectLoad:
    """
    A bound on the model's load before anything weighed it: `density` (kg/m^3) filling all of S u U, the centre of mass at its centroid (object frame).
    """
def next_best_view(model: ObjectModel, candidate_T_camera_object: typing.Any, intrinsics: CameraIntrinsics) -> int:
    """
    Index of the candidate with the largest next_best_view_scores (the first of equals).
    """
def next_best_view_scores(model: ObjectModel, candidate_T_camera_object: typing.Any, intrinsics: CameraIntrinsics, occluder_depth: typing.Any = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    For each candidate object pose in the camera frame ((K, 4, 4) or a list of 4x4), the
    number of U voxels visible in front of S rendered as voxel cubes. The best view has the
    largest score. occluder_depth: None, or per candidate an HxW depth image (metres; 0 where
    nothing) of what else stands in front of the object there, e.g. the robot's own body at
    the viewpoint's configuration, or None; U voxels behind it do not count.
    """
def project_points(intrinsics: CameraIntrinsics, points: typing.Any, T_world_camera: typing.Any = None) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
    """
    Projects Nx3 points (world frame when T_world_camera is given, else camera frame).
    Returns (pixels Nx2 as (u, v), depth N); pixels are NaN where depth <= 0.
    """
def seal_utilization(load: GraspLoad, capacity: SealCapacity = ...) -> float:
    """
    The share of the seal's capacity the load uses, safety factor included (<= 1: holds).
    """
__version__: str = '0.1.0'
