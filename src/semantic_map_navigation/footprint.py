"""2-D footprints of objects on the floor, as oriented rectangles, and their overlap test."""
from dataclasses import dataclass

import numpy as np

# Parts wholly outside this height band neither block the base nor count as overlapping furniture.
OBSTACLE_HEIGHT = (0.02, 1.8)


@dataclass
class Rectangle:
    centre: np.ndarray  # (2,)
    yaw: float
    half_extents: np.ndarray  # (2,)

    def axes(self):
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.array([[c, s], [-s, c]])  # rows: the rectangle's x and y axes

    def corners(self):
        signs = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float)
        return self.centre + (signs * self.half_extents) @ self.axes()

    def grown(self, margin):
        return Rectangle(self.centre, self.yaw, self.half_extents + margin)

    def contains(self, points):
        local = (np.asarray(points) - self.centre) @ self.axes().T
        return np.all(np.abs(local) <= self.half_extents, axis=-1)


def rectangles_overlap(a, b):
    """Separating-axis test for two oriented rectangles."""
    corners_a, corners_b = a.corners(), b.corners()
    for axis in np.vstack([a.axes(), b.axes()]):
        pa, pb = corners_a @ axis, corners_b @ axis
        if pa.max() < pb.min() or pb.max() < pa.min():
            return False
    return True


def _rectangle_from_box(pose, centre, rotation, extents):
    """Floor rectangle of a box (centre/rotation/extents in the frame of `pose`), assuming it turns about z."""
    world_centre = pose.transform_points(centre[None])[0]
    yaw = pose.yaw + np.arctan2(rotation[1, 0], rotation[0, 0])
    return Rectangle(world_centre[:2], yaw, extents[:2] / 2.0)


def _in_obstacle_band(pose, centre, extents):
    z = pose.position[2] + centre[2]
    return z + extents[2] / 2.0 > OBSTACLE_HEIGHT[0] and z - extents[2] / 2.0 < OBSTACLE_HEIGHT[1]


def part_rectangles(world, obj):
    """One rectangle per part of `obj` that stands in the base's way."""
    pose = world.object_pose(obj.name)
    out = []
    for part in obj.parts:
        centre, rotation, extents = obj.part_box_in_object(part)
        if _in_obstacle_band(pose, centre, extents):
            out.append(_rectangle_from_box(pose, centre, rotation, extents))
    return out


def object_rectangle(world, obj):
    """The rectangle of the object's whole box."""
    pose = world.object_pose(obj.name)
    return _rectangle_from_box(pose, (obj.box_min + obj.box_max) / 2.0, np.eye(3), obj.box_max - obj.box_min)


def swing_rectangles(world, obj, opening=np.pi / 2):
    """Floor that each hinged part of `obj` sweeps while it opens up to `opening` (or its limit)."""
    pose = world.object_pose(obj.name)
    out = []
    for part in obj.parts:
        if part.hinge is None:
            continue
        pivot = np.asarray(part.hinge.position)
        corners = np.array([[x, y] for x in (part.box_min[0], part.box_max[0]) for y in (part.box_min[1], part.box_max[1])])
        swept = []
        for angle in np.linspace(0.0, min(opening, part.hinge.limits[1]), 7):
            c, s = np.cos(angle), np.sin(angle)
            swept.append(pivot + (corners - pivot) @ np.array([[c, s], [-s, c]]))
        swept = np.vstack(swept)
        low, high = swept.min(axis=0), swept.max(axis=0)
        centre = np.array([(low[0] + high[0]) / 2.0, (low[1] + high[1]) / 2.0, 0.0])
        extents = np.array([high[0] - low[0], high[1] - low[1], 0.0])
        out.append(_rectangle_from_box(pose, centre, np.eye(3), extents))
    return out
