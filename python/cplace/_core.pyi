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
