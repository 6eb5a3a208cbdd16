"""cplace: task-driven perception and manipulation for constrained placement of unknown objects.

The geometry, perception and planning core is C++ (``cplace._core``); this package re-exports it
and adds configuration, the simulated world and the perception-planning loop.
"""

from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as _distribution_version

from ._core import (
    Action,
    ArmSpec,
    CameraIntrinsics,
    CollisionWorld,
    CollisionWorldParams,
    Environment,
    EnvironmentBox,
    FingerGraspParams,
    FingerGraspSampler,
    Grasp,
    GraspSamplingStats,
    IkParams,
    ManipulationPlanner,
    MeshRasterizer,
    ObjectModel,
    ObjectModelParams,
    Opening,
    OrientedBox,
    Placement,
    PlacementGenerator,
    PlacementParams,
    Plan,
    PlannerParams,
    PlanningObject,
    PlanResult,
    PlanStats,
    RobotModel,
    Tracker,
    TrackerParams,
    TrackingResult,
    VacuumGraspParams,
    VacuumGraspSampler,
    ViewUpdate,
    back_project,
    build_info,
    next_best_view,
    next_best_view_scores,
    project_points,
)

try:
    __version__ = _distribution_version("cplace")
except PackageNotFoundError:  # running from a source tree without an installed distribution
    from ._core import __version__

__all__ = [
    "Action",
    "ArmSpec",
    "CameraIntrinsics",
    "CollisionWorld",
    "CollisionWorldParams",
    "Environment",
    "EnvironmentBox",
    "FingerGraspParams",
    "FingerGraspSampler",
    "Grasp",
    "GraspSamplingStats",
    "IkParams",
    "ManipulationPlanner",
    "MeshRasterizer",
    "ObjectModel",
    "ObjectModelParams",
    "Opening",
    "OrientedBox",
    "Placement",
    "PlacementGenerator",
    "PlacementParams",
    "Plan",
    "PlanResult",
    "PlanStats",
    "PlannerParams",
    "PlanningObject",
    "RobotModel",
    "Tracker",
    "TrackerParams",
    "TrackingResult",
    "VacuumGraspParams",
    "VacuumGraspSampler",
    "ViewUpdate",
    "__version__",
    "back_project",
    "build_info",
    "next_best_view",
    "next_best_view_scores",
    "project_points",
]
