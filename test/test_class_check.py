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


def wall_view(world, camera_xy, target, label_rows, label_cols):
    """The PR2 looking at `target` from `camera_xy` (base facing it), with a window of the wall's
    pixels (fractions of the image: rows, columns) labelled refrigerator."""
    profile = load_profile("pr2")
    camera = profile.camera.scaled(320, 240)
    target = np.asarray(target, float)
    yaw = float(np.arctan2(target[1] - camera_xy[1], target[0] - camera_xy[0]))
    base = Pose.from_xyz_yaw(camera_xy[0], camera_xy[1], 0.0, yaw)
    camera_pose = base.compose(profile.optical_in_base(*profile.look_at_angles(base.inverse().transform_points(target[None])[0])))
    frame = Renderer(world, camera).render(camera_pose, np.random.default_rng(0))
    window = np.zeros(frame.instances.shape, bool)
    rows = (np.array(label_rows) * frame.instances.shape[0]).astype(int)
    cols = (np.array(label_cols) * frame.instances.shape[1]).astype(int)
    window[rows[0]:rows[1], cols[0]:cols[1]] = True
    walls = [o.name for o in world.objects].index("walls")
    labels = np.where(window & (frame.instances == walls), world.class_id("refrigerator"), 0)
    localiser = Localiser(class_shapes(world), label_count=len(world.classes))
    return localiser.process(labels, depth_to_points(frame.depth, camera), camera_pose), labels


def test_a_wall_labelled_refrigerator_is_rejected_where_it_goes_on_above_the_fridges_top(room):
    # The east wall, free there, 2.5 m ahead: the view reaches well over 1.45 m.
    result, labels = wall_view(room, (3.6, -0.3), (6.1, -0.3, 1.0), (0.45, 0.75), (0.4, 0.6))
    assert (labels > 0).sum() > 300
    assert not result.detections
    assert [d.rejected for d in result.rejected] == ["continues_above"]


def test_a_wall_labelled_refrigerator_is_rejected_where_it_goes_on_sideways(room):
    # Tilted down, the space over 1.45 m is out of view; the wall goes on left and right.
    result, labels = wall_view(room, (4.0, -0.3), (6.1, -0.3, 0.2), (0.2, 0.5), (0.45, 0.55))
    assert (labels > 0).sum() > 100
    assert not result.detections
    assert [d.rejected for d in result.rejected] == ["continues_sideways"]


def test_a_fridge_whose_labels_cover_a_strip_of_its_face_passes(room):
    """Past the strip the face goes on, but a fridge's face ends within its width: the checks look
    farther out, where the camera sees beyond it."""
    profile = load_profile("pr2")
    camera = profile.camera.scaled(320, 240)
    centre = room.box_centre(FRIDGE)
    base = Pose.from_xyz_yaw(centre[0] - 2.5, centre[1], 0.0, 0.0)
    camera_pose = base.compose(profile.optical_in_base(*profile.look_at_angles(
        base.inverse().transform_points(np.array([[centre[0], centre[1], 1.0]]))[0])))
    frame = Renderer(room, camera).render(camera_pose, np.random.default_rng(0))
    mine = frame.instances == [o.name for o in room.objects].index(FRIDGE)
    columns = np.flatnonzero(mine.any(axis=0))
    strip = np.zeros_like(mine)
    third = len(columns) // 3
    strip[:, columns[third]:columns[2 * third]] = True
    labels = np.where(mine & strip, room.class_id("refrigerator"), 0)
    result = Localiser(class_shapes(room), label_count=len(room.classes)).process(
        labels, depth_to_points(frame.depth, camera), camera_pose)
    assert not result.rejected
    assert [d.label for d in result.detections] == [room.class_id("refrigerator")]
