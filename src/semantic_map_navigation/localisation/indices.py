"""Per-class point indices from a label image (jsk_pcl_ros_utils LabelToClusterPointIndices)."""
import numpy as np


def label_indices(labels, bg_label=0, ignore_labels=(), label_count=None):
    """{label: flat indices} for every label present except bg_label and ignore_labels.

    Raises ValueError for a label outside 0..label_count-1 when label_count is given."""
    flat = np.asarray(labels).reshape(-1).astype(np.int64)
    if label_count is not None:
        bad = (flat < 0) | (flat >= label_count)
        if bad.any():
            raise ValueError(f"label {int(flat[bad][0])} is outside the {label_count} classes")
    skip = {bg_label, *ignore_labels}
    order = np.argsort(flat, kind="stable")
    values, starts = np.unique(flat[order], return_index=True)
    ends = np.append(starts[1:], len(flat))
    return {int(v): order[s:e] for v, s, e in zip(values, starts, ends) if int(v) not in skip}


def stride_mask(height, width, stride):
    """Flat mask keeping every `stride`-th row and column of an organized image (JSK's
    "make euclid clustering faster" subsampling)."""
    mask = np.zeros((height, width), dtype=bool)
    mask[::stride, ::stride] = True
    return mask.reshape(-1)


BOX_LABELS = ("class", "jsk")


def box_label_convention(value):
    """The ~box_labels value; ValueError names the choices."""
    if value not in BOX_LABELS:
        raise ValueError(f"expected one of {', '.join(BOX_LABELS)}, got '{value}'")
    return value


def box_label(class_id, convention="class", bg_label=0):
    """The label a box of class `class_id` carries: the class id itself ("class", this package's),
    or the index of the class's cluster in label_to_cluster_point_indices' output ("jsk": the
    background's cluster is left out, so class id - 1 with the background at 0), which is the label
    JSK's cluster_point_indices_decomposer gives its boxes."""
    box_label_convention(convention)
    return class_id - 1 if convention == "jsk" and class_id > bg_label else class_id
