"""How good self-generated labels are, graded against the simulator's true labels."""
import os

import numpy as np

from .labeller import IGNORE
from .writer import DatasetError, load_frame, read_dataset


def confusion(labels, truth, class_count):
    """Histogram[true, labelled] over pixels whose generated label is not IGNORE."""
    valid = (labels != IGNORE) & (truth < class_count) & (labels < class_count)
    index = truth[valid].astype(np.int64) * class_count + labels[valid]
    return np.bincount(index, minlength=class_count ** 2).reshape(class_count, class_count)


def scores(histogram):
    """Per-class IoU, precision and recall (NaN where a class never occurs)."""
    diagonal = np.diag(histogram).astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        precision = diagonal / histogram.sum(axis=0)
        recall = diagonal / histogram.sum(axis=1)
        iou = diagonal / (histogram.sum(axis=0) + histogram.sum(axis=1) - diagonal)
    return iou, precision, recall


def frame_is_bad(labels, truth, class_count, min_iou=0.5):
    """A frame is badly labelled when some object class present in the labels or the truth is
    labelled with IoU under `min_iou` (paper Fig. 4: shifted or wrong object regions)."""
    iou, _, _ = scores(confusion(labels, truth, class_count))
    present = [c for c in range(1, class_count) if (labels == c).any() or (truth == c).any()]
    return any(not np.isnan(iou[c]) and iou[c] < min_iou for c in present)


def grade(frames, class_count, min_iou=0.5):
    """frames: iterable of (labels, truth).  Totals over all frames plus the bad-frame share."""
    histogram = np.zeros((class_count, class_count), dtype=np.int64)
    bad = total = ignored = pixels = 0
    for labels, truth in frames:
        histogram += confusion(labels, truth, class_count)
        bad += frame_is_bad(labels, truth, class_count, min_iou)
        ignored += int((labels == IGNORE).sum())
        pixels += labels.size
        total += 1
    iou, precision, recall = scores(histogram)
    return {"frames": total, "iou": iou, "precision": precision, "recall": recall,
            "bad_share": bad / total if total else float("nan"),
            "ignored_share": ignored / pixels if pixels else float("nan")}


def graded_frames(directory, names):
    """Frames with a gt_label.png beside them; raises when none has one."""
    graded = [n for n in names if os.path.exists(os.path.join(directory, n, "gt_label.png"))]
    if not graded:
        raise DatasetError(f"{directory}: no frame has a gt_label.png (record the sim's /sim/ground_truth/label)")
    return graded


def frames_of(directory, names):
    """(labels, truth) of each named frame of a dataset directory."""
    for name in names:
        frame = load_frame(directory, name, ground_truth=True)
        yield frame["labels"], frame["gt_labels"]


def grade_dataset(directory, min_iou=0.5):
    """grade() of every frame of a dataset directory that has its ground truth."""
    meta, names = read_dataset(directory)
    return grade(frames_of(directory, graded_frames(directory, names)), len(meta["class_names"]), min_iou)
