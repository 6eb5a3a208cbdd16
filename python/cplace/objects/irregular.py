"""Objects that are not boxes (issue 19): shapes made in code with known geometry (a sphere, a
cylinder, a torus, a box, a wedge, L- and T-shapes, mugs of other proportions) and pybullet_data's
`random_urdfs` blobs, and the development set built from both.

Every shape is a union of convex parts, as the built-in objects are: the parts are what the
simulator collides and weighs, their union's surface is what the camera sees and what the
simulated suction cup seals on. The development set is written as one OBJ file per object (one
`o` group per convex part, metres) and an `objects.json` manifest with each object's mass, which
`load_object_set` (and `cplace bench --objects FOLDER`) reads back.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from .library import _mug_cup, _mug_handle, box_part, loft, obj_parts, rounded_rectangle
from .shape import ObjectShape

MANIFEST = "objects.json"
# The density that gives a shape of the set its mass (a light plastic part), kg/m³, and the range
# the masses are kept in, kg.
DENSITY = 400.0
MASS_RANGE = (0.08, 0.5)


def _ring(radius: float, z: float, segments: int = 48, offset=(0.0, 0.0)) -> np.ndarray:
    angles = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    x, y = offset[0] + radius * np.cos(angles), offset[1] + radius * np.sin(angles)
    return np.column_stack((x, y, np.full(segments, z)))


def sphere(radius: float = 0.05) -> list[np.ndarray]:
    """A sphere: one convex part (a geodesic polyhedron of 642 vertices)."""
    import trimesh

    return [np.asarray(trimesh.creation.icosphere(subdivisions=3, radius=radius).vertices)]


def cylinder(radius: float = 0.035, height: float = 0.16) -> list[np.ndarray]:
    """A cylinder along z (it comes to rest on its side when lying is stabler)."""
    return loft([_ring(radius, 0.0), _ring(radius, height)])


def torus(major: float = 0.06, minor: float = 0.028, segments: int = 48) -> list[np.ndarray]:
    """A torus about z: `segments` convex pieces, each the hull of two of the tube's circular
    cross-sections."""
    tube = np.linspace(0.0, 2 * np.pi, 36, endpoint=False)
    parts = []
    for k in range(segments):
        pts = []
        for a in (2 * np.pi * k / segments, 2 * np.pi * (k + 1) / segments):
            radial = major + minor * np.cos(tube)
            x, y = radial * np.cos(a), radial * np.sin(a)
            pts.append(np.column_stack((x, y, minor * np.sin(tube))))
        parts.append(np.vstack(pts))
    return parts


def box(x: float = 0.07, y: float = 0.1, z: float = 0.05) -> list[np.ndarray]:
    return [box_part(x, y, z)]


def wedge(length: float = 0.14, width: float = 0.08, height: float = 0.06) -> list[np.ndarray]:
    """A triangular prism: a right-angled wedge whose slope rises along x."""
    x, y = 0.5 * length, 0.5 * width
    corners = [[-x, -y, 0], [-x, y, 0], [x, -y, 0], [x, y, 0], [-x, -y, height], [-x, y, height]]
    return [np.array(corners, dtype=np.float64)]


def l_shape(long: float = 0.16, short: float = 0.1, width: float = 0.05, thick: float = 0.04):
    """An L of two boxes side by side (no overlap)."""
    a = box_part(long, width, thick) + np.array([0.5 * long, 0.0, 0.5 * thick])
    up = short - thick
    b = box_part(thick, width, up) + np.array([0.5 * thick, 0.0, thick + 0.5 * up])
    return [a, b]


def t_shape(bar: float = 0.16, stem: float = 0.11, width: float = 0.045, thick: float = 0.035):
    """A T of two boxes: a bar on top of a stem."""
    top = box_part(bar, width, thick) + np.array([0.0, 0.0, stem - 0.5 * thick])
    leg = box_part(thick, width, stem - thick) + np.array([0.0, 0.0, 0.5 * (stem - thick)])
    return [top, leg]


def capsule(radius: float = 0.03, length: float = 0.15) -> list[np.ndarray]:
    """A cylinder with hemispherical ends along z: one convex part."""
    ball = sphere(radius)[0]
    shift = np.array([0.0, 0.0, 0.5 * length - radius])
    return [np.vstack((ball - shift, ball + shift))]


def bottle(radius: float = 0.032, height: float = 0.2) -> list[np.ndarray]:
    """A round bottle: body, shoulder, neck and cap."""
    rings = [
        _ring(radius, 0.0), _ring(radius, 0.62 * height),
        _ring(0.45 * radius, 0.8 * height), _ring(0.4 * radius, 0.87 * height),
    ]  # fmt: skip
    cap = [_ring(0.47 * radius, 0.87 * height + 0.001), _ring(0.47 * radius, height)]
    return loft(rings) + loft(cap)


def cone_frustum(bottom: float = 0.05, top: float = 0.025, height: float = 0.12):
    return loft([_ring(bottom, 0.0), _ring(top, height)])


def rounded_block(x: float = 0.09, y: float = 0.12, z: float = 0.06, radius: float = 0.03):
    """A block with round vertical edges."""
    hx, hy = 0.5 * x, 0.5 * y
    return loft([rounded_rectangle(hx, hy, radius, 0.0), rounded_rectangle(hx, hy, radius, z)])


def mug_shape(radius: float, height: float, handle: bool = True) -> list[np.ndarray]:
    """A mug of other proportions than the built-in one."""
    parts = _mug_cup(radius=radius, height=height)
    if handle:
        parts += _mug_handle(radius=radius, height=height, reach=radius + 0.037)
    return parts


#: Shapes made in code: name -> convex parts (metres). The first five are the shapes of known
#: geometry that the seal tests use.
CODE_SHAPES: dict[str, Callable[[], list[np.ndarray]]] = {
    "sphere": sphere,
    "cylinder": cylinder,
    "torus": torus,
    "ring": lambda: torus(0.06, 0.014),  # a tube too thin for the cup: the hand's object
    "box": box,
    "wedge": wedge,
    "l_shape": l_shape,
    "t_shape": t_shape,
    "capsule": capsule,
    "bottle": bottle,
    "frustum": cone_frustum,
    "rounded_block": rounded_block,
    "mug_tall": lambda: mug_shape(0.032, 0.12),
    "mug_wide": lambda: mug_shape(0.05, 0.07),
    "cup_wide": lambda: mug_shape(0.045, 0.09, handle=False),
}

#: The `random_urdfs` blobs of the development set (pybullet_data/random_urdfs/NNN/NNN.obj) and
#: the largest extent each is scaled to, metres.
RANDOM_URDFS: dict[str, float] = {
    "000": 0.12, "003": 0.15, "010": 0.2, "020": 0.1, "050": 0.14, "100": 0.18,
    "200": 0.09, "300": 0.16, "400": 0.13, "500": 0.22, "600": 0.11, "700": 0.17,
}  # fmt: skip


def _mass_of(parts: list[np.ndarray]) -> float:
    volume = ObjectShape.from_parts("probe", parts, 1.0).volume
    return float(np.clip(DENSITY * volume, *MASS_RANGE))


def code_shape(name: str) -> ObjectShape:
    """A shape of CODE_SHAPES as an object (mass from DENSITY)."""
    if name not in CODE_SHAPES:
        raise ValueError(f"name: expected one of {sorted(CODE_SHAPES)}, got {name!r}")
    parts = CODE_SHAPES[name]()
    return ObjectShape.from_parts(name, parts, _mass_of(parts), rgba=(0.55, 0.6, 0.7, 1.0))


def write_obj(shape: ObjectShape, path: str | Path) -> Path:
    """Writes the shape's convex parts as an OBJ file, one `o` group per part (metres)."""
    path = Path(path)
    lines, base = [f"# {shape.name}: {len(shape.parts)} convex parts, metres"], 1
    for i, mesh in enumerate(shape.part_meshes):
        lines.append(f"o part_{i}")
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.vertices]
        lines += [f"f {a + base} {b + base} {c + base}" for a, b, c in mesh.faces]
        base += len(mesh.vertices)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def random_urdf_shape(number: str, size: float) -> ObjectShape:
    """A pybullet_data `random_urdfs` blob (its OBJ's convex parts), scaled to a largest extent of
    `size` metres."""
    import pybullet_data

    path = Path(pybullet_data.getDataPath()) / "random_urdfs" / number / f"{number}.obj"
    if not path.is_file():
        raise ValueError(f"number: no random_urdfs object {number!r} at {path}")
    parts = obj_parts(path)
    extent = np.ptp(np.vstack(parts), axis=0).max()
    parts = [p * (size / extent) for p in parts]
    rgba = (0.3, 0.5, 0.8, 1.0)
    return ObjectShape.from_parts(f"blob_{number}", parts, _mass_of(parts), rgba=rgba)


@dataclass(frozen=True)
class MeshObject:
    """An object of a set on disk: its name, mesh file, largest extent (metres) and mass (kg)."""

    name: str
    mesh: Path
    size: float
    mass: float


def mesh_object(path: str | Path, mass: float = 0.3) -> MeshObject:
    """A mesh file as an object of a set: at its own scale (metres), its file's name."""
    from .library import MESH_SUFFIXES

    path = Path(path)
    if path.suffix.lower() not in MESH_SUFFIXES or not path.is_file():
        raise ValueError(f"path: expected a mesh file ending in {MESH_SUFFIXES}, got {str(path)!r}")
    try:
        vertices = trimesh.load(path, force="mesh").vertices
    except Exception as error:
        raise ValueError(f"path: could not read a mesh from {str(path)!r}: {error}") from None
    extent = float(trimesh.bounds.oriented_bounds(np.asarray(vertices))[1].max())
    if not 0 < extent <= 2.0:
        raise ValueError(
            f"path: {str(path)!r} measures {extent:.3g} (its units must be metres, at most 2)"
        )
    return MeshObject(path.stem, path, extent, mass)


def development_set() -> list[ObjectShape]:
    """The development set: every shape of CODE_SHAPES and the RANDOM_URDFS blobs (26 objects,
    8 to 22 cm)."""
    shapes = [code_shape(name) for name in CODE_SHAPES]
    shapes += [random_urdf_shape(number, size) for number, size in RANDOM_URDFS.items()]
    return shapes


def write_object_set(shapes: list[ObjectShape], folder: str | Path) -> Path:
    """Writes `shapes` into `folder` (one OBJ each) with their manifest; returns the manifest."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    entries = []
    for shape in shapes:
        write_obj(shape, folder / f"{shape.name}.obj")
        # The largest extent as `load_mesh_object` measures it: in the canonical frame of the
        # minimum-volume box, not of the shape's own axes.
        size = float(trimesh.bounds.oriented_bounds(np.vstack(shape.parts))[1].max())
        entries.append(
            {"name": shape.name, "mesh": f"{shape.name}.obj", "size": round(size, 9),
             "mass": round(shape.mass, 4)}
        )  # fmt: skip
    manifest = folder / MANIFEST
    manifest.write_text(json.dumps({"objects": entries}, indent=1) + "\n", encoding="utf-8")
    return manifest


def load_object_set(path: str | Path) -> list[MeshObject]:
    """The objects of a folder: those its `objects.json` lists, or else every mesh file in it at
    its own scale (metres) and a mass of 0.3 kg (`mesh_object`)."""
    from .library import MESH_SUFFIXES

    folder = Path(path)
    if not folder.is_dir():
        raise ValueError(f"path: expected a folder of meshes, got {str(folder)!r}")
    manifest = folder / MANIFEST
    if manifest.is_file():
        try:
            entries = json.loads(manifest.read_text(encoding="utf-8"))["objects"]
            objects = [
                MeshObject(str(e["name"]), folder / e["mesh"], float(e["size"]), float(e["mass"]))
                for e in entries
            ]
        except (ValueError, KeyError, TypeError) as error:
            raise ValueError(f"path: {manifest} is not an object manifest: {error}") from None
    else:
        objects = [
            mesh_object(mesh)
            for mesh in sorted(folder.iterdir())
            if mesh.suffix.lower() in MESH_SUFFIXES
        ]
    if not objects:
        raise ValueError(f"path: no meshes in {str(folder)!r}")
    return objects
