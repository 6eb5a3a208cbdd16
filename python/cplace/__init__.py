"""cplace: task-driven perception and manipulation for constrained placement of unknown objects.

The geometry, perception and planning core is C++ (``cplace._core``); this package re-exports it
and adds configuration, the simulated world and the perception-planning loop.
"""

from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as _distribution_version

from ._core import (
    CameraIntrinsics,
    MeshRasterizer,
    back_project,
    build_info,
    project_points,
)

try:
    __version__ = _distribution_version("cplace")
except PackageNotFoundError:  # running from a source tree without an installed distribution
    from ._core import __version__

__all__ = [
    "CameraIntrinsics",
    "MeshRasterizer",
    "__version__",
    "back_project",
    "build_info",
    "project_points",
]
