"""The map's furniture put where a round's frames show it, before they are labelled from the map.

A semantic map saved after a task holds each object where the robot last believed it saw it.  The
humanoid walks on odometry alone, so an object it saw while its belief had drifted is saved that
far off (a fridge 0.4-0.6 m, in the closed loop's layouts), and an object the task never looked for
keeps its old place.  Frames labelled from such a map are labelled wrong there, however well their
own poses are corrected.  The frames' depth says where the furniture is: all of a round's frames,
taken together in the map frame, show each object from several sides.  Each movable object's shape
(its parts in the annotated world) is registered to those points on every axis around the map's
estimate (localisation/box_registration's search), after the points of the fixed structure (walls,
doors, floor) are taken out.

An object the task never looked for may stand metres from where the map keeps it (the drawer, 4.1 m
off in layout 3963), beyond any search around the estimate.  Where the frames' pixels carry the
current model's labels, the points it gives the object's class are clustered, as the online
localiser clusters them (the paper's FCN labels lifted into 3-D), and the shape is registered
again around each of the largest clusters.  A fit is taken only where the model calls most of
the points inside it by the object's class.  A registration that fails both ways leaves the
object where the map has it.
"""
import os
from dataclasses import dataclass, field
from typing import Optional

import cv2
import numpy as np
import open3d as o3d

from ..camera_geometry import depth_to_points
from ..geometry import Pose, wrap_angle
from ..localisation.box_registration import RegistrationOptions, register_box, shape_boxes, shape_centre
from ..localisation.clustering import dbscan_clusters
from ..segmentation.inputs import heights_above_floor
from ..sim.scene import RaycastScene
from .boxes import LabelBox
from .writer import DatasetError, frame_geometry, read_dataset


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
    # Looking for an object where the model sees its class (refine_map's `labels`):
    sighting_tolerance: float = 0.1  # m between neighbours of one cluster of the class's points
    min_sighting_voxels: int = 200  # a smaller cluster is not looked at (a few stray pixels)
    sighting_clusters: int = 2  # the largest this many clusters are tried, largest first
    min_sighting_share: float = 0.5  # of the furniture points inside the fit, the share the model calls its class


@dataclass
class ObjectRefinement:
    name: str
    moved: float  # m: how far its origin moved (0 when it was left)
    turned: float  # rad
    reason: str = ""  # why it was left where the map has it; empty when it was moved
    sighted: bool = False  # found where the model sees its class, not around the map's estimate

    def line(self):
        if self.reason:
            return f"{self.name}: left where the map has it ({self.reason})"
        where = " (where the model sees its class)" if self.sighted else ""
        return f"{self.name}: moved {self.moved:.2f} m{where}, turned {np.degrees(self.turned):.0f} deg"


@dataclass
class PooledFrames:
    points: np.ndarray  # (N, 3) in the map frame
    labels: Optional[np.ndarray] = None  # (N,) the segmenter's label of each point's pixel, or None


def pooled_frames(directory, options=None, segmenter=None):
    """PooledFrames of every frame of a dataset: the map-frame points of its depth.npy at the
    camera_pose and intrinsics of its info.yaml, every `pixel_stride`-th pixel, thinned to one per
    voxel; with a `segmenter` (inference.Segmenter), each point's label as it segments image.png."""
    options = options or RefinementOptions()
    _, names = read_dataset(directory)
    pooled, pooled_labels = [], []
    for name in names:
        path = os.path.join(directory, name)
        depth, pose, camera = frame_geometry(path, "refining the map")
        points = depth_to_points(depth, camera).reshape(-1, 3)
        taken = np.zeros(len(points), bool)
        taken[::options.pixel_stride] = True
        taken &= np.all(np.isfinite(points), axis=1)
        pooled.append(pose.transform_points(points[taken]))
        if segmenter is not None:
            pooled_labels.append(_segmented(segmenter, path, depth, camera, pose).reshape(-1)[taken])
    if not pooled:
        return PooledFrames(np.zeros((0, 3)), np.zeros(0, np.int64) if segmenter is not None else None)
    points = np.concatenate(pooled)
    _, first = np.unique(np.floor(points / options.voxel).astype(np.int64), axis=0, return_index=True)
    first = np.sort(first)
    return PooledFrames(points[first], np.concatenate(pooled_labels)[first] if segmenter is not None else None)


def _segmented(segmenter, path, depth, camera, pose):
    bgr = cv2.imread(os.path.join(path, "image.png"), cv2.IMREAD_COLOR)
    if bgr is None:
        raise DatasetError(f"{path}: refining the map from the model's labels needs image.png")
    heights = heights_above_floor(depth, camera, pose) if segmenter.needs_depth else None
    return segmenter.predict(bgr, depth=depth if segmenter.needs_depth else None, heights=heights)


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


def furniture_mask(world, points, options=None):
    """Which of `points` are not the world's fixed structure (walls, doors) nor the floor."""
    options = options or RefinementOptions()
    points = np.asarray(points, float).reshape(-1, 3)
    if not len(points):
        return np.zeros(0, bool)
    distance = RaycastScene(fixed_structure(world)).scene.compute_distance(
        o3d.core.Tensor(points.astype(np.float32))).numpy()
    return (distance > options.structure_clearance) & (points[:, 2] > options.structure_clearance)


def furniture_points(world, points, options=None):
    """The points that are not the world's fixed structure (walls, doors) nor the floor."""
    points = np.asarray(points, float).reshape(-1, 3)
    return points[furniture_mask(world, points, options)]


def refine_map(world, points, options=None, labels=None):
    """(a copy of `world` with each movable object in a class registered to `points` (map frame),
    [ObjectRefinement] per object tried).  With `labels` (the model's label of each point), an
    object not found around the map's estimate, or found where the model does not call most of its
    points by its class, is looked for where the model sees its class."""
    options = options or RefinementOptions()
    refined = world.copy()
    points = np.asarray(points, float).reshape(-1, 3)
    kept = furniture_mask(world, points, options)
    furniture = points[kept]
    furniture_labels = None if labels is None else np.asarray(labels).reshape(-1)[kept]
    report = []
    for obj in world.movable_objects():
        if obj.class_name is None:
            continue
        estimate = world.object_pose(obj.name)
        fit = register_box(furniture, obj, estimate, None, options.registration, search=True)
        sighted, why = False, ""
        # A fit around the estimate can take other furniture for the object (the drawer of layout
        # 3963, 4.1 m away, fitted to something else 0.56 m from its old place): where the model does not
        # call it by the object's class, the model's sightings are tried, and the fit kept if none holds.
        class_id = world.class_id(obj.class_name)
        if furniture_labels is not None and (fit.pose is None or _class_share(
                furniture, furniture_labels, obj, fit.pose, class_id) < options.min_sighting_share):
            found, why = _sighted_fit(furniture, furniture_labels, obj, class_id, estimate, options)
            if found is not None:
                fit, sighted = found, True
        if fit.pose is None:
            report.append(ObjectRefinement(obj.name, 0.0, 0.0, f"{fit.reason}; {why}" if why else fit.reason))
            continue
        refined.object(obj.name).pose = fit.pose
        report.append(ObjectRefinement(obj.name, float(np.linalg.norm(fit.pose.position[:2] - estimate.position[:2])),
                                       float(wrap_angle(fit.pose.yaw - estimate.yaw)), sighted=sighted))
    return refined, report


def _sighted_fit(furniture, labels, obj, class_id, estimate, options):
    """(Registration, "") of `obj` around one of the largest clusters of the furniture points the
    model calls `class_id`, or (None, why none was taken)."""
    sighted = furniture[labels == class_id]
    clusters = dbscan_clusters(sighted, options.sighting_tolerance, options.min_sighting_voxels)
    if not clusters:
        return None, f"the model sees no cluster of {options.min_sighting_voxels} points of its class"
    _, centre = shape_centre(*shape_boxes(obj))  # what the registration turns the shape about
    # the origin that puts that centre on a cluster's, facing as the map has it
    offset = Pose.from_xyz_yaw(0.0, 0.0, 0.0, estimate.yaw).transform_points(np.r_[centre, 0.0][None])[0]
    reasons = []
    for members in clusters[:options.sighting_clusters]:
        middle = sighted[members].mean(axis=0)
        start = Pose.from_xyz_yaw(middle[0] - offset[0], middle[1] - offset[1], estimate.position[2], estimate.yaw)
        fit = register_box(furniture, obj, start, None, options.registration, search=True)
        if fit.pose is None:
            reasons.append(fit.reason)
            continue
        share = _class_share(furniture, labels, obj, fit.pose, class_id)
        if share < options.min_sighting_share:
            reasons.append(f"the model calls {share:.0%} of the points in the fit its class")
            continue
        return fit, ""
    return None, "where the model sees its class: " + "; ".join(reasons)


def _class_share(points, labels, obj, pose, class_id):
    """Of `points` inside `obj`'s box at `pose` (2 cm of padding), the share labelled `class_id`."""
    box = LabelBox(pose.compose(Pose((obj.box_min + obj.box_max) / 2.0)), obj.dimensions + 0.04, class_id)
    inside = box.contains(points)
    return float(np.mean(labels[inside] == class_id)) if inside.any() else 0.0
