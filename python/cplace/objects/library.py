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
    segments = 32  # a 16-gon's 22.5-degree creases are more than the cup's lip takes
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


def obj_parts(path: str | Path) -> list[np.ndarray]:
    """The vertices of each `o` (or `g`) group of an OBJ file, one array per group (the faces'
    vertices; a file without groups is one group)."""
    vertices: list[list[float]] = []
    groups: list[set[int]] = [set()]
    for line in Path(path).read_text(encoding="utf-8", errors="replace").splitlines():
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "v" and len(fields) >= 4:
            vertices.append([float(v) for v in fields[1:4]])
        elif fields[0] in ("o", "g"):
            if groups[-1]:
                groups.append(set())
        elif fields[0] == "f":
            for item in fields[1:]:
                index = int(item.split("/")[0])
                groups[-1].add(index - 1 if index > 0 else len(vertices) + index)
    v = np.asarray(vertices, dtype=np.float64)
    return [v[sorted(g)] for g in groups if len(g) >= 4]


def load_mesh_object(
    path: str | Path, size: float, mass: float = 0.3, name: str | None = None
) -> ObjectShape:
    """A user mesh (OBJ, STL or PLY) scaled so that its largest extent is `size` metres.

    The mesh is moved into its canonical frame (its minimum-volume oriented bounding box, axes
    ordered by increasing extent). What collides and weighs are convex parts: an OBJ file's `o`
    or `g` groups when it has several (each group's hull, as pybullet_data's objects and
    `write_obj` store them); else the mesh's hull when the mesh is convex, and otherwise its
    approximate convex decomposition (V-HACD, computed once per mesh and cached, see
    `convex_decomposition`). The surface the camera sees is the mesh itself, or the union of the
    groups' hulls.
    """
    path = Path(path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise ValueError(f"path: expected a mesh file ending in {MESH_SUFFIXES}, got {path.name!r}")
    if not path.is_file():
        raise ValueError(f"path: no such file {str(path)!r}")
    if isinstance(size, bool) or not isinstance(size, int | float) or not 0 < size <= 2.0:
        raise ValueError(f"size: expected a largest extent in (0, 2] metres, got {size!r}")
    mass = float(mass) if mass is not None else 0.3
    groups = obj_parts(path) if path.suffix.lower() == ".obj" else []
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
    to_canonical = _canonical_transform(vertices, size)
    name = name or path.stem
    if len(groups) > 1:
        parts = [_apply(to_canonical, g) for g in groups]
        return ObjectShape.from_parts(name, parts, mass, rgba=(0.6, 0.6, 0.65, 1.0))
    vertices = _apply(to_canonical, vertices)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if np.linalg.det(to_canonical[:3, :3]) < 0:
        faces = faces[:, ::-1]
    return ObjectShape(
        name=name,
        parts=tuple(convex_decomposition(vertices, faces)),
        mass=mass,
        surface_vertices=vertices,
        surface_triangles=faces,
        rgba=(0.6, 0.6, 0.65, 1.0),
    )


def _apply(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    return np.asarray(points, dtype=np.float64) @ T[:3, :3].T + T[:3, 3]


def _canonical_transform(vertices: np.ndarray, size: float) -> np.ndarray:
    """The similarity (4x4) that moves `vertices` into their canonical frame (oriented bounding
    box, axes by increasing extent, centred) at a largest extent of `size`."""
    to_origin, extents = trimesh.bounds.oriented_bounds(vertices)
    order = np.argsort(extents)
    R = np.eye(3)[order] @ to_origin[:3, :3]
    t = np.eye(3)[order] @ to_origin[:3, 3]
    if np.linalg.det(R) < 0:  # keep the frame right-handed where the reordering mirrored it
        R[0], t[0] = -R[0], -t[0]
    moved = vertices @ R.T + t
    scale = float(size) / np.ptp(moved, axis=0).max()
    centre = 0.5 * (moved.min(axis=0) + moved.max(axis=0))
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = scale * R, scale * (t - centre)
    return T


# A mesh whose volume is at least this share of its hull's is taken as convex (one part).
CONVEX_VOLUME_SHARE = 0.97


def convex_decomposition(vertices: np.ndarray, faces: np.ndarray) -> list[np.ndarray]:
    """Convex parts whose union approximates the solid of a closed triangle mesh: its hull when
    the mesh is (nearly) convex or not a closed solid, else PyBullet's V-HACD. A decomposition
    takes up to a minute, so it is cached by the mesh's content in $CPLACE_CACHE/decompositions
    (else ~/.cache/cplace/decompositions)."""
    import hashlib
    import os

    mesh = trimesh.Trimesh(vertices, faces, process=False)
    hull = convex_hull_mesh(vertices)
    if not mesh.is_watertight or abs(mesh.volume) >= CONVEX_VOLUME_SHARE * hull.volume:
        return [np.asarray(hull.vertices)]
    digest = hashlib.sha256(
        np.ascontiguousarray(vertices, dtype=np.float64).tobytes()
        + np.ascontiguousarray(faces, dtype=np.int64).tobytes()
    ).hexdigest()[:24]
    root = os.environ.get("CPLACE_CACHE")
    folder = (Path(root) if root else Path.home() / ".cache" / "cplace") / "decompositions"
    cached = folder / f"{digest}.obj"
    if not cached.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        _run_vhacd(mesh, cached)
    parts = obj_parts(cached)
    if not parts:
        raise ValueError("mesh: its convex decomposition holds no parts")
    return parts


def _run_vhacd(mesh: trimesh.Trimesh, out: Path) -> None:
    """PyBullet's V-HACD on `mesh` into the OBJ file `out` (its chatter on stdout silenced)."""
    import os
    import tempfile

    import pybullet as pb

    with tempfile.TemporaryDirectory() as scratch:
        source, log = Path(scratch) / "in.obj", Path(scratch) / "log.txt"
        mesh.export(source)
        partial = Path(scratch) / "out.obj"
        saved = os.dup(1)
        try:
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
                pb.vhacd(str(source), str(partial), str(log), resolution=200000)
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        if not partial.is_file():
            raise ValueError("mesh: V-HACD produced no decomposition")
        os.replace(partial, out)  # atomic: a cache file is whole or absent
