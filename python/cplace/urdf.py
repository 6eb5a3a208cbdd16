"""The robot's own description read as geometry: each link's visual elements as triangle meshes.

Both sides of the wall read the robot's URDF: the simulator renders the robot's links into its
camera frames, and the pipeline renders the same description at the robot's measured joints to
tell its own body from the object it holds (self-filtering, as robot software does). The URDF is
what a real robot ships with; nothing here is the simulator's knowledge of the task.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache

import numpy as np


@dataclass(frozen=True)
class Visual:
    """One visual element of a link: a mesh file, box or cylinder at `origin` in the link frame."""

    link: str
    origin: np.ndarray
    kind: str  # "mesh", "box", "cylinder"
    filename: str | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    size: tuple[float, ...] = ()  # box: (x, y, z); cylinder: (radius, length)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The URDF's fixed-axis roll-pitch-yaw rotation."""
    cr, sr, cp, sp, cy, sy = (
        np.cos(roll),
        np.sin(roll),
        np.cos(pitch),
        np.sin(pitch),
        np.cos(yaw),
        np.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def origin_matrix(element: ET.Element | None) -> np.ndarray:
    """The 4x4 pose of a URDF `<origin xyz rpy>` element (identity when absent)."""
    T = np.eye(4)
    if element is None:
        return T
    xyz = [float(v) for v in element.get("xyz", "0 0 0").split()]
    r, p, y = (float(v) for v in element.get("rpy", "0 0 0").split())
    T[:3, :3] = rpy_matrix(r, p, y)
    T[:3, 3] = xyz
    return T


def link_visuals(root: ET.Element, element: str = "visual") -> list[Visual]:
    """Every `<visual>` (or, with `element="collision"`, every `<collision>`) of every link of a
    parsed URDF, in document order."""
    if element not in ("visual", "collision"):
        raise ValueError(f"element: expected 'visual' or 'collision', got {element!r}")
    visuals = []
    for link in root.findall("link"):
        for v in link.findall(element):
            geometry = v.find("geometry")[0]
            origin = origin_matrix(v.find("origin"))
            name = link.get("name")
            if geometry.tag == "mesh":
                scale = tuple(float(s) for s in geometry.get("scale", "1 1 1").split())
                visuals.append(Visual(name, origin, "mesh", geometry.get("filename"), scale))
            elif geometry.tag == "box":
                size = tuple(float(s) for s in geometry.get("size").split())
                visuals.append(Visual(name, origin, "box", size=size))
            elif geometry.tag == "cylinder":
                size = (float(geometry.get("radius")), float(geometry.get("length")))
                visuals.append(Visual(name, origin, "cylinder", size=size))
    return visuals


@dataclass(frozen=True)
class Inertial:
    """One link of a subtree (see `subtree_inertials`): its frame, its mass, its centre of mass."""

    link: str
    pose: np.ndarray  # 4x4: the link frame in the subtree root's frame, every joint at zero
    mass: float  # kilograms (0 for a link without an `<inertial>`)
    origin: np.ndarray  # 4x4: the link's centre-of-mass frame (`<inertial><origin>`) in its frame


def subtree_inertials(root: ET.Element, link: str) -> list[Inertial]:
    """The links of a parsed URDF from `link` down (`link` first, then its descendants, parents
    before children), each with its pose in `link`'s frame with every joint at zero and its
    `<inertial>` mass and origin: a gripper's own mass and centre of mass, as the robot's
    description states them."""
    links = {element.get("name"): element for element in root.findall("link")}
    if link not in links:
        raise ValueError(f"link: no link named {link!r} in the robot")
    children: dict[str, list[tuple[str, np.ndarray]]] = {}
    for joint in root.findall("joint"):
        parent, child = joint.find("parent").get("link"), joint.find("child").get("link")
        children.setdefault(parent, []).append((child, origin_matrix(joint.find("origin"))))
    inertials, queue = [], [(link, np.eye(4))]
    while queue:
        name, pose = queue.pop(0)
        inertial = links[name].find("inertial")
        mass = inertial.find("mass") if inertial is not None else None
        inertials.append(Inertial(
            name, pose, float(mass.get("value")) if mass is not None else 0.0,
            origin_matrix(inertial.find("origin") if inertial is not None else None),
        ))  # fmt: skip
        queue.extend((child, pose @ origin) for child, origin in children.get(name, ()))
    return inertials


@cache
def _mesh_file(filename: str) -> tuple[np.ndarray, np.ndarray]:
    import trimesh

    mesh = trimesh.load(filename, force="mesh", process=False)
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


def visual_mesh(visual: Visual) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) of a visual in its own frame (apply `visual.origin` to place it in
    the link frame)."""
    import trimesh

    if visual.kind == "mesh":
        vertices, faces = _mesh_file(visual.filename)
        return vertices * np.asarray(visual.scale), faces
    if visual.kind == "box":
        m = trimesh.creation.box(extents=visual.size)
    else:
        m = trimesh.creation.cylinder(radius=visual.size[0], height=visual.size[1], sections=24)
    return np.asarray(m.vertices), np.asarray(m.faces)


def boxes_mesh(boxes) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, faces) of boxes (each with a `pose` of its centre and a `size`), as one mesh."""
    import trimesh

    meshes = []
    for b in boxes:
        m = trimesh.creation.box(extents=np.asarray(b.size))
        m.apply_transform(np.asarray(b.pose))
        meshes.append(m)
    m = trimesh.util.concatenate(meshes)
    return np.asarray(m.vertices), np.asarray(m.faces)
