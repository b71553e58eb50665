"""Dataset on disk: one directory per kept frame, written atomically, resumable.

    DATASET/
      dataset.yaml              class names, filter parameters, source, per-class image counts
      1797051952603352000/      stamp in nanoseconds
        image.png               BGR as captured
        label.png               uint8 labels (0 background, 255 ignore)
        label_viz.png           labels over the image, for people
        depth.npy               float32 metres, NaN where no reading (uncompressed: lossless and fast)
        info.yaml               intrinsics, camera pose in the map, frame ids, stamp, classes present
        gt_label.png            (simulator only) true labels, for grading

A frame is written into a hidden temporary directory and renamed into place, so a killed run
never leaves a half-written frame; a rerun into the same directory skips stamps it already has
and removes temporary leftovers.
"""
import errno
import os
import shutil
import tempfile

import cv2
import numpy as np
import yaml

from .labeller import IGNORE

DATASET_FILE = "dataset.yaml"
FRAME_FILES = ("image.png", "label.png", "label_viz.png", "depth.npy", "info.yaml")
_TMP_PREFIX = ".tmp-"
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # libyaml when present: several times faster


class DatasetError(RuntimeError):
    pass


def palette(count):
    """Distinct BGR colours per label (0 black); IGNORE is white."""
    colours = np.zeros((256, 3), dtype=np.uint8)
    for label in range(1, count):
        hue = int(180 * ((label * 0.618034) % 1.0))
        colours[label] = cv2.cvtColor(np.uint8([[[hue, 220, 230]]]), cv2.COLOR_HSV2BGR)[0, 0]
    colours[IGNORE] = 255
    return colours


def label_overlay(bgr, labels, class_count, alpha=0.5):
    colours = palette(class_count)[labels]
    mask = (labels > 0)[..., None]
    return np.where(mask, (bgr * (1 - alpha) + colours * alpha).astype(np.uint8), bgr)


def _write_yaml(path, data):
    directory = os.path.dirname(path)
    handle, temporary = tempfile.mkstemp(prefix=_TMP_PREFIX, dir=directory)
    with os.fdopen(handle, "w") as stream:
        yaml.dump(data, stream, Dumper=_DUMPER, sort_keys=False)
    os.replace(temporary, path)


def _imwrite(path, image):
    if not cv2.imwrite(path, image):
        raise OSError(errno.EIO, f"could not write {path}")


class DatasetWriter:
    def __init__(self, directory, class_names, filter_options=None, source="", labeller="points_in_boxes"):
        self.directory = directory
        self.class_names = list(class_names)
        try:
            os.makedirs(directory, exist_ok=True)
        except OSError as error:
            raise DatasetError(f"{directory}: cannot create the dataset directory: {error.strerror}") from error
        if not os.access(directory, os.W_OK):
            raise DatasetError(f"{directory}: not writable")
        existing = os.path.join(directory, DATASET_FILE)
        if os.path.exists(existing):
            with open(existing) as stream:
                meta = yaml.safe_load(stream) or {}
            if meta.get("class_names") != self.class_names:
                raise DatasetError(f"{existing}: holds classes {meta.get('class_names')}, not {self.class_names}")
        for name in os.listdir(directory):
            if name.startswith(_TMP_PREFIX):
                path = os.path.join(directory, name)
                shutil.rmtree(path) if os.path.isdir(path) else os.remove(path)
        self.meta = {"class_names": self.class_names, "source": source, "labeller": labeller,
                     "filter": dict(filter_options.as_dict()) if filter_options else {}}
        self.frames = {}  # stamp name -> classes present
        for name in sorted(os.listdir(directory)):
            info = os.path.join(directory, name, "info.yaml")
            if name.isdigit() and os.path.exists(info):
                with open(info) as stream:
                    self.frames[name] = (yaml.safe_load(stream) or {}).get("classes_present", [])
        self._write_meta()

    def has(self, stamp_ns):
        return str(int(stamp_ns)) in self.frames

    def write(self, stamp_ns, bgr, labels, depth, info, gt_labels=None):
        """Write one frame; returns False when this stamp is already in the dataset."""
        name = str(int(stamp_ns))
        if name in self.frames:
            return False
        if labels.shape != bgr.shape[:2] or depth.shape != bgr.shape[:2]:
            raise DatasetError(f"frame {name}: image {bgr.shape[:2]}, label {labels.shape} and depth {depth.shape} differ")
        present = sorted(int(c) for c in np.unique(labels) if c != IGNORE and c < len(self.class_names))
        info = dict(info, stamp_ns=int(stamp_ns), classes_present=[self.class_names[c] for c in present])
        temporary = tempfile.mkdtemp(prefix=_TMP_PREFIX, dir=self.directory)
        try:
            _imwrite(os.path.join(temporary, "image.png"), bgr)
            _imwrite(os.path.join(temporary, "label.png"), labels)
            _imwrite(os.path.join(temporary, "label_viz.png"), label_overlay(bgr, labels, len(self.class_names)))
            np.save(os.path.join(temporary, "depth.npy"), depth.astype(np.float32))
            if gt_labels is not None:
                _imwrite(os.path.join(temporary, "gt_label.png"), gt_labels)
            with open(os.path.join(temporary, "info.yaml"), "w") as stream:
                yaml.dump(info, stream, Dumper=_DUMPER, sort_keys=False)
            os.rename(temporary, os.path.join(self.directory, name))
        except OSError as error:
            shutil.rmtree(temporary, ignore_errors=True)
            raise DatasetError(f"{self.directory}: writing frame {name} failed: {error.strerror or error}") from error
        self.frames[name] = info["classes_present"]
        self._write_meta()
        return True

    def class_counts(self):
        """Images containing each class, and their share of all images (the paper's Table I)."""
        total = len(self.frames)
        counts = {name: sum(name in present for present in self.frames.values()) for name in self.class_names}
        counts["background"] = sum(bool(present) for present in self.frames.values())
        return {name: {"images": count, "rate": round(count / total, 4) if total else 0.0}
                for name, count in counts.items()}

    def _write_meta(self):
        meta = dict(self.meta, frames=len(self.frames), class_counts=self.class_counts())
        _write_yaml(os.path.join(self.directory, DATASET_FILE), meta)


def read_dataset(directory):
    """(meta, sorted frame directory names); raises DatasetError for a missing or malformed dataset."""
    meta_path = os.path.join(directory, DATASET_FILE)
    if not os.path.isdir(directory):
        raise DatasetError(f"{directory}: no such dataset directory")
    if not os.path.exists(meta_path):
        raise DatasetError(f"{directory}: not a dataset (no {DATASET_FILE})")
    with open(meta_path) as stream:
        meta = yaml.safe_load(stream) or {}
    if not isinstance(meta.get("class_names"), list):
        raise DatasetError(f"{meta_path}: missing field 'class_names'")
    frames = sorted(name for name in os.listdir(directory)
                    if name.isdigit() and os.path.exists(os.path.join(directory, name, "info.yaml")))
    for name in frames:
        missing = [f for f in FRAME_FILES if not os.path.exists(os.path.join(directory, name, f))]
        if missing:
            raise DatasetError(f"{directory}/{name}: missing {', '.join(missing)}")
    return meta, frames


def load_frame(directory, name, ground_truth=False):
    path = os.path.join(directory, name)
    bgr = cv2.imread(os.path.join(path, "image.png"), cv2.IMREAD_COLOR)
    labels = cv2.imread(os.path.join(path, "label.png"), cv2.IMREAD_UNCHANGED)
    if bgr is None or labels is None:
        raise DatasetError(f"{path}: unreadable image.png or label.png")
    out = {"bgr": bgr, "labels": labels}
    if ground_truth:
        gt = cv2.imread(os.path.join(path, "gt_label.png"), cv2.IMREAD_UNCHANGED)
        out["gt_labels"] = gt
    return out
