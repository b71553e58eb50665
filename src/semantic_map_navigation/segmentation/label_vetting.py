"""Map labels that the current model does not see.

A closed-loop round labels its frames from the map saved at the end of a task.  An object the task
never looked for keeps its old place in that map, and its labels then mark whatever stands there now
(models/README.md: the drawer 3.5-5.7 m off, its labels at IoU 0.00).  The model before the round
was trained on other layouts and calls hardly any of those pixels by the object's class, while it
finds most of a class whose map is right.  Such a class is doubted: for the round, its labels and
the pixels the model gives it are ignored, so the round teaches the model neither the map's
mistake nor that the real object is background.  The pixels the model gives it are those it calls
by the class and those to which it gives the class some probability: the real object's edges and
the parts the model misses mostly get a little (models/README.md, "label vetting").

A map can also be wrong as a whole: when the task failed, every object can stay where the map had
it while the furniture stands elsewhere (the humanoid in layout 3948: label IoU 0.452 against the
truth, each class's labels half right, so no class is doubted).  The model before the round then
agrees with the labels left after vetting far less than with any map that is mostly right (mean
IU 0.42 there, 0.67-0.94 in the 29 other rounds recorded), and the round learns nothing from it."""
import numpy as np

from ..dataset.labeller import IGNORE
from ..dataset.quality import scores
from .metrics import confusion_histogram, shown_mean_iu


def label_histogram(pairs, class_count):
    """hist[labelled, predicted] over (labels, predicted) pairs of same-size label images; the labels
    take the truth's place: IGNORE and values beyond the classes count for nothing."""
    histogram = np.zeros((class_count, class_count), dtype=np.int64)
    for labels, predicted in pairs:
        if labels.shape != predicted.shape:
            raise ValueError(f"labels {labels.shape} and prediction {predicted.shape} differ in size")
        histogram += confusion_histogram(labels, predicted, class_count)
    return histogram


def label_recall(pairs, class_count):
    """Per class, over (labels, predicted) pairs of same-size label images: the share of the pixels
    labelled with the class that the model calls by it (NaN where no pixel is labelled with it)."""
    return scores(label_histogram(pairs, class_count))[2]


def map_agreement(pairs, class_count):
    """Mean IU of the model's predictions against the labels, over (labels, predicted) pairs of
    same-size label images and over the classes the labels show (NaN when they show none; IGNORE
    counts for nothing): how far the model before a round agrees with the map's labels."""
    return shown_mean_iu(label_histogram(pairs, class_count))


def doubted_classes(recall, min_recall, background=0):
    """Classes other than the background that are labelled somewhere and of whose labelled pixels
    the model calls under `min_recall` by their class."""
    return [c for c, share in enumerate(recall)
            if c != background and not np.isnan(share) and share < min_recall]


def doubted_pixels(probabilities, classes, min_probability):
    """(H, W) bool of an (H, W, classes) softmax: where the model calls one of `classes`, or gives
    one of them at least `min_probability` (above 1: only where it calls one)."""
    called = np.isin(probabilities.argmax(axis=-1), classes)
    return called | (probabilities[..., list(classes)] >= min_probability).any(axis=-1)


def without_classes(labels, probabilities, classes, min_probability):
    """A copy of `labels` with IGNORE wherever the label is one of `classes` or doubted_pixels()."""
    kept = labels.copy()
    if classes:
        kept[np.isin(labels, classes) | doubted_pixels(probabilities, classes, min_probability)] = IGNORE
    return kept
