"""Registering an object's known shape to rendered, noisy depth views: within 2 cm and 2 deg of the
truth from estimates several centimetres and degrees off, near-square objects seen from a side
and found turned by 90 degrees included; a clear failure, never a wrong pose, when it is not there."""
import numpy as np
import pytest

from semantic_map_navigation.camera_geometry import depth_to_points
from semantic_map_navigation.geometry import Pose, turned_about, wrap_angle
from semantic_map_navigation.localisation.box_registration import (RegistrationOptions, facing_evidence, register_box,
                                                                  seen_through, shape_boxes, shape_centre, top_at_class_height)
from semantic_map_navigation.rearrange import RearrangeOptions, rearrange
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.sim.render import Renderer

FRIDGE, TABLE = "room73b2-hitachi-fiesta-refrigerator", "room73b2-karimoku-table"


def view(world, robot, object_name, bearing, distance, rng, look_height=0.7):
    """Noisy depth points (map frame) seen by `robot`'s camera from `distance` m off the object's box
    centre, at `bearing` (rad, in the object's frame: 0 is straight in front), looking at its
    centre `look_height` m above the floor; and the camera's position (x, y, z)."""
    profile = load_profile(robot)
    camera = profile.camera.scaled(320, 240)
    centre = world.box_centre(object_name)
    direction = world.object_pose(object_name).yaw + bearing
    x, y = centre[0] + distance * np.cos(direction), centre[1] + distance * np.sin(direction)
    base = Pose.from_xyz_yaw(x, y, 0.0, direction + np.pi)
    target = base.inverse().transform_points(np.array([[centre[0], centre[1], look_height]]))[0]
    camera_pose = base.compose(profile.optical_in_base(*profile.look_at_angles(target)))
    frame = Renderer(world, camera).render(camera_pose, rng)
    return camera_pose.transform_points(depth_to_points(frame.depth, camera).reshape(-1, 3)), tuple(camera_pose.position)


def off(pose, dx, dy, dyaw_deg):
    return Pose.from_xyz_yaw(pose.position[0] + dx, pose.position[1] + dy, 0.0, pose.yaw + np.radians(dyaw_deg))


def errors(result, truth, symmetric=False):
    distance = float(np.linalg.norm(result.pose.position[:2] - truth.position[:2]))
    yaw = abs(np.degrees(wrap_angle(result.pose.yaw - truth.yaw)))
    return distance, (min(yaw, 180.0 - yaw) if symmetric else yaw)


# the views the tests take: (object, robot, bearing in deg, distance in m)
VIEWS = [(FRIDGE, robot, bearing, 1.6) for robot in ("pr2", "hrp2") for bearing in (0.0, 35.0, -30.0)] + \
    [(FRIDGE, "pr2", 50.0, 1.7), (TABLE, "pr2", 10.0, 1.6)]


def sees(world, name, robot, bearing, distance):
    """Whether that view shows the object (nothing stands between it and the camera)."""
    points, _ = view(world, robot, name, np.radians(bearing), distance, np.random.default_rng(0))
    obj = world.object(name)
    local = world.object_pose(name).inverse().transform_points(points[np.all(np.isfinite(points), axis=1)])
    inside = np.all((local >= obj.box_min - 0.03) & (local <= obj.box_max + 0.03), axis=1)
    return int(inside.sum()) >= 500


@pytest.fixture(scope="module")
def worlds(room):
    """The annotated room and the first two rearrangements from seed 2001 on in which every view
    the tests take shows its object (in some layouts furniture stands in the line of sight)."""
    chosen = []
    for seed in range(2001, 2041):
        world = rearrange(room, seed, RearrangeOptions())
        if all(sees(world, *v) for v in VIEWS):
            chosen.append(world)
        if len(chosen) == 2:
            return [room] + chosen
    raise AssertionError("fewer than two rearrangements with every view clear among seeds 2001-2040")


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
@pytest.mark.parametrize("bearing_deg", [0.0, 35.0, -30.0])
def test_the_fridge_is_found_within_2_cm_and_2_deg(worlds, robot, bearing_deg):
    rng = np.random.default_rng(int(abs(bearing_deg)) + 7)
    for world in worlds:
        truth = world.object_pose(FRIDGE)
        points, viewpoint = view(world, robot, FRIDGE, np.radians(bearing_deg), 1.6, rng)
        for dx, dy, dyaw in ((0.1, -0.08, 8.0), (-0.12, 0.06, -10.0)):
            result = register_box(points, world.object(FRIDGE), off(truth, dx, dy, dyaw), viewpoint)
            assert result.pose is not None, result.reason
            distance, yaw = errors(result, truth)
            assert distance <= 0.02 and yaw <= 2.0, (world.name, robot, bearing_deg, dx, dy, dyaw, distance, yaw)


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
def test_a_wall_beside_the_fridge_does_not_pull_it(room, robot):
    """Regression (tuning layout 1086): the fridge stood 17 cm from a side wall.  Matched with the
    fridge's hidden side (and the edge of its front), the wall pulled every registration against
    it, 13 to 23 cm off, from the stand-off and from the spot alike, and the door never opened."""
    rng = np.random.default_rng(4)
    world = room.copy()
    for gap in (0.17, 0.2, 0.23):  # the room's wall is at y = -1.6; the fridge is 0.54 m wide
        world.object(FRIDGE).pose = Pose.from_xyz_yaw(0.43, -1.6 + 0.27 + gap, 0.0, np.radians(0.7))
        truth = world.object_pose(FRIDGE)
        for distance_off in (1.0, 1.6):
            points, viewpoint = view(world, robot, FRIDGE, 0.0, distance_off, rng)
            for dx, dy, dyaw in ((0.0, 0.0, 2.0), (0.0, -0.1, 2.0), (0.03, 0.05, -3.0)):
                result = register_box(points, world.object(FRIDGE), off(truth, dx, dy, dyaw), viewpoint)
                assert result.pose is not None, result.reason
                distance, yaw = errors(result, truth)
                assert distance <= 0.02 and yaw <= 2.0, (gap, distance_off, dx, dy, dyaw, distance, yaw)


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
def test_a_neighbour_flush_with_the_fridges_side_does_not_drag_it(room, robot):
    """Regression (tuning layout 1075): a bookshelf stands behind the fridge, its corner flush with
    the fridge's side and beyond the fridge's back.  Seen from that side, its points pulled the
    shape along the face: from the true pose to no match at all, from a few cm off to a face 90 deg
    off."""
    world = rearrange(room, 1075, RearrangeOptions())
    truth = world.object_pose(FRIDGE)
    for bearing_deg in (-92.0, -105.0):
        points, viewpoint = view(world, robot, FRIDGE, np.radians(bearing_deg), 1.4, np.random.default_rng(5))
        for dx, dy, dyaw in ((0.0, 0.0, 0.0), (0.05, -0.04, 3.0), (-0.06, 0.03, -4.0)):
            result = register_box(points, world.object(FRIDGE), off(truth, dx, dy, dyaw), viewpoint)
            assert result.pose is not None, (bearing_deg, dx, dy, dyaw, result.reason)
            distance, yaw = errors(result, truth)
            assert distance <= 0.02 and yaw <= 2.0, (bearing_deg, dx, dy, dyaw, distance, yaw)


def test_a_ray_through_the_shape_is_seen_through_and_one_ending_on_it_is_not():
    lows, highs = np.array([[0.0, 0.0, 0.67]]), np.array([[1.0, 1.0, 0.7]])  # a table's top
    camera = np.array([-1.0, 0.5, 1.2])
    points = np.array([[2.0, 0.5, 0.0],  # the floor behind the top, seen through it
                       [0.5, 0.5, 0.7],  # on the top
                       [0.5, 0.5, 0.69],  # on the top, 1 cm deep (noise)
                       [-0.5, 0.5, 0.0],  # the floor in front of it
                       [3.7, 0.5, 0.0]])  # the floor just beyond, its ray grazing the top's far edge
    assert seen_through(points, camera, lows, highs).tolist() == [True, False, False, False, False]


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
def test_a_table_seen_end_on_and_estimated_90_deg_off_is_not_confirmed(room, robot):
    """Regression (layout 3542): seen from its end, 1.1 m off, the table's top is cut by the image
    border; the part in view is near-square and its other axis fits it as well.  Without the
    camera's height (no see-through check) the registration confirms an estimate 80-85 deg off; with
    it, the floor seen where that top would stand refuses it, and the search finds the table."""
    world = rearrange(room, 3542, RearrangeOptions())
    truth = world.object_pose(TABLE)
    points, camera = view(world, robot, TABLE, np.radians(90.0), 1.1, np.random.default_rng(1))
    for dx, dy, dyaw in ((-0.2, -0.07, -81.0), (0.1, 0.1, 85.0)):
        estimate = off(truth, dx, dy, dyaw)
        blind = register_box(points, world.object(TABLE), estimate, camera[:2])
        assert blind.pose is not None and errors(blind, truth, symmetric=True)[1] > 45.0, blind
        result = register_box(points, world.object(TABLE), estimate, camera)
        assert result.pose is not None, result.reason
        distance, yaw = errors(result, truth, symmetric=True)
        assert distance <= 0.02 and yaw <= 2.0, (dx, dy, dyaw, distance, yaw)
        assert result.see_through <= RegistrationOptions().max_see_through


def test_a_table_estimated_90_deg_off_from_close_by_is_found_or_refused_never_confirmed(worlds):
    """From close by (1 m), the search may not tell the pose either; then the registration fails
    (the task looks again from elsewhere), but it never returns the wrong axis."""
    refused = 0
    for world in worlds[1:]:
        truth = world.object_pose(TABLE)
        for bearing_deg, distance_off in ((90.0, 1.0), (-90.0, 1.0), (90.0, 1.2), (-90.0, 1.2)):
            points, camera = view(world, "pr2", TABLE, np.radians(bearing_deg), distance_off, np.random.default_rng(2))
            result = register_box(points, world.object(TABLE), off(truth, 0.1, 0.1, 85.0), camera)
            if result.pose is None:
                assert "sees through" in result.reason and result.contradicted, result.reason
                refused += 1
                continue
            distance, yaw = errors(result, truth, symmetric=True)
            assert distance <= 0.02 and yaw <= 2.0, (world.name, bearing_deg, distance_off, distance, yaw)
    assert refused < 8  # some view tells it


def test_a_fridge_seen_from_its_side_and_estimated_90_deg_off_is_turned_back(worlds):
    """In rearranged rooms objects stand apart, so a view from the side shows a side face.  (In the
    original room furniture flanks the fridge and only its front shows: a face of 0.54 m fits its
    0.6 m side as well, and which one it is cannot be told from the shape.)"""
    rng = np.random.default_rng(3)
    for world in worlds[1:]:
        truth = world.object_pose(FRIDGE)
        # The view from 50 deg off its front shows the front and a side: their lengths differ.
        points, viewpoint = view(world, "pr2", FRIDGE, np.radians(50.0), 1.7, rng)
        result = register_box(points, world.object(FRIDGE), off(truth, 0.05, 0.03, 88.0), viewpoint)
        assert result.pose is not None, result.reason
        distance, yaw = errors(result, truth)
        assert distance <= 0.02 and yaw <= 2.0, (world.name, distance, yaw)


def test_the_table_top_is_registered_modulo_its_symmetry(worlds):
    rng = np.random.default_rng(5)
    for world in worlds:
        truth = world.object_pose(TABLE)
        points, viewpoint = view(world, "pr2", TABLE, np.radians(10.0), 1.6, rng)
        result = register_box(points, world.object(TABLE), off(truth, -0.08, 0.1, 6.0), viewpoint)
        assert result.pose is not None, result.reason
        distance, yaw = errors(result, truth, symmetric=True)
        assert distance <= 0.02 and yaw <= 2.0, (world.name, distance, yaw)


@pytest.mark.parametrize("name, bearing_deg, dx, dy, dyaw", [
    (TABLE, 10.0, 0.3, -0.25, 88.0), (TABLE, -20.0, -0.2, 0.35, 62.0),
    (FRIDGE, 35.0, 0.25, 0.2, 92.0), (FRIDGE, -30.0, -0.3, 0.1, -75.0)])
def test_a_search_finds_an_estimate_turned_and_moved_beyond_the_icp(worlds, name, bearing_deg, dx, dy, dyaw):
    """The estimates a failed approach leaves (its axis 60-90 deg off and 0.3-0.4 m away): the search
    recovers them to the same 2 cm and 2 deg (the axis: which way the object faces stays the front
    features' to tell); for the table, the plain registration without the camera's height does not."""
    rng = np.random.default_rng(int(abs(dyaw)))
    recovered_by_plain = 0
    for world in worlds[1:]:
        truth = world.object_pose(name)
        points, viewpoint = view(world, "pr2", name, np.radians(bearing_deg), 1.6, rng)
        estimate = off(truth, dx, dy, dyaw)
        plain = register_box(points, world.object(name), estimate, viewpoint[:2])  # no see-through check
        recovered_by_plain += plain.pose is not None and max(np.array(errors(plain, truth, True)) / (0.02, 2.0)) <= 1.0
        result = register_box(points, world.object(name), estimate, viewpoint, search=True)
        assert result.pose is not None, result.reason
        # the shape is the same turned by 180 deg about its centre (the fridge's origin is off it)
        flipped = turned_about(truth, shape_centre(*shape_boxes(world.object(name)))[1], np.pi)
        distance, yaw = min(errors(result, truth), errors(result, flipped))
        assert distance <= 0.02 and yaw <= 2.0, (world.name, distance, yaw)
    if name == TABLE:  # not near-square, and without the camera's height nothing says its axis is wrong
        assert recovered_by_plain == 0


def test_a_search_where_nothing_stands_is_a_clear_failure(room):
    truth = room.object_pose(FRIDGE)
    points, viewpoint = view(room, "pr2", FRIDGE, 0.0, 1.6, np.random.default_rng(2))
    nowhere = truth.compose(Pose.from_xyz_yaw(1.3, 0.0, 0.0, 0.5))
    result = register_box(points, room.object(FRIDGE), nowhere, viewpoint, search=True)
    assert result.pose is None and result.reason


def test_the_handle_tells_which_way_the_fridge_faces_from_either_side_of_the_estimate(worlds):
    rng = np.random.default_rng(4)
    for world in worlds[1:]:
        truth = world.object_pose(FRIDGE)
        points, _ = view(world, "pr2", FRIDGE, np.radians(20.0), 1.4, rng)
        fridge = world.object(FRIDGE)
        backwards = turned_about(truth, shape_centre(*shape_boxes(fridge))[1], np.pi)  # its +x now the back, which the camera does not see
        assert facing_evidence(points, fridge, truth) == 1
        assert facing_evidence(points, fridge, backwards) == -1
        # from behind (where the room leaves a view of it), its back shows plain where the other
        # side of the estimate has its handle
        if sees(world, FRIDGE, "pr2", 180.0, 1.6):
            behind, _ = view(world, "pr2", FRIDGE, np.radians(180.0), 1.6, rng)
            assert facing_evidence(behind, fridge, truth) == 1
            assert facing_evidence(behind, fridge, backwards) == -1
        # where neither face is in view, nothing is decided
        elsewhere, _ = view(world, "pr2", TABLE, 0.0, 1.6, rng)
        assert facing_evidence(elsewhere[np.linalg.norm(elsewhere[:, :2] - truth.position[:2], axis=1) > 1.0],
                               fridge, truth) == 0


def test_an_object_that_is_not_there_is_a_clear_failure(room):
    rng = np.random.default_rng(11)
    truth = room.object_pose(FRIDGE)
    points, viewpoint = view(room, "pr2", FRIDGE, 0.0, 1.6, rng)
    # Where the floor is empty (a metre in front of it), nothing fits.
    in_front = truth.compose(Pose.from_xyz_yaw(1.0, 0.0, 0.0, 0.0))
    result = register_box(points, room.object(FRIDGE), in_front, viewpoint)
    assert result.pose is None and "points near the estimate" in result.reason
    assert result.nothing_near and not result.contradicted
    # Where an object of another shape stands (the table's place), its shape does not fit, and
    # what stands there contradicts the estimate.
    table = room.object_pose(TABLE)
    points, viewpoint = view(room, "pr2", TABLE, 0.0, 1.6, rng)
    result = register_box(points, room.object(FRIDGE), Pose.from_xyz_yaw(*table.position[:2], 0.0, table.yaw), viewpoint)
    assert result.pose is None and result.reason, result
    assert result.contradicted and not result.nothing_near, result
    empty = register_box(np.zeros((0, 3)), room.object(FRIDGE), truth)
    assert empty.pose is None and "points near the estimate" in empty.reason


def test_a_closed_cabinet_is_its_envelope_and_an_open_door_is_left_out(room):
    fridge = room.object(FRIDGE)
    lows, highs = shape_boxes(fridge)
    np.testing.assert_allclose(lows, [[-0.275, -0.27, 0.0]])
    np.testing.assert_allclose(highs, [[0.34, 0.27, 1.45]])  # the door's front, not the handle's
    opened = room.copy().object(FRIDGE)
    next(p for p in opened.parts if p.hinge is not None).hinge.angle = 1.5
    lows, highs = shape_boxes(opened)
    assert len(lows) > 1 and highs[:, 0].max() <= 0.3 + 1e-9  # an open frame now, without its door
    lows, highs = shape_boxes(room.object(TABLE))
    np.testing.assert_allclose(lows, [[-0.4, -0.625, 0.67]])  # the top; the thin legs are too small


def test_a_front_seen_with_a_pose_a_little_off_is_still_a_front(worlds):
    """Regression (tuning layout 1022, the humanoid): with the registered pose 1.5 cm and 2 deg off,
    the window around the thin handle holds more of the plain face beside it than of the handle;
    a majority rule called the front a back and turned a right estimate around."""
    from semantic_map_navigation.localisation.box_registration import front_evidence
    for world in worlds[1:]:
        truth = world.object_pose(FRIDGE)
        for bearing in (0.0, 30.0):
            points, _ = view(world, "pr2", FRIDGE, np.radians(bearing), 1.0, np.random.default_rng(1))
            for dy in (-0.015, 0.015):
                for dyaw in (-2.0, 2.0):
                    estimate = truth.compose(Pose.from_xyz_yaw(0.0, dy, 0.0, np.radians(dyaw)))
                    assert front_evidence(points, world.object(FRIDGE), estimate) == 1, (world.name, bearing, dy, dyaw)


DRAWER = "room73b2-hrp2-parts-drawer"


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
def test_only_the_fridge_tops_out_at_the_fridge_height(room, robot):
    """A fit of the fridge's shape that the labels did not confirm counts only where the points on it
    top out at 1.45 m: the fridge seen with its top in view does, the drawer's front (1.13 m, the
    wall behind it) fitted as a fridge does not, and a view that cuts off the top confirms nothing."""
    fridge, rng = room.object(FRIDGE), np.random.default_rng(5)
    points, _ = view(room, robot, FRIDGE, 0.0, 1.5, rng, look_height=1.25)
    result = register_box(points, fridge, off(room.object_pose(FRIDGE), 0.04, -0.03, 2.0))
    assert result.pose is not None, result.reason
    assert top_at_class_height(points, fridge, result.pose)
    low, _ = view(room, robot, FRIDGE, 0.0, 1.5, rng, look_height=0.5)
    assert not top_at_class_height(low, fridge, room.object_pose(FRIDGE))
    drawer_points, _ = view(room, robot, DRAWER, 0.0, 1.5, rng, look_height=1.0)
    # the fridge's door face on the drawer's front
    front_shift = room.object(DRAWER).box_max[0] - fridge.box_max[0]
    on_drawer = room.object_pose(DRAWER).compose(Pose.from_xyz_yaw(front_shift, 0.0, 0.0, 0.0))
    assert not top_at_class_height(drawer_points, fridge, on_drawer)
