"""Pictures of a trial: the first view with S and U over it, the grasps considered, the chosen
plan's key poses, the final state, and an animation of the execution."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw
from scipy.spatial import cKDTree

from .. import _core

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


def _base(frame) -> np.ndarray:
    if frame.rgb is None:
        raise ValueError("frame: expected a frame with RGB (capture(rgb=True))")
    return np.asarray(frame.rgb, dtype=np.float64).copy()


def model_overlay(frame, snapshot, alpha: float = 0.45) -> Image.Image:
    """The view with the model's voxels drawn over it: U red, S green (S on top)."""
    image = _base(frame)
    for points, colour in ((snapshot.unobserved, U_COLOUR), (snapshot.observed, S_COLOUR)):
        pixels, inside = _project(frame, points)
        p = np.rint(pixels[inside]).astype(int)
        image[p[:, 1], p[:, 0]] = (1 - alpha) * image[p[:, 1], p[:, 0]] + alpha * np.array(colour)
    picture = Image.fromarray(image.astype(np.uint8))
    draw = ImageDraw.Draw(picture)
    draw.text((8, 8), f"S: {len(snapshot.observed)} voxels (green)", fill=S_COLOUR)
    draw.text((8, 22), f"U: {len(snapshot.unobserved)} voxels (red)", fill=U_COLOUR)
    return picture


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
    image = np.asarray(model_overlay(frame, snapshot, alpha=0.3)).copy()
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
    picture = Image.new("RGB", (crop.width + 300, max(crop.height, 70)), (30, 30, 30))
    picture.paste(crop, (0, 0))
    draw = ImageDraw.Draw(picture)
    x = crop.width + 8
    draw.text((x, 8), f"S: {len(snapshot.observed)} voxels (green)", fill=S_COLOUR)
    draw.text((x, 22), f"U: {len(snapshot.unobserved)} voxels (red)", fill=U_COLOUR)
    draw.text((x, 36), f"unseen true surface in S|U: {int(in_u.sum())}", fill=HIDDEN_COLOUR)
    draw.text((x, 50), f"unseen, outside S|U: {int((hidden & ~in_u).sum())}", fill=MISSED_COLOUR)
    return picture


def grasps_picture(frame, snapshot, vacuum_grasps, finger_grasps, length: float = 0.04):
    """The first view with the grasps considered: each a line along its approach ending at the
    tool's point (vacuum blue, fingers orange), the best ones brightest."""
    picture = model_overlay(frame, snapshot, alpha=0.25)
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
    draw.text((8, 36), f"vacuum grasps: {len(vacuum_grasps)} (blue)", fill=VACUUM_COLOUR)
    draw.text((8, 50), f"finger grasps: {len(finger_grasps)} (orange)", fill=FINGER_COLOUR)
    return picture


# The 12 edges of a box whose corner i has coordinate k at its k-th bit.
BOX_EDGES = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]


def box_corners(pose: np.ndarray, extents: np.ndarray) -> np.ndarray:
    signs = np.array([[(i >> k) & 1 for k in range(3)] for i in range(8)]) * 2.0 - 1.0
    local = 0.5 * signs * np.asarray(extents)
    return local @ pose[:3, :3].T + pose[:3, 3]


def key_poses(kinematics, executed) -> list[tuple[str, np.ndarray]]:
    """The object's pose at the end of each carrying motion executed, in order (world).
    executed: (plan, number of its actions executed) pairs."""
    out = []
    for plan, done in executed:
        for action in plan.actions[:done]:
            if not action.carrying or action.type not in ("move", "insert"):
                continue
            T_tool_object = (
                plan.T_left_tool_object if action.arm == "left" else plan.T_right_tool_object
            )
            T = kinematics.tip_pose(action.arm, action.path[-1]) @ T_tool_object
            out.append((action.label, T))
    return out


def plan_picture(frame, snapshot, final, poses) -> Image.Image:
    """The first view with the object's enclosing box B_O (of the `final` model snapshot) drawn
    at each key pose of the plans (from the lift to the release), blue (first) to red (last)."""
    picture = model_overlay(frame, snapshot, alpha=0.2)
    draw = ImageDraw.Draw(picture)
    T_object_box = np.linalg.inv(final.T_world_object) @ final.box_pose
    for i, (label, T) in enumerate(poses):
        t = i / max(1, len(poses) - 1)
        colour = (int(255 * t), 60, int(255 * (1 - t)))
        pixels, inside = _project(frame, box_corners(T @ T_object_box, final.box_extents))
        if not inside.all():
            continue
        for a, b in BOX_EDGES:
            draw.line([tuple(pixels[a]), tuple(pixels[b])], fill=colour, width=2)
        draw.text(tuple(pixels[0] + 4), f"{i + 1} {label}", fill=colour)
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
