"""Export a dataset to the PASCAL VOC segmentation layout:
JPEGImages/ID.jpg, SegmentationClass/ID.png (palette PNG, 255 = ignore), ImageSets/Segmentation/
{train,val,trainval}.txt with an 8:2 split from a fixed seed."""
import os

import cv2
import numpy as np
from PIL import Image

from .writer import load_frame, palette, read_dataset


def split_frames(frames, validation_share=0.2, seed=0):
    """(train, val) lists of frame names: a fixed-seed shuffle, the last share as validation."""
    order = np.random.default_rng(seed).permutation(len(frames))
    cut = len(frames) - int(round(len(frames) * validation_share))
    return sorted(frames[i] for i in order[:cut]), sorted(frames[i] for i in order[cut:])


def export_voc(dataset_dir, output_dir, validation_share=0.2, seed=0):
    meta, frames = read_dataset(dataset_dir)
    for sub in ("JPEGImages", "SegmentationClass", os.path.join("ImageSets", "Segmentation")):
        os.makedirs(os.path.join(output_dir, sub), exist_ok=True)
    colours = palette(len(meta["class_names"]))[:, ::-1]  # RGB for the PNG palette
    for name in frames:
        frame = load_frame(dataset_dir, name)
        cv2.imwrite(os.path.join(output_dir, "JPEGImages", f"{name}.jpg"), frame["bgr"], [cv2.IMWRITE_JPEG_QUALITY, 95])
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
