"""A segmenter graded against ground truth on frames rendered in worlds it may never have seen, for
one or more robots' cameras, with one table over them all (evaluate_fcn --sim-world)."""
from dataclasses import dataclass

import numpy as np

from .inputs import heights_above_floor
from .metrics import class_iu, confusion_histogram, label_accuracy_score


@dataclass
class Graded:
    world: str  # the world file's name
    robot: str
    frames: int
    histogram: np.ndarray


def sim_frames(world_path, robot, count, width, height, seed):
    """(bgr, true labels, depth, heights above the floor) of `count` frames from random robot poses
    in the world."""
    from ..localisation.evaluation import camera_poses
    from ..robot_profile import load_profile
    from ..sim.render import Renderer
    from ..world import load_world
    world, profile = load_world(world_path), load_profile(robot)
    camera = profile.camera.scaled(width, height)
    renderer, rng = Renderer(world, camera), np.random.default_rng(seed)
    for pose in camera_poses(world, profile, count, seed):
        frame = renderer.render(pose, rng)
        yield frame.bgr, frame.labels, frame.depth, heights_above_floor(frame.depth, camera, pose)


def grade(segmenter, world_path, robot, count, width, height, seed, scale=1.0, progress=None):
    n = len(segmenter.class_names)
    histogram = np.zeros((n, n), dtype=np.int64)
    frames = sim_frames(world_path, robot, count, width, height, seed)
    for bgr, labels, depth, heights in (progress(frames, total=count) if progress else frames):
        histogram += confusion_histogram(labels, segmenter.predict(bgr, scale, depth=depth, heights=heights), n)
    return histogram


def iu_table(results, class_names):
    """Markdown lines: a row per world and camera (mean IU, then each class's IU), and the pooled row."""
    header = "| world | camera | frames | mean IU | " + " | ".join(class_names) + " |"
    lines = [header, "|" + " --- |" * (4 + len(class_names))]
    rows = list(results)
    if len(rows) > 1:
        rows.append(Graded("all", "all", sum(r.frames for r in rows), sum(r.histogram for r in rows)))
    for row in rows:
        mean_iu = label_accuracy_score(row.histogram)[2]
        cells = " | ".join("-" if np.isnan(v) else f"{v:.3f}" for v in class_iu(row.histogram))
        lines.append(f"| {row.world} | {row.robot} | {row.frames} | {mean_iu:.3f} | {cells} |")
    return lines
