"""A small numpy ray-caster for tests: noise-free depth and masks of boxes, cylinders and a mug on
a table, with inside tests and signed distances to check the object model's geometric properties.
Independent of the simulation package."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

INF = np.inf


def rotation_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def pose(rotation: np.ndarray | None = None, translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation
    T[:3, 3] = translation
    return T


def look_at(eye, target) -> np.ndarray:
    """Camera pose (OpenCV axes: x right, y down, z forward) at `eye` looking at `target`."""
    eye = np.asarray(eye, dtype=float)
    forward = np.asarray(target, dtype=float) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    if np.linalg.norm(right) < 1e-9:
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    return pose(np.column_stack([right, down, forward]), eye)


def orbit_camera(target, distance: float, azimuth: float, elevation: float) -> np.ndarray:
    """A camera `distance` from `target` at the given azimuth and elevation (radians)."""
    target = np.asarray(target, dtype=float)
    offset = distance * np.array(
        [
            np.cos(elevation) * np.cos(azimuth),
            np.cos(elevation) * np.sin(azimuth),
            np.sin(elevation),
        ]
    )
    return look_at(target + offset, target)


def _to_local(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    return (points - T[:3, 3]) @ T[:3, :3]


def _slab(o, d, half):
    """Entry and exit parameters of rays o + t d through |x| <= half (per ray, one axis)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (-half - o) / d
        b = (half - o) / d
    parallel = np.abs(d) < 1e-15
    inside = np.abs(o) <= half
    lo = np.where(parallel, np.where(inside, -INF, INF), np.minimum(a, b))
    hi = np.where(parallel, np.where(inside, INF, -INF), np.maximum(a, b))
    return lo, hi


def _box_interval(o, d, half):
    lo = np.full(len(d), -INF)
    hi = np.full(len(d), INF)
    for i in range(3):
        a, b = _slab(o[:, i], d[:, i], half[i])
        lo, hi = np.maximum(lo, a), np.minimum(hi, b)
    return lo, hi


def _cylinder_interval(o, d, radius, z_low, z_high):
    centre, half = 0.5 * (z_low + z_high), 0.5 * (z_high - z_low)
    lo, hi = _slab(o[:, 2] - centre, d[:, 2], half)
    a = d[:, 0] ** 2 + d[:, 1] ** 2
    b = o[:, 0] * d[:, 0] + o[:, 1] * d[:, 1]
    c = o[:, 0] ** 2 + o[:, 1] ** 2 - radius**2
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - a * c
        root = np.sqrt(np.maximum(disc, 0.0))
        r_lo = np.where(a < 1e-15, np.where(c <= 0, -INF, INF), (-b - root) / a)
        r_hi = np.where(a < 1e-15, np.where(c <= 0, INF, -INF), (-b + root) / a)
    miss = (a >= 1e-15) & (disc < 0)
    r_lo, r_hi = np.where(miss, INF, r_lo), np.where(miss, -INF, r_hi)
    return np.maximum(lo, r_lo), np.minimum(hi, r_hi)


def _first_hit(lo, hi):
    """First t > 0 of the interval [lo, hi], or inf (a ray starting inside sees nothing)."""
    return np.where((lo <= hi) & (lo > 0), lo, INF)


def _box_sdf(p, half):
    q = np.abs(p) - half
    return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)


def _cylinder_sdf(p, radius, z_low, z_high):
    centre, half = 0.5 * (z_low + z_high), 0.5 * (z_high - z_low)
    q = np.column_stack([np.hypot(p[:, 0], p[:, 1]) - radius, np.abs(p[:, 2] - centre) - half])
    return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)


@dataclass
class Shape:
    """A solid in its own frame (z up through its centre), placed by T_world_shape."""

    T_world_shape: np.ndarray = field(default_factory=lambda: np.eye(4))

    def local_half_box(self) -> np.ndarray:
        raise NotImplementedError

    def local_hit(self, o, d) -> np.ndarray:
        raise NotImplementedError

    def local_sdf(self, p) -> np.ndarray:
        raise NotImplementedError

    def intersect(self, origin, directions) -> np.ndarray:
        """t of the first hit of rays origin + t · directions (world; origin (3,) or (N, 3))."""
        R, t = self.T_world_shape[:3, :3], self.T_world_shape[:3, 3]
        o = np.broadcast_to((np.asarray(origin, dtype=float) - t) @ R, directions.shape)
        return self.local_hit(np.ascontiguousarray(o), directions @ R)

    def signed_distance(self, world) -> np.ndarray:
        """Signed distance (negative inside); exact for boxes and cylinders, a bound for the mug."""
        return self.local_sdf(_to_local(self.T_world_shape, np.atleast_2d(world)))

    def contains(self, world) -> np.ndarray:
        return self.signed_distance(world) <= 0.0

    def interior_samples(self, count: int, rng: np.random.Generator) -> np.ndarray:
        half = self.local_half_box()
        samples = []
        total = 0
        while total < count:
            local = rng.uniform(-half, half, size=(4 * count, 3))
            world = local @ self.T_world_shape[:3, :3].T + self.T_world_shape[:3, 3]
            world = world[self.contains(world)]
            samples.append(world)
            total += len(world)
        return np.concatenate(samples)[:count]

    def surface_samples(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """Hits of rays from random directions aimed at random interior points."""
        aims = self.interior_samples(count, rng)
        directions = rng.normal(size=(count, 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        origins = aims - directions  # 1 m away: outside every test shape
        t = self.intersect(origins, directions)
        hits = origins + t[:, None] * directions
        return hits[np.isfinite(t)]

    def true_box_corners(self) -> np.ndarray:
        half = self.local_half_box()
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        local = signs * half
        return local @ self.T_world_shape[:3, :3].T + self.T_world_shape[:3, 3]


@dataclass
class Box(Shape):
    size: tuple = (0.1, 0.1, 0.1)

    def local_half_box(self):
        return 0.5 * np.asarray(self.size, dtype=float)

    def local_hit(self, o, d):
        return _first_hit(*_box_interval(o, d, self.local_half_box()))

    def local_sdf(self, p):
        return _box_sdf(p, self.local_half_box())


@dataclass
class Cylinder(Shape):
    diameter: float = 0.075
    height: float = 0.25

    def local_half_box(self):
        r = 0.5 * self.diameter
        return np.array([r, r, 0.5 * self.height])

    def local_hit(self, o, d):
        h = 0.5 * self.height
        return _first_hit(*_cylinder_interval(o, d, 0.5 * self.diameter, -h, h))

    def local_sdf(self, p):
        h = 0.5 * self.height
        return _cylinder_sdf(p, 0.5 * self.diameter, -h, h)


@dataclass
class Mug(Shape):
    """An open cup (outer radius, wall, bottom) with a C-shaped handle of three bars along +x."""

    radius: float = 0.04
    height: float = 0.10
    wall: float = 0.006
    bottom: float = 0.008
    handle_reach: float = 0.035  # how far the handle sticks out from the body
    handle_bar: float = 0.012  # thickness of the handle's bars

    def _handle_boxes(self):
        """(centre, half size) of the handle's top bar, bottom bar and outer bar."""
        r, h, reach, bar = self.radius, self.height, self.handle_reach, self.handle_bar

        def span(low, high):
            return 0.5 * (low + high), 0.5 * (high - low)

        x_bar = span(r - 0.002, r + reach)  # overlaps the wall a little
        y_bar = span(-0.5 * bar, 0.5 * bar)
        z_top = span(0.5 * h - 0.015 - 0.5 * bar, 0.5 * h - 0.015 + 0.5 * bar)
        z_low = span(-0.5 * h + 0.02 - 0.5 * bar, -0.5 * h + 0.02 + 0.5 * bar)
        x_outer = span(r + reach - bar, r + reach)
        z_outer = span(z_low[0] - z_low[1], z_top[0] + z_top[1])
        boxes = [(x_bar, y_bar, z_top), (x_bar, y_bar, z_low), (x_outer, y_bar, z_outer)]
        return [(np.array([x[0], y[0], z[0]]), np.array([x[1], y[1], z[1]])) for x, y, z in boxes]

    def local_half_box(self):
        return np.array([self.radius + self.handle_reach, self.radius, 0.5 * self.height])

    def local_hit(self, o, d):
        h = 0.5 * self.height
        t0, t1 = _cylinder_interval(o, d, self.radius, -h, h)
        s0, s1 = _cylinder_interval(o, d, self.radius - self.wall, -h + self.bottom, h + 1.0)
        enters_in_hollow = (t0 >= s0) & (t0 <= s1) & (s0 <= s1)
        body = np.where(
            t0 <= t1,
            np.where(enters_in_hollow, np.where(s1 < t1, s1, INF), t0),
            INF,
        )
        body = np.where(body > 0, body, INF)
        best = body
        for centre, half in self._handle_boxes():
            best = np.minimum(best, _first_hit(*_box_interval(o - centre, d, half)))
        return best

    def local_sdf(self, p):
        h = 0.5 * self.height
        outer = _cylinder_sdf(p, self.radius, -h, h)
        inner = _cylinder_sdf(p, self.radius - self.wall, -h + self.bottom, h + 1.0)
        sdf = np.maximum(outer, -inner)
        for centre, half in self._handle_boxes():
            sdf = np.minimum(sdf, _box_sdf(p - centre, half))
        return sdf

    def handle_samples(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """Interior points of the handle's outer bar (the part a view from -x never sees)."""
        centre, half = self._handle_boxes()[2]
        local = centre + rng.uniform(-half, half, size=(count, 3))
        return local @ self.T_world_shape[:3, :3].T + self.T_world_shape[:3, 3]


def standing(shape: Shape, table_height: float, x=0.0, y=0.0, yaw=0.0) -> Shape:
    """Places `shape` on the table at (x, y), turned by `yaw` about world z."""
    half_height = shape.local_half_box()[2]
    shape.T_world_shape = pose(rotation_z(yaw), (x, y, table_height + half_height))
    return shape


@dataclass
class Scene:
    """Shapes on an infinite table plane z = table_height; shapes[0] is the target."""

    table_height: float
    shapes: list

    def render(self, intrinsics, T_world_camera):
        """(depth float32 HxW in metres, 0 = no return; target mask bool HxW)."""
        h, w = intrinsics.height, intrinsics.width
        v, u = np.mgrid[0:h, 0:w]
        rays = np.stack(
            [
                (u.ravel() - intrinsics.cx) / intrinsics.fx,
                (v.ravel() - intrinsics.cy) / intrinsics.fy,
                np.ones(h * w),
            ],
            axis=1,
        )
        directions = rays @ T_world_camera[:3, :3].T  # camera z = 1: t is the depth
        origin = T_world_camera[:3, 3]
        best = np.full(h * w, INF)
        if origin[2] > self.table_height:
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (self.table_height - origin[2]) / directions[:, 2]
            best = np.where(directions[:, 2] < -1e-12, t, INF)
        hit = np.full(h * w, -1)
        for index, shape in enumerate(self.shapes):
            t = shape.intersect(origin, directions)
            closer = t < best
            best = np.where(closer, t, best)
            hit = np.where(closer, index, hit)
        depth = np.where(np.isfinite(best), best, 0.0).astype(np.float32).reshape(h, w)
        return depth, (hit == 0).reshape(h, w)
