"""Stable resting poses of a rigid object on a horizontal plane, computed from its convex hull.

An object rests on a face of its convex hull. The face is a stable support when the centre of
mass projects (along the face's normal) strictly inside the face, by at least `margin`. The
probability of each resting face is the solid angle it subtends at the centre of mass over 4π
(the chance that the object, dropped in a random orientation and rolling quasi-statically over
its hull, first meets the plane through that face), renormalised over the stable faces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from .shape import ObjectShape


@dataclass(frozen=True)
class StablePose:
    """A resting pose: `T_support_object` puts the object on the plane z = 0 of a support frame,
    its centre of mass above the frame's origin."""

    T_support_object: np.ndarray
    probability: float
    support_normal: np.ndarray  # outward normal of the resting face, object frame
    com_height: float  # height of the centre of mass above the plane, metres
    margin: float  # distance from the centre of mass's projection to the face's edge, metres


def _rotation_taking(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector a onto unit vector b."""
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if c < -1.0 + 1e-12:
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1.0 + c)


def _solid_angle(apex: np.ndarray, polygon: np.ndarray) -> float:
    """Solid angle of a convex planar polygon (ordered vertices) seen from `apex`."""
    total = 0.0
    r = polygon - apex
    for i in range(1, len(r) - 1):
        a, b, c = r[0], r[i], r[i + 1]
        la, lb, lc = np.linalg.norm(a), np.linalg.norm(b), np.linalg.norm(c)
        numerator = abs(np.dot(a, np.cross(b, c)))
        denominator = la * lb * lc + np.dot(a, b) * lc + np.dot(a, c) * lb + np.dot(b, c) * la
        total += 2.0 * np.arctan2(numerator, denominator)
    return total


def stable_poses(shape: ObjectShape, margin: float = 0.002) -> list[StablePose]:
    """The stable resting poses of `shape`, most probable first."""
    if not margin >= 0:
        raise ValueError(f"margin: expected a non-negative distance in metres, got {margin!r}")
    points = shape.hull_vertices
    hull = ConvexHull(points)
    com = shape.center_of_mass
    # Group the hull's triangles into faces (coplanar facets share a plane equation).
    keys = np.round(hull.equations / np.array([1e-6, 1e-6, 1e-6, 1e-7]))
    (
        _,
        face_of,
    ) = np.unique(keys, axis=0, return_inverse=True)[:2]
    face_of = np.asarray(face_of).ravel()
    poses = []
    for face in np.unique(face_of):
        simplices = hull.simplices[face_of == face]
        normal = hull.equations[face_of == face][0, :3]
        offset = hull.equations[face_of == face][0, 3]
        corners = points[np.unique(simplices)]
        # A 2-D basis of the face's plane.
        u = np.cross(normal, [1.0, 0.0, 0.0])
        if np.linalg.norm(u) < 0.1:
            u = np.cross(normal, [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(normal, u)
        flat = np.column_stack((corners @ u, corners @ v))
        projected = com - (np.dot(normal, com) + offset) * normal
        p2 = np.array([projected @ u, projected @ v])
        if len(corners) < 3:
            continue
        outline = ConvexHull(flat)
        inside = -(outline.equations[:, :2] @ p2 + outline.equations[:, 2]).max()
        ordered = corners[outline.vertices]
        probability = _solid_angle(com, ordered) / (4.0 * np.pi)
        if inside < margin:
            continue
        R = _rotation_taking(normal, np.array([0.0, 0.0, -1.0]))
        rotated = points @ R.T
        t = np.array([0.0, 0.0, -rotated[:, 2].min()])
        t[:2] = -(R @ com)[:2]
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = t
        poses.append(
            StablePose(
                T_support_object=T,
                probability=float(probability),
                support_normal=normal.copy(),
                com_height=float((R @ com)[2] + t[2]),
                margin=float(inside),
            )
        )
    if not poses:
        return []
    total = sum(p.probability for p in poses)
    poses = [
        StablePose(
            p.T_support_object, p.probability / total, p.support_normal, p.com_height, p.margin
        )
        for p in poses
    ]
    return sorted(poses, key=lambda p: -p.probability)
