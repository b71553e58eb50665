"""An annotated world as a EusLisp scene file of named boxes and spots that irteusgl loads.

Each object becomes a cascaded-link of make-cube bodies (one per part, in the part's current pose)
placed with :newcoords, under the name the EusLisp scene it came from gave it; its class, parent,
movability and world name ride along as properties (:semantic-class, :smn-parent, :smn-movable,
:smn-name), spots carry :spot-object, and the scene carries the
world's classes, bounds and robot start as JSON in :smn-world, so reading the file back gives the
same world.  Lengths are millimetres, as EusLisp files have them.
"""
import json
import re

import numpy as np

from ..atomic_file import atomic_open
from .to_world import NO_CLASS

_PRELUDE = """\
(defclass smn-box-object :super cascaded-link :slots ())
(defmethod smn-box-object
  (:init
   (&rest args &key (name "box") (boxes nil) &allow-other-keys)
   ;; boxes: a list of (part-name size centre yaw colour), lengths in mm, yaw in rad about the part centre
   (let (bodies link)
     (send-super :init :name name)
     (dolist (spec boxes)
       (let ((body (make-cube (elt (elt spec 1) 0) (elt (elt spec 1) 1) (elt (elt spec 1) 2))))
         (send body :name (elt spec 0))
         (send body :rotate (elt spec 3) :z)
         (send body :locate (elt spec 2) :world)
         (send body :set-color (elt spec 4))
         (when bodies (send (car bodies) :assoc body))
         (setq bodies (append bodies (list body)))))
     (setq link (instance bodyset-link :init (make-cascoords) :bodies bodies :name :smn-body))
     (send self :assoc link)
     (setq links (list link))
     (send self :init-ending)
     self)))
"""


def lisp_function_name(world_name):
    name = re.sub(r"[^a-z0-9-]+", "-", world_name.lower()).strip("-") or "scene"
    return name if not name[0].isdigit() else f"scene-{name}"


def _string(text):
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _number(value):
    text = f"{float(value):.6f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _vector(values):
    return "(float-vector " + " ".join(_number(v) for v in values) + ")"


def _matrix(rotation):
    return "#2f(" + " ".join("(" + " ".join(_number(v) for v in row) + ")" for row in rotation) + ")"


def _coords(pose):
    return f"(make-coords :pos {_vector(pose.position * 1000.0)} :rot {_matrix(pose.rotation.as_matrix())})"


def _object_form(world, obj):
    boxes = []
    for part in obj.parts:
        centre, rotation, extents = obj.part_box_in_object(part)
        yaw = float(np.arctan2(rotation[1, 0], rotation[0, 0]))
        boxes.append(f"(list {_string(part.name)} {_vector(extents * 1000.0)} {_vector(centre * 1000.0)} "
                     f"{_number(yaw)} {_vector(part.color)})")
    lines = [f"(let ((obj (instance smn-box-object :init :name {_string(obj.eus_name or obj.name)}",
             "                :boxes (list " + "\n                             ".join(boxes) + "))))",
             f"  (send obj :newcoords {_coords(world.object_pose(obj.name))})",
             f"  (send obj :put :semantic-class {_string(obj.class_name or NO_CLASS)})",
             f"  (send obj :put :smn-movable {_string('true' if obj.movable else 'false')})"]
    if obj.parent is not None:
        lines.append(f"  (send obj :put :smn-parent {_string(obj.parent)})")
    if obj.eus_name is not None:  # EusLisp's own (repeated) name is restored; the world's rides along
        lines.append(f"  (send obj :put :smn-name {_string(obj.name)})")
    lines.append("  obj)")
    return "\n".join("    " + line for line in lines)


def _spot_form(world, spot):
    pose = world.spot_pose(spot.name)
    return (f"    (let ((spot (make-cascoords :name {_string(spot.name)} :pos {_vector(pose.position * 1000.0)}"
            f" :rot {_matrix(pose.rotation.as_matrix())})))\n"
            f"      (send spot :put :spot-object {_string(spot.object_name)})\n      spot)")


def world_to_euslisp(world, function_name=None):
    """EusLisp text defining (FUNCTION) that returns the world as a scene-model."""
    function_name = function_name or lisp_function_name(world.name)
    settings = {"name": world.name, "frame_id": world.frame_id, "classes": list(world.classes),
                "symmetric_classes": list(world.symmetric_classes),
                "bounds": {"min": [float(v) for v in world.bounds_min], "max": [float(v) for v in world.bounds_max]},
                "robot_start": {"position": [float(v) for v in world.robot_start.position],
                                "orientation": [float(v) for v in world.robot_start.orientation]}}
    forms = [_object_form(world, obj) for obj in world.objects] + [_spot_form(world, s) for s in world.spots]
    return (f";; {world.name}: an annotated world as a EusLisp scene (lengths in mm).\n"
            f";; Written by semantic_map_navigation's world_to_eus_scene; build it with ({function_name}).\n"
            + _PRELUDE +
            f"\n(defun {function_name} ()\n"
            f"  (let ((scene (instance scene-model :init :name {_string(world.name)} :objects\n"
            "   (list\n" + "\n".join(forms) + "))))\n"
            f"    (send scene :put :smn-world {_string(json.dumps(settings))})\n"
            "    scene))\n")


def write_euslisp_scene(world, path, function_name=None):
    text = world_to_euslisp(world, function_name)
    with atomic_open(path) as stream:
        stream.write(text)
    return function_name or lisp_function_name(world.name)
