"""The whole chain for one frame, with per-stage timings."""
import time
from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np

from .box_fit import Box, fit_box, organized_normals
from .clustering import CLUSTERINGS, voxel_clusters, voxel_downsample
from .class_check import continues_beyond, pinhole_from_cloud, shape_problem, top_confirmed
from .completion import CompletedObject, complete
from .indices import label_indices, stride_mask


@dataclass
class LocaliserOptions:
    bg_label: int = 0
    ignore_labels: tuple = (255,)
    downsample: str = "stride"  # stride | voxel | none
    stride: int = 4  # JSK subsampled every 4th row and column
    leaf_size: float = 0.05
    tolerance: float = 0.1  # JSK's localize_object_with_fcn.launch
    min_size: int = 10
    max_size: int = 25000
    keep: str = "largest"  # largest | all clusters per class
    box_yaw: str = "min_area"  # min_area | pca: footprint fallback when few face normals
    use_normals: bool = True  # yaw from the vertical faces' normals where there are enough
    clustering: str = "grid"  # grid (exact, fast) | pcl (full cloud) | open3d: the same partition
    cluster_leaf: float = 0.0  # m: > 0 clusters one point per voxel of this size instead (an approximation)
    check_class: bool = True  # drop detections whose size cannot be their class's (class_check.py)
    cut_top_band: float = 0.1  # m under its top: where the bottom border must cut a cluster to cut its top

    def __post_init__(self):
        if self.clustering not in CLUSTERINGS:
            raise ValueError(f"clustering must be one of {', '.join(CLUSTERINGS)}, got '{self.clustering}'")


@dataclass
class Detection:
    label: int
    indices: np.ndarray  # flat indices into the label image / organized cloud
    box: Box  # observed, in the target frame
    completed: CompletedObject = None
    truncated: bool = False  # the cluster touches the image border
    rejected: str = ""  # why its size cannot be its class's (class_check.shape_problem), when it cannot


@dataclass
class Result:
    detections: List[Detection] = field(default_factory=list)
    rejected: List[Detection] = field(default_factory=list)  # clusters that do not fit their class
    timings: Dict[str, float] = field(default_factory=dict)  # ms per stage


class Localiser:
    """The chain for one frame.  Clusters much longer than their class's footprint (two doors side
    by side touch, so they cluster as one) are cut into as many equal pieces as fit."""

    def __init__(self, shapes, options=None, label_count=None):
        self.shapes = shapes  # {label: ClassShape}
        self.options = options or LocaliserOptions()
        self.label_count = label_count

    def split_oversized(self, points, normals, members, label):
        """[(piece, box)]: the cluster, or as many equal pieces along its long side as its class's
        footprint fits, each with the box fitted to it."""
        box = self._fit(points, normals, members)
        shape = self.shapes.get(label)
        if shape is None or box is None:
            return [(members, box)]
        axis = np.array([np.cos(box.yaw), np.sin(box.yaw)])
        if box.dimensions[1] > box.dimensions[0]:
            axis = np.array([-axis[1], axis[0]])
        pieces = int(round(max(box.dimensions[:2]) / max(shape.dimensions[:2])))
        if pieces < 2:
            return [(members, box)]
        along = points[members, :2] @ axis
        edges = np.linspace(along.min(), along.max(), pieces + 1)
        bins = np.clip(np.searchsorted(edges, along, side="right") - 1, 0, pieces - 1)
        return [(piece, self._fit(points, normals, piece)) for piece in (members[bins == k] for k in range(pieces))]

    def _fit(self, points, normals, members):
        if len(members) < 3:
            return None
        return fit_box(points[members], self.options.box_yaw, normals=normals[members] if normals is not None else None)

    def _below_class_top(self, class_points, part, label, margin=0.1):
        """A cluster's points no higher than its class's top (plus a margin): labels that spill onto
        the wall above a fridge are not the fridge, and must neither stretch its box nor get a
        true detection rejected as too tall.  The cluster as it was when too few points remain."""
        shape = self.shapes.get(label)
        if shape is None or not self.options.check_class:
            return part
        kept = part[class_points[part, 2] <= shape.dimensions[2] + margin]
        return kept if len(kept) >= max(self.options.min_size, 0.3 * len(part)) else part

    # ------------------------------------------------------------------ the stages of a frame
    def _class_indices(self, labels, points):
        """{label: flat indices of its finite (strided) points}."""
        options = self.options
        height, width = labels.shape
        if options.downsample == "stride" and options.stride > 1:
            candidates = np.flatnonzero(stride_mask(height, width, options.stride))
        else:
            candidates = np.arange(height * width)
        flat_points = points.reshape(-1, 3)
        candidates = candidates[np.all(np.isfinite(flat_points[candidates]), axis=1)]
        return {label: candidates[index] for label, index in label_indices(
            labels.reshape(-1)[candidates], options.bg_label, options.ignore_labels, self.label_count).items()}

    def _step(self):
        options = self.options
        return options.stride if options.downsample == "stride" and options.stride > 1 else 1

    def _normals(self, points, rotation):
        """Normals in the target frame on the (strided) organized grid, so that neighbours are a step
        apart as the points are; None when not used."""
        if not self.options.use_normals:
            return None
        step = self._step()
        grid = organized_normals(points[::step, ::step]) @ rotation.T.astype(np.float32)
        return grid.reshape(-1, 3), grid.shape[1]

    def _class_cloud(self, index, points, camera_pose, rotation, normals, width):
        """The class's points (and normals) in the target frame, voxel-thinned where asked."""
        class_points = points.reshape(-1, 3)[index] @ rotation.T + camera_pose.position
        class_normals = None
        if normals is not None:
            grid_normals, grid_width = normals
            step = self._step()
            rows, cols = np.divmod(index, width)
            class_normals = grid_normals[(rows // step) * grid_width + cols // step]
        if self.options.downsample == "voxel":
            chosen = voxel_downsample(class_points, self.options.leaf_size)
            index, class_points = index[chosen], class_points[chosen]
            class_normals = class_normals[chosen] if class_normals is not None else None
        return index, class_points, class_normals

    def _clusters(self, class_points):
        options = self.options
        cluster = CLUSTERINGS[options.clustering]
        if options.cluster_leaf > 0:
            clusters = voxel_clusters(class_points, options.tolerance, options.min_size, options.max_size,
                                      options.cluster_leaf, cluster)
        else:
            clusters = cluster(class_points, options.tolerance, options.min_size, options.max_size)
        return clusters[:1] if options.keep == "largest" else clusters

    def _detection(self, label, index, part, box, shape_check, labels_shape, class_points):
        """The detection of one fitted piece, or None when its box is no box."""
        if box is None or not box.is_valid():
            return None
        height, width = labels_shape
        border = max(2, self._step())
        rows, cols = np.divmod(index[part], width)
        on_bottom_border = rows >= height - border
        truncated = bool(rows.min() < border or cols.min() < border or on_bottom_border.any() or
                         cols.max() >= width - border)
        # Cut below at its top: the bottom border runs through the top itself, not only through
        # legs that reach down out of the view in front of a top seen whole.
        top = box.centre[2] + box.dimensions[2] / 2.0
        cut_below = bool(on_bottom_border.any() and
                         class_points[part][on_bottom_border][:, 2].max() >= top - self.options.cut_top_band)
        detection = Detection(label, index[part], box, truncated=truncated)
        if label in self.shapes:
            detection.rejected = shape_check(box, label, class_points[part]) or ""
            if not detection.rejected:
                detection.completed = complete(box, shape_check.camera_position, self.shapes[label], len(part),
                                               truncated, cut_below=cut_below)
        return detection

    def process(self, labels, points, camera_pose):
        """labels (H, W) ints and organized points (H, W, 3) of one frame in the camera's optical
        frame; camera_pose puts that frame in the target frame (z up, floor at 0)."""
        result = Result()
        if labels.shape != points.shape[:2]:
            raise ValueError(f"label image {labels.shape[1]}x{labels.shape[0]} and cloud "
                             f"{points.shape[1]}x{points.shape[0]} differ in size")
        lap = _Laps(result.timings)
        per_class = self._class_indices(labels, points)
        lap("indices")
        rotation = camera_pose.rotation.as_matrix()
        normals = self._normals(points, rotation)
        lap("normals")
        shape_check = _ShapeCheck(self, points, camera_pose)
        for label, index in per_class.items():
            index, class_points, class_normals = self._class_cloud(index, points, camera_pose, rotation, normals,
                                                                   labels.shape[1])
            lap("transform")
            clusters = self._clusters(class_points)
            lap("clustering")
            for members in clusters:
                members = self._below_class_top(class_points, members, label)
                for part, box in self.split_oversized(class_points, class_normals, members, label):
                    detection = self._detection(label, index, part, box, shape_check, labels.shape, class_points)
                    if detection is not None:
                        (result.rejected if detection.rejected else result.detections).append(detection)
            lap("boxes")
        return result


class _Laps:
    """Milliseconds per stage, added up over a frame's classes."""

    def __init__(self, timings):
        self.timings, self.tick = timings, time.perf_counter()

    def __call__(self, name):
        now = time.perf_counter()
        self.timings[name] = self.timings.get(name, 0.0) + (now - self.tick) * 1000.0
        self.tick = now


class _ShapeCheck:
    """Whether a box can be its class's (class_check.shape_problem); the camera's intrinsics are
    fitted once per frame, when a box is first checked."""

    def __init__(self, localiser, points, camera_pose):
        self.localiser, self.points, self.camera_pose = localiser, points, camera_pose
        self.camera_position = camera_pose.position
        self.intrinsics = None

    def __call__(self, box, label, cluster_points):
        if not self.localiser.options.check_class:
            return ""
        shape = self.localiser.shapes[label]
        if self.intrinsics is None:
            self.intrinsics = pinhole_from_cloud(self.points)
        height = float(shape.dimensions[2])
        seen_top = top_confirmed(box, height, self.points, self.camera_pose, self.intrinsics)
        problem = shape_problem(box, shape, seen_top)
        if problem is None and shape.closed:
            problem = continues_beyond(box, cluster_points, shape, self.points, self.camera_pose, self.intrinsics)
        return problem
