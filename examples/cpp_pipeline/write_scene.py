"""Writes the example's input from the simulator's first view, once: `depth.pgm` (16-bit, mm),
`mask.pgm` (the target's mask, 8-bit) and `scene.txt` (the camera, the table height, the opening
and the cell's boxes). What a robot's own software would hand the library.

    .venv/bin/python examples/cpp_pipeline/write_scene.py [--object sugar_box] [--seed 0]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import cplace
from cplace.config import from_dict
from cplace.sim import SimulatedRobot, World, WorldConfig


def write_pgm(path: Path, image: np.ndarray) -> None:
    """A binary PGM (P5): 8-bit for uint8, else 16-bit big-endian."""
    big = image.dtype != np.uint8
    data = image.astype(">u2" if big else np.uint8)
    header = f"P5\n{image.shape[1]} {image.shape[0]}\n{65535 if big else 255}\n".encode()
    path.write_bytes(header + data.tobytes())


def numbers(values) -> str:
    return " ".join(f"{float(v):.9g}" for v in np.asarray(values).ravel())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="sugar_box")
    parser.add_argument("--opening", default="wide")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--margin", type=int, default=120, help="pixels kept around the target")
    parser.add_argument("--out", default=str(Path(__file__).resolve().parent / "data"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    config = from_dict(WorldConfig, {"object": {"name": args.object}, "seed": args.seed,
                                     "scene": {"opening": args.opening}})  # fmt: skip
    with World(config) as world:
        robot = SimulatedRobot(world)
        frame = robot.first_view()
        # The image cropped to the target and a margin around it, the principal point moved with
        # it: the same camera, a smaller file (the rest shows the table, which the model ignores).
        rows, cols = np.nonzero(frame.target_mask)
        k = frame.intrinsics
        m = args.margin
        r0, c0 = max(0, rows.min() - m), max(0, cols.min() - m)
        r1, c1 = min(k.height, rows.max() + m + 1), min(k.width, cols.max() + m + 1)
        depth = np.asarray(frame.depth)[r0:r1, c0:c1]
        depth_mm = np.clip(np.rint(depth * 1000.0), 0, 65535).astype(np.uint16)
        write_pgm(out / "depth.pgm", depth_mm)
        mask = np.asarray(frame.target_mask)[r0:r1, c0:c1]
        write_pgm(out / "mask.pgm", np.where(mask, 255, 0).astype(np.uint8))
        k = cplace.CameraIntrinsics(k.fx, k.fy, k.cx - c0, k.cy - r0, c1 - c0, r1 - r0)
        opening = robot.opening
        lines = [
            f"# cplace example scene: {args.object}, opening {args.opening}, seed {args.seed}",
            "# (written by write_scene.py from the simulator's first view; metres, radians;",
            "# poses are 4x4 row-major; depth.pgm is millimetres, mask.pgm the target's mask)",
            f"# the first view cropped to the target and {args.margin} pixels around it",
            f"intrinsics {numbers([k.fx, k.fy, k.cx, k.cy])} {k.width} {k.height}",
            f"T_world_camera {numbers(frame.T_world_camera)}",
            f"table_height {robot.table_height:.9g}",
            f"opening {numbers(opening.T_world_opening)} {numbers(opening.size)} "
            f"{opening.depth:.9g}",
        ]
        lines += [
            f"box {b.name} {numbers(b.pose)} {numbers(b.size)}" for b in robot.environment().boxes
        ]
        (out / "scene.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {out}/depth.pgm, mask.pgm, scene.txt")


if __name__ == "__main__":
    main()
