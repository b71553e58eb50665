"""Annotated-world files: the objects of a home, their boxes, parts, appearance and spots.

The same schema (docs in worlds/README.md) describes the robot's belief (the annotated world) and
the real world the simulator renders.  Poses are in metres and radians; an object's pose is in its
parent's frame (the world frame when it has no parent) and a spot's pose is in its object's frame,
so spots and contained objects move with the furniture they belong to.
"""
import copy
import logging
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np
import yaml

from .atomic_file import atomic_open
from .geometry import Pose
from .yaml_file import read_yaml_file

FORMAT_VERSION = 1
TEXTURE_KINDS = ("plain", "noise", "wood", "checker", "stripes")
LOG = logging.getLogger(__name__)


class WorldError(ValueError):
    """A world file that breaks the schema; the message names the file, object and field."""


@dataclass
class Texture:
    kind: str = "plain"
    scale: float = 0.1  # m: wavelength of the pattern
    amplitude: float = 0.0  # 0..1: how far the pattern darkens the colour


@dataclass
class Hinge:
    """A vertical axis through `position` (x, y in the object frame); `angle` opens the part."""

    position: np.ndarray
    angle: float = 0.0
    limits: tuple = (0.0, np.pi / 2)


@dataclass
class Part:
    name: str
    box_min: np.ndarray
    box_max: np.ndarray
    color: np.ndarray = field(default_factory=lambda: np.array([0.7, 0.7, 0.7]))
    texture: Texture = field(default_factory=Texture)
    hinge: Optional[Hinge] = None
    attached_to: Optional[str] = None  # a part whose hinge carries this one


@dataclass
class WorldObject:
    name: str
    class_name: Optional[str]  # None: an obstacle in no class (rendered as background)
    pose: Pose  # in the parent's frame
    box_min: np.ndarray  # in the object's frame
    box_max: np.ndarray
    parts: List[Part] = field(default_factory=list)
    movable: bool = False
    parent: Optional[str] = None
    eus_name: Optional[str] = None  # the name in the EusLisp scene it came from, where that was not unique

    @property
    def dimensions(self):
        return self.box_max - self.box_min

    def part(self, name):
        for part in self.parts:
            if part.name == name:
                return part
        raise KeyError(f"object '{self.name}' has no part '{name}'")

    def part_box_in_object(self, part):
        """The part as an oriented box in the object's frame: (centre, 3x3 rotation, full extents)."""
        centre = (part.box_min + part.box_max) / 2.0
        extents = part.box_max - part.box_min
        rotation = np.eye(3)
        hinge = part.hinge or (self.part(part.attached_to).hinge if part.attached_to else None)
        if hinge is not None and hinge.angle != 0.0:
            c, s = np.cos(hinge.angle), np.sin(hinge.angle)
            rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            pivot = np.array([hinge.position[0], hinge.position[1], 0.0])
            centre = pivot + rotation @ (centre - pivot)
        return centre, rotation, extents


@dataclass
class Spot:
    name: str
    object_name: str
    pose: Pose  # in the object's frame


@dataclass
class World:
    name: str
    frame_id: str
    classes: List[str]
    bounds_min: np.ndarray  # (x, y) of the free floor inside the walls
    bounds_max: np.ndarray
    objects: List[WorldObject]
    spots: List[Spot]
    robot_start: Pose = field(default_factory=Pose)
    source: str = "<memory>"
    symmetric_classes: List[str] = field(default_factory=list)  # the same turned 180 deg: yaw known modulo pi

    def object(self, name):
        for obj in self.objects:
            if obj.name == name:
                return obj
        raise KeyError(f"{self.source}: no object named '{name}'")

    def spot(self, name):
        for spot in self.spots:
            if spot.name == name:
                return spot
        raise KeyError(f"{self.source}: no spot named '{name}'")

    def class_id(self, class_name):
        """Label value of a class; 0 (background) for objects in no class."""
        return 0 if class_name is None else self.classes.index(class_name)

    def object_pose(self, name):
        """The object's pose in the world frame, through its chain of parents."""
        obj = self.object(name)
        pose = obj.pose
        while obj.parent is not None:
            obj = self.object(obj.parent)
            pose = obj.pose.compose(pose)
        return pose

    def box_centre(self, name):
        """The centre of the object's box in the world frame."""
        obj = self.object(name)
        return self.object_pose(name).transform_points(((obj.box_min + obj.box_max) / 2.0)[None])[0]

    def spot_pose(self, name):
        spot = self.spot(name)
        return self.object_pose(spot.object_name).compose(spot.pose)

    def objects_of_class(self, class_name):
        return [obj for obj in self.objects if obj.class_name == class_name]

    def movable_objects(self):
        """The furniture that may be anywhere: movable objects standing on no other (what a
        rearrangement moves; what stands on them moves with them)."""
        return [obj for obj in self.objects if obj.movable and obj.parent is None]

    def structure_objects(self):
        """What rearranging leaves in place: objects that are not movable and stand on their own
        (walls, doors, floor, ceiling; not the can in the fridge)."""
        return [obj for obj in self.objects if not obj.movable and obj.parent is None]

    def copy(self):
        return copy.deepcopy(self)

    def to_dict(self):
        return _world_to_dict(self)

    def save(self, path):
        with atomic_open(path) as stream:
            stream.write(f"# {self.name}: annotated-world format {FORMAT_VERSION} (see worlds/README.md)\n")
            yaml.safe_dump(self.to_dict(), stream, sort_keys=False, default_flow_style=None, width=110)


# --------------------------------------------------------------------------- loading

class _Reader:
    """Pulls typed fields out of nested dicts, raising WorldError that says where it was."""

    def __init__(self, source):
        self.source = source

    def fail(self, where, message):
        raise WorldError(f"{self.source}: {where}: {message}")

    def check_keys(self, data, where, required, optional=()):
        if not isinstance(data, dict):
            self.fail(where, f"must be a mapping, got {type(data).__name__}")
        for key in required:
            if key not in data:
                self.fail(where, f"missing field '{key}'")
        unknown = sorted(set(data) - set(required) - set(optional))
        if unknown:
            self.fail(where, f"unknown field '{unknown[0]}' (known: {', '.join(list(required) + list(optional))})")

    def vector(self, value, where, length):
        try:
            out = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            self.fail(where, f"must be {length} numbers, got {value!r}")
        if out.shape != (length,) or not np.all(np.isfinite(out)):
            self.fail(where, f"must be {length} finite numbers, got {value!r}")
        return out

    def number(self, value, where):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            self.fail(where, f"must be a finite number, got {value!r}")
        return float(value)

    def name(self, value, where):
        if not isinstance(value, str) or not value:
            self.fail(where, f"must be a non-empty string, got {value!r}")
        return value

    def pose(self, data, where):
        self.check_keys(data, where, ["position"], ["yaw", "orientation"])
        position = self.vector(data["position"], f"{where}.position", 3)
        if "yaw" in data and "orientation" in data:
            self.fail(where, "give either 'yaw' or 'orientation', not both")
        if "orientation" in data:
            quaternion = self.vector(data["orientation"], f"{where}.orientation", 4)
            norm = np.linalg.norm(quaternion)
            if norm < 1e-9:
                self.fail(f"{where}.orientation", "quaternion has zero length")
            if abs(norm - 1.0) > 1e-6:
                LOG.warning("%s: %s.orientation: quaternion of norm %.6f normalised", self.source, where, norm)
            return Pose(position, quaternion / norm)
        return Pose.from_xyz_yaw(*position, yaw=self.number(data.get("yaw", 0.0), f"{where}.yaw"))

    def box(self, data, where):
        self.check_keys(data, where, ["min", "max"])
        box_min = self.vector(data["min"], f"{where}.min", 3)
        box_max = self.vector(data["max"], f"{where}.max", 3)
        size = box_max - box_min
        if np.any(size <= 0.0):
            axis = "xyz"[int(np.argmin(size))]
            self.fail(where, f"size along {axis} is {size.min():.4g} m; max must exceed min")
        return box_min, box_max


def _read_part(reader, data, where):
    reader.check_keys(data, where, ["name", "box"], ["appearance", "hinge", "attached_to"])
    box_min, box_max = reader.box(data["box"], f"{where}.box")
    part = Part(reader.name(data["name"], f"{where}.name"), box_min, box_max)
    appearance = data.get("appearance", {})
    reader.check_keys(appearance, f"{where}.appearance", [], ["color", "texture"])
    if "color" in appearance:
        part.color = reader.vector(appearance["color"], f"{where}.appearance.color", 3)
        if np.any(part.color < 0.0) or np.any(part.color > 1.0):
            reader.fail(f"{where}.appearance.color", "components must lie in 0..1")
    if "texture" in appearance:
        texture = appearance["texture"]
        at = f"{where}.appearance.texture"
        reader.check_keys(texture, at, ["kind"], ["scale", "amplitude"])
        if texture["kind"] not in TEXTURE_KINDS:
            reader.fail(f"{at}.kind", f"unknown texture '{texture['kind']}' (known: {', '.join(TEXTURE_KINDS)})")
        part.texture = Texture(texture["kind"], reader.number(texture.get("scale", 0.1), f"{at}.scale"),
                               reader.number(texture.get("amplitude", 0.0), f"{at}.amplitude"))
        if part.texture.scale <= 0.0:
            reader.fail(f"{at}.scale", "must be positive")
    if "hinge" in data:
        at = f"{where}.hinge"
        reader.check_keys(data["hinge"], at, ["position"], ["angle", "limits"])
        hinge = data["hinge"]
        limits = tuple(reader.vector(hinge.get("limits", [0.0, np.pi / 2]), f"{at}.limits", 2))
        part.hinge = Hinge(reader.vector(hinge["position"], f"{at}.position", 2),
                           reader.number(hinge.get("angle", 0.0), f"{at}.angle"), limits)
        if not limits[0] <= part.hinge.angle <= limits[1]:
            reader.fail(f"{at}.angle", f"{part.hinge.angle} is outside limits {list(limits)}")
    if "attached_to" in data:
        part.attached_to = reader.name(data["attached_to"], f"{where}.attached_to")
    return part


def _read_object(reader, data, where, classes):
    if isinstance(data, dict) and isinstance(data.get("name"), str) and data["name"]:
        where = f"object '{data['name']}'"
    reader.check_keys(data, where, ["name", "class", "pose", "box"], ["parts", "movable", "parent", "eus_name"])
    name = reader.name(data["name"], f"{where}.name")
    class_name = data["class"]
    if class_name is not None and class_name not in classes:
        reader.fail(f"{where}.class", f"unknown class '{class_name}' (classes: {', '.join(classes)})")
    if class_name == classes[0]:
        reader.fail(f"{where}.class", f"'{class_name}' is the background; use null for objects in no class")
    box_min, box_max = reader.box(data["box"], f"{where}.box")
    movable = data.get("movable", False)
    if not isinstance(movable, bool):
        reader.fail(f"{where}.movable", f"must be true or false, got {movable!r}")
    parts_data = data.get("parts") or [{"name": "body", "box": data["box"]}]
    if not isinstance(parts_data, list):
        reader.fail(f"{where}.parts", "must be a list")
    parts = [_read_part(reader, part, f"{where}.parts[{i}]") for i, part in enumerate(parts_data)]
    part_names = [part.name for part in parts]
    for part in parts:
        if part_names.count(part.name) > 1:
            reader.fail(f"{where}.parts", f"duplicate part name '{part.name}'")
        if part.attached_to is not None:
            if part.attached_to not in part_names:
                reader.fail(f"{where}.part '{part.name}'.attached_to", f"no part named '{part.attached_to}'")
            if next(p for p in parts if p.name == part.attached_to).hinge is None:
                reader.fail(f"{where}.part '{part.name}'.attached_to", f"part '{part.attached_to}' has no hinge")
    parent = data.get("parent")
    if parent is not None:
        parent = reader.name(parent, f"{where}.parent")
    eus_name = data.get("eus_name")
    if eus_name is not None:
        eus_name = reader.name(eus_name, f"{where}.eus_name")
    return WorldObject(name, class_name, reader.pose(data["pose"], f"{where}.pose"), box_min, box_max,
                       parts, movable, parent, eus_name)


def world_from_dict(data, source="<memory>"):
    reader = _Reader(source)
    reader.check_keys(data, "top level", ["format_version", "name", "frame_id", "classes", "bounds", "objects"],
                      ["spots", "robot_start", "symmetric_classes"])
    if data["format_version"] != FORMAT_VERSION:
        reader.fail("format_version", f"is {data['format_version']!r}; this reader knows {FORMAT_VERSION}")
    classes = data["classes"]
    if not isinstance(classes, list) or not classes or not all(isinstance(c, str) and c for c in classes):
        reader.fail("classes", "must be a non-empty list of names")
    if classes[0] != "background":
        reader.fail("classes", f"the first class must be 'background', got '{classes[0]}'")
    if len(set(classes)) != len(classes):
        reader.fail("classes", "duplicate class names")
    reader.check_keys(data["bounds"], "bounds", ["min", "max"])
    bounds_min = reader.vector(data["bounds"]["min"], "bounds.min", 2)
    bounds_max = reader.vector(data["bounds"]["max"], "bounds.max", 2)
    if np.any(bounds_max <= bounds_min):
        reader.fail("bounds", "max must exceed min")
    if not isinstance(data["objects"], list):
        reader.fail("objects", "must be a list")
    objects = [_read_object(reader, obj, f"objects[{i}]", classes) for i, obj in enumerate(data["objects"])]
    names = set()
    for obj in objects:
        if obj.name in names:
            reader.fail(f"object '{obj.name}'", "duplicate object name")
        names.add(obj.name)
    for obj in objects:
        if obj.parent is not None and obj.parent not in names:
            reader.fail(f"object '{obj.name}'.parent", f"no object named '{obj.parent}'")
    _check_parent_cycles(reader, objects)
    spots = []
    for i, spot in enumerate(data.get("spots") or []):
        reader.check_keys(spot, f"spots[{i}]", ["name", "object", "pose"])
        name = reader.name(spot["name"], f"spots[{i}].name")
        if spot["object"] not in names:
            reader.fail(f"spot '{name}'.object", f"no object named '{spot['object']}'")
        if any(existing.name == name for existing in spots):
            reader.fail(f"spot '{name}'", "duplicate spot name")
        spots.append(Spot(name, spot["object"], reader.pose(spot["pose"], f"spot '{name}'.pose")))
    robot_start = reader.pose(data["robot_start"], "robot_start") if "robot_start" in data else Pose()
    symmetric = data.get("symmetric_classes") or []
    if not isinstance(symmetric, list) or any(c not in classes[1:] for c in symmetric):
        reader.fail("symmetric_classes", f"must be a list of the classes {classes[1:]}, got {symmetric!r}")
    return World(data["name"], data["frame_id"], list(classes), bounds_min, bounds_max, objects, spots,
                 robot_start, source, list(symmetric))


def _check_parent_cycles(reader, objects):
    parents = {obj.name: obj.parent for obj in objects}
    for name in parents:
        seen, current = set(), name
        while current is not None:
            if current in seen:
                reader.fail(f"object '{name}'.parent", "parents form a cycle")
            seen.add(current)
            current = parents[current]


def load_world(path):
    data = read_yaml_file(path, WorldError, mapping=False)  # world_from_dict says where a non-mapping is
    return world_from_dict(data, source=str(path))


# --------------------------------------------------------------------------- writing

def _floats(values):
    return [round(float(v), 6) for v in values]


def _pose_to_dict(pose):
    if pose.is_yaw_only():
        return {"position": _floats(pose.position), "yaw": round(pose.yaw, 6)}
    return {"position": _floats(pose.position), "orientation": _floats(pose.orientation)}


def _part_to_dict(part):
    out = {"name": part.name, "box": {"min": _floats(part.box_min), "max": _floats(part.box_max)},
           "appearance": {"color": _floats(part.color),
                          "texture": {"kind": part.texture.kind, "scale": part.texture.scale,
                                      "amplitude": part.texture.amplitude}}}
    if part.hinge is not None:
        out["hinge"] = {"position": _floats(part.hinge.position), "angle": round(part.hinge.angle, 6),
                        "limits": _floats(part.hinge.limits)}
    if part.attached_to is not None:
        out["attached_to"] = part.attached_to
    return out


def _world_to_dict(world):
    objects = []
    for obj in world.objects:
        entry = {"name": obj.name, "class": obj.class_name, "movable": obj.movable}
        if obj.parent is not None:
            entry["parent"] = obj.parent
        if obj.eus_name is not None:
            entry["eus_name"] = obj.eus_name
        entry["pose"] = _pose_to_dict(obj.pose)
        entry["box"] = {"min": _floats(obj.box_min), "max": _floats(obj.box_max)}
        entry["parts"] = [_part_to_dict(part) for part in obj.parts]
        objects.append(entry)
    return {
        "format_version": FORMAT_VERSION,
        "name": world.name,
        "frame_id": world.frame_id,
        "classes": list(world.classes),
        "symmetric_classes": list(world.symmetric_classes),
        "bounds": {"min": _floats(world.bounds_min), "max": _floats(world.bounds_max)},
        "robot_start": _pose_to_dict(world.robot_start),
        "objects": objects,
        "spots": [{"name": s.name, "object": s.object_name, "pose": _pose_to_dict(s.pose)} for s in world.spots],
    }
