"""Primitive meshes and surface samples, for tests, benchmarks and scripted scenes."""

from __future__ import annotations

import numpy as np

# The 12 triangles of a box over its 8 corners (corner i has x, y, z signs from bits 0, 1, 2).
_BOX_TRIANGLES = np.array(
    [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
     [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
)  # fmt: skip


def _half_extents(half_extents) -> np.ndarray:
    half = np.asarray(half_extents, dtype=np.float64)
    if half.shape != (3,) or not np.all(np.isfinite(half)) or np.any(half <= 0):
        raise ValueError(f"half_extents: expected three positive lengths, got {half_extents!r}")
    return half


def box_mesh(half_extents) -> tuple[np.ndarray, np.ndarray]:
    """(vertices 8x3, triangles 12x3) of an axis-aligned box centred at the origin."""
    half = _half_extents(half_extents)
    signs = np.array([[(i >> a) & 1 for a in range(3)] for i in range(8)], dtype=np.float64)
    return (2.0 * signs - 1.0) * half, _BOX_TRIANGLES.copy()


def box_surface_points(half_extents, spacing: float) -> np.ndarray:
    """Points on the six faces of the box on a grid of `spacing` (Nx3)."""
    half = _half_extents(half_extents)
    if not spacing > 0:
        raise ValueError(f"spacing: expected a positive length, got {spacing!r}")
    faces = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        a, b = np.meshgrid(
            np.arange(-half[u], half[u] + 1e-9, spacing),
            np.arange(-half[v], half[v] + 1e-9, spacing),
        )
        for sign in (-1.0, 1.0):
            p = np.zeros((a.size, 3))
            p[:, axis], p[:, u], p[:, v] = sign * half[axis], a.ravel(), b.ravel()
            faces.append(p)
    return np.vstack(faces)
