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
