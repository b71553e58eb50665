"""The map's furniture put where a round's frames show it, before they are labelled from the map.

A semantic map saved after a task holds each object where the robot last believed it saw it.  The
humanoid walks on odometry alone, so an object it saw while its belief had drifted is saved that
far off (a fridge 0.4-0.6 m, in the closed loop's layouts), and an object the task never looked for
keeps its old place.  Frames labelled from such a map are labelled wrong there, however well their
own poses are corrected.  The frames' depth says where the furniture is: all of a round's frames,
taken together in the map frame, show each object from several sides.  Each movable object's shape
(its parts in the annotated world) is registered to those points on every axis around the map's
estimate (localisation/box_registration's search), after the points of the fixed structure (walls,
doors, floor) are taken out.  A registration that fails leaves the object where the map has it.
"""
import os
from dataclasses import dataclass, field

import numpy as np
import open3d as o3d

from ..camera_geometry import depth_to_points
from ..geometry import wrap_angle
from ..localisation.box_registration import RegistrationOptions, register_box
from ..sim.scene import RaycastScene
from .writer import frame_geometry, read_dataset


def _pooled_registration():
    # Pooled frames show most objects from several sides, where a single view shows one face: the
    # best fit is taken (no ambiguity refusal), and more points are used.
    return RegistrationOptions(max_points=3000, search_ambiguity=1.0)


@dataclass
class RefinementOptions:
    pixel_stride: int = 7  # every n-th pixel of each frame
    voxel: float = 0.03  # m: the pooled points are thinned to one per voxel
    structure_clearance: float = 0.05  # m: points this near a wall, a door or the floor are not furniture
    registration: RegistrationOptions = field(default_factory=_pooled_registration)


@dataclass
class ObjectRefinement:
    name: str
    moved: float  # m: how far its origin moved (0 when it was left)
    turned: float  # rad
    reason: str = ""  # why it was left where the map has it; empty when it was moved

    def line(self):
        if self.reason:
            return f"{self.name}: left where the map has it ({self.reason})"
        return f"{self.name}: moved {self.moved:.2f} m, turned {np.degrees(self.turned):.0f} deg"


def dataset_points(directory, options=None):
    """(N, 3) map-frame points of every frame of a dataset (its depth.npy at the camera_pose and
    intrinsics of its info.yaml), every `pixel_stride`-th pixel, thinned to one per voxel."""
    options = options or RefinementOptions()
    _, names = read_dataset(directory)
    pooled = []
    for name in names:
        depth, pose, camera = frame_geometry(os.path.join(directory, name), "refining the map")
        points = depth_to_points(depth, camera).reshape(-1, 3)[::options.pixel_stride]
        pooled.append(pose.transform_points(points[np.all(np.isfinite(points), axis=1)]))
    if not pooled:
        return np.zeros((0, 3))
    points = np.concatenate(pooled)
    _, first = np.unique(np.floor(points / options.voxel).astype(np.int64), axis=0, return_index=True)
    return points[np.sort(first)]


def fixed_structure(world):
    """A copy of `world` with only what never moves: no movable object and nothing standing on one."""
    def moves(obj):
        while obj is not None:
            if obj.movable:
                return True
            obj = world.object(obj.parent) if obj.parent is not None else None
        return False

    fixed = world.copy()
    fixed.objects = [obj for obj in fixed.objects if not moves(world.object(obj.name))]
    return fixed


def furniture_points(world, points, options=None):
    """The points that are not the world's fixed structure (walls, doors) nor the floor."""
    options = options or RefinementOptions()
    points = np.asarray(points, float).reshape(-1, 3)
    if not len(points):
        return points
    distance = RaycastScene(fixed_structure(world)).scene.compute_distance(
        o3d.core.Tensor(points.astype(np.float32))).numpy()
    return points[(distance > options.structure_clearance) & (points[:, 2] > options.structure_clearance)]


def refine_map(world, points, options=None):
    """(a copy of `world` with each movable object in a class registered to `points` (map frame),
    [ObjectRefinement] per object tried)."""
    options = options or RefinementOptions()
    refined = world.copy()
    furniture = furniture_points(world, points, options)
    report = []
    for obj in world.movable_objects():
        if obj.class_name is None:
            continue
        estimate = world.object_pose(obj.name)
        fit = register_box(furniture, obj, estimate, None, options.registration, search=True)
        if fit.pose is None:
            report.append(ObjectRefinement(obj.name, 0.0, 0.0, fit.reason))
            continue
        refined.object(obj.name).pose = fit.pose
        report.append(ObjectRefinement(obj.name, float(np.linalg.norm(fit.pose.position[:2] - estimate.position[:2])),
                                       float(wrap_angle(fit.pose.yaw - estimate.yaw))))
    return refined, report
