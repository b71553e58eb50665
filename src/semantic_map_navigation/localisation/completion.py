"""Complete a partly seen object's box from its class's known size.

A Kinect sees only the faces turned to it, so an observed box is thinner than the object along
the line of sight. With the class's footprint known (from the annotated world):
- 90 deg ambiguity: the observed box's two floor axes may hold the object's length or its width.
  The axis more across the line of sight is seen whole, so its extent should match the known size
  it is assigned; the other axis is seen partly and must not exceed its known size. The assignment
  with the smaller mismatch wins.
- 180 deg ambiguity: the visible face is the front (+x of the object) when the class has one;
  symmetric classes (a table) keep the yaw closest to the observed one.
- Centre: along each floor axis, a partly seen extent grows away from the camera, so the centre
  lies half the known size behind the visible face. Furniture stands on the floor, so the
  completed box's bottom is put on it (z = 0 of the target frame).
- A cluster cut by the image border (`truncated`) shows neither extent whole: its completion is
  a guess and its confidence is halved.
- An open frame (a table, seen as its top) looked down on and cut by the image's bottom border
  (`cut_below`) lost its near part, not its far one: the top's far edge is seen, so there the box
  grows towards the camera.  (Grown away, a table 1 m in front of a robot looking ahead stands
  half a metre too far, often in the wall behind it.)
"""
from dataclasses import dataclass

import numpy as np

from ..geometry import Pose, wrap_angle
from .box_fit import Box
from .box_registration import is_closed, shape_boxes


@dataclass
class ClassShape:
    dimensions: np.ndarray  # (3,) full box size in the object's frame
    box_offset: np.ndarray  # (3,) box centre in the object's frame (the object origin is elsewhere)
    has_front: bool = True  # +x is a front (doors, handles) that faces whoever sees it
    closed: bool = False  # a closed cabinet (the fridge): its shape is one box down to the floor

    def origin_pose(self, box_centre, yaw):
        """The object's own pose (its origin, on the floor) from its box's centre and yaw: the one
        place that turns a box into an object pose (the localiser's completion and the map node)."""
        offset = Pose.from_xyz_yaw(0.0, 0.0, 0.0, yaw).transform_points(self.box_offset[None])[0]
        origin = np.asarray(box_centre, float) - offset
        return Pose.from_xyz_yaw(origin[0], origin[1], 0.0, yaw)


@dataclass
class CompletedObject:
    box: Box  # completed box: centre, object yaw, known dimensions
    pose: Pose  # the object's own pose (its origin), as the annotated world gives objects
    confidence: float


def class_shapes(world):
    """{class id: ClassShape} from the first object of each class in the world (the world says which
    classes are symmetric)."""
    shapes = {}
    for obj in world.objects:
        if obj.class_name is None:
            continue
        class_id = world.class_id(obj.class_name)
        if class_id not in shapes:
            lows, _ = shape_boxes(obj)
            shapes[class_id] = ClassShape(obj.dimensions.copy(), (obj.box_min + obj.box_max) / 2.0,
                                          obj.class_name not in world.symmetric_classes, closed=is_closed(lows))
    return shapes


def complete(observed, camera_position, shape, point_count, truncated=False, full_tolerance=0.08, cut_below=False):
    """CompletedObject for an observed gravity-aligned box (target frame, z up, floor at z = 0)."""
    known = shape.dimensions
    observed_top = observed.centre[2] + observed.dimensions[2] / 2.0
    near_part_cut = cut_below and not shape.closed and camera_position[2] > observed_top
    centre_xy = observed.centre[:2]
    to_camera = camera_position[:2] - centre_xy
    view = to_camera / max(np.linalg.norm(to_camera), 1e-9)

    best = None
    for quarter in (0, 1):
        yaw = observed.yaw + quarter * np.pi / 2
        seen = observed.dimensions[:2] if quarter == 0 else observed.dimensions[1::-1]
        axes = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])
        across = 1.0 - np.abs(axes @ view)  # 1 for the axis across the line of sight
        excess = np.maximum(seen - known[:2], 0.0)
        mismatch = np.sum(across * np.abs(seen - known[:2])) + 4.0 * np.sum(excess)
        if best is None or mismatch < best[0]:
            best = (mismatch, yaw, seen, excess)
    _, yaw, seen, excess = best

    front = np.array([np.cos(yaw), np.sin(yaw)])
    if shape.has_front:
        if front @ view < 0:
            yaw += np.pi
    elif abs(wrap_angle(yaw + np.pi - observed.yaw)) < abs(wrap_angle(yaw - observed.yaw)):
        yaw += np.pi
    yaw = wrap_angle(yaw)  # a half turn keeps the extents seen along each axis
    axes = np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])

    camera_local = axes @ (camera_position[:2] - centre_xy)
    centre_local = np.zeros(2)
    for axis in range(2):
        low, high = -seen[axis] / 2.0, seen[axis] / 2.0
        if known[axis] - seen[axis] <= full_tolerance:
            continue  # seen whole along this axis
        if camera_local[axis] < low:
            centre_local[axis] = high - known[axis] / 2.0 if near_part_cut else low + known[axis] / 2.0
        elif camera_local[axis] > high:
            centre_local[axis] = low + known[axis] / 2.0 if near_part_cut else high - known[axis] / 2.0
    centre = np.empty(3)
    centre[:2] = centre_xy + axes.T @ centre_local
    centre[2] = shape.box_offset[2]  # standing on the floor: the object's origin is at z = 0
    box = Box(centre, yaw, known.copy())
    pose = shape.origin_pose(centre, yaw)

    coverage = float(np.mean(np.minimum(np.append(seen, observed.dimensions[2]) / known, 1.0)))
    size = 1.0 - np.exp(-point_count / 200.0)
    fit = float(np.exp(-np.sum(excess) / 0.1))
    confidence = float(np.clip(size * (0.5 + 0.5 * coverage) * fit * (0.5 if truncated else 1.0), 0.0, 1.0))
    return CompletedObject(box, pose, confidence)
