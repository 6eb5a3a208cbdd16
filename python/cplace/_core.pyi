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
    def __init__(
        self,
        resolution: float = 0.005,
        max_dim: float = 0.30,
        correspondence_threshold: float = 0.0,
        table_margin: float = 0.002,
        depth_margin: float = 0.002,
        carve_footprint: int = 1,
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
