"""The whole chain for one frame, with per-stage timings."""
import time
from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np

from .box_fit import Box, fit_box, organized_normals
from .clustering import dbscan_clusters, euclidean_clusters, voxel_clusters, voxel_downsample
from .class_check import pinhole_from_cloud, shape_problem, top_confirmed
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
    clustering: str = "pcl"  # pcl | open3d
    cluster_leaf: float = 0.05  # m: cluster one point per voxel of this size (0: every point)
    check_class: bool = True  # drop detections whose size cannot be their class's (class_check.py)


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
        shape = self.shapes.get(label)
        if shape is None:
            return [members]
        xy = points[members, :2]
        box = fit_box(points[members], self.options.box_yaw,
                      normals=normals[members] if normals is not None else None)
        axis = np.array([np.cos(box.yaw), np.sin(box.yaw)])
        if box.dimensions[1] > box.dimensions[0]:
            axis = np.array([-axis[1], axis[0]])
        pieces = int(round(max(box.dimensions[:2]) / max(shape.dimensions[:2])))
        if pieces < 2:
            return [members]
        along = xy @ axis
        edges = np.linspace(along.min(), along.max(), pieces + 1)
        bins = np.clip(np.searchsorted(edges, along, side="right") - 1, 0, pieces - 1)
        return [members[bins == k] for k in range(pieces)]

    def _below_class_top(self, class_points, part, label, margin=0.1):
        """A cluster's points no higher than its class's top (plus a margin): labels that spill onto
        the wall above a fridge are not the fridge, and must neither stretch its box nor get a
        true detection rejected as too tall.  The cluster as it was when too few points remain."""
        shape = self.shapes.get(label)
        if shape is None or not self.options.check_class:
            return part
        kept = part[class_points[part, 2] <= shape.dimensions[2] + margin]
        return kept if len(kept) >= max(self.options.min_size, 0.3 * len(part)) else part

    def process(self, labels, points, camera_pose):
        """labels (H, W) ints and organized points (H, W, 3) of one frame in the camera's optical
        frame; camera_pose puts that frame in the target frame (z up, floor at 0)."""
        options, result = self.options, Result()
        if labels.shape != points.shape[:2]:
            raise ValueError(f"label image {labels.shape[1]}x{labels.shape[0]} and cloud "
                             f"{points.shape[1]}x{points.shape[0]} differ in size")
        tick = time.perf_counter()

        def lap(name):
            nonlocal tick
            now = time.perf_counter()
            result.timings[name] = result.timings.get(name, 0.0) + (now - tick) * 1000.0
            tick = now

        height, width = labels.shape
        flat_points = points.reshape(-1, 3)
        if options.downsample == "stride" and options.stride > 1:
            candidates = np.flatnonzero(stride_mask(height, width, options.stride))
        else:
            candidates = np.arange(height * width)
        candidates = candidates[np.all(np.isfinite(flat_points[candidates]), axis=1)]
        per_class = {label: candidates[index] for label, index in label_indices(
            labels.reshape(-1)[candidates], options.bg_label, options.ignore_labels, self.label_count).items()}
        step = options.stride if options.downsample == "stride" and options.stride > 1 else 1
        border = max(2, step)
        lap("indices")
        rotation = camera_pose.rotation.as_matrix()
        normals = None
        if options.use_normals:
            # On the (strided) organized grid, so neighbours are a step apart as the points are.
            grid_normals = organized_normals(points[::step, ::step]) @ rotation.T.astype(np.float32)
            grid_width = grid_normals.shape[1]
            normals = grid_normals.reshape(-1, 3)
        lap("normals")
        intrinsics = None
        cluster = dbscan_clusters if options.clustering == "open3d" else euclidean_clusters
        for label, index in per_class.items():
            class_points = flat_points[index] @ rotation.T + camera_pose.position
            class_normals = None
            if normals is not None:
                rows, cols = np.divmod(index, width)
                class_normals = normals[(rows // step) * grid_width + cols // step]
            lap("transform")
            if options.downsample == "voxel":
                chosen = voxel_downsample(class_points, options.leaf_size)
                index, class_points = index[chosen], class_points[chosen]
                class_normals = class_normals[chosen] if class_normals is not None else None
            if options.cluster_leaf > 0:
                clusters = voxel_clusters(class_points, options.tolerance, options.min_size, options.max_size,
                                          options.cluster_leaf, cluster)
            else:
                clusters = cluster(class_points, options.tolerance, options.min_size, options.max_size)
            lap("clustering")
            if options.keep == "largest":
                clusters = clusters[:1]
            for members in clusters:
                for part in self.split_oversized(class_points, class_normals, members, label):
                    part = self._below_class_top(class_points, part, label)
                    if len(part) < 3:
                        continue
                    box = fit_box(class_points[part], options.box_yaw,
                                  normals=class_normals[part] if class_normals is not None else None)
                    if not box.is_valid():
                        continue
                    rows, cols = np.divmod(index[part], width)
                    truncated = bool(rows.min() < border or cols.min() < border or
                                     rows.max() >= height - border or cols.max() >= width - border)
                    detection = Detection(label, index[part], box, truncated=truncated)
                    if options.check_class and label in self.shapes:
                        if intrinsics is None:  # fitted once per frame, when a cluster is first checked
                            intrinsics = [pinhole_from_cloud(points)]
                        seen_top = top_confirmed(box, float(self.shapes[label].dimensions[2]), points, camera_pose,
                                                 intrinsics[0])
                        detection.rejected = shape_problem(box, self.shapes[label], seen_top) or ""
                        if detection.rejected:
                            result.rejected.append(detection)
                            continue
                    if label in self.shapes:
                        detection.completed = complete(box, camera_pose.position, self.shapes[label], len(part),
                                                       truncated)
                    result.detections.append(detection)
            lap("boxes")
        return result
