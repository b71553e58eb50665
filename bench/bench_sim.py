#!/usr/bin/env python3
"""Render rate at VGA and QVGA, message packing cost, and the simulator's real-time factor.

Run: ./with_env.sh python3 bench/bench_sim.py [--seconds 20]
"""
import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
try:
    import semantic_map_navigation  # noqa: F401  (catkin devel space, with the generated messages)
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))

from semantic_map_navigation.geometry import Pose  # noqa: E402
from semantic_map_navigation.robot_profile import load_profile  # noqa: E402
from semantic_map_navigation.sim.render import Renderer  # noqa: E402
from semantic_map_navigation.camera_geometry import depth_to_points  # noqa: E402
from semantic_map_navigation.sim.simulator import SimConfig, Simulator  # noqa: E402
from semantic_map_navigation.world import load_world  # noqa: E402


def time_renders(world, profile, width, height, repeats):
    camera = profile.camera.scaled(width, height)
    renderer = Renderer(world, camera)
    rng = np.random.default_rng(0)
    poses = [Pose.from_xyz_yaw(x, 0.9, 0.0, yaw).compose(profile.optical_in_base(0.0, 0.3))
             for x, yaw in zip(np.linspace(1.5, 4.0, repeats), np.linspace(-0.5, 0.8, repeats))]
    renderer.render(poses[0], rng)
    start = time.perf_counter()
    for pose in poses:
        frame = renderer.render(pose, rng)
    render_ms = (time.perf_counter() - start) / repeats * 1000
    pack_ms = float("nan")
    try:
        from semantic_map_navigation.ros import messages
        start = time.perf_counter()
        for _ in range(repeats):
            messages.cloud_msg(depth_to_points(frame.depth, camera), frame.bgr, messages.header("cam", 0.0))
            messages.image_msg(frame.bgr, "bgr8", messages.header("cam", 0.0))
        pack_ms = (time.perf_counter() - start) / repeats * 1000
    except ImportError:
        pass
    return render_ms, pack_ms


def real_time_factor(world, profile, width, height, camera_rate, seconds):
    sim = Simulator(world, profile, SimConfig(width=width, height=height, camera_rate=camera_rate))
    spots = [world.spot_pose(s.name) for s in world.spots]
    target = 0
    frames = 0
    start = time.perf_counter()
    while sim.time < seconds:
        goal = sim.base.goal
        if goal is None or goal.status != "active":
            spot = spots[target % len(spots)]
            sim.base.set_goal(sim.believed_pose(), np.array([spot.position[0], spot.position[1], spot.yaw]), sim.time)
            target += 1
        frames += sim.step() is not None
    wall = time.perf_counter() - start
    return sim.time / wall, frames / wall


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=20.0, help="sim seconds for the real-time factor")
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()
    world = load_world(os.path.join(ROOT, "worlds", "room73b2.yaml"))
    profile = load_profile("pr2")
    print(f"{'resolution':>10} {'render ms':>10} {'frames/s':>9} {'pack ms':>8} {'RTF @10Hz cam':>14} {'RTF @30Hz cam':>14}")
    for width, height in ((640, 480), (320, 240)):
        render_ms, pack_ms = time_renders(world, profile, width, height, args.repeats)
        rtf10, _ = real_time_factor(world, profile, width, height, 10.0, args.seconds)
        rtf30, _ = real_time_factor(world, profile, width, height, 30.0, args.seconds)
        print(f"{width}x{height:<4} {render_ms:>10.1f} {1000 / render_ms:>9.1f} {pack_ms:>8.1f} {rtf10:>14.2f} {rtf30:>14.2f}")
    rtf_none, _ = real_time_factor(world, profile, 320, 240, 1e-6, args.seconds)
    print(f"physics and control only (no camera): real-time factor {rtf_none:.0f}")


if __name__ == "__main__":
    main()
