"""Object library: the paper's YCB objects at their published sizes and masses, two mugs, and
user meshes; their stable resting poses."""

from .library import (
    BUILTIN_OBJECTS,
    YCB_DIMENSIONS,
    builtin_object,
    load_mesh_object,
    with_mass,
)
from .primitives import box_mesh, box_surface_points
from .shape import ObjectShape, convex_hull_mesh
from .stable import StablePose, stable_poses

__all__ = [
    "BUILTIN_OBJECTS",
    "YCB_DIMENSIONS",
    "ObjectShape",
    "StablePose",
    "box_mesh",
    "box_surface_points",
    "builtin_object",
    "convex_hull_mesh",
    "load_mesh_object",
    "stable_poses",
    "with_mass",
]
