"""The placement task: an opening in the table above a receptacle (paper Sec. VI).

An opening is sized from the object's canonical dimensions a <= b <= c with a tolerance (2 cm in
the paper). An object *approaches* the opening along one of its six axis directions (±a, ±b, ±c:
the axis that points down into the receptacle); it can be inserted that way when the footprint
of the other two dimensions fits the opening, turned about the vertical as needed.

- ``wide``: (a + tol) x (c + tol). Admits standing on the b axis (footprint a x c) and on the c
  axis (a x b): 4 of 6 directions when the dimensions are distinct (b - a > tol).
- ``narrow``: (a + tol) x (b + tol). Admits only standing on the c axis: 2 of 6 when c - b > tol.

The opening itself is the core's ``cplace.Opening``: its pose (origin at the centre of the hole in
the table's top surface, z up, x along the opening's length), ``size`` = (length, width) and the
receptacle's depth.
"""

from __future__ import annotations

import numpy as np

OPENING_CLASSES = ("wide", "narrow")


def _dimensions(dimensions) -> tuple[float, float, float]:
    dims = np.asarray(dimensions, dtype=np.float64)
    if dims.shape != (3,) or not np.all(np.isfinite(dims)) or np.any(dims <= 0):
        raise ValueError(
            f"dimensions: expected three positive lengths in metres, got {dimensions!r}"
        )
    a, b, c = sorted(float(d) for d in dims)
    return a, b, c


def opening_size(dimensions, kind: str, tolerance: float = 0.02) -> tuple[float, float]:
    """(width, length) of an opening of class `kind` for an object of these dimensions."""
    if kind not in OPENING_CLASSES:
        raise ValueError(f"kind: expected one of {list(OPENING_CLASSES)}, got {kind!r}")
    if not tolerance > 0:
        raise ValueError(f"tolerance: expected a positive length in metres, got {tolerance!r}")
    a, b, c = _dimensions(dimensions)
    if kind == "wide":
        return (a + tolerance, c + tolerance)
    return (a + tolerance, b + tolerance)


def admitted_approach_directions(dimensions, width: float, length: float) -> list[tuple[int, int]]:
    """The approach directions (sorted-dimension index 0/1/2 for a/b/c, sign ±1) along which an
    object with these dimensions fits an opening of `width` x `length` (axis-aligned footprint)."""
    a, b, c = _dimensions(dimensions)
    dims = (a, b, c)
    short, long = sorted((float(width), float(length)))
    admitted = []
    for axis in range(3):
        d1, d2 = sorted(dims[i] for i in range(3) if i != axis)
        if d1 <= short and d2 <= long:
            admitted.extend([(axis, 1), (axis, -1)])
    return admitted


def receptacle_depth(dimensions, margin: float = 0.05) -> float:
    """A receptacle deep enough to hold the object standing on any axis."""
    return _dimensions(dimensions)[2] + margin
