"""Which EusLisp objects are which of the package's classes: a small YAML file of rules.

    classes: [background, refrigerator, table, drawer, door]
    rules:                                # first match wins; unmatched objects are obstacles
    - {contains: refrigerator, class: refrigerator}
    - {regex: '^room73b2-door-(left|right)$', class: door, movable: false}
    spots: {bin-spot: mini-trash-bin}     # optional: the object a spot belongs to
    world: {name: ..., frame_id: map, bounds: {min: [x, y], max: [x, y]},
            robot_start: init-spot}        # a spot's pose, or {position: [x, y, z], yaw: rad}
"""
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from ..world import WorldError
from ..yaml_file import read_yaml_file

DEFAULT_CLASSES = ["background", "refrigerator", "table", "drawer", "door"]


@dataclass
class Rule:
    class_name: Optional[str]
    contains: Optional[str] = None
    regex: Optional[re.Pattern] = None
    movable: Optional[bool] = None

    def matches(self, name):
        if self.contains is not None and self.contains.lower() not in name.lower():
            return False
        return self.regex is None or self.regex.search(name) is not None


@dataclass
class Mapping:
    classes: List[str] = field(default_factory=lambda: list(DEFAULT_CLASSES))
    rules: List[Rule] = field(default_factory=list)
    spots: Dict[str, str] = field(default_factory=dict)
    world: dict = field(default_factory=dict)
    source: str = "<default mapping>"

    def classify(self, name):
        """(class or None, movable) for an object name."""
        for rule in self.rules:
            if rule.matches(name):
                movable = rule.movable if rule.movable is not None else rule.class_name is not None
                return rule.class_name, movable
        return None, False


def mapping_from_dict(data, source="<memory>"):
    def fail(where, message):
        raise WorldError(f"{source}: {where}: {message}")

    if not isinstance(data, dict):
        fail("top level", "must be a mapping")
    unknown = sorted(set(data) - {"classes", "rules", "spots", "world"})
    if unknown:
        fail(unknown[0], "unknown field (known: classes, rules, spots, world)")
    classes = data.get("classes", list(DEFAULT_CLASSES))
    if not isinstance(classes, list) or not classes or classes[0] != "background":
        fail("classes", "must be a list of names starting with 'background'")
    rules = []
    for i, entry in enumerate(data.get("rules") or []):
        where = f"rules[{i}]"
        if not isinstance(entry, dict) or "class" not in entry:
            fail(where, "needs 'class' (a class name or null) and 'contains' or 'regex'")
        extra = sorted(set(entry) - {"class", "contains", "regex", "movable"})
        if extra:
            fail(f"{where}.{extra[0]}", "unknown field (known: class, contains, regex, movable)")
        if "contains" not in entry and "regex" not in entry:
            fail(where, "needs 'contains' or 'regex'")
        class_name = entry["class"]
        if class_name is not None and (class_name not in classes or class_name == classes[0]):
            fail(f"{where}.class", f"'{class_name}' is not one of the classes {classes[1:]}")
        try:
            regex = re.compile(entry["regex"]) if "regex" in entry else None
        except re.error as error:
            fail(f"{where}.regex", f"not a regular expression: {error}")
        movable = entry.get("movable")
        if movable is not None and not isinstance(movable, bool):
            fail(f"{where}.movable", "must be true or false")
        rules.append(Rule(class_name, entry.get("contains"), regex, movable))
    spots = data.get("spots") or {}
    if not isinstance(spots, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in spots.items()):
        fail("spots", "must map spot names to object names")
    world = data.get("world") or {}
    if not isinstance(world, dict):
        fail("world", "must be a mapping")
    extra = sorted(set(world) - {"name", "frame_id", "bounds", "robot_start", "symmetric_classes"})
    if extra:
        fail(f"world.{extra[0]}", "unknown field (known: name, frame_id, bounds, robot_start, symmetric_classes)")
    start = world.get("robot_start")
    if start is not None and not (isinstance(start, str) and start) and \
            not (isinstance(start, dict) and "position" in start):
        fail("world.robot_start", "must name a spot of the scene (init-spot) or give {position: [x, y, z], yaw: ...}")
    return Mapping(list(classes), rules, dict(spots), dict(world), source)


def load_mapping(path):
    return mapping_from_dict(read_yaml_file(path, WorldError, mapping=False), str(path))
