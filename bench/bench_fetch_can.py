#!/usr/bin/env python3
"""The paper's claim, measured: fetch-can success rate and sim time over random rearrangements of
room 73B2, for the semantic map with the shipped model and for the geometric baseline, on both
robot profiles; and where failures happened.

Rearrangement seeds start at 1000, away from the training layouts (101-109) and the test room (7).
"""
import argparse
import os
import sys
import time
from collections import Counter
from multiprocessing import Pool
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

FRIDGE = "room73b2-hitachi-fiesta-refrigerator"


def run_one(job):
    import torch
    torch.set_num_threads(1)
    from semantic_map_navigation.rearrange import RearrangeOptions, rearrange
    from semantic_map_navigation.robot_profile import load_profile
    from semantic_map_navigation.segmentation.inference import Segmenter
    from semantic_map_navigation.tasks.fetch_can import run_fetch_can
    from semantic_map_navigation.world import load_world

    seed, robot, mode, labels, model, world_localisation = job
    annotated = load_world(ROOT / "worlds" / "room73b2.yaml")
    real = annotated if seed is None else rearrange(annotated, seed, RearrangeOptions())
    segmenter = Segmenter.from_checkpoint(model) if labels == "model" and mode == "semantic" else None
    start = time.perf_counter()
    result = run_fetch_can(annotated, real, load_profile(robot), mode, segmenter, labels, seed=seed or 0,
                           world_localisation=world_localisation)
    moved = float(np.linalg.norm(real.spot_pose("fridge-front-spot").position[:2]
                                 - annotated.spot_pose("fridge-front-spot").position[:2]))
    last_failure = next((s[0] for s in reversed(result.steps) if s[1] != "succeeded"), "sim-time limit")
    return dict(seed=seed, robot=robot, mode=mode, labels=labels, ok=result.succeeded, sim_time=result.sim_time,
                wall=time.perf_counter() - start, moved=moved, ended_at=last_failure if not result.succeeded else "",
                failed=[s[0] for s in result.steps if s[1] != "succeeded"],
                spot_errors=[(e.distance, e.yaw) for e in result.spot_errors], misfits=result.misfits)


def through_ros(job, port):
    """The same run through the ROS graph (fetch_can.launch via `fetch_can`, the simulator at full
    speed) on its own master; (succeeded, wall seconds)."""
    import subprocess
    import tempfile
    from semantic_map_navigation.rearrange import RearrangeOptions, rearrange
    from semantic_map_navigation.world import load_world
    seed, robot, mode, labels, model, world_localisation = job
    with tempfile.TemporaryDirectory() as scratch:
        real = load_world(ROOT / "worlds" / "room73b2.yaml")
        if seed is not None:
            real = rearrange(real, seed, RearrangeOptions())
        world_file = os.path.join(scratch, "real.yaml")
        real.save(world_file)
        env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOME=scratch)
        command = [sys.executable, str(ROOT / "scripts" / "fetch_can"), f"real_world:={world_file}", f"robot:={robot}",
                   f"mode:={mode}", f"labels:={labels}", f"model:={model}", f"seed:={seed or 0}", "real_time_factor:=0",
                   f"world_localisation:={str(world_localisation).lower()}"]
        start = time.perf_counter()
        run = subprocess.run(command, env=env, capture_output=True, text=True, timeout=1800)
        # the executor's one-line result ("task SUCCEEDED ..." / "task FAILED ...: why")
        lines = [line for line in (run.stdout + run.stderr).splitlines() if line.strip()]
        # else the last line said, e.g. fetch_can's own one-line error when ROS is not sourced
        result = next((line.split("]: ", 1)[-1] for line in reversed(lines) if "]: task " in line),
                      f"exit status {run.returncode}: {lines[-1] if lines else 'no output'}")
        return run.returncode == 0, time.perf_counter() - start, result


def ros_package_found():
    """As fetch_can finds its launch file: rospack must know the package."""
    try:
        import rospkg
    except ImportError:
        return False
    try:
        rospkg.RosPack().get_path("semantic_map_navigation")
        return True
    except rospkg.ResourceNotFound:
        return False


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rearrangements", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1000)
    parser.add_argument("--model", default=str(ROOT / "models" / "compact_rgbd_room73b2.pt"))
    parser.add_argument("--oracle", action="store_true", help="also run with the simulator's true labels")
    parser.add_argument("--robots", nargs="+", default=["pr2", "hrp2"])
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--through-ros", type=int, default=0, metavar="N",
                        help="also run the first N semantic runs of each robot through fetch_can.launch")
    parser.add_argument("--no-world-localisation", dest="world_localisation", action="store_false",
                        help="the humanoid walks on odometry alone (map -> odom from its depth frames is off)")
    args = parser.parse_args()
    if args.through_ros and not ros_package_found():
        parser.error("--through-ros: the package semantic_map_navigation is not on ROS_PACKAGE_PATH "
                     "(run the benchmark under ./with_env.sh)")
    configs = [(mode, "model") for mode in ("semantic", "geometric")] + ([("semantic", "truth")] if args.oracle else [])
    seeds = [None] + list(range(args.first_seed, args.first_seed + args.rearrangements))
    jobs = [(seed, robot, mode, labels, args.model, args.world_localisation) for robot in args.robots for mode, labels in configs for seed in seeds]
    started = time.perf_counter()
    with Pool(args.workers) as pool:
        rows = pool.map(run_one, jobs, chunksize=1)
    print(f"{len(jobs)} runs in {time.perf_counter() - started:.0f} s wall ({args.workers} workers); "
          f"model {Path(args.model).name}; QVGA; manipulation tolerance 10 cm / 10 deg; world localisation "
          f"{'on' if args.world_localisation else 'off'} (humanoid)\n")
    print(f"{'robot':5} {'mode':9} {'labels':6} | {'original':8} | {'rearranged: success':19} {'sim s (ok)':>10} | "
          f"{'spot error cm, deg: median / p90':33} | where the failed runs ended")
    for robot in args.robots:
        for mode, labels in configs:
            group = [r for r in rows if (r["robot"], r["mode"], r["labels"]) == (robot, mode, labels)]
            original = next(r for r in group if r["seed"] is None)
            moved = [r for r in group if r["seed"] is not None]
            ok = [r for r in moved if r["ok"]]
            ends = Counter(r["ended_at"] for r in moved if not r["ok"])
            sim = f"{np.mean([r['sim_time'] for r in ok]):.0f}" if ok else "-"
            errors = np.array([e for r in moved for e in r["spot_errors"]]).reshape(-1, 2)
            spot = (f"{np.median(errors[:, 0]) * 100:4.1f}, {np.degrees(np.median(errors[:, 1])):4.1f} / "
                    f"{np.percentile(errors[:, 0], 90) * 100:4.1f}, {np.degrees(np.percentile(errors[:, 1], 90)):4.1f}"
                    f" ({len(errors)})") if len(errors) else "-"
            print(f"{robot:5} {mode:9} {labels:6} | {'ok' if original['ok'] else 'FAILED':8} | "
                  f"{len(ok):2d}/{len(moved):2d} = {100.0 * len(ok) / max(len(moved), 1):5.1f}%    {sim:>10} | "
                  f"{spot:33} | " + ", ".join(f"{k} {v}" for k, v in ends.most_common()))
    print("\nfailed rearranged runs (seed: the action it ended at):")
    for robot in args.robots:
        for mode, labels in configs:
            if mode == "geometric":
                continue
            failed = [r for r in rows if (r["robot"], r["mode"], r["labels"]) == (robot, mode, labels)
                      and r["seed"] is not None and not r["ok"]]
            print(f"  {robot:5} {mode:9} {labels:6}: " + (", ".join(f"{r['seed']}: {r['ended_at']}" for r in failed) or "none"))
    geometric = [r for r in rows if r["mode"] == "geometric" and r["seed"] is not None]
    far = [r for r in geometric if r["moved"] > 0.10]
    print(f"\ngeometric baseline: fridge spot moved > 10 cm in {len(far)} of {len(geometric)} runs; "
          f"it succeeded in {sum(r['ok'] for r in far)} of those and in "
          f"{sum(r['ok'] for r in geometric if r['moved'] <= 0.10)} of the other {len(geometric) - len(far)}")
    failed_steps = Counter(step for r in rows if r["mode"] == "semantic" for step in r["failed"])
    print("failed actions along the way (semantic runs, recovered or not): "
          + ", ".join(f"{k} {v}" for k, v in failed_steps.most_common()))
    misfits = Counter()
    for r in rows:
        misfits.update(r["misfits"])
    print("detections rejected for not fitting their class (semantic runs): "
          + (", ".join(f"{k} {v}" for k, v in misfits.most_common()) or "none"))
    if args.through_ros:
        chosen = [(job, row) for job, row in zip(jobs, rows) if row["mode"] == "semantic" and row["seed"] is not None]
        sample = [pair for robot in args.robots for pair in [p for p in chosen if p[1]["robot"] == robot][:args.through_ros]]
        print(f"\nthrough the ROS graph (fetch_can.launch, sim at full speed), {len(sample)} runs:")
        agree = 0
        for index, (job, row) in enumerate(sample):
            ok, wall, result = through_ros(job, 11500 + index)
            agree += ok == row["ok"]
            print(f"  {row['robot']:5} seed {row['seed']} {row['labels']:6}: in-process {'ok' if row['ok'] else 'failed'}, "
                  f"ROS {'ok' if ok else 'failed'} ({wall:.0f} s wall)" + ("" if ok == row["ok"] else f": {result}"))
        print(f"  outcomes agree in {agree} of {len(sample)}")


if __name__ == "__main__":
    main()
