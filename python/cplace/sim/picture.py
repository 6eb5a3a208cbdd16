"""Pictures of a scene: the sensor's RGB and depth side by side, the opening outlined."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

import cplace

from .camera import CameraFrame


def colourise_depth(depth: np.ndarray, near: float | None = None, far: float | None = None):
    """An RGB picture of a depth image: near is warm, far is cool, no return is black."""
    valid = depth > 0
    if not valid.any():
        return np.zeros((*depth.shape, 3), dtype=np.uint8)
    near = float(depth[valid].min()) if near is None else near
    far = float(depth[valid].max()) if far is None else far
    t = np.clip((depth - near) / max(far - near, 1e-6), 0.0, 1.0)
    rgb = np.stack((1.0 - t, 1.0 - np.abs(2.0 * t - 1.0), t), axis=-1) * 0.85 + 0.1
    rgb[~valid] = 0.0
    return (rgb * 255).astype(np.uint8)


def opening_outline(
    frame: CameraFrame, opening: cplace.Opening | cplace.PlacementTask
) -> list[tuple[float, float]]:
    """The outline in the frame's pixels of an opening or of a task's region on the table."""
    corners = opening.corners_world()
    pixels, z = cplace.project_points(frame.intrinsics, corners, frame.T_world_camera)
    return [(float(u), float(v)) for (u, v), d in zip(pixels, z, strict=True) if d > 0]


def scene_picture(
    frame: CameraFrame, opening: cplace.Opening | cplace.PlacementTask
) -> Image.Image:
    """RGB (left) and depth (right), the opening's (or the task region's) outline on both."""
    if frame.rgb is None:
        raise ValueError("frame: expected a frame with RGB (capture(rgb=True))")
    left = Image.fromarray(frame.rgb)
    right = Image.fromarray(colourise_depth(frame.depth))
    outline = opening_outline(frame, opening)
    for panel in (left, right):
        draw = ImageDraw.Draw(panel)
        if len(outline) == 4:
            draw.polygon(outline, outline=(255, 0, 255), width=2)
        mask = Image.fromarray((frame.target_mask * 255).astype(np.uint8))
        edges = np.asarray(mask.resize(panel.size)) > 0
        inner = edges.copy()
        inner[1:-1, 1:-1] = (
            edges[1:-1, 1:-1]
            & edges[:-2, 1:-1]
            & edges[2:, 1:-1]
            & edges[1:-1, :-2]
            & edges[1:-1, 2:]
        )
        contour = edges & ~inner
        pixels = np.asarray(panel).copy()
        pixels[contour] = (0, 255, 0)
        panel.paste(Image.fromarray(pixels))
    picture = Image.new("RGB", (left.width + right.width, left.height))
    picture.paste(left, (0, 0))
    picture.paste(right, (left.width, 0))
    return picture


def save_scene_picture(
    frame: CameraFrame, opening: cplace.Opening | cplace.PlacementTask, path: str | Path
) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    scene_picture(frame, opening).save(path)
    return path
