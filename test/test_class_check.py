"""Detections that cannot be their class are dropped by the localiser and counted: the white cabinet
(0.9 m) labelled refrigerator is rejected; a fridge seen so close that the image cuts its top still
passes, and so does one whose lower part a table hides."""
import numpy as np

from semantic_map_navigation.camera_geometry import depth_to_points
from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.localisation.box_fit import Box
from semantic_map_navigation.localisation.class_check import shape_problem
from semantic_map_navigation.localisation.completion import class_shapes
from semantic_map_navigation.localisation.pipeline import Localiser
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.sim.render import Renderer

FRIDGE, CABINET = "room73b2-hitachi-fiesta-refrigerator", "white-cabinet"


def looking_at(world, name, distance, tilt_target=0.7):
    profile = load_profile("pr2")
    camera = profile.camera.scaled(320, 240)
    centre = world.box_centre(name)
    yaw = world.object_pose(name).yaw
    base = Pose.from_xyz_yaw(centre[0] + distance * np.cos(yaw), centre[1] + distance * np.sin(yaw), 0.0, yaw + np.pi)
    target = base.inverse().transform_points(np.array([[centre[0], centre[1], tilt_target]]))[0]
    return camera, base.compose(profile.optical_in_base(*profile.look_at_angles(target)))


def localise(world, name, distance, label_as, tilt_target=0.7):
    camera, camera_pose = looking_at(world, name, distance, tilt_target)
    frame = Renderer(world, camera).render(camera_pose, np.random.default_rng(0))
    index = [o.name for o in world.objects].index(name)
    labels = np.where(frame.instances == index, world.class_id(label_as), 0)
    localiser = Localiser(class_shapes(world), label_count=len(world.classes))
    return localiser.process(labels, depth_to_points(frame.depth, camera), camera_pose), labels


def test_the_white_cabinet_labelled_refrigerator_is_rejected_as_too_low(room):
    result, labels = localise(room, CABINET, 1.8, "refrigerator")
    assert (labels > 0).sum() > 500  # it is well in view
    assert not result.detections
    assert [d.rejected for d in result.rejected] == ["too_low"]


def test_a_fridge_cut_by_the_image_top_or_hidden_below_still_passes(room):
    close, labels = localise(room, FRIDGE, 0.9, "refrigerator", tilt_target=0.4)
    top_rows = np.flatnonzero(labels.any(axis=1))
    assert top_rows.min() == 0  # the view cuts the fridge's top
    assert [d.label for d in close.detections] == [room.class_id("refrigerator")] and not close.rejected
    shape = class_shapes(room)[room.class_id("refrigerator")]
    behind_table = Box(np.array([0.0, 0.0, 1.075]), 0.0, np.array([0.5, 0.6, 0.75]))  # a 0.7 m table hides the rest
    assert shape_problem(behind_table, shape, top_confirmed=True) is None


def test_each_reason_by_hand(room):
    shape = class_shapes(room)[room.class_id("refrigerator")]  # 0.64 x 0.54 x 1.45 m
    def box(bottom, top, length=0.6, width=0.5):
        return Box(np.array([0.0, 0.0, (bottom + top) / 2]), 0.0, np.array([length, width, top - bottom]))
    assert shape_problem(box(0.0, 1.45), shape, True) is None
    assert shape_problem(box(0.0, 0.9), shape, True) == "too_low"
    assert shape_problem(box(0.0, 0.9), shape, False) is None  # its top is not seen: it may be taller
    assert shape_problem(box(0.0, 0.9, length=0.1, width=0.1), shape, True) is None  # a sliver tells nothing
    assert shape_problem(box(0.0, 2.3), shape, True) == "too_tall"  # a wall
    assert shape_problem(box(1.2, 1.45), shape, True) == "floating"  # higher than a table in front hides
    assert shape_problem(box(0.9, 1.45), shape, True) is None
    assert shape_problem(box(0.0, 1.45, length=1.6), shape, True) == "too_wide"
