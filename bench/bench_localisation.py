#!/usr/bin/env python3
"""Milliseconds per VGA frame of the localisation chain and of each stage, on sim frames with
their true labels; in the same run, on the full clouds (stride 1, no downsampling), the package's
exact grid clustering, python3-pcl's EuclideanClusterExtraction and Open3D's cluster_dbscan, as
ratios, with how many of the class clouds each partitions as PCL does; and the box accuracy of the
chain against full-resolution clustering.

Run: ./with_env.sh python3 bench/bench_localisation.py [--frames 30]"""
import argparse
import os
import time

import numpy as np

from semantic_map_navigation.localisation.clustering import dbscan_clusters, euclidean_clusters, voxel_clusters
from semantic_map_navigation.localisation.grid_clustering import grid_clusters
from semantic_map_navigation.localisation.completion import class_shapes
from semantic_map_navigation.localisation.evaluation import camera_poses, evaluate, summary_rows
from semantic_map_navigation.localisation.indices import label_indices
from semantic_map_navigation.localisation.pipeline import Localiser, LocaliserOptions
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.sim.render import Renderer
from semantic_map_navigation.camera_geometry import depth_to_points
from semantic_map_navigation.world import load_world

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--full-frames", type=int, default=3,
                        help="frames for the full-resolution comparisons (seconds each)")
    parser.add_argument("--world", default=os.path.join(ROOT, "worlds", "room73b2_rearranged.yaml"))
    args = parser.parse_args()
    world, annotated = load_world(args.world), load_world(os.path.join(ROOT, "worlds", "room73b2.yaml"))
    profile = load_profile("pr2")
    camera = profile.camera
    renderer, rng = Renderer(world, camera), np.random.default_rng(0)
    frames = []
    for pose in camera_poses(world, profile, args.frames, 3):
        frame = renderer.render(pose, rng)
        frames.append((frame.labels, depth_to_points(frame.depth, camera), pose))
    shapes = class_shapes(annotated)
    chain = Localiser(shapes, LocaliserOptions(), len(annotated.classes))
    stages, totals = {}, []
    for labels, points, pose in frames:
        start = time.perf_counter()
        result = chain.process(labels, points, pose)
        totals.append((time.perf_counter() - start) * 1000)
        for key, value in result.timings.items():
            stages.setdefault(key, []).append(value)
    print(f"chain at 640x480 over {len(frames)} frames: {np.mean(totals):.1f} ms/frame "
          f"({1000 / np.mean(totals):.0f} Hz); stages: " +
          ", ".join(f"{k} {np.mean(v):.1f}" for k, v in stages.items()))

    timings = {"pcl": [], "grid": [], "open3d": [], "voxel approximation": []}
    methods = {"pcl": euclidean_clusters, "grid": grid_clusters, "open3d": dbscan_clusters,
               "voxel approximation": lambda p, t, lo, hi: voxel_clusters(p, t, lo, hi, 0.05)}
    same, points_count = {name: 0 for name in methods}, []
    full = frames[: min(args.full_frames, len(frames))]
    for labels, points, pose in full:
        flat = points.reshape(-1, 3)
        finite = np.flatnonzero(np.all(np.isfinite(flat), axis=1))
        for _, index in label_indices(labels.reshape(-1)[finite], 0, (255,)).items():
            class_points = pose.transform_points(flat[finite[index]]).astype(np.float32)
            points_count.append(len(class_points))
            partitions = {}
            for name, method in methods.items():
                start = time.perf_counter()
                partitions[name] = {frozenset(c.tolist()) for c in method(class_points, 0.1, 10, 25000)}
                timings[name].append((time.perf_counter() - start) * 1000)
            for name in methods:
                same[name] += partitions[name] == partitions["pcl"]
    per_frame = {name: np.sum(values) / len(full) for name, values in timings.items()}
    print(f"full-resolution clustering of {len(points_count)} class clouds from {len(full)} VGA frames "
          f"({np.mean(points_count):.0f} points on average, tolerance 0.1 m, sizes 10-25000): " +
          "; ".join(f"{name} {per_frame[name]:.1f} ms/frame, PCL's partition in {same[name]}/{len(points_count)}"
                    for name in methods) +
          f"; pcl / grid {per_frame['pcl'] / per_frame['grid']:.1f}x, open3d / pcl "
          f"{per_frame['open3d'] / per_frame['pcl']:.2f}x")

    for title, options in (("chain (stride 4, exact grid clustering)", LocaliserOptions()),
                           ("full resolution, every point clustered",
                            LocaliserOptions(downsample="none", cluster_leaf=0.0))):
        errors, _ = evaluate(Localiser(shapes, options, len(annotated.classes)), world, profile, camera,
                             frames=2 * args.full_frames, seed=5)
        row = [r for r in summary_rows(errors) if r[0] == "all"][0]
        print(f"accuracy, {title}: centre median {row[3] * 100:.1f} cm, p90 {row[4] * 100:.1f} cm; "
              f"yaw median {row[5]:.1f} deg, p90 {row[6]:.1f} deg ({row[1]} objects)")


if __name__ == "__main__":
    main()
