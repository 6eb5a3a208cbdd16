"""Frames per second of the simulated RGB-D sensor, pinned to one core.

Depth + segmentation come from the core's MeshRasterizer over the scene's meshes (what the 20 Hz
stream uses); RGB from PyBullet's TinyRenderer. Target: depth + segmentation >= 20 frames/s at
640x480.
"""

import os
import time

import numpy as np

from cplace.config import from_dict
from cplace.sim import World, WorldConfig


def rate(fn, seconds=3.0, minimum=5):
    fn()  # warm up
    count, start = 0, time.perf_counter()
    while count < minimum or time.perf_counter() - start < seconds:
        fn()
        count += 1
    return count / (time.perf_counter() - start)


def main():
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    for width, height in ((640, 480), (1280, 720)):
        config = from_dict(WorldConfig, {"camera": {"width": width, "height": height}})
        with World(config) as world:
            q = world.joint_positions("right")
            poses = [
                q + np.array([0.0, 0.2 * np.sin(i), 0.0, 0.2, 0.0, 0.0, 0.0]) for i in range(4)
            ]
            state = {"i": 0}

            def depth_and_labels(world=world, poses=poses, state=state):
                # Move the arm between frames so link poses change, as in a stream.
                world.motion.targets["right"] = poses[state["i"] % len(poses)]
                state["i"] += 1
                world.step()
                world.capture(rgb=False)

            fps = rate(depth_and_labels)
            rgb_fps = rate(lambda world=world: world.capture(rgb=True), seconds=2.0)
            target = "  (target >= 20)" if width == 640 else ""
            print(
                f"camera {width}x{height}: depth+segmentation (with noise, one physics step "
                f"each) {fps:6.1f} frames/s{target}; with RGB {rgb_fps:5.1f} frames/s"
            )


if __name__ == "__main__":
    main()
