"""fcn's label_accuracy_score, from a vectorised confusion histogram."""
import numpy as np


def confusion_histogram(truth, prediction, class_count):
    """hist[true, predicted] over pixels whose true label lies in [0, class_count)."""
    truth, prediction = np.asarray(truth).reshape(-1), np.asarray(prediction).reshape(-1)
    valid = (truth >= 0) & (truth < class_count)
    index = class_count * truth[valid].astype(np.int64) + prediction[valid].astype(np.int64)
    return np.bincount(index, minlength=class_count ** 2).reshape(class_count, class_count)


def class_iu(histogram):
    """Each class's intersection over union (NaN for a class in neither truth nor prediction), of a
    (classes, classes) histogram or of each of a stack of them (..., classes, classes)."""
    histogram = np.asarray(histogram, dtype=np.float64)
    diagonal = np.diagonal(histogram, axis1=-2, axis2=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return diagonal / (histogram.sum(axis=-1) + histogram.sum(axis=-2) - diagonal)


def shown_mean_iu(histogram):
    """Mean IU of a hist[true, predicted] over the classes the truth shows (NaN when it shows none):
    a class with no true pixel, out of view or its labels ignored, has nothing to be judged against,
    where fcn's mean IU counts it as 0 as soon as one pixel is predicted as it."""
    histogram = np.asarray(histogram)
    shown = histogram.sum(axis=1) > 0
    return float(np.mean(class_iu(histogram)[shown])) if shown.any() else float("nan")


def label_accuracy_score(histogram):
    """acc, acc_cls, mean_iu, fwavacc exactly as fcn.utils.label_accuracy_score."""
    histogram = np.asarray(histogram, dtype=np.float64)
    diagonal = np.diag(histogram)
    with np.errstate(divide="ignore", invalid="ignore"):
        acc = diagonal.sum() / histogram.sum()
        acc_cls = np.nanmean(diagonal / histogram.sum(axis=1))
        iu = class_iu(histogram)
        mean_iu = np.nanmean(iu)
        freq = histogram.sum(axis=1) / histogram.sum()
        fwavacc = (freq[freq > 0] * iu[freq > 0]).sum()
    return float(acc), float(acc_cls), float(mean_iu), float(fwavacc)
