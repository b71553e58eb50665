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
import hashlib
import os
import shutil
import tempfile

import cv2
import numpy as np
import yaml

from .. import yaml_file
from ..atomic_file import TEMPORARY_PREFIX, atomic_open
from ..geometry import Pose
from ..robot_profile import CameraModel
from .labeller import IGNORE

DATASET_FILE = "dataset.yaml"
FRAME_FILES = ("image.png", "label.png", "label_viz.png", "depth.npy", "info.yaml")
_TMP_PREFIX = TEMPORARY_PREFIX
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # libyaml when present: several times faster


class DatasetError(RuntimeError):
    pass


def world_digest(path):
    """sha256 of an annotated world's file: what a dataset records of the world that labelled it."""
    with open(path, "rb") as stream:
        return hashlib.sha256(stream.read()).hexdigest()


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
    with atomic_open(path) as stream:
        yaml.dump(data, stream, Dumper=_DUMPER, sort_keys=False)


def _imwrite(path, image):
    if not cv2.imwrite(path, image):
        raise OSError(errno.EIO, f"could not write {path}")


def read_yaml_file(path):
    """A dataset's YAML mapping (dataset.yaml, info.yaml); DatasetError naming the file for anything wrong."""
    return yaml_file.read_yaml_file(path, DatasetError, empty_ok=True)


def _settings_problem(meta, labeller, filter_settings, world_digest):
    """Why a dataset built with `meta` cannot take frames made with these settings, or None."""
    if meta.get("labeller", labeller) != labeller:
        return f"labeller '{meta['labeller']}' (--method / ~method), not '{labeller}'"
    old_filter = meta.get("filter") or {}
    for key in sorted(set(old_filter) | set(filter_settings)):
        if key in old_filter and key in filter_settings and old_filter[key] != filter_settings[key]:
            flag = "--no-filter / ~filter" if key == "enabled" else f"--{key.replace('_', '-')} / ~{key}"
            return f"filter {key} {old_filter[key]!r} ({flag}), not {filter_settings[key]!r}"
    old_world = meta.get("world_sha256")
    if old_world and world_digest and old_world != world_digest:
        return "another annotated world (--world / ~world: its contents differ)"
    return None


class DatasetWriter:
    """`world_digest` (world_digest() of the annotated world's file) is stored, so that resuming
    with another world is refused, as is resuming with another labeller or filter."""

    def __init__(self, directory, class_names, filter_options=None, source="", labeller="points_in_boxes",
                 world_digest=None):
        self.directory = directory
        self.class_names = list(class_names)
        self.created = not os.path.exists(directory)
        try:
            os.makedirs(directory, exist_ok=True)
        except OSError as error:
            raise DatasetError(f"{directory}: cannot create the dataset directory: {error.strerror}") from error
        if not os.access(directory, os.W_OK):
            raise DatasetError(f"{directory}: not writable")
        filter_settings = dict(filter_options.as_dict()) if filter_options else {}
        existing = os.path.join(directory, DATASET_FILE)
        old_meta = {}
        if os.path.exists(existing):
            old_meta = read_yaml_file(existing)
            if old_meta.get("class_names") != self.class_names:
                raise DatasetError(f"{existing}: holds classes {old_meta.get('class_names')}, not {self.class_names}")
            problem = _settings_problem(old_meta, labeller, filter_settings, world_digest)
            if problem:
                raise DatasetError(f"{existing}: this dataset was built with {problem}; resume it with the same "
                                   "settings or write to another directory")
        for name in os.listdir(directory):
            if name.startswith(_TMP_PREFIX):
                path = os.path.join(directory, name)
                shutil.rmtree(path) if os.path.isdir(path) else os.remove(path)
        self.meta = {"class_names": self.class_names, "source": source, "labeller": labeller,
                     "filter": filter_settings}
        if world_digest or old_meta.get("world_sha256"):
            self.meta["world_sha256"] = world_digest or old_meta["world_sha256"]
        self.frames = {}  # stamp name -> classes present
        for name in sorted(os.listdir(directory)):
            info = os.path.join(directory, name, "info.yaml")
            if name.isdigit() and os.path.exists(info):
                self.frames[name] = read_yaml_file(info).get("classes_present", [])
        self._write_meta()

    def discard_if_empty(self):
        """After a run that wrote nothing: remove the directory this writer created, so a failed
        run leaves no dataset.yaml of an empty dataset behind.  True when it removed it."""
        if not self.created or self.frames:
            return False
        shutil.rmtree(self.directory)
        return True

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
    meta = read_yaml_file(meta_path)
    if not isinstance(meta.get("class_names"), list):
        raise DatasetError(f"{meta_path}: missing field 'class_names'")
    frames = sorted(name for name in os.listdir(directory)
                    if name.isdigit() and os.path.exists(os.path.join(directory, name, "info.yaml")))
    for name in frames:
        missing = [f for f in FRAME_FILES if not os.path.exists(os.path.join(directory, name, f))]
        if missing:
            raise DatasetError(f"{directory}/{name}: missing {', '.join(missing)}")
    return meta, frames


def frame_pose(path, needed_by, info=None):
    """The camera pose in the map of the frame directory `path` (its info.yaml's camera_pose, or
    that of `info` when already read).  DatasetError names `needed_by` when it is missing or malformed."""
    info = read_yaml_file(os.path.join(path, "info.yaml")) if info is None else info
    try:
        return Pose(info["camera_pose"]["position"], info["camera_pose"]["orientation"])
    except (ValueError, KeyError, TypeError) as error:
        raise DatasetError(f"{path}: {needed_by} needs camera_pose in info.yaml ({type(error).__name__}: {error})") from error


def frame_geometry(path, needed_by):
    """(depth, camera pose in the map, CameraModel) of the frame directory `path`: its depth.npy and
    the camera_pose and intrinsics of its info.yaml.  DatasetError names `needed_by` when one is
    missing or malformed."""
    info = read_yaml_file(os.path.join(path, "info.yaml"))
    pose = frame_pose(path, needed_by, info)
    try:
        depth = np.load(os.path.join(path, "depth.npy"))
        k = info["intrinsics"]["K"]
        camera = CameraModel(info["intrinsics"]["width"], info["intrinsics"]["height"], k[0], k[4], k[2], k[5], 0.0, np.inf)
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise DatasetError(f"{path}: {needed_by} needs depth.npy, and camera_pose and intrinsics in info.yaml "
                           f"({type(error).__name__}: {error})") from error
    return depth, pose, camera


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
