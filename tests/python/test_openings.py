"""Opening classes: sizes from the canonical dimensions and the approach directions they admit."""

import numpy as np
import pytest

from cplace import Opening
from cplace.objects import BUILTIN_OBJECTS, builtin_object
from cplace.sim.openings import (
    admitted_approach_directions,
    opening_size,
    receptacle_depth,
)

TOL = 0.02


def distinct(dims):
    a, b, c = sorted(dims)
    return b - a > TOL and c - b > TOL


DISTINCT = [n for n in sorted(BUILTIN_OBJECTS) if distinct(builtin_object(n).canonical_dimensions)]


def test_the_paper_objects_with_distinct_dimensions_are_covered():
    assert set(DISTINCT) >= {"cracker_box", "sugar_box", "mustard_bottle", "bleach_cleanser"}


@pytest.mark.parametrize("name", DISTINCT)
@pytest.mark.parametrize(("kind", "count", "axes"), [("wide", 4, {1, 2}), ("narrow", 2, {2})])
def test_opening_class_admits_the_stated_number_of_directions(name, kind, count, axes):
    dims = builtin_object(name).canonical_dimensions
    width, length = opening_size(dims, kind, TOL)
    admitted = admitted_approach_directions(dims, width, length)
    assert len(admitted) == count
    assert {axis for axis, _ in admitted} == axes  # b and c standing / c standing only
    assert {sign for _, sign in admitted} == {-1, 1}


def test_sizes_follow_the_paper():
    assert opening_size((0.06, 0.158, 0.21), "wide") == pytest.approx((0.08, 0.23))
    assert opening_size((0.21, 0.06, 0.158), "narrow") == pytest.approx((0.08, 0.178))
    assert receptacle_depth((0.06, 0.158, 0.21)) == pytest.approx(0.26)


def test_a_footprint_larger_than_the_opening_is_refused():
    assert admitted_approach_directions((0.1, 0.2, 0.3), 0.09, 0.5) == []
    assert len(admitted_approach_directions((0.1, 0.2, 0.3), 0.5, 0.5)) == 6


def test_rejections():
    with pytest.raises(ValueError, match="kind"):
        opening_size((0.1, 0.2, 0.3), "medium")
    with pytest.raises(ValueError, match="dimensions"):
        opening_size((0.1, -0.2, 0.3), "wide")
    with pytest.raises(ValueError, match="dimensions"):
        opening_size((0.1, 0.2), "wide")
    with pytest.raises(ValueError, match="tolerance"):
        opening_size((0.1, 0.2, 0.3), "wide", tolerance=0)


def test_receptacle_volume_contains_points_below_the_hole_only():
    T = np.eye(4)
    T[:3, 3] = (0.5, 0.0, 0.75)
    opening = Opening(T, (0.2, 0.1), 0.3)  # (length, width)
    points = np.array(
        [
            [0.5, 0.0, 0.6],  # inside
            [0.59, 0.04, 0.46],  # inside, near a corner and the floor
            [0.5, 0.0, 0.8],  # above the table
            [0.62, 0.0, 0.6],  # beyond the length
            [0.5, 0.06, 0.6],  # beyond the width
            [0.5, 0.0, 0.4],  # below the floor
        ]
    )
    assert opening.contains(points).tolist() == [True, True, False, False, False, False]
    assert opening.contains(points, tolerance=0.025).tolist() == [
        True,
        True,
        False,
        True,
        True,
        False,
    ]
    corners = opening.corners_world()
    assert np.allclose(np.ptp(corners, axis=0), (0.2, 0.1, 0.0))
    # Counter-clockwise seen from above, from the +x+y corner.
    np.testing.assert_allclose(corners[0], (0.6, 0.05, 0.75))
    edges = np.diff(np.vstack([corners, corners[:1]]), axis=0)
    assert all(np.cross(edges[i], edges[(i + 1) % 4])[2] > 0 for i in range(4))
    # A turned opening turns its corners with it.
    T_turned = T.copy()
    T_turned[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    turned = Opening(T_turned, (0.2, 0.1), 0.3)
    assert np.allclose(np.ptp(turned.corners_world(), axis=0), (0.1, 0.2, 0.0))
    assert turned.contains([[0.5, 0.09, 0.6]]).tolist() == [True]
    with pytest.raises(ValueError, match="points_world"):
        opening.contains(np.zeros((2, 2)))
