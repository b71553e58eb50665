#!/usr/bin/env python3
"""Labeller milliseconds per frame on sim frames (points in boxes, and the naive box projection).

Run: ./with_env.sh python3 bench/bench_labeller.py [--width 640 --height 480]"""
import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
try:
    import semantic_map_navigation  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))

from semantic_map_navigation.dataset.boxes import world_label_boxes  # noqa: E402
from semantic_map_navigation.dataset.labeller import box_projection_labels, label_frame  # noqa: E402
from semantic_map_navigation.geometry import Pose  # noqa: E402
from semantic_map_navigation.robot_profile import load_profile  # noqa: E402
from semantic_map_navigation.sim.render import Renderer  # noqa: E402
from semantic_map_navigation.camera_geometry import depth_to_points  # noqa: E402
from semantic_map_navigation.world import load_world  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--frames", type=int, default=20)
    args = parser.parse_args()
    world = load_world(os.path.join(ROOT, "worlds", "room73b2.yaml"))
    profile = load_profile("pr2")
    camera = profile.camera.scaled(args.width, args.height)
    renderer = Renderer(world, camera)
    rng = np.random.default_rng(0)
    boxes = world_label_boxes(world, 1.2)
    frames = []
    for x, yaw in zip(np.linspace(1.5, 4.0, args.frames), np.linspace(-0.4, 0.8, args.frames)):
        pose = Pose.from_xyz_yaw(x, 0.9, 0.0, yaw).compose(profile.optical_in_base(0.0, 0.35))
        frames.append((depth_to_points(renderer.render(pose, rng).depth, camera), pose))
    for name, run in (("points in boxes", lambda p, c: label_frame(p, c, boxes, camera)),
                      ("naive box projection", lambda p, c: box_projection_labels(c, boxes, camera))):
        run(*frames[0])
        start = time.perf_counter()
        for points, pose in frames:
            run(points, pose)
        print(f"{name:<22} {args.width}x{args.height}: {(time.perf_counter() - start) / len(frames) * 1000:6.1f} ms/frame")


if __name__ == "__main__":
    main()
