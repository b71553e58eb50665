"""A EusLisp scene dump (millimetres, world frame) as an annotated world (metres, spots on objects)."""
import json

import numpy as np

from ..geometry import Pose
from ..world import Part, Spot, World, WorldError, WorldObject, world_from_dict

NO_CLASS = "none"  # the writer's :semantic-class for an object that is in no class
DEFAULT_MARGIN = 0.5  # m of floor around the objects when no bounds are given


def _pose(transform_mm):
    matrix = np.array(transform_mm, dtype=float)
    matrix[:3, 3] *= 1e-3
    pose = Pose.from_matrix(matrix)
    if pose.is_yaw_only(1e-7):
        pose = Pose.from_xyz_yaw(*pose.position, yaw=pose.yaw)
    return pose


def _spot_object(spot, objects, mapping):
    name = spot.properties.get("spot-object") or mapping.spots.get(spot.name)
    if name is not None:
        if name not in objects:
            raise WorldError(f"{mapping.source}: spot '{spot.name}' belongs to '{name}', which the scene lacks")
        return name
    # A spot with no owner goes to the object it is nearest to on the floor (JSK's spots face theirs).
    position = spot.transform[:3, 3] * 1e-3
    best, best_distance = None, np.inf
    for obj_name, (obj, pose) in objects.items():
        local = pose.inverse().transform_points(position[None])[0]
        gap = np.maximum(np.maximum(obj.box_min * 1e-3 - local, local - obj.box_max * 1e-3), 0.0)[:2]
        distance = float(np.linalg.norm(gap))
        if distance < best_distance:
            best, best_distance = obj_name, distance
    if best is None:
        raise WorldError(f"{mapping.source}: spot '{spot.name}' has no object to belong to")
    return best


def dump_to_world(dump, mapping, name=None):
    settings = dict(mapping.world)
    if "smn-world" in dump.scene_properties:
        settings = {**json.loads(dump.scene_properties["smn-world"]), **settings}
    classes = settings.get("classes", mapping.classes)
    objects, world_poses = [], {}
    seen = set()
    for item in dump.objects:
        if item.name in seen:
            raise WorldError(f"{dump.source}: two objects are named '{item.name}'")
        seen.add(item.name)
        if not item.parts:
            raise WorldError(f"{dump.source}: object '{item.name}' has no bodies, so no box")
        class_name, movable = mapping.classify(item.name)
        if "semantic-class" in item.properties:
            class_name = None if item.properties["semantic-class"] == NO_CLASS else item.properties["semantic-class"]
            if class_name is not None and class_name not in classes:
                raise WorldError(f"{dump.source}: object '{item.name}': class '{class_name}' is not one of {classes}")
        if "smn-movable" in item.properties:
            movable = item.properties["smn-movable"] == "true"
        pose = _pose(item.transform)
        world_poses[item.name] = (item, pose)
        parts = [Part(part.name, part.box_min * 1e-3, part.box_max * 1e-3) for part in item.parts]
        for part, dumped in zip(parts, item.parts):
            if dumped.color is not None:
                part.color = np.clip(dumped.color, 0.0, 1.0)
        names = [p.name for p in parts]
        for i, part in enumerate(parts):
            if names.count(part.name) > 1:
                part.name = f"{part.name}-{i}"
        objects.append(WorldObject(item.name, class_name, pose, item.box_min * 1e-3, item.box_max * 1e-3,
                                   parts, movable))
    for obj in objects:
        parent = world_poses[obj.name][0].properties.get("smn-parent")
        if parent is not None:
            if parent not in world_poses:
                raise WorldError(f"{dump.source}: object '{obj.name}' has parent '{parent}', which the scene lacks")
            obj.parent = parent
            obj.pose = world_poses[parent][1].inverse().compose(world_poses[obj.name][1])
    spots = []
    for spot in dump.spots:
        owner = _spot_object(spot, world_poses, mapping)
        relative = world_poses[owner][1].inverse().compose(_pose(spot.transform))
        if relative.is_yaw_only(1e-7):
            relative = Pose.from_xyz_yaw(*relative.position, yaw=relative.yaw)
        spots.append(Spot(spot.name, owner, relative))
    world = World(name or settings.get("name", "scene"), settings.get("frame_id", "map"), list(classes),
                  *_bounds(settings, objects, world_poses, dump), objects, spots, source=dump.source)
    if "robot_start" in settings:
        start = settings["robot_start"]
        world.robot_start = Pose(start["position"], start["orientation"]) if "orientation" in start else \
            Pose.from_xyz_yaw(*start["position"], yaw=start.get("yaw", 0.0))
    # Round-trip through the schema's own reader, so a converted world obeys every rule of a world file.
    return world_from_dict(world.to_dict(), source=f"{dump.source} (converted)")


def _bounds(settings, objects, world_poses, dump):
    if "bounds" in settings:
        return np.array(settings["bounds"]["min"], float), np.array(settings["bounds"]["max"], float)
    corners = []
    for obj in objects:
        pose = world_poses[obj.name][1]
        box = np.array([[x, y, 0.0] for x in (obj.box_min[0], obj.box_max[0]) for y in (obj.box_min[1], obj.box_max[1])])
        corners.append(pose.transform_points(box)[:, :2])
    corners += [spot.transform[:2, 3][None] * 1e-3 for spot in dump.spots]
    if not corners:
        raise WorldError(f"{dump.source}: the scene has no objects")
    points = np.vstack(corners)
    return points.min(axis=0) - DEFAULT_MARGIN, points.max(axis=0) + DEFAULT_MARGIN
