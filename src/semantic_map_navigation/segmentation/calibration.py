"""Per-class logit offsets, fitted on self-labelled frames, that a checkpoint carries and inference
adds to the network's logits.

A model trained with class-balanced loss weights (train.median_frequency_weights) learns the rare
classes, the door above all, but its posteriors are those of the weighted loss: it calls too many
pixels door or fridge (the shipped RGB-D model labels about a tenth of all background pixels door in
layouts it never saw, where it finds 95-98 % of each object's pixels).  One offset per class moves
each class's decision boundary back.  The offsets are chosen to maximise the mean IU of the
predictions against the frames' own labels (the acquisition's, never a human's or the
simulator's), by coordinate ascent over a grid.  Only differences between offsets change a
prediction, so the background's offset is subtracted from all at the end (it is searched too: a
model that calls everything one class is undone faster by raising the background than by lowering
that class past the others)."""
import os
from dataclasses import dataclass

import numpy as np

from .checkpoint import save_calibrated
from .data import IGNORE, load_frames
from .inference import Segmenter
from .metrics import class_iu, confusion_histogram


@dataclass
class OffsetSearch:
    span: float = 4.0  # each offset is searched within +- span (logit units)
    steps: int = 33  # grid points over [-span, span]
    sweeps: int = 3  # passes over the classes (a pass that improves nothing ends the search)


@dataclass
class Calibration:
    offsets: np.ndarray  # (classes,) float, added to the logits
    mean_iu_before: float  # on the fitting pixels, without offsets
    mean_iu_after: float
    class_iu_before: np.ndarray
    class_iu_after: np.ndarray
    pixels: int


def predictions_with(log_probabilities, offsets):
    """(N,) argmax of the (N, classes) log-probabilities with `offsets` added."""
    return np.argmax(log_probabilities + np.asarray(offsets, np.float32), axis=1)


def mean_ius(histograms):
    """Mean IU (over the classes in truth or prediction) of each of (..., classes, classes) histograms."""
    return np.nanmean(class_iu(histograms), axis=-1)


def histograms_over_grid(log_probabilities, labels, offsets, c, grid):
    """(len(grid), classes, classes) confusion histograms, with class c's offset set to each of the
    ascending `grid` values and the others as in `offsets`, in one pass over the pixels: a pixel
    is called c exactly for the grid values above its margin (the best other class's score less
    c's), and otherwise keeps the best other class."""
    count = log_probabilities.shape[1]
    others = log_probabilities + np.asarray(offsets, np.float32)
    others[:, c] = -np.inf
    best_other = np.argmax(others, axis=1)
    margin = others[np.arange(len(others)), best_other] - log_probabilities[:, c]
    first_won = np.searchsorted(grid, margin, side="right")  # c wins from this grid index on
    counts = np.bincount((first_won * count + labels) * count + best_other,
                         minlength=(len(grid) + 1) * count * count).reshape(len(grid) + 1, count, count)
    won = np.cumsum(counts, axis=0)[:-1]  # per grid value: the pixels c wins, by (label, other)
    histograms = counts.sum(axis=0)[None] - won
    histograms[:, :, c] += won.sum(axis=2)
    return histograms


def fit_class_offsets(log_probabilities, labels, search=None):
    """Calibration of (N, classes) log-probabilities (or logits) against (N,) labels in
    0..classes-1 (IGNORE pixels must be dropped before)."""
    search = search or OffsetSearch()
    log_probabilities = np.asarray(log_probabilities, np.float32)
    labels = np.asarray(labels, np.int64)
    count = log_probabilities.shape[1]
    if len(labels) == 0:
        raise ValueError("no labelled pixels to fit class offsets on")
    if labels.min() < 0 or labels.max() >= count:
        raise ValueError(f"labels beyond the {count} classes")
    offsets = np.zeros(count, np.float32)
    before = confusion_histogram(labels, predictions_with(log_probabilities, offsets), count)
    best = float(mean_ius(before))
    grid = np.linspace(-search.span, search.span, search.steps, dtype=np.float32)
    for _ in range(search.sweeps):
        improved = False
        for c in range(count):
            scores = mean_ius(histograms_over_grid(log_probabilities, labels, offsets, c, grid))
            i = int(np.nanargmax(scores))
            if scores[i] > best + 1e-9:
                best, improved = float(scores[i]), True
                offsets[c] = grid[i]
        if not improved:
            break
    offsets = offsets - offsets[0]
    after = confusion_histogram(labels, predictions_with(log_probabilities, offsets), count)
    return Calibration(offsets, float(mean_ius(before)), float(mean_ius(after)), class_iu(before),
                       class_iu(after), len(labels))


def sampled_log_probabilities(segmenter, frames, stride=2):
    """((N, classes) float32 log-probabilities, (N,) labels) of every `stride`-th pixel in both
    directions of load_frames' (name, network image, labels) frames, from the segmenter's raw
    network (any offsets it carries left out), IGNORE pixels dropped."""
    chunks, targets = [], []
    for _, image, labels, *_ in frames:
        proba = segmenter.network_probabilities(image, with_offsets=False)[::stride, ::stride]
        sampled = labels[::stride, ::stride].reshape(-1)
        keep = sampled != IGNORE
        chunks.append(np.log(np.maximum(proba.reshape(-1, proba.shape[-1])[keep], 1e-8)))
        targets.append(sampled[keep].astype(np.int64))
    if not chunks:
        raise ValueError("no frames to fit class offsets on")
    return np.concatenate(chunks).astype(np.float32), np.concatenate(targets)


def calibrate_checkpoint(checkpoint, datasets, output, stride=2, search=None, progress=lambda frames: frames):
    """Fits `checkpoint`'s class offsets on the self-labelled `datasets` (any offsets it carries are
    replaced) and writes it with them to `output`, atomically (output may be checkpoint itself).
    Returns (Calibration, frame count, class names).  `progress` wraps the frames (tqdm)."""
    search = search or OffsetSearch()
    segmenter = Segmenter.from_checkpoint(checkpoint)
    frames, _ = load_frames(datasets, segmenter.class_names, input_kind=segmenter.input_kind)
    log_probabilities, labels = sampled_log_probabilities(segmenter, progress(frames), stride)
    calibration = fit_class_offsets(log_probabilities, labels, search)
    provenance = {"datasets": [os.path.basename(os.path.normpath(d)) for d in datasets],
                  "frames": len(frames), "pixels": calibration.pixels, "stride": stride,
                  "span": search.span, "steps": search.steps, "sweeps": search.sweeps,
                  "mean_iu_before": calibration.mean_iu_before, "mean_iu_after": calibration.mean_iu_after}
    save_calibrated(output, segmenter.state, calibration.offsets, provenance)
    return calibration, len(frames), segmenter.class_names
