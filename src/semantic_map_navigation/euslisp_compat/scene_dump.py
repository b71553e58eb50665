"""What a reader gets out of a EusLisp scene: objects with world transforms and per-body boxes, and
spots.  Both back-ends (Python and irteusgl) produce this, in millimetres as EusLisp has it."""
import os
import re
import shlex
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from ..package_paths import data_path
from . import coords as geo
from .interpreter import Interpreter, truthy
from .sexpr import EusLispError, NIL, symbol

DUMP_SCRIPT = data_path("euslisp_compat", "dump_scene.l")
PROPERTY_KEYS = (":semantic-class", ":spot-object", ":smn-parent", ":smn-movable", ":smn-name")
SCENE_PROPERTY_KEYS = (":smn-world",)


@dataclass
class DumpedPart:
    name: str
    box_min: np.ndarray  # mm, in the object's frame
    box_max: np.ndarray
    color: Optional[np.ndarray] = None


@dataclass
class DumpedObject:
    name: str
    transform: np.ndarray  # 4x4, mm, world from object
    parts: List[DumpedPart]
    properties: Dict[str, str] = field(default_factory=dict)

    @property
    def box_min(self):
        return np.min([p.box_min for p in self.parts], axis=0)

    @property
    def box_max(self):
        return np.max([p.box_max for p in self.parts], axis=0)


@dataclass
class DumpedSpot:
    name: str
    transform: np.ndarray
    properties: Dict[str, str] = field(default_factory=dict)


@dataclass
class SceneDump:
    source: str
    objects: List[DumpedObject]
    spots: List[DumpedSpot]
    scene_properties: Dict[str, str] = field(default_factory=dict)
    warnings: List[str] = field(default_factory=list)  # what the reader worked around, a line each


def default_scene_function(scene_file):
    """JSK's convention: room73b2-scene.l defines (room73b2)."""
    stem = Path(scene_file).stem
    return stem[: -len("-scene")] if stem.endswith("-scene") else stem


def scene_search_path(scene_file, objects_path=()):
    """Where both readers look for the files a scene loads, in this order: the scene's own folder,
    its parent (JSK's scenes live in models/ and load "models/...-object.l"), then each
    --objects-path directory.  A name is tried relative to each, as given and with `.l`."""
    folder = Path(scene_file).resolve().parent
    return list(dict.fromkeys([str(folder), str(folder.parent)] + [str(Path(p).resolve()) for p in objects_path]))


def irteusgl_available():
    return shutil.which("irteusgl") is not None


# ---------------------------------------------------------------------- Python back-end

def dump_with_python(scene_file, scene_function=None, objects_path=()):
    scene_function = scene_function or default_scene_function(scene_file)
    interp = Interpreter(search_path=scene_search_path(scene_file, objects_path))
    interp.load_file(scene_file)
    function = interp.functions.get(symbol(scene_function))
    if function is None:
        raise EusLispError(f"{scene_file}: defines no function '{scene_function}' to build the scene "
                           "(name it with --scene-function)")
    scene = interp.apply(function, [], _Where(scene_file))
    if not isinstance(scene, geo.SceneModel):
        raise EusLispError(f"{scene_file}: ({scene_function}) returned {type(scene).__name__}, not a scene-model")
    objects, spots = [], []
    for item in scene.objects:
        properties = {key.lstrip(":"): str(value) for key, value in item.properties.items()
                      if key in PROPERTY_KEYS and truthy(value)}
        if type(item) is geo.Coords:
            spots.append(DumpedSpot(_name(item), item.world().copy(), properties))
            continue
        frame_inverse = np.linalg.inv(item.world())
        parts = []
        for index, body in enumerate(item.bodies()):
            local = body.world_vertices() @ frame_inverse[:3, :3].T + frame_inverse[:3, 3]
            parts.append(DumpedPart(_name(body, f"body-{index}"), local.min(axis=0), local.max(axis=0),
                                    None if body.color is None else body.color.copy()))
        objects.append(DumpedObject(_name(item), item.world().copy(), parts, properties))
    scene_properties = {key.lstrip(":"): str(value) for key, value in scene.properties.items()
                        if key in SCENE_PROPERTY_KEYS and truthy(value)}
    return SceneDump(str(scene_file), objects, spots, scene_properties, list(interp.warnings))


def _name(item, default="nil"):
    return default if item.name is None or item.name == NIL else str(item.name)


class _Where:
    def __init__(self, source):
        self.position = f"{source}: calling the scene function"


# ---------------------------------------------------------------------- irteusgl back-end

def dump_with_irteusgl(scene_file, scene_function=None, objects_path=(), timeout=120.0):
    if not irteusgl_available():
        raise EusLispError("irteusgl is not installed (Debian package jskeus); use the Python back-end")
    scene_function = scene_function or default_scene_function(scene_file)
    env = dict(os.environ, SMN_SCENE_FILE=str(Path(scene_file).resolve()), SMN_SCENE_FUNCTION=scene_function,
               SMN_OBJECTS_PATH=":".join(scene_search_path(scene_file, objects_path)))
    try:
        # stdin is closed so that an error drops irteusgl's REPL at once instead of waiting for input
        # run in the scene's folder: EusLisp's load tries the working directory before *load-path*
        result = subprocess.run(["irteusgl", str(DUMP_SCRIPT)], env=env, stdin=subprocess.DEVNULL,
                                cwd=str(Path(scene_file).resolve().parent),
                                capture_output=True, text=True, timeout=timeout, check=False)
    except subprocess.TimeoutExpired as error:
        raise EusLispError(f"{scene_file}: irteusgl did not finish within {timeout:.0f} s") from error
    output = result.stdout
    if "SMN-DUMP-END" not in output:
        errors = re.findall(r"ERROR th=\d+\s*(.*?)(?:Call Stack|$)", result.stderr + output, flags=re.M)
        detail = errors[0].strip()[:400] if errors else (result.stderr.strip()[-400:] or "no output")
        raise EusLispError(f"{scene_file}: irteusgl could not build the scene: {detail}")
    body = output.split("SMN-DUMP-BEGIN", 1)[1].split("SMN-DUMP-END", 1)[0]
    return parse_dump(body, str(scene_file))


def _transform(numbers):
    matrix = np.eye(4)
    values = np.array(numbers, dtype=float).reshape(3, 4)
    matrix[:3, :3] = values[:, :3] * 1e-9
    matrix[:3, 3] = values[:, 3] * 1e-3
    return matrix


def parse_dump(text, source):
    objects, spots, last, scene_properties = [], [], None, {}
    for line_number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        fields = shlex.split(line)
        kind, name, numbers = fields[0], fields[1], fields[2:]
        try:
            if kind == "object":
                last = DumpedObject(name, _transform(numbers), [])
                objects.append(last)
            elif kind == "spot":
                last = DumpedSpot(name, _transform(numbers))
                spots.append(last)
            elif kind == "part":
                values = np.array(numbers, dtype=float)
                color = values[6:9] * 1e-9 if len(values) >= 9 else None
                last.parts.append(DumpedPart(name, values[:3] * 1e-3, values[3:6] * 1e-3, color))
            elif kind == "scene-property":
                scene_properties[name] = numbers[0]
            elif kind == "property":
                last.properties[name] = numbers[0]
            else:
                raise ValueError(f"unknown record '{kind}'")
        except (ValueError, IndexError, AttributeError) as error:
            raise EusLispError(f"{source}: irteusgl dump line {line_number} unreadable ({error}): {line}") from error
    return SceneDump(source, objects, spots, scene_properties)


def dump_scene(scene_file, scene_function=None, objects_path=(), backend="auto"):
    """`backend`: 'irteusgl', 'python' or 'auto' (irteusgl when installed)."""
    if backend not in ("auto", "irteusgl", "python"):
        raise ValueError(f"unknown back-end '{backend}' (auto, irteusgl or python)")
    if backend == "irteusgl" or (backend == "auto" and irteusgl_available()):
        return dump_with_irteusgl(scene_file, scene_function, objects_path)
    return dump_with_python(scene_file, scene_function, objects_path)
