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


FLOOR_HEIGHT = 0.05  # m: an object no taller than this, lying on the ground, is floor


MIN_THICKNESS = 0.001  # m: a flat body (one face, a poster) is given this much, so that it is a box


def _solid_box(box_min, box_max, where, warnings):
    flat = box_max - box_min < MIN_THICKNESS
    if np.any(flat):
        centre = (box_min + box_max) / 2.0
        box_min = np.where(flat, centre - MIN_THICKNESS / 2.0, box_min)
        box_max = np.where(flat, centre + MIN_THICKNESS / 2.0, box_max)
        axes = ", ".join(axis for axis, is_flat in zip("xyz", flat) if is_flat)
        warnings.append(f"{where}: flat along {axes}; given {MIN_THICKNESS * 1000:.0f} mm so that it is a box")
    return box_min, box_max


def unique_names(dump):
    """World names for the dumped objects, in scene order: a name EusLisp gives several objects
    (the same object file loaded twice) becomes NAME-1, NAME-2, ... for each of them; a name the
    package wrote itself (:smn-name) is kept."""
    names = [item.properties.get("smn-name") or item.name for item in dump.objects]
    repeated = {name for name in names if names.count(name) > 1}
    taken, counters, out = set(names) - repeated, {}, []
    for name in names:
        if name not in repeated:
            out.append(name)
            continue
        while True:
            counters[name] = counters.get(name, 0) + 1
            candidate = f"{name}-{counters[name]}"
            if candidate not in taken:
                break
        taken.add(candidate)
        out.append(candidate)
    return out


def _owner_named(name, objects, eus_names, where):
    if name in objects:
        return name
    matches = [world_name for world_name, eus_name in eus_names.items() if eus_name == name]
    if len(matches) == 1:
        return matches[0]
    if matches:
        raise WorldError(f"{where}: '{name}' names {len(matches)} objects of the scene; name one of "
                         f"{', '.join(matches)}")
    raise WorldError(f"{where}: '{name}', which the scene lacks")


def _floor_under(position, objects):
    """The flat object on the ground whose footprint holds `position`, or None."""
    for obj_name, (obj, pose) in objects.items():
        local = pose.inverse().transform_points(position[None])[0]
        low, high = obj.box_min * 1e-3, obj.box_max * 1e-3
        flat = high[2] - low[2] <= FLOOR_HEIGHT and pose.position[2] + high[2] <= FLOOR_HEIGHT
        if flat and np.all(local[:2] >= low[:2]) and np.all(local[:2] <= high[:2]):
            return obj_name
    return None


def _spot_object(spot, objects, eus_names, mapping, warnings):
    name = spot.properties.get("spot-object") or mapping.spots.get(spot.name)
    if name is not None:
        return _owner_named(name, objects, eus_names, f"{mapping.source}: spot '{spot.name}' belongs to")
    position = spot.transform[:3, 3] * 1e-3
    floor = _floor_under(position, objects)
    if floor is not None:
        warnings.append(f"{mapping.source}: spot '{spot.name}' has no owner (mapping spots:); it stays on the "
                        f"floor, '{floor}'")
        return floor
    # no floor object: the object it is nearest to on the floor (JSK's spots face theirs)
    best, best_distance = None, np.inf
    for obj_name, (obj, pose) in objects.items():
        local = pose.inverse().transform_points(position[None])[0]
        gap = np.maximum(np.maximum(obj.box_min * 1e-3 - local, local - obj.box_max * 1e-3), 0.0)[:2]
        distance = float(np.linalg.norm(gap))
        if distance < best_distance:
            best, best_distance = obj_name, distance
    if best is None:
        raise WorldError(f"{mapping.source}: spot '{spot.name}' has no object to belong to")
    warnings.append(f"{mapping.source}: spot '{spot.name}' has no owner (mapping spots:); it goes with the "
                    f"nearest object, '{best}'")
    return best


def dump_to_world(dump, mapping, name=None):
    settings = dict(mapping.world)
    if "smn-world" in dump.scene_properties:
        settings = {**json.loads(dump.scene_properties["smn-world"]), **settings}
    classes = settings.get("classes", mapping.classes)
    objects, world_poses, eus_names = [], {}, {}
    for item, world_name in zip(dump.objects, unique_names(dump)):
        if not item.parts:
            raise WorldError(f"{dump.source}: object '{item.name}' has no bodies, so no box")
        eus_names[world_name] = item.name
        class_name, movable = mapping.classify(item.name)
        if "semantic-class" in item.properties:
            class_name = None if item.properties["semantic-class"] == NO_CLASS else item.properties["semantic-class"]
            if class_name is not None and class_name not in classes:
                raise WorldError(f"{dump.source}: object '{item.name}': class '{class_name}' is not one of {classes}")
        if "smn-movable" in item.properties:
            movable = item.properties["smn-movable"] == "true"
        pose = _pose(item.transform)
        world_poses[world_name] = (item, pose)
        parts = [Part(part.name, *_solid_box(part.box_min * 1e-3, part.box_max * 1e-3,
                                             f"{dump.source}: object '{world_name}' part '{part.name}'", dump.warnings))
                 for part in item.parts]
        for part, dumped in zip(parts, item.parts):
            if dumped.color is not None:
                part.color = np.clip(dumped.color, 0.0, 1.0)
        names = [p.name for p in parts]
        for i, part in enumerate(parts):
            if names.count(part.name) > 1:
                part.name = f"{part.name}-{i}"
        box_min, box_max = np.min([p.box_min for p in parts], axis=0), np.max([p.box_max for p in parts], axis=0)
        objects.append(WorldObject(world_name, class_name, pose, box_min, box_max,
                                   parts, movable, eus_name=item.name if item.name != world_name else None))
    for obj in objects:
        parent = world_poses[obj.name][0].properties.get("smn-parent")
        if parent is not None:
            parent = _owner_named(parent, world_poses, eus_names, f"{dump.source}: object '{obj.name}' has parent")
            obj.parent = parent
            obj.pose = world_poses[parent][1].inverse().compose(world_poses[obj.name][1])
    spots = []
    for spot in dump.spots:
        owner = _spot_object(spot, world_poses, eus_names, mapping, dump.warnings)
        relative = world_poses[owner][1].inverse().compose(_pose(spot.transform))
        if relative.is_yaw_only(1e-7):
            relative = Pose.from_xyz_yaw(*relative.position, yaw=relative.yaw)
        spots.append(Spot(spot.name, owner, relative))
    world = World(name or settings.get("name", "scene"), settings.get("frame_id", "map"), list(classes),
                  *_bounds(settings, objects, world_poses, dump), objects, spots, source=dump.source,
                  symmetric_classes=list(settings.get("symmetric_classes", [])))
    if "robot_start" in settings:
        start = settings["robot_start"]
        if isinstance(start, str):  # a spot of the scene, e.g. JSK's init-spot
            named = [spot for spot in dump.spots if spot.name == start]
            if not named:
                raise WorldError(f"{mapping.source}: world.robot_start: the scene has no spot '{start}'")
            pose = _pose(named[0].transform)
            world.robot_start = Pose.from_xyz_yaw(pose.position[0], pose.position[1], 0.0, yaw=pose.yaw)
        else:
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
