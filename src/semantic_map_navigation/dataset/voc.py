"""Export a dataset to the PASCAL VOC segmentation layout:
JPEGImages/ID.jpg, SegmentationClass/ID.png (palette PNG, 255 = ignore), ImageSets/Segmentation/
{train,val,trainval}.txt with an 8:2 split from a fixed seed."""
import errno
import os
import shutil
import tempfile

import cv2
import numpy as np
from PIL import Image

from ..atomic_file import TEMPORARY_PREFIX
from .writer import DatasetError, load_frame, palette, read_dataset


def split_frames(frames, validation_share=0.2, seed=0):
    """(train, val) lists of frame names: a fixed-seed shuffle, the last share as validation."""
    order = np.random.default_rng(seed).permutation(len(frames))
    cut = len(frames) - int(round(len(frames) * validation_share))
    return sorted(frames[i] for i in order[:cut]), sorted(frames[i] for i in order[cut:])


def export_voc(dataset_dir, output_dir, validation_share=0.2, seed=0):
    """Write the VOC tree into a temporary directory beside `output_dir` and rename it into place at
    the end, so a failed export leaves no half-built tree (and an earlier export stays until then)."""
    meta, frames = read_dataset(dataset_dir)
    if not frames:
        raise DatasetError(f"{dataset_dir}: the dataset holds no frames; nothing to export")
    parent = os.path.dirname(os.path.abspath(output_dir))
    building = tempfile.mkdtemp(prefix=f"{TEMPORARY_PREFIX}{os.path.basename(output_dir)}.", dir=parent)
    try:
        counts = _write_voc_tree(dataset_dir, building, meta, frames, validation_share, seed)
        _swap_into_place(building, output_dir)
    except BaseException:
        shutil.rmtree(building, ignore_errors=True)
        raise
    return counts


def _swap_into_place(building, output_dir):
    if not os.path.exists(output_dir):
        os.rename(building, output_dir)
        return
    retired = tempfile.mkdtemp(prefix=f"{TEMPORARY_PREFIX}old.", dir=os.path.dirname(os.path.abspath(output_dir)))
    os.rmdir(retired)
    os.rename(output_dir, retired)
    os.rename(building, output_dir)
    shutil.rmtree(retired)


def _write_voc_tree(dataset_dir, output_dir, meta, frames, validation_share, seed):
    for sub in ("JPEGImages", "SegmentationClass", os.path.join("ImageSets", "Segmentation")):
        os.makedirs(os.path.join(output_dir, sub), exist_ok=True)
    colours = palette(len(meta["class_names"]))[:, ::-1]  # RGB for the PNG palette
    for name in frames:
        frame = load_frame(dataset_dir, name)
        jpeg = os.path.join(output_dir, "JPEGImages", f"{name}.jpg")
        if not cv2.imwrite(jpeg, frame["bgr"], [cv2.IMWRITE_JPEG_QUALITY, 95]):
            raise OSError(errno.EIO, f"could not write {jpeg}")
        labels = np.ascontiguousarray(frame["labels"])
        image = Image.frombytes("P", (labels.shape[1], labels.shape[0]), labels.tobytes())
        image.putpalette(colours.flatten().tolist())
        image.save(os.path.join(output_dir, "SegmentationClass", f"{name}.png"))
    train, val = split_frames(frames, validation_share, seed)
    lists = {"train": train, "val": val, "trainval": sorted(train + val)}
    for split, names in lists.items():
        with open(os.path.join(output_dir, "ImageSets", "Segmentation", f"{split}.txt"), "w") as stream:
            stream.write("".join(f"{n}\n" for n in names))
    with open(os.path.join(output_dir, "class_names.txt"), "w") as stream:
        stream.write("".join(f"{c}\n" for c in meta["class_names"]))
    return {split: len(names) for split, names in lists.items()}
