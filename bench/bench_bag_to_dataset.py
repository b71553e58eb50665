#!/usr/bin/env python3
"""bag_to_dataset speed as a multiple of real time on a recorded acquisition bag, and the label
quality table (filters on, filters off, naive box projection) from that same bag.

Run: ./with_env.sh python3 bench/bench_bag_to_dataset.py [--bag PATH] [--seconds 300]
Without an existing --bag it first records one with launch/acquisition.launch (record_bag:=true)."""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

import rosbag

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORLD = os.path.join(ROOT, "worlds", "room73b2.yaml")


def record(bag, seconds, width, height, camera_rate, rtf):
    online = tempfile.mkdtemp(prefix="bench_online_")
    command = ["roslaunch", "semantic_map_navigation", "acquisition.launch", "record_bag:=true", f"bag:={bag}",
               f"save_dir:={online}", f"duration:={seconds}", f"width:={width}", f"height:={height}",
               f"camera_rate:={camera_rate}", f"real_time_factor:={rtf}"]
    print("recording:", " ".join(command), flush=True)
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    shutil.rmtree(online, ignore_errors=True)


def convert(bag, output, *extra):
    shutil.rmtree(output, ignore_errors=True)
    start = time.perf_counter()
    run = subprocess.run(["rosrun", "semantic_map_navigation", "bag_to_dataset", bag, output, "--world", WORLD, *extra],
                         check=True, capture_output=True, text=True)
    return time.perf_counter() - start, run.stdout.splitlines()[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--bag", default=os.path.join(tempfile.gettempdir(), "semantic_map_navigation_bench.bag"))
    parser.add_argument("--seconds", type=float, default=300.0, help="sim seconds to record when no bag exists")
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    parser.add_argument("--camera-rate", type=float, default=10.0)
    parser.add_argument("--real-time-factor", type=float, default=3.0)
    args = parser.parse_args()
    if not os.path.exists(args.bag):
        record(args.bag, args.seconds, args.width, args.height, args.camera_rate, args.real_time_factor)
    with rosbag.Bag(args.bag) as bag:
        duration = bag.get_end_time() - bag.get_start_time()
        images = bag.get_message_count("/kinect_head/rgb/image_rect_color")
    size = os.path.getsize(args.bag) / 1e9
    print(f"bag: {args.bag}: {duration:.0f} s, {images} images, {size:.2f} GB")
    work = tempfile.mkdtemp(prefix="bench_datasets_")
    variants = [("filters-on", []), ("filters-off", ["--no-filter"]), ("naive-boxes", ["--method", "boxes"])]
    for name, extra in variants:
        seconds, summary = convert(args.bag, os.path.join(work, name), *extra)
        print(f"{name:<12} {seconds:6.1f} s  = {duration / seconds:6.1f}x real time   {summary}")
    sys.stdout.flush()
    subprocess.run(["rosrun", "semantic_map_navigation", "label_quality"] +
                   [f"{name}={os.path.join(work, name)}" for name, _ in variants], check=True, stderr=subprocess.DEVNULL)
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
