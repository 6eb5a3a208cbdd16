"""The ``cplace`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import cplace


def _print_info() -> None:
    info = cplace.build_info()
    print(f"cplace {info['version']} (core built with:)")
    width = max(len(lib["name"]) for lib in info["libraries"])
    for lib in info["libraries"]:
        print(f"  {lib['name']:<{width}}  {lib['version']:<8}  {lib['purpose']}")


def _cmd_info(_args: argparse.Namespace) -> int:
    _print_info()
    return 0


def _cmd_demo(_args: argparse.Namespace) -> int:
    # Until the simulated world lands, the demo reports what the installed core can do and
    # exercises its camera model on a synthetic plane.
    _print_info()
    import numpy as np

    intrinsics = cplace.CameraIntrinsics.from_vertical_fov(640, 480, 75.0)
    depth = np.full(intrinsics.shape, 1.0, dtype=np.float32)
    points = cplace.back_project(intrinsics, depth)
    pixels, _ = cplace.project_points(intrinsics, points)
    print(f"camera model: {intrinsics!r}")
    print(
        f"  a 1 m plane back-projects to {len(points)} points spanning "
        f"{np.ptp(points[:, 0]):.3f} x {np.ptp(points[:, 1]):.3f} m; re-projection error "
        f"{np.abs(pixels - np.indices(intrinsics.shape)[::-1].reshape(2, -1).T).max():.2e} px"
    )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cplace",
        description="Task-driven perception and manipulation for constrained placement of "
        "unknown objects.",
    )
    parser.add_argument("--version", action="version", version=f"cplace {cplace.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.add_parser("info", help="print the version and the libraries the core was built with")
    sub.add_parser("demo", help="run the main demonstration")
    return parser


_COMMANDS = {"info": _cmd_info, "demo": _cmd_demo}


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    return _COMMANDS[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
