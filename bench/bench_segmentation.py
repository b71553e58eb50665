#!/usr/bin/env python3
"""Forward-pass frames per second of each segmentation model at QVGA and VGA, and training steps
per second, on the CPU (and on CUDA when present).

With --checkpoints, also each checkpoint's whole Segmenter.predict at QVGA on the CPU, input
preparation included (for an RGB-D model: the heights above the floor from the depth and the pose).

Run: ./with_env.sh python3 bench/bench_segmentation.py [--models compact fcn32s ...] [--checkpoints CKPT ...]"""
import argparse
import time

import torch
from torch.nn import functional as F

from semantic_map_navigation.segmentation.models import MODELS, make_model


def timed(function, repeats, device):
    function()
    if device.type == "cuda":
        torch.cuda.synchronize()
    start = time.perf_counter()
    for _ in range(repeats):
        function()
    if device.type == "cuda":
        torch.cuda.synchronize()
    return (time.perf_counter() - start) / repeats


def checkpoint_line(path, repeats):
    import numpy as np
    from semantic_map_navigation.geometry import Pose
    from semantic_map_navigation.robot_profile import load_profile
    from semantic_map_navigation.segmentation.inference import Segmenter
    from semantic_map_navigation.segmentation.inputs import heights_above_floor
    segmenter = Segmenter.from_checkpoint(path)
    camera = load_profile("pr2").camera.scaled(320, 240)
    rng = np.random.default_rng(0)
    bgr = rng.integers(0, 255, (240, 320, 3)).astype(np.uint8)
    depth = rng.uniform(0.5, 4.0, (240, 320)).astype(np.float32)
    pose = Pose.from_xyz_yaw(1.0, 1.0, 1.3, 0.3)

    def predict():
        heights = heights_above_floor(depth, camera, pose) if segmenter.needs_depth else None
        segmenter.predict(bgr, depth=depth if segmenter.needs_depth else None, heights=heights)
    seconds = timed(predict, repeats, torch.device("cpu"))
    return f"{path}: {segmenter.input_kind} model, Segmenter.predict at QVGA on the CPU: {1.0 / seconds:.1f} fps"


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--models", nargs="+", default=sorted(MODELS))
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--checkpoints", nargs="*", default=[])
    args = parser.parse_args()
    for path in args.checkpoints:
        print(checkpoint_line(path, args.repeats))
    devices = [torch.device("cpu")] + ([torch.device("cuda")] if torch.cuda.is_available() else [])
    print(f"torch {torch.__version__}, {torch.get_num_threads()} CPU threads")
    print(f"{'model':<9}{'device':>7}{'params':>9}{'QVGA fps':>10}{'VGA fps':>9}{'train steps/s':>15}")
    for name in args.models:
        for device in devices:
            model = make_model(name, 5).to(device)
            repeats = args.repeats if name == "compact" or device.type == "cuda" else 2
            fps = []
            model.eval()
            for height, width in ((240, 320), (480, 640)):
                x = torch.randn(1, 3, height, width, device=device)
                with torch.no_grad():
                    fps.append(1.0 / timed(lambda: model(x), repeats, device))
            model.train()
            batch = 8 if name == "compact" else 1
            x = torch.randn(batch, 3, 240, 320, device=device)
            y = torch.randint(0, 5, (batch, 240, 320), device=device)
            optimizer = torch.optim.Adam(model.parameters(), 1e-4)

            def step():
                optimizer.zero_grad()
                F.cross_entropy(model(x), y).backward()
                torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
                optimizer.step()
            steps = 1.0 / timed(step, max(1, repeats // 2), device)
            params = sum(p.numel() for p in model.parameters()) / 1e6
            print(f"{name:<9}{device.type:>7}{params:>8.1f}M{fps[0]:>10.1f}{fps[1]:>9.1f}{steps:>9.2f} (batch {batch})")


if __name__ == "__main__":
    main()
