"""Frames of one or more self-labelled datasets as training tensors."""
import os

import cv2
import numpy as np
import torch

from ..dataset.voc import split_frames
from ..dataset.writer import DatasetError, frame_geometry, read_dataset
from .inputs import heights_above_floor, network_image

IGNORE = 255
# JSK's fcn_object_segmentation.py subtracts this mean from BGR images.
MEAN_BGR = (104.00698793, 116.66876762, 122.67891434)
STD_BGR = (57.4, 57.1, 58.4)


def normalise(image, mean=MEAN_BGR, std=STD_BGR):
    """(H, W, C) network image (uint8 BGR, or inputs.network_image's float32) -> (C, H, W) float32."""
    return ((image.astype(np.float32) - np.asarray(mean, np.float32)) / np.asarray(std, np.float32)).transpose(2, 0, 1)


def resize_image(image, size, interpolation):
    """cv2.resize to `size` (width, height) for any channel count (cv2 takes at most 4 at a time)."""
    image = np.ascontiguousarray(image)
    if image.ndim == 2 or image.shape[2] <= 4:
        return cv2.resize(image, size, interpolation=interpolation).reshape(size[1], size[0], *image.shape[2:])
    return np.concatenate([resize_image(image[..., i:i + 4], size, interpolation)
                           for i in range(0, image.shape[2], 4)], axis=-1)


def scale_to_fit(bgr, labels, max_size):
    """Shrink so that neither side exceeds max_size (the paper's 500 x 500 bound)."""
    height, width = bgr.shape[:2]
    factor = min(1.0, max_size / max(height, width))
    if factor >= 1.0:
        return bgr, labels
    size = (int(round(width * factor)), int(round(height * factor)))
    return resize_image(bgr, size, cv2.INTER_AREA), cv2.resize(labels, size, interpolation=cv2.INTER_NEAREST)


def frame_network_image(path, bgr, input_kind):
    """The frame's network image (inputs.network_image): for "rgbd" from its stored depth and the
    camera pose and intrinsics in its info.yaml."""
    if input_kind == "rgb":
        return bgr
    depth, pose, camera = frame_geometry(path, "an RGB-D model")
    return network_image(bgr, input_kind, depth, heights_above_floor(depth, camera, pose))


def dataset_prefix(directory, taken):
    """The name frames of `directory` go by: its folder's name, with as many parent folders as make
    it unique among `taken` (closed-loop rounds each have a folder named frames/)."""
    parts = os.path.normpath(os.path.abspath(directory)).split(os.sep)
    for depth in range(1, len(parts) + 1):
        prefix = "/".join(parts[-depth:])
        if prefix not in taken:
            taken.add(prefix)
            return prefix
    return directory


def load_frames(directories, class_names=None, max_size=500, ground_truth=False, input_kind="rgb"):
    """[(name, image, labels[, gt])] of every frame in the datasets, which must share their classes;
    `image` is what a model of `input_kind` is fed (inputs.network_image)."""
    given = [os.path.realpath(d) for d in directories]
    twice = next((d for i, d in enumerate(directories) if given[i] in given[:i]), None)
    if twice is not None:
        raise DatasetError(f"{twice}: given twice")
    frames, prefixes = [], set()
    for directory in directories:
        meta, names = read_dataset(directory)
        prefix = dataset_prefix(directory, prefixes)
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
            image = frame_network_image(path, bgr, input_kind)
            entry = [f"{prefix}/{name}", *scale_to_fit(image, labels, max_size)]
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
    """Flips, colour jitter (on the colour channels only) and a random scale with a crop back to (or
    padding up to) the frame's own size, so that one batch keeps one size."""

    def __init__(self, flip=True, jitter=0.15, seed=0, scale=(1.0, 1.0)):
        self.flip, self.jitter, self.scale = flip, jitter, tuple(scale)
        self.rng = np.random.default_rng(seed)

    def __call__(self, image, labels):
        if self.flip and self.rng.random() < 0.5:
            image, labels = image[:, ::-1], labels[:, ::-1]
        if self.jitter > 0:
            gain = 1.0 + self.rng.uniform(-self.jitter, self.jitter, 3)
            offset = self.rng.uniform(-self.jitter, self.jitter) * 40.0
            colour = np.clip(image[..., :3].astype(np.float32) * gain + offset, 0, 255)
            image = colour.astype(np.uint8) if image.dtype == np.uint8 else np.concatenate([colour, image[..., 3:]], -1)
        if self.scale != (1.0, 1.0):
            image, labels = self.rescale(image, labels, self.rng.uniform(*self.scale))
        return np.ascontiguousarray(image), np.ascontiguousarray(labels)

    def rescale(self, image, labels, factor):
        height, width = labels.shape
        size = (max(1, int(round(width * factor))), max(1, int(round(height * factor))))
        image = resize_image(image, size, cv2.INTER_LINEAR)
        labels = cv2.resize(np.ascontiguousarray(labels), size, interpolation=cv2.INTER_NEAREST)
        if factor >= 1.0:  # a random crop of the frame's size
            top, left = self.rng.integers(0, size[1] - height + 1), self.rng.integers(0, size[0] - width + 1)
            return image[top:top + height, left:left + width], labels[top:top + height, left:left + width]
        padded_image = np.zeros((height, width, image.shape[2]), image.dtype)
        padded_image[..., :3] = np.asarray(MEAN_BGR, np.float32).astype(image.dtype)  # pads normalise to 0
        padded_labels = np.full((height, width), IGNORE, labels.dtype)
        top, left = self.rng.integers(0, height - size[1] + 1), self.rng.integers(0, width - size[0] + 1)
        padded_image[top:top + size[1], left:left + size[0]] = image
        padded_labels[top:top + size[1], left:left + size[0]] = labels
        return padded_image, padded_labels


def batch(frames, indices, augment=None, mean=MEAN_BGR, std=STD_BGR):
    """Stack frames of one size into tensors (images, labels)."""
    images, labels = [], []
    for i in indices:
        _, image, label = frames[i][:3]
        if augment is not None:
            image, label = augment(image, label)
        images.append(normalise(image, mean, std))
        labels.append(label.astype(np.int64))
    return torch.from_numpy(np.stack(images)), torch.from_numpy(np.stack(labels))
