"""Pictures of a trial: the first view with S and U over it, the grasps considered, the chosen
plan's key poses, the final state, and an animation of the execution."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont
from scipy.spatial import cKDTree

from .. import _core
from ..sim.judge import PHASE_WORDS

S_COLOUR = (40, 220, 60)
U_COLOUR = (235, 50, 40)
VACUUM_COLOUR = (40, 120, 255)
FINGER_COLOUR = (255, 150, 0)


def _project(frame, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixels (N x 2) and a mask of the points in front of the camera and inside the image."""
    if len(points) == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=bool)
    pixels, z = _core.project_points(frame.intrinsics, np.asarray(points), frame.T_world_camera)
    k = frame.intrinsics
    inside = (z > 0) & (pixels[:, 0] >= 0) & (pixels[:, 0] <= k.width - 1)
    inside &= (pixels[:, 1] >= 0) & (pixels[:, 1] <= k.height - 1)
    return pixels, inside


LEGEND_BACKGROUND = (20, 20, 24)
LEGEND_TEXT = (245, 245, 245)


def _font(size: int = 14):
    """Pillow's own scalable font (no system fonts needed)."""
    return ImageFont.load_default(size=size)


def legend(picture: Image.Image, entries, at: tuple[int, int] = (8, 8)) -> Image.Image:
    """A legend on a solid dark box at `at`: one line per (text, colour), a swatch of the colour
    before white text, readable over any scene."""
    if not entries:
        return picture
    draw, font = ImageDraw.Draw(picture), _font()
    line = font.size + 6
    width = max(draw.textlength(text, font=font) for text, _ in entries)
    x, y = at
    draw.rectangle([x, y, x + int(width) + 36, y + line * len(entries) + 8], fill=LEGEND_BACKGROUND)
    for i, (text, colour) in enumerate(entries):
        top = y + 6 + i * line
        draw.rectangle([x + 8, top + 2, x + 8 + font.size - 4, top + font.size - 2], fill=colour)
        draw.text((x + 8 + font.size + 4, top), text, fill=LEGEND_TEXT, font=font)
    return picture


def label(draw: ImageDraw.ImageDraw, at, text: str, colour) -> None:
    """A short label on a dark box, in `colour` (a key pose's number and name)."""
    font = _font(12)
    x, y = (int(v) for v in at)
    box = draw.textbbox((x, y), text, font=font)
    draw.rectangle([box[0] - 2, box[1] - 2, box[2] + 2, box[3] + 2], fill=LEGEND_BACKGROUND)
    draw.text((x, y), text, fill=colour, font=font)


def _base(frame) -> np.ndarray:
    if frame.rgb is None:
        raise ValueError("frame: expected a frame with RGB (capture(rgb=True))")
    return np.asarray(frame.rgb, dtype=np.float64).copy()


def model_overlay(
    frame, snapshot, alpha: float = 0.45, extra=(), show_legend: bool = True
) -> Image.Image:
    """The view with the model's voxels drawn over it: U red, S green (S on top); the legend
    names them, then the `extra` (text, colour) entries."""
    image = _base(frame)
    for points, colour in ((snapshot.unobserved, U_COLOUR), (snapshot.observed, S_COLOUR)):
        pixels, inside = _project(frame, points)
        p = np.rint(pixels[inside]).astype(int)
        image[p[:, 1], p[:, 0]] = (1 - alpha) * image[p[:, 1], p[:, 0]] + alpha * np.array(colour)
    picture = Image.fromarray(image.astype(np.uint8))
    return legend(picture, [*_model_entries(snapshot), *extra]) if show_legend else picture


def _model_entries(snapshot) -> list[tuple[str, tuple[int, int, int]]]:
    return [
        (f"S, observed: {len(snapshot.observed)} voxels", S_COLOUR),
        (f"U, unobserved: {len(snapshot.unobserved)} voxels", U_COLOUR),
    ]


HIDDEN_COLOUR = (255, 0, 255)
MISSED_COLOUR = (255, 230, 0)


def true_surface_points(judge) -> np.ndarray:
    """The true object's surface samples (its mesh's vertices and triangle centres), world frame,
    at its pose now: the judge's knowledge, for pictures and measures on the simulator's side."""
    shape, T = judge.object_shape, judge.object_pose()
    vertices = shape.surface_vertices
    points = np.vstack((vertices, vertices[shape.surface_triangles].mean(axis=1)))
    return points @ T[:3, :3].T + T[:3, 3]


def hidden_truth(frame, snapshot, truth_points: np.ndarray, voxel: float, margin: float = 0.005):
    """Which of the true object's surface points (world, the judge's) the first view did not see
    (behind what the sensor measured by more than `margin`, or outside its returns), and which of
    those the model covered: within a voxel's half-diagonal of a voxel of S | U (the unseen side
    of a seen wall lies in S's voxels). (hidden, covered) masks."""
    pixels, z = _core.project_points(
        frame.intrinsics, np.asarray(truth_points), frame.T_world_camera
    )
    k = frame.intrinsics
    u = np.clip(np.rint(pixels[:, 0]).astype(int), 0, k.width - 1)
    v = np.clip(np.rint(pixels[:, 1]).astype(int), 0, k.height - 1)
    measured = frame.depth[v, u]
    hidden = (measured <= 0) | (z > measured + margin)
    covered = np.zeros(len(truth_points), dtype=bool)
    voxels = np.vstack((snapshot.observed, snapshot.unobserved))
    if len(voxels):
        distance, _ = cKDTree(voxels).query(truth_points)
        covered = distance <= 0.87 * voxel
    return hidden, covered & hidden


def hidden_picture(frame, snapshot, truth_points: np.ndarray, voxel: float) -> Image.Image:
    """The first view with S and U, and the true object's surface points it did not see drawn
    over them (where a hidden part, a mug's handle, was): magenta where S | U covered them,
    yellow where it did not. Cropped to the object and enlarged three times, the legend beside."""
    hidden, in_u = hidden_truth(frame, snapshot, truth_points, voxel)
    image = np.asarray(model_overlay(frame, snapshot, alpha=0.3, show_legend=False)).copy()
    for mask, colour in ((hidden & ~in_u, MISSED_COLOUR), (in_u, HIDDEN_COLOUR)):
        pixels, inside = _project(frame, truth_points[mask])
        p = np.rint(pixels[inside]).astype(int)
        image[p[:, 1], p[:, 0]] = colour
    pixels, inside = _project(frame, truth_points)
    if inside.any():
        (u0, v0), (u1, v1) = pixels[inside].min(axis=0) - 25, pixels[inside].max(axis=0) + 25
        u0, v0 = max(0, int(u0)), max(0, int(v0))
        u1, v1 = min(image.shape[1], int(u1) + 1), min(image.shape[0], int(v1) + 1)
        image = image[v0:v1, u0:u1]
    crop = Image.fromarray(image).resize((3 * image.shape[1], 3 * image.shape[0]), Image.NEAREST)
    picture = Image.new("RGB", (crop.width + 330, max(crop.height, 110)), LEGEND_BACKGROUND)
    picture.paste(crop, (0, 0))
    return legend(picture, [
        *_model_entries(snapshot),
        (f"unseen true surface in S|U: {int(in_u.sum())}", HIDDEN_COLOUR),
        (f"unseen, outside S|U: {int((hidden & ~in_u).sum())}", MISSED_COLOUR),
    ], at=(crop.width, 0))  # fmt: skip


def grasps_picture(frame, snapshot, vacuum_grasps, finger_grasps, length: float = 0.04):
    """The first view with the grasps considered: each a line along its approach ending at the
    tool's point (vacuum blue, fingers orange), the best ones brightest."""
    picture = model_overlay(frame, snapshot, alpha=0.25, extra=[
        (f"vacuum grasps: {len(vacuum_grasps)} (the best 10 brighter)", VACUUM_COLOUR),
        (f"finger grasps: {len(finger_grasps)}", FINGER_COLOUR),
    ])  # fmt: skip
    draw = ImageDraw.Draw(picture)
    T = snapshot.T_world_object
    for grasps, colour in ((finger_grasps, FINGER_COLOUR), (vacuum_grasps, VACUUM_COLOUR)):
        for rank, g in enumerate(grasps):
            T_tool = T @ g.T_object_tool
            tip = T_tool[:3, 3]
            tail = tip - length * T_tool[:3, 2]
            pixels, inside = _project(frame, np.stack([tail, tip]))
            if not inside.all():
                continue
            best = rank < 10
            fill = tuple(int(c * (1.0 if best else 0.45)) for c in colour)
            draw.line([tuple(pixels[0]), tuple(pixels[1])], fill=fill, width=2 if best else 1)
    return picture


# The 12 edges of a box whose corner i has coordinate k at its k-th bit.
BOX_EDGES = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]


def box_corners(pose: np.ndarray, extents: np.ndarray) -> np.ndarray:
    signs = np.array([[(i >> k) & 1 for k in range(3)] for i in range(8)]) * 2.0 - 1.0
    local = 0.5 * signs * np.asarray(extents)
    return local @ pose[:3, :3].T + pose[:3, 3]


def tool_poses(kinematics, action) -> list[np.ndarray]:
    """The tool frame (world, 4x4) of `action`'s arm at each waypoint of its joint path."""
    return [kinematics.tip_pose(action.arm, q) for q in np.asarray(action.path)]


def T_tool_object(plan, arm: str) -> np.ndarray:
    """The object in the tool frame of `arm` while it carries it under `plan`."""
    return np.asarray(plan.T_left_tool_object if arm == "left" else plan.T_right_tool_object)


def key_poses(kinematics, executed) -> list[tuple[str, np.ndarray]]:
    """The object's pose at the end of each carrying motion executed, in order (world).
    executed: (plan, number of its actions executed) pairs."""
    out = []
    for plan, done in executed:
        for action in plan.actions[:done]:
            if not action.carrying or action.type not in ("move", "insert"):
                continue
            T = kinematics.tip_pose(action.arm, action.path[-1]) @ T_tool_object(plan, action.arm)
            out.append((action.label, T))
    return out


def plan_picture(frame, snapshot, final, poses) -> Image.Image:
    """The first view with the object's enclosing box B_O (of the `final` model snapshot) drawn
    at each key pose of the plans (from the lift to the release), blue (first) to red (last)."""
    picture = model_overlay(frame, snapshot, alpha=0.2)
    draw = ImageDraw.Draw(picture)
    T_object_box = final.T_object_box
    for i, (name, T) in enumerate(poses):
        t = i / max(1, len(poses) - 1)
        colour = (int(255 * t), 60, int(255 * (1 - t)))
        pixels, inside = _project(frame, box_corners(T @ T_object_box, final.box_extents))
        if not inside.all():
            continue
        for a, b in BOX_EDGES:
            draw.line([tuple(pixels[a]), tuple(pixels[b])], fill=colour, width=2)
        label(draw, pixels[0] + 4, f"{i + 1} {name}", colour)
    return picture


def save_animation(frames: list[np.ndarray], path: str | Path, fps: float = 4.0) -> Path | None:
    """An animated GIF of RGB frames (H x W x 3 uint8); None when there are none."""
    if not frames:
        return None
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(f) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    return path


# ------------------------------------------------------------------------------ the 3D view
def scene_3d(
    camera_rgb: np.ndarray | None,
    observed: np.ndarray,
    unobserved: np.ndarray,
    links: list[tuple[np.ndarray, np.ndarray]] = (),
    paths: list[tuple[np.ndarray, tuple[int, int, int], str]] = (),
    boxes: list[tuple[np.ndarray, str]] = (),
    trajectories: list[tuple[np.ndarray, tuple[int, int, int], str]] = (),
    outline: np.ndarray | None = None,
    title: str = "",
) -> Image.Image:
    """The camera's picture beside a 3D view of the same moment: S and U (voxel centres), the
    robot's links (world-frame (vertices, triangles)), tool `paths` and object `trajectories`
    ((n x 3 points, colour, name)), boxes (8 corners in `box_corners` order, name) and the
    opening's `outline` (closed polyline). Everything in world coordinates, metres."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    def rgb(colour):
        return tuple(c / 255 for c in colour)

    figure = plt.figure(figsize=(13, 5.6), dpi=100)
    panels = 2 if camera_rgb is not None else 1
    if camera_rgb is not None:
        ax = figure.add_subplot(1, 2, 1)
        ax.imshow(camera_rgb)
        ax.set_axis_off()
        ax.set_title("the camera", fontsize=10)
    ax = figure.add_subplot(1, panels, panels, projection="3d")
    for vertices, triangles in links:
        ax.add_collection3d(Poly3DCollection(vertices[triangles], facecolor=(0.78, 0.78, 0.82),
                                             edgecolor="none", alpha=0.35))  # fmt: skip
    for points, colour, name in (
        (unobserved, U_COLOUR, f"U ({len(unobserved)} voxels)"),
        (observed, S_COLOUR, f"S ({len(observed)} voxels)"),
    ):
        if len(points):
            step = max(1, len(points) // 4000)
            p = np.asarray(points)[::step]
            ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=2, color=rgb(colour), label=name,
                       depthshade=False)  # fmt: skip
    for points, colour, name in [*paths, *trajectories]:
        p = np.asarray(points)
        if len(p) > 1:
            ax.plot(p[:, 0], p[:, 1], p[:, 2], color=rgb(colour), lw=1.5, label=name)
    for i, (corners, name) in enumerate(boxes):
        t = i / max(1, len(boxes) - 1)
        segments = [(corners[a], corners[b]) for a, b in BOX_EDGES]
        ax.add_collection3d(Line3DCollection(segments, colors=[(t, 0.25, 1 - t)], lw=1.2))
        ax.text(*corners[0], f"{i + 1} {name}", fontsize=7, color=(t, 0.25, 1 - t))
    if outline is not None:
        o = np.asarray(outline)
        ax.plot(o[:, 0], o[:, 1], o[:, 2], color="goldenrod", lw=2, label="opening")
    # Equal axes around what matters: the object and the paths (the robot may reach beyond).
    focus = [np.asarray(p).reshape(-1, 3) for p in (observed, unobserved) if len(p)]
    focus += [np.asarray(p).reshape(-1, 3) for p, _, _ in [*paths, *trajectories] if len(p)]
    if outline is not None:
        focus.append(np.asarray(outline))
    if focus:
        every = np.vstack(focus)
        centre = (every.min(axis=0) + every.max(axis=0)) / 2
        half = max(0.15, float((every.max(axis=0) - every.min(axis=0)).max()) / 2 + 0.05)
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=28, azim=-130)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.set_zlabel("z (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(loc="upper left", fontsize=8, facecolor="white", framealpha=1.0, markerscale=4)
    ax.set_title(title or "S and U in 3D", fontsize=10)
    figure.tight_layout()
    figure.canvas.draw()
    picture = Image.fromarray(np.asarray(figure.canvas.buffer_rgba())[..., :3].copy())
    plt.close(figure)
    return picture


def link_meshes() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each link's collision geometry as one mesh (vertices, triangles) in the link's frame,
    from the package's robot description."""
    import xml.etree.ElementTree as ET

    from ..sim.robot import resolved_urdf_text
    from ..urdf import link_visuals, visual_mesh

    parts: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for visual in link_visuals(ET.fromstring(resolved_urdf_text()), "collision"):
        vertices, triangles = visual_mesh(visual)
        vertices = vertices @ visual.origin[:3, :3].T + visual.origin[:3, 3]
        parts.setdefault(visual.link, []).append((vertices, triangles))
    meshes = {}
    for link, pieces in parts.items():
        offsets = np.cumsum([0] + [len(v) for v, _ in pieces[:-1]])
        meshes[link] = (
            np.vstack([v for v, _ in pieces]),
            np.vstack([t + o for (_, t), o in zip(pieces, offsets, strict=True)]),
        )
    return meshes


def posed_links(meshes, link_poses: dict[str, np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
    """`link_meshes` moved to the links' world poses ({link: 4x4})."""
    out = []
    for link, (vertices, triangles) in meshes.items():
        T = np.asarray(link_poses[link])
        out.append((vertices @ T[:3, :3].T + T[:3, 3], triangles))
    return out


def executed_tool_paths(kinematics, executed) -> list[tuple[np.ndarray, tuple[int, int, int], str]]:
    """The tool's path of each executed action that moves it (world points; the vacuum arm's
    blue, the hand's orange), named by the action."""
    out = []
    for plan, done in executed:
        for action in plan.actions[:done]:
            if len(action.path) < 2:
                continue
            points = np.array([T[:3, 3] for T in tool_poses(kinematics, action)])
            colour = VACUUM_COLOUR if action.arm == "left" else FINGER_COLOUR
            out.append((points, colour, ""))
    return out


CONTACT_COLOURS = {"rim": (255, 60, 60), "walls": (255, 170, 0), "floor": (80, 200, 255)}


def contacts_picture(picture: Image.Image, contacts, intrinsics, T_world_camera) -> Image.Image:
    """The close-up of the placement with each boundary contact of the object (the judge's
    `BoundaryContact`s) marked where it first happened, and a legend of them (boundary, phase,
    time): why an outcome is marginal, at a glance."""
    draw = ImageDraw.Draw(picture)
    entries = []
    for c in contacts:
        colour = CONTACT_COLOURS.get(c.boundary, (255, 255, 255))
        entries.append((f"{c.boundary}, {PHASE_WORDS[c.phase]}, from {c.first_time:.2f} s",
                        colour))  # fmt: skip
        if c.first_point is None or c.boundary == "floor":  # the floor is out of sight
            continue
        pixels, z = _core.project_points(intrinsics, np.array([c.first_point]), T_world_camera)
        (u, v), depth = pixels[0], z[0]
        if depth > 0 and 0 <= u < picture.width and 0 <= v < picture.height:
            draw.ellipse([u - 9, v - 9, u + 9, v + 9], outline=colour, width=3)
    return legend(picture, entries or [("no contact with the rim, walls or floor", (40, 220, 60))])
