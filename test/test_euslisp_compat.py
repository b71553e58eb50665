"""EusLisp scenes: the Python reader, the irteusgl reader, the mapping, the writer and the CLI."""
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from semantic_map_navigation.euslisp_compat.interpreter import Interpreter
from semantic_map_navigation.euslisp_compat.mapping import load_mapping, mapping_from_dict
from semantic_map_navigation.euslisp_compat.scene_dump import (dump_with_irteusgl, dump_with_python,
                                                                irteusgl_available)
from semantic_map_navigation.euslisp_compat.sexpr import EusLispError, read_text
from semantic_map_navigation.euslisp_compat.to_world import dump_to_world
from semantic_map_navigation.euslisp_compat.writer import write_euslisp_scene
from semantic_map_navigation.world import WorldError, load_world

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "test" / "euslisp"
SCENE = FIXTURES / "mini-room-scene.l"
OBJECTS = [FIXTURES / "objects"]
needs_irteusgl = pytest.mark.skipif(not irteusgl_available(), reason="irteusgl (Debian jskeus) not installed")


def rotation_angle_deg(a, b):
    return np.degrees((Rotation.from_matrix(a[:3, :3]).inv() * Rotation.from_matrix(b[:3, :3])).magnitude())


def assert_dumps_agree(first, second):
    assert [o.name for o in first.objects] == [o.name for o in second.objects]
    assert [s.name for s in first.spots] == [s.name for s in second.spots]
    for a, b in zip(first.objects + first.spots, second.objects + second.spots):
        assert np.abs(a.transform[:3, 3] - b.transform[:3, 3]).max() < 1.0, a.name  # mm
        assert rotation_angle_deg(a.transform, b.transform) < 0.1, a.name
        assert a.properties == b.properties
    for a, b in zip(first.objects, second.objects):
        assert [p.name for p in a.parts] == [p.name for p in b.parts]
        for p, q in zip(a.parts, b.parts):
            assert np.abs(p.box_min - q.box_min).max() < 1.0 and np.abs(p.box_max - q.box_max).max() < 1.0, p.name


# ---------------------------------------------------------------------- syntax

def test_reader_reads_vectors_matrices_comments_and_positions():
    forms = read_text('; comment\n(a #f(1 2.5 -3e1)\n  #2f((1 0) (0 1)) "s\\"x" :Key #| block |# \'b)', "t.l")
    form = forms[0]
    assert form.position.line == 2 and form.position.column == 1
    np.testing.assert_allclose(form[1], [1.0, 2.5, -30.0])
    np.testing.assert_allclose(form[2], np.eye(2))
    assert form[3] == 's"x' and form[4] == ":key" and form[5] == ["quote", "b"]


@pytest.mark.parametrize("text, where, words", [
    ("(a (b c)\n", "t.l:1:1", "never closed"),
    ("(a b))", "t.l:1:6", "unbalanced ')'"),
    ("(a #\\xyz)", "t.l:1:4", "unknown character name"),
    ('(a "open)', "t.l:1:4", "unterminated string"),
])
def test_malformed_syntax_names_file_line_and_column(text, where, words):
    with pytest.raises(EusLispError, match=f"^{re.escape(where)}: .*{re.escape(words)}"):
        read_text(text, "t.l")


def test_backquote_and_characters_are_read_and_backquote_is_refused_where_evaluated(tmp_path):
    form = read_text("(f `(a ,b ,@c) #\\- #\\space)", "t.l")[0]
    assert form[1] == ["backquote", ["a", ["comma", "b"], ["comma-at", "c"]]] and form[2:] == [ord("-"), ord(" ")]
    path = tmp_path / "bq.l"
    path.write_text("(defun later () `(a ,b))\n(setq x `(a))\n")
    with pytest.raises(EusLispError, match=r"bq.l:2:9: unknown function 'backquote'"):
        Interpreter().load_file(path)


def test_unknown_function_is_reported_where_it_is_called(tmp_path):
    path = tmp_path / "bad.l"
    path.write_text("(setq a 1)\n(defun room () (let ((x 2))\n   (make-teapot 3)))\n(room)\n")
    with pytest.raises(EusLispError, match=r"bad.l:3:4: unknown function 'make-teapot'"):
        Interpreter().load_file(path)


def test_missing_object_file_names_the_file_and_the_search_path(tmp_path):
    path = tmp_path / "room-scene.l"
    path.write_text('(load "models/no-such-object.l")\n')
    with pytest.raises(EusLispError, match=r"room-scene.l:1:1: cannot find file 'models/no-such-object.l'"):
        Interpreter(search_path=[tmp_path / "elsewhere"]).load_file(path)


def test_scene_needs_its_objects_path():
    with pytest.raises(EusLispError, match="cannot find file 'mini-fridge-object'.*--objects-path"):
        dump_with_python(SCENE)


# ---------------------------------------------------------------------- evaluation

def evaluate(text):
    interp = Interpreter()
    result = None
    for form in read_text(text, "t.l"):
        result = interp.eval(form, interp.globals)
    return result


def test_coordinates_follow_euslisp_frame_rules():
    # :locate moves in the object's own axes by default; :world places it absolutely
    c = evaluate("(let ((c (make-coords :pos #f(100 0 0) :rpy (list pi/2 0 0)))) (send c :locate #f(10 0 0)) c)")
    np.testing.assert_allclose(c.world()[:3, 3], [100, 10, 0], atol=1e-9)
    c = evaluate("(let ((c (make-coords :pos #f(100 0 0) :rpy (list pi/2 0 0)))) (send c :locate #f(10 0 0) :world) c)")
    np.testing.assert_allclose(c.world()[:3, 3], [10, 0, 0], atol=1e-9)
    # an associated child keeps its world pose, then moves with its parent
    d = evaluate("(let ((p (make-cascoords :pos #f(100 0 0))) (d (make-cascoords :pos #f(100 50 0))))"
                 " (send p :assoc d) (send p :rotate pi/2 :z :world) d)")
    np.testing.assert_allclose(d.world()[:3, 3], [50, 0, 0], atol=1e-9)


def test_keyword_arguments_defaults_and_slots():
    value = evaluate("(defclass thing :super cascaded-coords :slots (size))"
                     "(defmethod thing (:init (&key ((:size s) 3) (extra 1)) (setq size (* s extra)) self)"
                     " (:size () size))"
                     "(send (instance thing :init :extra 5) :size)")
    assert value == 15
    with pytest.raises(EusLispError, match="unknown keyword :colour"):
        evaluate("(defun f (&key a) a) (f :colour 2)")


# ---------------------------------------------------------------------- the miniature scene

def test_python_reader_reads_the_miniature_scene():
    dump = dump_with_python(SCENE, objects_path=OBJECTS)
    names = [o.name for o in dump.objects]
    assert names == ["mini-hitachi-refrigerator", "mini-karimoku-table", "mini-trash-bin", "plain-shelf"]
    fridge = dump.objects[0]
    np.testing.assert_allclose(fridge.transform[:3, 3], [3620, 1060, 0], atol=1e-6)  # transform, then translate
    np.testing.assert_allclose(fridge.box_min, [-275, -270, 0], atol=1e-6)
    np.testing.assert_allclose(fridge.box_max, [362, 270, 1450], atol=1e-6)  # the nested handle sticks out
    np.testing.assert_allclose(fridge.parts[0].color, [0.9, 0.9, 0.92])
    table = dump.objects[1]
    assert np.degrees(np.arctan2(table.transform[1, 0], table.transform[0, 0])) == pytest.approx(30.0)
    legs = table.parts[1:]
    assert len(legs) == 4  # legs turned 45 deg: their boxes grow to 50 * sqrt(2)
    assert legs[0].box_max[0] - legs[0].box_min[0] == pytest.approx(50 * np.sqrt(2))
    assert [s.name for s in dump.spots] == ["fridge-front-spot", "table-front-spot", "bin-spot"]


@needs_irteusgl
def test_both_readers_agree_on_the_miniature_scene():
    assert_dumps_agree(dump_with_python(SCENE, objects_path=OBJECTS), dump_with_irteusgl(SCENE, objects_path=OBJECTS))


@needs_irteusgl
def test_irteusgl_reader_reports_a_missing_object_file():
    with pytest.raises(EusLispError, match="irteusgl could not build the scene.*not found"):
        dump_with_irteusgl(SCENE)  # no objects path


def test_mapping_classifies_and_attaches_spots():
    mapping = load_mapping(FIXTURES / "mini-mapping.yaml")
    world = dump_to_world(dump_with_python(SCENE, objects_path=OBJECTS), mapping)
    assert {o.name: o.class_name for o in world.objects} == {
        "mini-hitachi-refrigerator": "refrigerator", "mini-karimoku-table": "table",
        "mini-trash-bin": None, "plain-shelf": None}
    assert world.object("mini-karimoku-table").movable and not world.object("plain-shelf").movable
    fridge_pose = world.object_pose("mini-hitachi-refrigerator")
    np.testing.assert_allclose(fridge_pose.position, [3.62, 1.06, 0.0], atol=1e-9)
    assert abs(abs(fridge_pose.yaw) - np.pi) < 1e-6  # world files keep 6 decimals
    spot = world.spot("fridge-front-spot")  # no owner given: the nearest object
    assert spot.object_name == "mini-hitachi-refrigerator"
    np.testing.assert_allclose(spot.pose.position, [0.92, 0.0, 0.0], atol=1e-9)
    assert world.spot("bin-spot").object_name == "mini-trash-bin"  # from the mapping's spots
    np.testing.assert_allclose(world.spot_pose("table-front-spot").position, [0.677, 1.125, 0.0], atol=1e-6)
    np.testing.assert_allclose(world.robot_start.position, [0.5, 0.5, 0.0])


@pytest.mark.parametrize("data, words", [
    ({"rules": [{"contains": "x", "class": "sofa"}]}, r"rules\[0\].class: 'sofa' is not one of"),
    ({"rules": [{"class": "table"}]}, r"rules\[0\]: needs 'contains' or 'regex'"),
    ({"rules": [{"regex": "(", "class": "table"}]}, r"rules\[0\].regex: not a regular expression"),
    ({"colours": []}, "colours: unknown field"),
])
def test_bad_mapping_names_the_field(data, words):
    with pytest.raises(WorldError, match=f"map.yaml: {words}"):
        mapping_from_dict(data, "map.yaml")


# ---------------------------------------------------------------------- writer

def assert_worlds_equal(original, read_back):
    assert [o.name for o in original.objects] == [o.name for o in read_back.objects]
    for obj in original.objects:
        other = read_back.object(obj.name)
        assert (other.class_name, other.movable, other.parent) == (obj.class_name, obj.movable, obj.parent)
        a, b = original.object_pose(obj.name), read_back.object_pose(obj.name)
        assert np.abs(a.position - b.position).max() < 1e-3
        assert rotation_angle_deg(a.matrix(), b.matrix()) < 0.1
        np.testing.assert_allclose(other.box_min, obj.box_min, atol=1e-3)
        np.testing.assert_allclose(other.box_max, obj.box_max, atol=1e-3)
        assert [p.name for p in other.parts] == [p.name for p in obj.parts]
    assert [(s.name, s.object_name) for s in original.spots] == [(s.name, s.object_name) for s in read_back.spots]
    for spot in original.spots:
        assert np.abs(original.spot_pose(spot.name).position - read_back.spot_pose(spot.name).position).max() < 1e-3
    assert read_back.classes == original.classes
    np.testing.assert_allclose(read_back.bounds_min, original.bounds_min)
    np.testing.assert_allclose(read_back.robot_start.position, original.robot_start.position)


@pytest.mark.parametrize("backend", ["python", pytest.param("irteusgl", marks=needs_irteusgl)])
def test_written_scene_reads_back_as_the_same_world(tmp_path, backend):
    original = load_world(ROOT / "worlds" / "room73b2_rearranged.yaml")
    path = tmp_path / "room73b2-rearranged-scene.l"
    function = write_euslisp_scene(original, path)
    dump = (dump_with_python if backend == "python" else dump_with_irteusgl)(path, function)
    assert_worlds_equal(original, dump_to_world(dump, mapping_from_dict({})))


# ---------------------------------------------------------------------- command line

def run_script(name, *args):
    return subprocess.run([sys.executable, str(ROOT / "scripts" / name), *map(str, args)],
                          capture_output=True, text=True, env=dict(os.environ), check=False)


def test_command_line_converts_the_miniature_scene(tmp_path):
    out = tmp_path / "mini.yaml"
    result = run_script("eus_scene_to_world", SCENE, "--objects-path", OBJECTS[0], "--mapping",
                        FIXTURES / "mini-mapping.yaml", "--backend", "python", "-o", out)
    assert result.returncode == 0, result.stderr
    assert "4 objects (2 in a class), 3 spots" in result.stdout
    assert load_world(out).object("mini-karimoku-table").class_name == "table"


def test_command_line_reports_bad_input(tmp_path):
    bad = tmp_path / "broken-scene.l"
    bad.write_text("(defun broken () (list 1 2)\n")
    result = run_script("eus_scene_to_world", bad, "--backend", "python", "-o", tmp_path / "x.yaml")
    assert result.returncode == 1
    assert "broken-scene.l:1:1: unbalanced '('" in result.stderr, result.stderr
    assert not (tmp_path / "x.yaml").exists()
