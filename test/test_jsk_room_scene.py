"""A scene in the form of EusLisp's models/room73b2-scene.l, read as it is (fixture test/euslisp/jsk-room,
written with the constructs JSK's object files use): one search-path rule for both readers, repeated
names, colour names, holes, textures, transparency, faces of one vertex, empty colours, spots and
the robot start from the mapping; the converted world runs in the simulator."""
import subprocess
from pathlib import Path

import numpy as np
import pytest

from semantic_map_navigation.euslisp_compat.colours import named_colour
from semantic_map_navigation.euslisp_compat.mapping import load_mapping, mapping_from_dict
from semantic_map_navigation.euslisp_compat.scene_dump import dump_with_irteusgl, dump_with_python, scene_search_path
from semantic_map_navigation.euslisp_compat.to_world import dump_to_world
from semantic_map_navigation.euslisp_compat.writer import write_euslisp_scene
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.sim.simulator import SimConfig, Simulator
from semantic_map_navigation.world import WorldError
from test_euslisp_compat import assert_dumps_agree, needs_irteusgl
from test_navigation import run_to_goal

ROOM = Path(__file__).resolve().parent / "euslisp" / "jsk-room"
SCENE, MAPPING = ROOM / "models" / "jsk-room-scene.l", ROOM / "jsk-room-mapping.yaml"


@pytest.fixture(scope="module")
def python_dump():
    return dump_with_python(SCENE)  # no --objects-path: "models/..." loads resolve from the parent of models/


@pytest.fixture(scope="module")
def world(python_dump):
    return dump_to_world(python_dump, load_mapping(MAPPING))


def test_the_search_path_is_the_scenes_folder_its_parent_then_the_given_ones(tmp_path):
    assert scene_search_path(SCENE, [tmp_path]) == [str(ROOM / "models"), str(ROOM), str(tmp_path)]


@needs_irteusgl
def test_both_readers_agree_on_every_object_part_and_spot(python_dump):
    irteusgl_dump = dump_with_irteusgl(SCENE)
    assert_dumps_agree(python_dump, irteusgl_dump)
    for a, b in zip(python_dump.objects, irteusgl_dump.objects):  # colours too, named ones included
        for p, q in zip(a.parts, b.parts):
            assert (p.color is None) == (q.color is None) and (p.color is None or np.allclose(p.color, q.color, atol=1e-6))
    mapping = load_mapping(MAPPING)
    assert dump_to_world(irteusgl_dump, mapping).to_dict() == dump_to_world(python_dump, mapping).to_dict()


def test_repeated_names_become_unique_in_load_order_and_the_writer_restores_them(world, tmp_path):
    shelves = [obj for obj in world.objects if obj.eus_name == "jsk-room-shelf"]
    assert [obj.name for obj in shelves] == ["jsk-room-shelf-1", "jsk-room-shelf-2"]
    assert shelves[0].pose.position[0] < shelves[1].pose.position[0]  # scene order
    assert world.object("jsk-room-fridge").eus_name is None  # a unique name stays as it was
    path = tmp_path / "written-scene.l"
    function = write_euslisp_scene(world, path)
    assert path.read_text().count(':name "jsk-room-shelf"') == 2
    again = dump_to_world(dump_with_python(path, function), load_mapping(MAPPING))
    assert [o.name for o in again.objects] == [o.name for o in world.objects]
    assert again.object("jsk-room-shelf-2").eus_name == "jsk-room-shelf"


def test_colour_names_empty_colours_textures_transparency_and_holes(python_dump, world):
    parts = {(o.name, p.name): p for o in python_dump.objects for p in o.parts}
    np.testing.assert_allclose(parts[("jsk-room-fridge", "body-0")].color, [255 / 256, 255 / 256, 240 / 256])  # ivory1
    np.testing.assert_allclose(parts[("jsk-room-shelf", "body-1")].color, [0.5, 0.5, 0.5])  # (list): the default
    np.testing.assert_allclose(parts[("jsk-room-floor", "body-0")].color, [0.0, 0.0, 0.0])  # textured, black
    np.testing.assert_allclose(parts[("jsk-room-table", "body-0")].color, named_colour(":burlywood"))  # transparent
    door = world.object("jsk-room-fridge").part("body-5")  # its front face has a hole: the outline sets the box
    np.testing.assert_allclose(door.box_max - door.box_min, [0.035, 0.64, 1.42], atol=1e-9)


def test_faces_of_one_vertex_are_skipped_with_a_line_naming_file_and_line(python_dump):
    lines = [w for w in python_dump.warnings if "no polygon" in w]
    assert len(lines) == 2 and all("jsk-room-cart-object.l:2" in w for w in lines)
    cart = next(o for o in python_dump.objects if o.name == "jsk-room-cart")
    np.testing.assert_allclose(cart.parts[0].box_max - cart.parts[0].box_min, [600, 400, 800])  # mm


def test_spots_belong_to_the_mapped_objects_and_the_rest_stay_on_the_floor(world, python_dump):
    assert world.spot("fridge-front-spot").object_name == "jsk-room-fridge"
    assert world.spot("table-front-spot").object_name == "jsk-room-table"
    assert world.spot("/eng2/7f/jsk-room-corner").object_name == "jsk-room-floor"
    assert any("'/eng2/7f/jsk-room-corner' has no owner" in w and "stays on the floor" in w
               for w in python_dump.warnings)
    np.testing.assert_allclose(world.robot_start.position, [0.5, 0.0, 0.0], atol=1e-9)  # init-spot
    bad = mapping_from_dict({"spots": {"fridge-front-spot": "jsk-room-shelf"}}, "m.yaml")
    with pytest.raises(WorldError, match="'jsk-room-shelf' names 2 objects of the scene; name one of "
                                         "jsk-room-shelf-1, jsk-room-shelf-2"):
        dump_to_world(python_dump, bad)
    with pytest.raises(WorldError, match="world.robot_start: the scene has no spot 'start-spot'"):
        dump_to_world(python_dump, mapping_from_dict({"world": {"robot_start": "start-spot"}}, "m.yaml"))


def test_the_converted_room_renders_and_the_pr2_reaches_the_fridge_front_spot(world):
    sim = Simulator(world, load_profile("pr2"), SimConfig(width=80, height=60))
    np.testing.assert_allclose(sim.true_pose[:2], [0.5, 0.0], atol=1e-6)
    spot = world.spot_pose("fridge-front-spot")
    goal = run_to_goal(sim, [spot.position[0], spot.position[1], spot.yaw])
    assert goal.status == "succeeded", goal.text
    assert np.hypot(*(sim.true_pose[:2] - spot.position[:2])) < 0.15
    labels = sim.render_frame().frame.labels
    assert (labels == world.classes.index("refrigerator")).mean() > 0.3  # it faces the fridge


def test_the_command_converts_the_scene_as_it_is(tmp_path):
    out = tmp_path / "room.yaml"
    result = subprocess.run(["rosrun", "semantic_map_navigation", "eus_scene_to_world", str(SCENE), "--mapping",
                             str(MAPPING), "--backend", "python", "-o", str(out)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert "6 objects (2 in a class), 5 spots" in result.stdout
    assert "warning:" in result.stderr and "jsk-room-cart-object.l:27:10: a face of 1 vertex" in result.stderr


def test_the_room73b2_mapping_attaches_jsks_spots_and_starts_at_init_spot():
    mapping = load_mapping(Path(__file__).resolve().parents[1] / "euslisp_compat" / "room73b2-mapping.yaml")
    assert mapping.world["robot_start"] == "init-spot"
    assert mapping.spots["fridge-front-spot"] == "room73b2-hitachi-fiesta-refrigerator"
    assert mapping.classify("room73b2-karimoku-1200-desk") == ("table", True)
    assert mapping.classify("room73b2-door-left") == ("door", False)
