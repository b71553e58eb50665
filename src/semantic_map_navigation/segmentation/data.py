"""Frames of one or more self-labelled datasets as training tensors."""
import os

import cv2
import numpy as np
import torch

from ..dataset.voc import split_frames
from ..dataset.writer import DatasetError, read_dataset

IGNORE = 255
# JSK's fcn_object_segmentation.py subtracts this mean from BGR images.
MEAN_BGR = (104.00698793, 116.66876762, 122.67891434)
STD_BGR = (57.4, 57.1, 58.4)


def normalise(bgr, mean=MEAN_BGR, std=STD_BGR):
    """(H, W, 3) uint8 BGR -> (3, H, W) float32."""
    return ((bgr.astype(np.float32) - np.asarray(mean, np.float32)) / np.asarray(std, np.float32)).transpose(2, 0, 1)


def scale_to_fit(bgr, labels, max_size):
    """Shrink so that neither side exceeds max_size (the paper's 500 x 500 bound)."""
    height, width = bgr.shape[:2]
    factor = min(1.0, max_size / max(height, width))
    if factor >= 1.0:
        return bgr, labels
    size = (int(round(width * factor)), int(round(height * factor)))
    return cv2.resize(bgr, size, interpolation=cv2.INTER_AREA), cv2.resize(labels, size, interpolation=cv2.INTER_NEAREST)


def load_frames(directories, class_names=None, max_size=500, ground_truth=False):
    """[(name, bgr, labels[, gt])] of every frame in the datasets, which must share their classes."""
    frames = []
    for directory in directories:
        meta, names = read_dataset(directory)
        if class_names is None:
            class_names = meta["class_names"]
        elif meta["class_names"] != class_names:
            raise DatasetError(f"{directory}: classes {meta['class_names']} differ from {class_names}")
        for name in names:
            path = os.path.join(directory, name)
            bgr = cv2.imread(os.path.join(path, "image.png"), cv2.IMREAD_COLOR)
            labels = cv2.imread(os.path.join(path, "label.png"), cv2.IMREAD_UNCHANGED)
            if bgr is None or labels is None or labels.ndim != 2 or labels.shape != bgr.shape[:2]:
                raise DatasetError(f"{path}: image.png and label.png must be a colour image and a same-size label image")
            entry = [f"{os.path.basename(os.path.normpath(directory))}/{name}", *scale_to_fit(bgr, labels, max_size)]
            if ground_truth:
                gt_path = os.path.join(path, "gt_label.png")
                gt = cv2.imread(gt_path, cv2.IMREAD_UNCHANGED) if os.path.exists(gt_path) else None
                entry.append(None if gt is None else scale_to_fit(bgr, gt, max_size)[1])
            frames.append(tuple(entry))
    if not frames:
        raise DatasetError(f"no frames in {', '.join(directories)}")
    bad = [name for name, _, labels, *_ in frames if labels[labels != IGNORE].max(initial=0) >= len(class_names)]
    if bad:
        raise DatasetError(f"{bad[0]}: label values beyond the {len(class_names)} classes")
    return frames, class_names


def split(frames, validation_share=0.2, seed=0):
    train_names, val_names = split_frames([f[0] for f in frames], validation_share, seed)
    by_name = {f[0]: f for f in frames}
    return [by_name[n] for n in train_names], [by_name[n] for n in val_names]


class Augmenter:
    def __init__(self, flip=True, jitter=0.15, seed=0):
        self.flip, self.jitter = flip, jitter
        self.rng = np.random.default_rng(seed)

    def __call__(self, bgr, labels):
        if self.flip and self.rng.random() < 0.5:
            bgr, labels = bgr[:, ::-1], labels[:, ::-1]
        if self.jitter > 0:
            gain = 1.0 + self.rng.uniform(-self.jitter, self.jitter, 3)
            offset = self.rng.uniform(-self.jitter, self.jitter) * 40.0
            bgr = np.clip(bgr.astype(np.float32) * gain + offset, 0, 255).astype(np.uint8)
        return np.ascontiguousarray(bgr), np.ascontiguousarray(labels)


def batch(frames, indices, augment=None):
    """Stack frames of one size into tensors (images, labels)."""
    images, labels = [], []
    for i in indices:
        _, bgr, label = frames[i][:3]
        if augment is not None:
            bgr, label = augment(bgr, label)
        images.append(normalise(bgr))
        labels.append(label.astype(np.int64))
    return torch.from_numpy(np.stack(images)), torch.from_numpy(np.stack(labels))
