import copy
import logging

import numpy as np
import pytest
import yaml

from semantic_map_navigation.world import WorldError, load_world, world_from_dict


@pytest.fixture
def room_dict(root):
    with open(f"{root}/worlds/room73b2.yaml") as stream:
        return yaml.safe_load(stream)


def write(tmp_path, data, name="world.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return str(path)


def fridge(data):
    return next(o for o in data["objects"] if o["class"] == "refrigerator")


def test_room_matches_jsk_2016_layout(room):
    fridge_pose = room.object_pose("room73b2-hitachi-fiesta-refrigerator")
    np.testing.assert_allclose(fridge_pose.position, [5.72, 1.48, 0.0], atol=1e-6)
    assert abs(abs(fridge_pose.yaw) - np.pi) < 1e-5
    np.testing.assert_allclose(room.object_pose("room73b2-karimoku-table").position, [3.1, 1.6, 0.0])
    np.testing.assert_allclose(room.object_pose("room73b2-hrp2-parts-drawer").position, [5.72, 2.45, 0.0])
    assert room.classes == ["background", "refrigerator", "table", "drawer", "door"]
    spot = room.spot_pose("fridge-front-spot")
    np.testing.assert_allclose(spot.position, [4.8, 1.48, 0.0], atol=1e-5)
    assert abs(spot.yaw) < 1e-5


def test_can_is_inside_the_fridge(room):
    can = room.object_pose("georgia-coffee-can").position
    fridge = room.object("room73b2-hitachi-fiesta-refrigerator")
    local = room.object_pose(fridge.name).inverse().transform_points(can[None])[0]
    assert np.all(local > fridge.box_min) and np.all(local < fridge.box_max)


def test_spot_moves_and_turns_with_its_object(room):
    world = room.copy()
    fridge_obj = world.object("room73b2-hitachi-fiesta-refrigerator")
    from semantic_map_navigation.geometry import Pose
    fridge_obj.pose = Pose.from_xyz_yaw(2.0, -1.0, 0.0, np.pi / 2)
    spot = world.spot_pose("fridge-front-spot")
    np.testing.assert_allclose(spot.position, [2.0, -1.0 + 0.92, 0.0], atol=1e-6)
    assert abs(spot.yaw - (-np.pi / 2)) < 1e-6


def test_save_and_load_round_trip(room, tmp_path):
    path = tmp_path / "copy.yaml"
    room.save(path)
    again = load_world(path)
    assert [o.name for o in again.objects] == [o.name for o in room.objects]
    for a, b in zip(room.objects, again.objects):
        np.testing.assert_allclose(a.pose.matrix(), b.pose.matrix(), atol=1e-5)
        assert [p.name for p in a.parts] == [p.name for p in b.parts]
    assert again.spot_pose("table-front-spot").position == pytest.approx(room.spot_pose("table-front-spot").position)


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.pop("classes"), "top level: missing field 'classes'"),
    (lambda d: d.update(colour="red"), "unknown field 'colour'"),
    (lambda d: fridge(d).pop("pose"), "object 'room73b2-hitachi-fiesta-refrigerator': missing field 'pose'"),
    (lambda d: fridge(d).update(weight=3), "object 'room73b2-hitachi-fiesta-refrigerator': unknown field 'weight'"),
    (lambda d: fridge(d)["box"].update(max=[0.362, -0.3, 1.45]),
     "object 'room73b2-hitachi-fiesta-refrigerator'.box: size along y is -0.03 m"),
    (lambda d: d["objects"].append(copy.deepcopy(fridge(d))),
     "object 'room73b2-hitachi-fiesta-refrigerator': duplicate object name"),
    (lambda d: fridge(d).update({"class": "sofa"}), "object 'room73b2-hitachi-fiesta-refrigerator'.class: unknown class 'sofa'"),
    (lambda d: d["spots"][0].update(object="no-such-fridge"), "spot 'fridge-front-spot'.object: no object named 'no-such-fridge'"),
    (lambda d: fridge(d)["pose"].update(position=[1, 2]), "object 'room73b2-hitachi-fiesta-refrigerator'.pose.position: must be 3"),
    (lambda d: d.update(format_version=9), "format_version: is 9"),
    (lambda d: d.update(classes=["refrigerator", "background"]), "the first class must be 'background'"),
    (lambda d: fridge(d)["parts"][0]["appearance"]["texture"].update(kind="marble"), "unknown texture 'marble'"),
    (lambda d: fridge(d).update(parent="room73b2-hitachi-fiesta-refrigerator"), "parents form a cycle"),
])
def test_bad_files_name_file_object_and_field(tmp_path, room_dict, mutate, message):
    mutate(room_dict)
    path = write(tmp_path, room_dict)
    with pytest.raises(WorldError) as error:
        load_world(path)
    assert message in str(error.value)
    assert str(error.value).startswith(path)


def test_unreadable_and_empty_files(tmp_path):
    with pytest.raises(WorldError, match="cannot read"):
        load_world(str(tmp_path / "missing.yaml"))
    (tmp_path / "empty.yaml").write_text("")
    with pytest.raises(WorldError, match="empty file"):
        load_world(str(tmp_path / "empty.yaml"))
    (tmp_path / "broken.yaml").write_text("objects: [\n")
    with pytest.raises(WorldError, match="not valid YAML"):
        load_world(str(tmp_path / "broken.yaml"))


def test_non_unit_quaternion_is_normalised_with_a_warning(room_dict, caplog):
    fridge(room_dict)["pose"] = {"position": [5.72, 1.48, 0.0], "orientation": [0.0, 0.0, 2.0, 0.0]}
    with caplog.at_level(logging.WARNING):
        world = world_from_dict(room_dict, source="mem.yaml")
    assert "normalised" in caplog.text and "mem.yaml" in caplog.text
    np.testing.assert_allclose(world.object("room73b2-hitachi-fiesta-refrigerator").pose.orientation, [0, 0, 1, 0])


def test_hinge_opens_door_outwards(room):
    world = room.copy()
    fridge_obj = world.object("room73b2-hitachi-fiesta-refrigerator")
    door = fridge_obj.part("door")
    closed_centre = fridge_obj.part_box_in_object(door)[0]
    door.hinge.angle = np.pi / 2
    open_centre = fridge_obj.part_box_in_object(door)[0]
    handle_centre = fridge_obj.part_box_in_object(fridge_obj.part("handle"))[0]
    # The door swings out in front of the fridge (+x in its frame) and takes the handle with it.
    assert open_centre[0] > closed_centre[0] + 0.2
    assert handle_centre[0] > 0.5
