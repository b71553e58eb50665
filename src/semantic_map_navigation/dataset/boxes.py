"""Object boxes of an annotated world, oriented and padded, as the labeller uses them."""
from dataclasses import dataclass

import numpy as np

from ..geometry import Pose


@dataclass
class LabelBox:
    pose: Pose  # box centre and axes in the map frame
    dimensions: np.ndarray  # full edge lengths (m), padding applied
    label: int  # class id

    def contains(self, points):
        """(N,) bool: which map-frame points (N, 3) lie inside."""
        points = np.asarray(points, dtype=np.float32)
        inside = np.zeros(len(points), dtype=bool)
        inside[self.inside_indices(np.ascontiguousarray(points.T), np.arange(len(points)))] = True
        return inside

    def inside_indices(self, columns, index):
        """The entries of `index` whose points lie inside; `columns` is (3, N) x, y, z rows.

        Narrows axis by axis on the box's axis-aligned bounds (one pass over a contiguous column
        each), then runs the exact oriented test on the few points left."""
        rotation = self.pose.rotation.as_matrix()
        reach = np.abs(rotation) @ (self.dimensions / 2.0)
        for axis in range(3):
            index = index[np.abs(columns[axis, index] - self.pose.position[axis]) <= reach[axis]]
        local = (columns[:, index].T - self.pose.position) @ rotation
        return index[np.all(np.abs(local) <= self.dimensions / 2.0, axis=1)]


def world_label_boxes(world, padding_factor=1.2):
    """One box per object in a class, its dimensions scaled by `padding_factor` about its centre
    (as JSK's eus_model_to_bounding_box with ~padding_factor)."""
    out = []
    for obj in world.objects:
        if obj.class_name is None:
            continue
        centre = world.object_pose(obj.name).compose(Pose((obj.box_min + obj.box_max) / 2.0))
        out.append(LabelBox(centre, obj.dimensions * padding_factor, world.class_id(obj.class_name)))
    return out
