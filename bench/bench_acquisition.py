#!/usr/bin/env python3
"""Acquisition speed at QVGA: frames kept per wall second and sim seconds per wall second, in process
(dataset/sim_acquisition.py, what sim_acquisition and closed_loop_round run) and, with
--through-ros, through acquisition.launch with the simulator at full speed, on the same world, robot
and seed; with the label quality of both (label_quality's mean IoU against the truth).  The
baseline, in process with the pose correction off (--no-pose-correction), is measured in the same run.

Run: ./with_env.sh python3 bench/bench_acquisition.py [--duration 300] [--through-ros]"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from semantic_map_navigation.closed_loop import RoundOptions, acquire_from_map  # noqa: E402
from semantic_map_navigation.dataset.quality import grade_dataset  # noqa: E402
from semantic_map_navigation.dataset.sim_acquisition import AcquisitionOptions  # noqa: E402
from semantic_map_navigation.dataset.writer import read_dataset  # noqa: E402


def label_iou(directory):
    """label_quality's mean IoU of the self-labels against the truth (every class, background included)."""
    return float(np.nanmean(grade_dataset(directory)["iou"]))


def through_ros(world, robot, duration, seed, save_dir, port):
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOME=os.path.dirname(save_dir))
    command = ["roslaunch", "-p", str(port), "semantic_map_navigation", "acquisition.launch", f"world:={world}",
               f"robot:={robot}", f"save_dir:={save_dir}", f"duration:={duration}", "width:=320", "height:=240",
               "real_time_factor:=0", f"seed:={seed}"]
    start = time.perf_counter()
    run = subprocess.run(command, env=env, capture_output=True, text=True, timeout=3600)
    if run.returncode != 0 and not os.path.isdir(save_dir):
        raise RuntimeError(f"acquisition.launch failed: {run.stderr[-500:]}")
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--world", default=str(ROOT / "worlds" / "room73b2.yaml"))
    parser.add_argument("--robots", nargs="+", default=["pr2", "hrp2"])
    parser.add_argument("--duration", type=float, default=300.0, help="sim seconds per run")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--through-ros", action="store_true", help="also run acquisition.launch (sim at full speed)")
    args = parser.parse_args()
    print(f"{Path(args.world).name}, QVGA, {args.duration:.0f} s of sim time per run, seed {args.seed}")
    print("| robot | path | frames kept | wall s | x real time | kept frames per wall s | label IoU vs truth |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as scratch:
        for index, robot in enumerate(args.robots):
            for correct, path in ((False, "in process, no pose correction (baseline)"), (True, "in process")):
                directory = os.path.join(scratch, f"{robot}_in_process_{correct}")
                options = RoundOptions(acquisition=AcquisitionOptions(duration=args.duration, seed=args.seed,
                                                                      correct_pose=correct))
                report = acquire_from_map(args.world, args.world, robot, directory, options)
                print(f"| {robot} | {path} | {report.kept} | {report.wall_seconds:.1f} | "
                      f"{report.sim_seconds / report.wall_seconds:.1f} | {report.kept / report.wall_seconds:.1f} | "
                      f"{label_iou(directory):.3f} |", flush=True)
            if args.through_ros:
                directory = os.path.join(scratch, f"{robot}_ros")
                wall = through_ros(args.world, robot, args.duration, args.seed, directory, 11600 + index)
                kept = len(read_dataset(directory)[1])
                print(f"| {robot} | acquisition.launch | {kept} | {wall:.1f} (with start-up) | "
                      f"{args.duration / wall:.1f} | {kept / wall:.1f} | {label_iou(directory):.3f} |", flush=True)


if __name__ == "__main__":
    main()
