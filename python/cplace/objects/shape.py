"""Rigid object shapes: convex parts for physics and mass, a triangle surface for rendering.

Every object is described in its own *canonical frame*: the origin is the centre of its
bounding box and the box's sides lie along x, y and z. The canonical dimensions a <= b <= c
(the paper's three dimensions that decide which approach directions an opening admits) are
the box's extents, sorted. Built-in objects stand upright along +z in this frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import trimesh
from scipy.spatial import ConvexHull


def _check_points(points: np.ndarray, name: str) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < 4:
        raise ValueError(f"{name}: expected an Nx3 array of at least 4 points, got {points.shape}")
    if not np.all(np.isfinite(points)):
        raise ValueError(f"{name}: expected finite coordinates")
    return points


def convex_hull_mesh(points: np.ndarray) -> trimesh.Trimesh:
    """The convex hull of `points` as a closed, outward-oriented triangle mesh."""
    hull = ConvexHull(_check_points(points, "points"))
    mesh = trimesh.Trimesh(hull.points[hull.vertices], process=False)
    remap = np.full(len(hull.points), -1)
    remap[hull.vertices] = np.arange(len(hull.vertices))
    faces = remap[hull.simplices]
    # Orient every triangle so that its normal agrees with the hull facet's outward normal.
    v = mesh.vertices
    normals = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
    flip = np.einsum("ij,ij->i", normals, hull.equations[:, :3]) < 0
    faces[flip] = faces[flip][:, ::-1]
    return trimesh.Trimesh(v, faces, process=False)


@dataclass(frozen=True, eq=False)
class ObjectShape:
    """A rigid object: convex parts (physics and mass), a surface mesh (rendering), a mass.

    `parts` are vertex arrays of convex pieces whose interiors do not overlap; their union is
    the object's solid. `surface_vertices`/`surface_triangles` are what a camera sees (for the
    built-in objects, the union of the parts' hulls). Density is uniform over the parts.
    """

    name: str
    parts: tuple[np.ndarray, ...]
    mass: float
    surface_vertices: np.ndarray
    surface_triangles: np.ndarray
    rgba: tuple[float, float, float, float] = (0.8, 0.3, 0.2, 1.0)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("name: expected a non-empty string")
        if not np.isfinite(self.mass) or self.mass <= 0:
            raise ValueError(f"mass: expected a positive number of kilograms, got {self.mass!r}")
        if len(self.parts) == 0:
            raise ValueError("parts: expected at least one convex part")
        for i, part in enumerate(self.parts):
            _check_points(part, f"parts[{i}]")
        tris = np.asarray(self.surface_triangles)
        verts = np.asarray(self.surface_vertices)
        if verts.ndim != 2 or verts.shape[1] != 3:
            raise ValueError(f"surface_vertices: expected Nx3, got {verts.shape}")
        if tris.ndim != 2 or tris.shape[1] != 3 or tris.min() < 0 or tris.max() >= len(verts):
            raise ValueError("surface_triangles: expected Mx3 indices into surface_vertices")

    @classmethod
    def from_parts(
        cls,
        name: str,
        parts: list[np.ndarray],
        mass: float,
        rgba: tuple[float, float, float, float] = (0.8, 0.3, 0.2, 1.0),
    ) -> ObjectShape:
        """An object whose surface is the union of its convex parts, in its canonical frame."""
        parts = [_check_points(p, f"parts[{i}]") for i, p in enumerate(parts)]
        allpts = np.vstack(parts)
        centre = 0.5 * (allpts.min(axis=0) + allpts.max(axis=0))
        parts = [p - centre for p in parts]
        hulls = [convex_hull_mesh(p) for p in parts]
        surface = trimesh.util.concatenate(hulls)
        return cls(
            name=name,
            parts=tuple(np.asarray(h.vertices) for h in hulls),
            mass=float(mass),
            surface_vertices=np.asarray(surface.vertices, dtype=np.float64),
            surface_triangles=np.asarray(surface.faces, dtype=np.int64),
            rgba=rgba,
        )

    @cached_property
    def part_meshes(self) -> tuple[trimesh.Trimesh, ...]:
        return tuple(convex_hull_mesh(p) for p in self.parts)

    @cached_property
    def hull_vertices(self) -> np.ndarray:
        """Vertices of the convex hull of the whole object (its support on any plane)."""
        allpts = np.vstack(self.parts)
        hull = ConvexHull(allpts)
        return allpts[hull.vertices]

    @cached_property
    def volume(self) -> float:
        return float(sum(m.volume for m in self.part_meshes))

    @cached_property
    def center_of_mass(self) -> np.ndarray:
        """Centre of mass in the canonical frame (uniform density over the parts)."""
        vols = np.array([m.volume for m in self.part_meshes])
        centres = np.array([m.center_mass for m in self.part_meshes])
        return (vols[:, None] * centres).sum(axis=0) / vols.sum()

    @cached_property
    def inertia(self) -> np.ndarray:
        """3x3 inertia tensor about the centre of mass, canonical axes, kg m^2."""
        density = self.mass / self.volume
        total = np.zeros((3, 3))
        com = self.center_of_mass
        for mesh in self.part_meshes:
            m = mesh.volume * density
            d = mesh.center_mass - com
            total += mesh.moment_inertia * density + m * (d @ d * np.eye(3) - np.outer(d, d))
        return total

    @cached_property
    def extents(self) -> np.ndarray:
        """Side lengths of the bounding box along the canonical x, y, z axes (metres)."""
        allpts = np.vstack(self.parts)
        return allpts.max(axis=0) - allpts.min(axis=0)

    @property
    def canonical_dimensions(self) -> tuple[float, float, float]:
        """The three canonical dimensions a <= b <= c (metres)."""
        a, b, c = sorted(float(e) for e in self.extents)
        return (a, b, c)

    def surface_points_world(self, T_world_object: np.ndarray) -> np.ndarray:
        v = self.surface_vertices
        return v @ T_world_object[:3, :3].T + T_world_object[:3, 3]

    def hull_points_world(self, T_world_object: np.ndarray) -> np.ndarray:
        v = self.hull_vertices
        return v @ T_world_object[:3, :3].T + T_world_object[:3, 3]
