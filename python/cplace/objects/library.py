"""The built-in objects: the paper's five YCB objects at the published sizes and masses, two mugs.

Shapes are made in code from cross-section rings (rounded rectangles and circles) stacked along
z; each pair of consecutive rings bounds one convex part. They are not the YCB scans, but they
have the YCB objects' overall dimensions and masses and their character (a cylinder, two boxes,
rounded bottles with shoulders, necks and caps; a mug with and without a handle).
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import pairwise
from pathlib import Path

import numpy as np
import trimesh

from .shape import ObjectShape, convex_hull_mesh


def rounded_rectangle(
    half_x: float,
    half_y: float,
    radius: float,
    z: float,
    offset: tuple[float, float] = (0.0, 0.0),
    arc_segments: int = 6,
) -> np.ndarray:
    """Points of a rounded rectangle (|x| <= half_x, |y| <= half_y) at height z.

    The corner arcs end where their tangents are axis-aligned, so the ring reaches exactly
    ±half_x and ±half_y. radius = half_x = half_y gives a circle.
    """
    if not 0 < radius <= min(half_x, half_y) + 1e-12:
        raise ValueError(f"radius: expected 0 < radius <= min(half_x, half_y), got {radius}")
    cx, cy = half_x - radius, half_y - radius
    points = []
    for corner, (sx, sy) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1))):
        angles = np.linspace(0.5 * np.pi * corner, 0.5 * np.pi * (corner + 1), arc_segments + 1)
        for a in angles:
            points.append((sx * cx + radius * np.cos(a), sy * cy + radius * np.sin(a), z))
    ring = np.array(points)
    ring[:, 0] += offset[0]
    ring[:, 1] += offset[1]
    return ring


def circle(radius: float, z: float, offset: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    return rounded_rectangle(radius, radius, radius, z, offset)


def loft(rings: list[np.ndarray]) -> list[np.ndarray]:
    """Convex parts between consecutive cross-section rings."""
    return [np.vstack((lower, upper)) for lower, upper in pairwise(rings)]


def box_part(x: float, y: float, z: float) -> np.ndarray:
    return np.array(
        [[sx * x / 2, sy * y / 2, sz * z / 2] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    )


def chips_can() -> ObjectShape:
    """YCB 001 chips can: a cylinder of 75 mm diameter and 250 mm height, 205 g."""
    r, h = 0.0375, 0.250
    return ObjectShape.from_parts(
        "chips_can", loft([circle(r, 0.0), circle(r, h)]), 0.205, rgba=(0.85, 0.15, 0.1, 1.0)
    )


def cracker_box() -> ObjectShape:
    """YCB 003 cracker box: 60 x 158 x 210 mm, 411 g."""
    return ObjectShape.from_parts(
        "cracker_box", [box_part(0.060, 0.158, 0.210)], 0.411, rgba=(0.9, 0.75, 0.2, 1.0)
    )


def sugar_box() -> ObjectShape:
    """YCB 004 sugar box: 38 x 89 x 175 mm, 514 g."""
    return ObjectShape.from_parts(
        "sugar_box", [box_part(0.038, 0.089, 0.175)], 0.514, rgba=(0.95, 0.95, 0.85, 1.0)
    )


def mustard_bottle() -> ObjectShape:
    """YCB 006 mustard bottle: 50 x 85 x 175 mm overall, 603 g.

    A rounded body with a chamfered base, a shoulder tapering to the cap, a cap and a nozzle.
    """
    rings = [
        rounded_rectangle(0.023, 0.0405, 0.018, 0.000),
        rounded_rectangle(0.025, 0.0425, 0.020, 0.005),
        rounded_rectangle(0.025, 0.0425, 0.020, 0.120),
        rounded_rectangle(0.016, 0.0220, 0.014, 0.140),
        circle(0.012, 0.145),
        circle(0.012, 0.165),
        circle(0.005, 0.175),
    ]
    return ObjectShape.from_parts("mustard_bottle", loft(rings), 0.603, rgba=(0.95, 0.8, 0.05, 1.0))


def bleach_cleanser() -> ObjectShape:
    """YCB 021 bleach cleanser: 65 x 98 x 250 mm overall, 1131 g.

    A rounded body, a shoulder rising to a narrower neck set towards one side, and a cap.
    """
    neck = (0.0, 0.022)
    rings = [
        rounded_rectangle(0.0305, 0.047, 0.015, 0.000),
        rounded_rectangle(0.0325, 0.049, 0.018, 0.006),
        rounded_rectangle(0.0325, 0.049, 0.018, 0.170),
        circle(0.016, 0.205, neck),
        circle(0.014, 0.215, neck),
    ]
    cap = [circle(0.017, 0.2155, neck), circle(0.017, 0.250, neck)]
    return ObjectShape.from_parts(
        "bleach_cleanser", loft(rings) + loft(cap), 1.131, rgba=(0.95, 0.95, 0.97, 1.0)
    )


def _mug_cup(
    radius: float = 0.040, height: float = 0.082, wall: float = 0.005, bottom: float = 0.006
) -> list[np.ndarray]:
    segments = 16
    angles = np.linspace(0.0, 2 * np.pi, segments + 1)
    rim = np.column_stack((radius * np.cos(angles[:-1]), radius * np.sin(angles[:-1])))
    parts = [np.vstack([np.column_stack((rim, np.full(segments, z))) for z in (0.0, bottom)])]
    for a0, a1 in pairwise(angles):
        pts = []
        for a in (a0, a1):
            for r in (radius - wall, radius):
                for z in (bottom, height):
                    pts.append((r * np.cos(a), r * np.sin(a), z))
        parts.append(np.array(pts))
    return parts


def _mug_handle(
    radius: float = 0.040, height: float = 0.082, reach: float = 0.077
) -> list[np.ndarray]:
    """A C-shaped handle in the x-z plane on the +x side, reaching x = `reach`."""
    thickness, width = 0.010, 0.014
    centre_z = 0.5 * height
    arc_radius = 0.024
    centre_x = reach - arc_radius - 0.5 * thickness
    parts = []

    def section(theta: float, x_shift: float = 0.0) -> np.ndarray:
        radial = np.array([np.cos(theta), 0.0, np.sin(theta)])
        c = np.array([centre_x + x_shift, 0.0, centre_z]) + arc_radius * radial
        pts = []
        for dr in (-0.5 * thickness, 0.5 * thickness):
            for dy in (-0.5 * width, 0.5 * width):
                pts.append(c + dr * radial + np.array([0.0, dy, 0.0]))
        return np.array(pts)

    thetas = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 7)
    for t0, t1 in pairwise(thetas):
        parts.append(np.vstack((section(t0), section(t1))))
    # Straight stubs joining the arc's ends to the cup wall.
    for theta in (-0.5 * np.pi, 0.5 * np.pi):
        end = section(theta)
        stub = end.copy()
        stub[:, 0] = radius - 0.001
        parts.append(np.vstack((stub, end)))
    return parts


def mug() -> ObjectShape:
    """A mug (about YCB 025: 80 mm diameter, 82 mm tall, 117 mm across the handle), 118 g."""
    return ObjectShape.from_parts(
        "mug", _mug_cup() + _mug_handle(), 0.118, rgba=(0.2, 0.45, 0.8, 1.0)
    )


def mug_no_handle() -> ObjectShape:
    """The same mug without its handle (80 mm diameter, 82 mm tall), 105 g."""
    return ObjectShape.from_parts("mug_no_handle", _mug_cup(), 0.105, rgba=(0.2, 0.45, 0.8, 1.0))


BUILTIN_OBJECTS: dict[str, Callable[[], ObjectShape]] = {
    "chips_can": chips_can,
    "cracker_box": cracker_box,
    "sugar_box": sugar_box,
    "mustard_bottle": mustard_bottle,
    "bleach_cleanser": bleach_cleanser,
    "mug": mug,
    "mug_no_handle": mug_no_handle,
}

#: The paper's five YCB objects with their published (sorted) dimensions in metres and masses.
YCB_DIMENSIONS = {
    "chips_can": ((0.075, 0.075, 0.250), 0.205),
    "cracker_box": ((0.060, 0.158, 0.210), 0.411),
    "sugar_box": ((0.038, 0.089, 0.175), 0.514),
    "mustard_bottle": ((0.050, 0.085, 0.175), 0.603),
    "bleach_cleanser": ((0.065, 0.098, 0.250), 1.131),
}


def builtin_object(name: str, mass: float | None = None) -> ObjectShape:
    """A built-in object by name; `mass` (kg) overrides its mass when given."""
    if name not in BUILTIN_OBJECTS:
        raise ValueError(f"name: expected one of {sorted(BUILTIN_OBJECTS)}, got {name!r}")
    shape = BUILTIN_OBJECTS[name]()
    if mass is not None:
        shape = with_mass(shape, mass)
    return shape


def with_mass(shape: ObjectShape, mass: float) -> ObjectShape:
    if isinstance(mass, bool) or not isinstance(mass, int | float) or not mass > 0:
        raise ValueError(f"mass: expected a positive number of kilograms, got {mass!r}")
    return ObjectShape(
        name=shape.name,
        parts=shape.parts,
        mass=float(mass),
        surface_vertices=shape.surface_vertices,
        surface_triangles=shape.surface_triangles,
        rgba=shape.rgba,
    )


MESH_SUFFIXES = (".obj", ".stl", ".ply")


def load_mesh_object(
    path: str | Path, size: float, mass: float = 0.3, name: str | None = None
) -> ObjectShape:
    """A user mesh (OBJ, STL or PLY) scaled so that its largest extent is `size` metres.

    The mesh is moved into its canonical frame (its minimum-volume oriented bounding box, axes
    ordered by increasing extent); collision and mass use its convex hull.
    """
    path = Path(path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise ValueError(f"path: expected a mesh file ending in {MESH_SUFFIXES}, got {path.name!r}")
    if not path.is_file():
        raise ValueError(f"path: no such file {str(path)!r}")
    if isinstance(size, bool) or not isinstance(size, int | float) or not 0 < size <= 2.0:
        raise ValueError(f"size: expected a largest extent in (0, 2] metres, got {size!r}")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as error:
        raise ValueError(
            f"path: could not read a triangle mesh from {str(path)!r}: {error}"
        ) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"path: {str(path)!r} holds no triangles")
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    if not np.all(np.isfinite(vertices)) or np.ptp(vertices, axis=0).max() <= 0:
        raise ValueError(f"path: {str(path)!r} has degenerate or non-finite vertices")
    to_origin, extents = trimesh.bounds.oriented_bounds(vertices)
    vertices = vertices @ to_origin[:3, :3].T + to_origin[:3, 3]
    order = np.argsort(extents)
    vertices = vertices[:, order]
    if np.linalg.det(np.eye(3)[order]) < 0:  # keep the frame right-handed
        vertices[:, 0] = -vertices[:, 0]
    scale = float(size) / np.ptp(vertices, axis=0).max()
    vertices = vertices * scale
    vertices -= 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if np.linalg.det(np.eye(3)[order]) < 0:
        faces = faces[:, ::-1]
    hull = convex_hull_mesh(vertices)
    return ObjectShape(
        name=name or path.stem,
        parts=(np.asarray(hull.vertices),),
        mass=float(mass) if mass is not None else 0.3,
        surface_vertices=vertices,
        surface_triangles=faces,
        rgba=(0.6, 0.6, 0.65, 1.0),
    )
