"""Semantic map: association, filtering, negative evidence, relocation and spots; sim manipulation;
the fetch-can task on the simulator."""
from pathlib import Path

import numpy as np
import pytest

from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.localisation.completion import class_shapes
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.semantic_map.semantic_map import Observation, SemanticMap, expected_visible
from semantic_map_navigation.sim.manipulation import Manipulator
from semantic_map_navigation.sim.render import Renderer
from semantic_map_navigation.sim.simulator import SimConfig, Simulator
from semantic_map_navigation.tasks.fetch_can import run_fetch_can
from semantic_map_navigation.tasks.sim_robot import SimRobot
from semantic_map_navigation.world import load_world

ROOT = Path(__file__).resolve().parents[1]
FRIDGE, TABLE, CAN = "room73b2-hitachi-fiesta-refrigerator", "room73b2-karimoku-table", "georgia-coffee-can"


@pytest.fixture(scope="module")
def world():
    return load_world(ROOT / "worlds" / "room73b2.yaml")


def seen(class_name, x, y, yaw, confidence=0.6, stamp=1.0):
    return Observation(class_name, Pose.from_xyz_yaw(x, y, 0.0, yaw), confidence, stamp)


def test_a_near_detection_updates_its_object_by_confidence(world):
    semantic_map = SemanticMap(world)
    before = semantic_map.object_pose(FRIDGE)
    report = semantic_map.observe([seen("refrigerator", 5.62, 1.48, np.pi, confidence=1.0, stamp=3.0)], stamp=3.0)
    assert report.associated == {"0": FRIDGE}
    after = semantic_map.object_pose(FRIDGE)
    assert after.position[0] == pytest.approx(before.position[0] - 0.05)  # weight 1 + 1: halfway
    assert semantic_map.track(FRIDGE).last_seen == 3.0
    assert semantic_map.object_pose(TABLE).position == pytest.approx(world.object_pose(TABLE).position)


def test_spots_move_and_turn_with_their_object(world):
    semantic_map = SemanticMap(world)
    semantic_map.track(FRIDGE).belief = 0.1  # seen missing where the map had it
    semantic_map.observe([seen("refrigerator", 2.0, 1.0, np.pi / 2)], stamp=2.0)
    assert semantic_map.object_pose(FRIDGE).position[0] == pytest.approx(5.72)  # once is not enough
    semantic_map.observe([seen("refrigerator", 2.0, 1.0, np.pi / 2, stamp=2.1)], stamp=2.1)
    spot = semantic_map.spot_pose("fridge-front-spot")
    # 0.92 m in front of the fridge, facing it: the fridge now faces +y
    assert spot.position[:2] == pytest.approx([2.0, 1.92], abs=1e-9)
    assert np.cos(spot.yaw - (-np.pi / 2)) == pytest.approx(1.0)
    can = semantic_map.world.object_pose(CAN)  # the can inside moved with it
    assert np.linalg.norm(can.position[:2] - [2.0, 1.12]) < 1e-9


def test_far_detection_of_a_believed_object_is_provisional_until_the_object_is_missed(world):
    semantic_map = SemanticMap(world)
    report = semantic_map.observe([seen("refrigerator", 2.0, 1.0, 0.0)], stamp=1.0)
    assert report.created == ["refrigerator-seen-1"]
    semantic_map.observe([seen("refrigerator", 2.0, 1.0, 0.0, stamp=1.1)], stamp=1.1)
    assert semantic_map.object_pose(FRIDGE).position[0] == pytest.approx(5.72)
    for stamp in (2.0, 3.0, 4.0):  # the fridge's place was in view three times, with no fridge
        semantic_map.negative_evidence([FRIDGE], set(), stamp)
    assert "refrigerator-seen-1" not in semantic_map.tracks  # merged: the fridge moved there
    assert semantic_map.track(FRIDGE).belief >= 0.5
    assert semantic_map.object_pose(FRIDGE).position[:2] == pytest.approx([2.0, 1.0])
    assert semantic_map.track(FRIDGE).relocations == 1


def test_marking_an_object_missing_relocates_it_at_once_to_a_sighting_seen_twice(world):
    """The table is glimpsed elsewhere while the robot works on the fridge; find-object then fails
    where the map had it: the map moves it to the sighting then, not at the next frame."""
    semantic_map = SemanticMap(world)
    for stamp in (1.0, 1.1):
        semantic_map.observe([seen("table", 1.0, 1.5, 0.0, confidence=0.8, stamp=stamp)], stamp=stamp)
    assert semantic_map.object_pose(TABLE).position[:2] != pytest.approx([1.0, 1.5])  # still believed
    semantic_map.mark_missing(TABLE)
    assert semantic_map.object_pose(TABLE).position[:2] == pytest.approx([1.0, 1.5])
    assert "table-seen-1" not in semantic_map.tracks and semantic_map.track(TABLE).relocations == 1
    assert semantic_map.track(TABLE).last_seen == 1.1  # when it was seen there, not now


def test_two_detections_in_one_frame_are_one_sighting_and_relocate_nothing(world):
    """Segmentation can label a stretch of white wall fridge in two detections half a metre apart
    in one frame; that is one sighting, and a missing fridge is not carried there until a second
    frame sees it again (HRP2 layout 3596: the robot was sent to a fridge in the wall)."""
    semantic_map = SemanticMap(world)
    semantic_map.mark_missing(FRIDGE)
    report = semantic_map.observe([seen("refrigerator", 3.42, -1.33, 1.8, stamp=5.0),
                                   seen("refrigerator", 3.94, -1.20, 1.8, stamp=5.0)], stamp=5.0)
    assert report.relocated == [] and report.created == ["refrigerator-seen-1"]
    assert report.associated == {"0": "refrigerator-seen-1", "1": "refrigerator-seen-1"}
    assert semantic_map.object_pose(FRIDGE).position[0] == pytest.approx(5.72)
    report = semantic_map.observe([seen("refrigerator", 3.7, -1.25, 1.8, stamp=5.1)], stamp=5.1)
    assert report.relocated == [FRIDGE]
    assert np.linalg.norm(semantic_map.object_pose(FRIDGE).position[:2] - [3.7, -1.25]) < 0.4


def test_a_refuted_estimate_is_not_made_again_by_the_far_views_that_made_it(world):
    """RGB-D model, PR2 tuning layout 3730: a bookshelf labelled fridge from afar relocated the
    fridge there; from close it was unlabelled and its shape was not there.  Refuted, the fridge is
    missing, sightings near the bookshelf neither move it back nor start an instance, and the real fridge seen twice relocates it.  Forgotten, the place counts again."""
    semantic_map = SemanticMap(world)
    bookshelf = (4.14, 2.68)
    semantic_map.mark_missing(FRIDGE)
    for stamp in (1.0, 1.1):
        semantic_map.observe([seen("refrigerator", *bookshelf, 0.0, stamp=stamp)], stamp=stamp)
    assert semantic_map.object_pose(FRIDGE).position[:2] == pytest.approx(bookshelf)

    semantic_map.refute(FRIDGE)
    assert semantic_map.track(FRIDGE).belief < semantic_map.options.relocate_below
    for stamp in (2.0, 2.1):
        report = semantic_map.observe([seen("refrigerator", 4.0, 2.5, 0.3, stamp=stamp)], stamp=stamp)
        assert report.refuted == ["0"] and report.associated == {} and report.created == []
    assert semantic_map.object_pose(FRIDGE).position[:2] == pytest.approx(bookshelf)
    assert semantic_map.track(FRIDGE).belief < semantic_map.options.relocate_below
    real = (2.28, -0.07)
    for stamp in (3.0, 3.1):
        semantic_map.observe([seen("refrigerator", *real, -2.4, stamp=stamp)], stamp=stamp)
    assert semantic_map.object_pose(FRIDGE).position[:2] == pytest.approx(real)
    assert semantic_map.track(FRIDGE).refuted == [pytest.approx(bookshelf)]

    assert semantic_map.forget_refuted(FRIDGE) and not semantic_map.forget_refuted(FRIDGE)
    report = semantic_map.observe([seen("refrigerator", *bookshelf, 0.0, stamp=4.0)], stamp=4.0)
    assert report.refuted == [] and len(report.created) == 1


def test_views_of_an_object_whose_door_is_held_open_neither_move_it_nor_count_against_it(world):
    """With its door swung out, the fridge's completed box turns around and its origin lands 0.6 m
    off; through ROS the map took those frames during the grasp and relocated the fridge there."""
    semantic_map = SemanticMap(world)
    semantic_map.mark_missing(FRIDGE)  # as low as negative evidence takes it in front of the open door
    semantic_map.door_opened(FRIDGE)
    flipped = [seen("refrigerator", 4.85, 1.48, 0.0, stamp=stamp) for stamp in (1.0, 1.1)]
    for observation in flipped:
        report = semantic_map.observe([observation], stamp=observation.stamp)
        assert report.by_open_door == ["0"] and report.created == [] and report.relocated == []
    belief = semantic_map.track(FRIDGE).belief
    assert semantic_map.negative_evidence([FRIDGE], set(), 1.2) == []
    assert semantic_map.track(FRIDGE).belief == belief
    assert semantic_map.object_pose(FRIDGE).position[:2] == pytest.approx(world.object_pose(FRIDGE).position[:2])

    semantic_map.door_closed(FRIDGE)
    assert semantic_map.negative_evidence([FRIDGE], set(), 2.0) == [FRIDGE]
    for stamp in (2.1, 2.2):
        report = semantic_map.observe([seen("refrigerator", 4.85, 1.48, 0.0, stamp=stamp)], stamp=stamp)
        assert report.by_open_door == []
    assert report.relocated == [FRIDGE]


def test_the_fridge_stays_put_while_the_task_holds_its_door_open(world):
    """In process as the ROS map node does it: every frame in front of the open fridge is folded
    in.  open-door and close-door tell the map; meanwhile no frame lowers the fridge's belief."""
    from semantic_map_navigation.localisation.pipeline import Localiser
    from semantic_map_navigation.semantic_map.perception import Perception
    from semantic_map_navigation.tasks.fetch_actions import FetchActions

    real = load_world(ROOT / "worlds" / "room73b2_rearranged.yaml")
    semantic_map = SemanticMap(world)
    semantic_map.place_measured(FRIDGE, real.object_pose(FRIDGE))  # registered from its spot
    sim = sim_at_spot(real, "fridge-front-spot")
    perception = Perception(semantic_map, Localiser(class_shapes(world), label_count=len(world.classes)), sim.camera)
    robot = SimRobot(sim, perception, labels="truth")
    actions = FetchActions(robot, semantic_map)
    robot.look_at(actions._object_centre(FRIDGE), _NeverStop())
    assert actions.open_door(FRIDGE, "fridge-front-spot", _NeverStop())[0]
    robot.perceive(20, _NeverStop())
    assert semantic_map.track(FRIDGE).belief >= semantic_map.options.relocate_below
    assert actions.close_door(FRIDGE, "fridge-front-spot", _NeverStop())[0]
    assert not semantic_map.track(FRIDGE).door_open
    assert np.hypot(*(semantic_map.object_pose(FRIDGE).position[:2] - real.object_pose(FRIDGE).position[:2])) < 0.05


def test_a_door_is_never_relocated_and_a_door_seen_far_from_both_starts_nothing(world):
    """The annotated world does not mark the room's doors movable: a wall labelled door in mid-room,
    seen again and again while the real doors are out of view, moves neither door."""
    semantic_map = SemanticMap(world)
    door = "room73b2-door-left"
    before = semantic_map.object_pose(door).position.copy()
    for stamp in (1.0, 1.1, 1.2):
        report = semantic_map.observe([seen("door", 2.0, 0.7, 0.0, confidence=0.9, stamp=stamp)], stamp=stamp)
        assert report.created == [] and report.associated == {}
        semantic_map.negative_evidence([door, "room73b2-door-right"], set(), stamp)
    assert semantic_map.track(door).belief < semantic_map.options.relocate_below
    assert semantic_map.object_pose(door).position == pytest.approx(before)
    assert semantic_map.track(door).relocations == 0
    assert len(semantic_map.world.objects) == len(world.objects)


def test_weak_or_invalid_detections_change_nothing(world):
    semantic_map = SemanticMap(world)
    semantic_map.observe([seen("refrigerator", 2.0, 1.0, 0.0, confidence=0.05),
                          Observation("table", Pose([np.nan, 0.0, 0.0]), 0.9, 1.0)], stamp=1.0)
    assert len(semantic_map.world.objects) == len(world.objects)
    assert semantic_map.object_pose(TABLE).position == pytest.approx(world.object_pose(TABLE).position)


def test_symmetric_yaw_is_filtered_modulo_pi(world):
    semantic_map = SemanticMap(world)
    semantic_map.observe([seen("table", 3.1, 1.6, np.pi + 0.1, confidence=1.0)], stamp=1.0)
    assert semantic_map.object_pose(TABLE).yaw == pytest.approx(0.05, abs=1e-6)  # the table looks the same turned


def test_expected_visible_needs_a_clear_line_of_sight(world):
    profile = load_profile("pr2")
    camera = profile.camera.scaled(320, 240)
    renderer = Renderer(world, camera)
    # standing at the fridge's spot, looking at it
    base = world.spot_pose("fridge-front-spot")
    camera_pose = base.compose(profile.optical_in_base(*profile.look_at_angles([0.9, 0.0, 0.7])))
    frame = renderer.render(camera_pose, np.random.default_rng(0), noisy=False)
    semantic_map = SemanticMap(world)
    assert FRIDGE in expected_visible(semantic_map, camera_pose, camera, frame.depth)
    blocked = np.full_like(frame.depth, 0.3)  # something right in front of the camera
    assert FRIDGE not in expected_visible(semantic_map, camera_pose, camera, blocked)


def test_object_pose_from_completed_box(world):
    shape = class_shapes(world)[world.class_id("refrigerator")]
    # turned by pi, the box centre lies on the other side of the origin: origin = centre + offset
    box = Pose.from_xyz_yaw(5.72 - 3 * shape.box_offset[0], 1.48, shape.box_offset[2], np.pi)
    pose = shape.origin_pose(box.position, box.yaw)
    assert pose.position == pytest.approx([5.72 - 2 * shape.box_offset[0], 1.48, 0.0], abs=1e-9)
    assert np.cos(pose.yaw - np.pi) == pytest.approx(1.0)


# ---------------------------------------------------------------------- manipulation in the simulator

def sim_at_spot(world, spot, offset=(0.0, 0.0)):
    sim = Simulator(world, load_profile("pr2"), SimConfig(width=160, height=120))
    pose = world.spot_pose(spot)
    sim.true_pose = np.array([pose.position[0] + offset[0], pose.position[1] + offset[1], pose.yaw])
    return sim


def test_manipulation_changes_the_real_world(world):
    sim, hand = sim_at_spot(world, "fridge-front-spot"), Manipulator()
    ok, message = hand.attempt(sim, "grasp-object", CAN, FRIDGE, "fridge-front-spot")
    assert not ok and "door" in message and "closed" in message
    assert hand.attempt(sim, "open-door", None, FRIDGE, "fridge-front-spot")[0]
    assert sim.world.object(FRIDGE).part("door").hinge.angle > 1.5
    assert hand.attempt(sim, "grasp-object", CAN, FRIDGE, "fridge-front-spot")[0]
    assert CAN not in [o.name for o in sim.world.objects] and hand.holding == CAN
    sim.true_pose[:] = [*world.spot_pose("table-front-spot").position[:2], world.spot_pose("table-front-spot").yaw]
    assert hand.attempt(sim, "place-object", CAN, TABLE, "table-front-spot")[0]
    can = sim.world.object(CAN)
    assert can.parent == TABLE and can.pose.position[2] == pytest.approx(world.object(TABLE).box_max[2])


def test_manipulation_needs_the_real_spot(world):
    sim = sim_at_spot(world, "fridge-front-spot", offset=(0.12, 0.0))
    ok, message = Manipulator().attempt(sim, "open-door", None, FRIDGE, "fridge-front-spot")
    assert not ok and "12 cm" in message
    assert sim.world.object(FRIDGE).part("door").hinge.angle == 0.0


@pytest.mark.parametrize("offset, succeeds", [((0.0, 0.0), True), ((0.3, 0.0), False)])
def test_a_manipulation_takes_the_manipulators_time_standing_still(world, offset, succeeds):
    """The attempt's duration is the Manipulator's (sim_node's /sim/manipulate waits the same),
    whether it succeeds or not, and the base does not move meanwhile."""
    sim = sim_at_spot(world, "fridge-front-spot", offset)
    robot = SimRobot(sim, manipulator=Manipulator(duration=2.5))
    start, pose = sim.time, sim.true_pose.copy()
    ok, _ = robot.manipulate("open-door", None, FRIDGE, "fridge-front-spot", _NeverStop())
    assert ok == succeeds
    assert sim.time - start == pytest.approx(2.5, abs=sim.config.step * 1.01)
    assert sim.true_pose == pytest.approx(pose, abs=1e-9)


# ---------------------------------------------------------------------- the task on the simulator

@pytest.mark.parametrize("real, mode, expected", [
    ("room73b2.yaml", "semantic", True),
    ("room73b2_rearranged.yaml", "semantic", True),
    ("room73b2_rearranged.yaml", "geometric", False),
])
def test_fetch_can_in_the_simulator(world, real, mode, expected):
    # The simulator's true labels stand in for the FCN here, so this tests the map and the task
    # (the shipped model is tested by the rostests and measured by bench/bench_fetch_can.py).
    result = run_fetch_can(world, load_world(ROOT / "worlds" / real), load_profile("pr2"), mode, labels="truth",
                           width=320, height=240)
    assert result.succeeded == expected, result.steps
    if not expected:
        assert result.status == "failed" and result.failed_actions


def test_saved_map_is_an_annotated_world_to_start_from(world, tmp_path):
    semantic_map = SemanticMap(world)
    semantic_map.track(FRIDGE).belief = 0.1
    for stamp in (2.0, 2.1):
        semantic_map.observe([seen("refrigerator", 2.0, 1.0, np.pi / 2, stamp=stamp)], stamp=stamp)
    semantic_map.observe([seen("table", 0.5, -1.0, 0.0)], stamp=2.0)  # far from the table: provisional
    semantic_map.save(tmp_path / "map.yaml")
    again = load_world(tmp_path / "map.yaml")
    assert [o.name for o in again.objects] == [o.name for o in world.objects]  # provisional ones are not kept
    assert again.object_pose(FRIDGE).position[:2] == pytest.approx([2.0, 1.0])
    assert again.spot_pose("fridge-front-spot").position[:2] == pytest.approx([2.0, 1.92])


def test_turning_an_estimate_keeps_its_box_where_it_was_seen(world):
    semantic_map = SemanticMap(world)
    centre = semantic_map.world.box_centre(FRIDGE)
    yaw = semantic_map.object_pose(FRIDGE).yaw
    semantic_map.turn_around(FRIDGE)
    # The fridge's origin lies 4 cm off its box centre: turning about the origin would move the box 9 cm.
    assert semantic_map.world.box_centre(FRIDGE)[:2] == pytest.approx(centre[:2], abs=1e-9)
    assert np.cos(semantic_map.object_pose(FRIDGE).yaw - yaw - np.pi) == pytest.approx(1.0)
    assert not semantic_map.facing_decided(FRIDGE)  # turning decides nothing
    semantic_map.decide_facing(FRIDGE)
    assert semantic_map.facing_decided(FRIDGE)


def test_a_detection_where_the_object_cannot_stand_is_rejected(world):
    semantic_map = SemanticMap(world)
    before = semantic_map.object_pose(FRIDGE).position.copy()
    # 0.5 m from the believed fridge, but its footprint would stick 0.4 m out through the wall.
    report = semantic_map.observe([seen("refrigerator", 6.2, 1.48, np.pi, confidence=1.0)], stamp=1.0)
    assert report.rejected == ["0"] and report.associated == {} and report.created == []
    assert semantic_map.object_pose(FRIDGE).position == pytest.approx(before)


def test_a_fridge_by_the_wall_seen_on_drifted_odometry_still_counts(world):
    # The humanoid's belief drifts: the fridge by the x = 6.1 wall is seen 0.33 m farther out,
    # its back through the wall, its centre still in the room.  A wall labelled fridge is completed
    # wholly behind the wall (the test above); this one is the fridge.
    semantic_map = SemanticMap(world)
    report = semantic_map.observe([seen("refrigerator", 6.05, 1.48, np.pi, confidence=1.0)], stamp=1.0)
    assert report.rejected == [] and report.associated == {"0": FRIDGE}
    assert semantic_map.object_pose(FRIDGE).position[0] > 5.72 + 0.05


class _StopsShortRobot:
    """move_base that 'succeeds' 0.3 m short of goals near `blocked` (as navfn moves a goal that lies
    in an obstacle to free space nearby), and reaches every other goal."""

    def __init__(self, blocked):
        self.blocked, self.pose = np.asarray(blocked), (0.0, 0.0, 0.0)

    def move_to(self, x, y, yaw, context):
        short = np.hypot(x - self.blocked[0], y - self.blocked[1]) < 0.2
        self.pose = (x + 0.3 if short else x, y, yaw)
        return True, "goal reached"

    def base_pose(self):
        return self.pose


class _NeverStop:
    @staticmethod
    def should_stop():
        return False


def test_a_spot_move_base_only_gets_near_is_tried_from_the_other_side(world):
    from semantic_map_navigation.tasks.fetch_actions import FetchActions
    semantic_map = SemanticMap(world)
    blocked = semantic_map.spot_pose("table-front-spot").position[:2]
    robot = _StopsShortRobot(blocked)
    actions = FetchActions(robot, semantic_map)
    ok, message = actions._move_to_spot(TABLE, "table-front-spot", 0.0, _NeverStop())
    assert ok and message == "reached the other side"
    spot = semantic_map.spot_pose("table-front-spot")  # the table's estimate is turned: the spot is free
    assert np.hypot(spot.position[0] - blocked[0], spot.position[1] - blocked[1]) > 1.0
    assert robot.pose[:2] == pytest.approx(spot.position[:2])


class _RecordingRobot(_StopsShortRobot):
    def __init__(self, pose):
        super().__init__(blocked=(np.inf, np.inf))
        self.pose, self.goals, self.looks = pose, [], 0

    def move_to(self, x, y, yaw, context):
        self.goals.append((x, y, yaw))
        return super().move_to(x, y, yaw, context)

    def now(self):
        return 0.0

    def look_at(self, point, context):
        return True

    def perceive(self, frames, context):
        self.looks += frames
        return frames


def test_find_object_steps_back_when_the_object_would_overflow_the_view(world):
    from semantic_map_navigation.tasks.fetch_actions import FetchActions
    semantic_map = SemanticMap(world)
    spot = semantic_map.spot_pose("table-front-spot")
    robot = _RecordingRobot((spot.position[0], spot.position[1], spot.yaw))  # 0.95 m from the table's centre
    ok, _ = FetchActions(robot, semantic_map).find_object(TABLE, _NeverStop())
    assert not ok and robot.looks == 5  # nothing was detected: the fake robot sees nothing
    back = np.array(robot.goals[0][:2])
    assert np.linalg.norm(back - spot.position[:2]) == pytest.approx(1.2)  # the first stand-off
    assert semantic_map.track(TABLE).belief < 0.35  # marked missing


def test_an_object_found_again_by_looking_around_has_its_facing_open_again(world):
    from semantic_map_navigation.tasks.fetch_actions import FetchActions
    semantic_map = SemanticMap(world)

    class SeesTheFridge(_RecordingRobot):
        def perceive(self, frames, context):
            semantic_map.track(FRIDGE).last_seen = 1.0  # as a detection folded into the map would
            return super().perceive(frames, context)

    actions = FetchActions(SeesTheFridge((3.0, 1.0, 0.0)), semantic_map)
    semantic_map.decide_facing(FRIDGE)  # a door failure had turned the old estimate
    ok, message = actions.look_around(FRIDGE, _NeverStop())
    assert ok and message == "found after turning 0 deg"
    assert not semantic_map.facing_decided(FRIDGE)


def test_look_around_first_looks_where_the_map_relocated_the_object(world):
    """find-object failed; marking the table missing relocated it to a sighting whose estimate is
    turned round, so its front spot's views lie outside the room: look-around looks from the other
    side's view, sees it, and turns nothing around."""
    from semantic_map_navigation.tasks.fetch_actions import FetchActions
    semantic_map = SemanticMap(world)
    seen_at = (4.5, -0.3)  # turned: its front spot 0.95 m south of it, the views short of it out of the room
    sighting = semantic_map.observe([seen("table", *seen_at, np.pi / 2, confidence=0.8, stamp=1.0)], 1.0).created[0]
    semantic_map.observe([seen("table", *seen_at, np.pi / 2, confidence=0.8, stamp=1.1)], 1.1)

    class SeesOnlyTheSighting(_RecordingRobot):
        def __init__(self, pose):
            super().__init__(pose)
            self.time, self.looked = 2.0, []

        def now(self):
            return self.time

        def move_to(self, x, y, yaw, context):
            if not semantic_map.world.bounds_min[1] <= y <= semantic_map.world.bounds_max[1]:
                return False, "goal lies outside the map"
            return super().move_to(x, y, yaw, context)

        def look_at(self, point, context):
            self.looked.append(np.asarray(point)[:2])
            return True

        def perceive(self, frames, context):
            self.time += 1.0
            if np.linalg.norm(self.looked[-1] - seen_at) < 0.5:  # as a detection of the real table would
                semantic_map.observe([seen("table", *seen_at, np.pi / 2, stamp=self.time)], self.time)
            return super().perceive(frames, context)

    robot = SeesOnlyTheSighting((0.5, 2.5, 0.0))  # 2.8 m from the annotated table, 4.9 m from the sighting
    actions = FetchActions(robot, semantic_map)
    ok, _ = actions.find_object(TABLE, _NeverStop())
    assert not ok and sighting not in semantic_map.tracks  # relocated when marked missing
    spot, twin = semantic_map.spot_pose("table-front-spot"), semantic_map.spot_pose_turned("table-front-spot")
    ok, message = actions.look_around(TABLE, _NeverStop())
    assert ok and message == "seen where the map relocated it", message
    assert np.linalg.norm(robot.looked[-1] - seen_at) < 0.5
    assert np.cos(robot.goals[-1][2] - twin.yaw) == pytest.approx(1.0)  # from the other side's view
    assert semantic_map.spot_pose("table-front-spot").yaw == pytest.approx(spot.yaw, abs=0.3)  # not turned


def test_a_relocated_estimate_whose_views_all_stand_in_furniture_is_looked_at_from_around_it(world):
    """Regression (fetch_can_rearranged.test through ROS): the table relocated 0.2 m and 43 deg off,
    its spot's views on either side stood in furniture, and both look places in range too (laid out
    for the annotated world); the robot turned around at four places for 150 s, and the rostest ran
    out of time.  Views on circles around the estimate are tried next: one is free."""
    from semantic_map_navigation.coverage import coverage_waypoints
    from semantic_map_navigation.localisation.pipeline import Localiser
    from semantic_map_navigation.semantic_map.perception import Perception
    from semantic_map_navigation.tasks.fetch_actions import FetchActions

    real = load_world(ROOT / "worlds" / "room73b2_rearranged.yaml")
    semantic_map = SemanticMap(world)
    semantic_map.place_measured(FRIDGE, real.object_pose(FRIDGE))
    semantic_map.world.object(TABLE).pose = Pose.from_xyz_yaw(4.25, 2.20, 0.0, np.radians(51.0))  # as relocated
    sim = sim_at_spot(real, "fridge-front-spot")  # where the robot had closed the fridge
    perception = Perception(semantic_map, Localiser(class_shapes(world), label_count=len(world.classes)), sim.camera)
    actions = FetchActions(SimRobot(sim, perception, labels="truth"), semantic_map,
                           look_places=coverage_waypoints(world, step=1.0))
    actions.looked_at[TABLE] = world.object_pose(TABLE).position  # where find-object had looked
    start = sim.time
    ok, message = actions.look_around(TABLE, _NeverStop())
    assert ok and message == "seen where the map relocated it", message
    assert sim.time - start < 60.0


def test_trying_the_other_side_of_a_blocked_spot_decides_no_facing(world):
    """Regression: the map used to be turned to try the other side and turned back, which left its
    facing 'decided'; a later detection 160 deg off was then folded by a half turn and moved the
    estimate 20 deg the wrong way."""
    from semantic_map_navigation.tasks.fetch_actions import FetchActions
    semantic_map = SemanticMap(world)
    spot, twin = semantic_map.spot_pose("fridge-front-spot"), semantic_map.spot_pose_turned("fridge-front-spot")
    assert np.linalg.norm(spot.position[:2] - twin.position[:2]) > 1.0  # the twin is behind the fridge
    before = semantic_map.object_pose(FRIDGE)

    class BothSidesBlocked(_StopsShortRobot):  # move_base gets only near either side, nearer the first
        def move_to(self, x, y, yaw, context):
            short = 0.3 if np.hypot(x - spot.position[0], y - spot.position[1]) < 0.2 else 0.5
            self.pose = (x + short, y, yaw)
            return True, "goal reached"

    FetchActions(BothSidesBlocked((np.inf, np.inf)), semantic_map)._move_to_spot(FRIDGE, "fridge-front-spot", 0.0,
                                                                                 _NeverStop())
    assert not semantic_map.facing_decided(FRIDGE)
    assert semantic_map.object_pose(FRIDGE).yaw == pytest.approx(before.yaw)  # the query changed nothing
    semantic_map.track(FRIDGE).weight = 1.0  # a young estimate: a detection moves it
    turned = Pose.from_xyz_yaw(*before.position[:2], 0.0, before.yaw + np.radians(160.0))
    semantic_map.observe([Observation("refrigerator", turned, 0.9, 5.0)], 5.0)
    moved = np.degrees(np.arctan2(np.sin(semantic_map.object_pose(FRIDGE).yaw - before.yaw),
                                  np.cos(semantic_map.object_pose(FRIDGE).yaw - before.yaw)))
    assert moved > 0.0, f"the estimate turned {moved:.1f} deg, away from the detection"


@pytest.mark.parametrize("search", [False, True])
def test_an_estimate_turned_90_deg_whose_spots_are_blocked_is_searched_and_approached(world, search):
    """Regression (tuning layout 1033): after a look-around, the table was estimated turned 91 deg
    and 0.5 m off, which put its spot and its twin in a wall; every approach failed.  The search
    finds it (where it was seen from, 0.8 m away, shows a corner that fits several poses alike:
    a look place farther off tells), and the robot ends within the manipulation tolerance of the
    real spot (either side: the table is symmetric)."""
    from semantic_map_navigation.coverage import coverage_waypoints
    from semantic_map_navigation.localisation.pipeline import Localiser
    from semantic_map_navigation.rearrange import rearrange
    from semantic_map_navigation.semantic_map.perception import Perception
    from semantic_map_navigation.sim.manipulation import ManipulationTolerance
    from semantic_map_navigation.tasks.fetch_actions import FetchActions, FetchOptions
    real = rearrange(world, 1033)
    real.robot_start = Pose.from_xyz_yaw(4.5, -0.04, 0.0, -1.27)  # where the look-around had found it
    estimate = world.copy()
    estimate.object(TABLE).pose = Pose.from_xyz_yaw(5.23, -1.06, 0.0, np.radians(73.0))
    semantic_map = SemanticMap(estimate)
    sim = Simulator(real, load_profile("pr2"), SimConfig(width=320, height=240, seed=3))
    perception = Perception(semantic_map, Localiser(class_shapes(world), label_count=len(world.classes)), sim.camera)
    actions = FetchActions(SimRobot(sim, perception, labels="truth"), semantic_map,
                           options=FetchOptions(search_shape=search), look_places=coverage_waypoints(world, step=1.0))
    actions.seen_from[TABLE] = tuple(sim.believed_pose())
    ok, message = actions.approach_to(TABLE, "table-front-spot", _NeverStop())
    spot = real.spot_pose("table-front-spot")
    tolerance = ManipulationTolerance()
    errors = []
    for yaw, position in ((spot.yaw, spot.position), (spot.yaw + np.pi, 2 * real.box_centre(TABLE) - spot.position)):
        errors.append((np.hypot(*(sim.true_pose[:2] - position[:2])),
                       abs(np.arctan2(np.sin(sim.true_pose[2] - yaw), np.cos(sim.true_pose[2] - yaw)))))
    at_spot = any(d <= tolerance.xy and a <= tolerance.yaw for d, a in errors)
    if search:
        assert ok and at_spot, (message, errors)
    else:
        assert not ok and "blocked" in message, message


@pytest.mark.parametrize("there", [True, False])
def test_an_approach_whose_labels_miss_the_object_registers_its_shape(world, there):
    """The labels miss the fridge on the approach (the FCN's false negatives): its shape, registered
    independently of them, still brings the robot to its real spot; where no fridge stands, the
    approach fails as not seen rather than stopping at a spot of nothing, and the estimate is
    refuted."""
    from semantic_map_navigation.sim.manipulation import ManipulationTolerance
    from semantic_map_navigation.tasks.fetch_actions import FetchActions
    from semantic_map_navigation.tasks.sim_robot import SimRobot

    class LabelsMissIt(SimRobot):
        def perceive(self, frames, context):
            for _ in range(frames):  # the frames come, and no detection from them
                while self.sim.step(render=True) is None:
                    pass
            return frames

    real = world.copy()
    estimate = world.copy()
    estimate.object(FRIDGE).pose = Pose.from_xyz_yaw(5.64, 1.53, 0.0, np.pi + np.radians(4.0))  # 9 cm, 4 deg off
    if not there:
        real.object(FRIDGE).pose = Pose.from_xyz_yaw(5.72, -1.0, 0.0, np.pi)  # moved away along the wall
    semantic_map = SemanticMap(estimate)
    sim = Simulator(real, load_profile("pr2"), SimConfig(width=320, height=240, seed=3))
    actions = FetchActions(LabelsMissIt(sim), semantic_map)
    ok, message = actions.approach_to(FRIDGE, "fridge-front-spot", _NeverStop())
    if not there:
        assert not ok and message.startswith("not seen on the approach"), message
        assert semantic_map.track(FRIDGE).refuted and semantic_map.track(FRIDGE).belief < 0.35
        return
    assert ok and not semantic_map.track(FRIDGE).refuted, message
    spot = real.spot_pose("fridge-front-spot")
    tolerance = ManipulationTolerance()
    assert np.hypot(*(sim.true_pose[:2] - spot.position[:2])) <= tolerance.xy
    assert abs(np.arctan2(np.sin(sim.true_pose[2] - spot.yaw), np.cos(sim.true_pose[2] - spot.yaw))) <= tolerance.yaw


def test_a_bookshelf_labelled_fridge_from_afar_is_refuted_from_close(world):
    """Regression (RGB-D model, PR2 tuning layout 3713): from afar the labels made a bookshelf the
    fridge; from close they did not label it, and the search of the fridge's shape fitted the
    bookshelf's side.  A fit whose top is not at the fridge's height is refused when the labels
    did not see it: the estimate is refuted, and the robot looks for the fridge elsewhere."""
    from semantic_map_navigation.coverage import coverage_waypoints
    from semantic_map_navigation.rearrange import rearrange
    from semantic_map_navigation.tasks.fetch_actions import FetchActions
    from semantic_map_navigation.tasks.sim_robot import SimRobot

    class LabelsMissIt(SimRobot):
        def perceive(self, frames, context):
            for _ in range(frames):
                while self.sim.step(render=True) is None:
                    pass
            return frames

    real = rearrange(world, 3713)
    assert np.hypot(*(real.object_pose("bookshelf").position[:2] - [2.96, 0.52])) < 0.05
    estimate = world.copy()
    estimate.object(FRIDGE).pose = Pose.from_xyz_yaw(2.59, 0.56, 0.0, np.radians(50.0))  # the false relocation
    semantic_map = SemanticMap(estimate)
    sim = Simulator(real, load_profile("pr2"), SimConfig(width=320, height=240, seed=3))
    actions = FetchActions(LabelsMissIt(sim), semantic_map, look_places=coverage_waypoints(world, step=1.0))
    ok, message = actions.approach_to(FRIDGE, "fridge-front-spot", _NeverStop())
    assert not ok and message == "not seen on the approach", message
    assert semantic_map.track(FRIDGE).refuted == [pytest.approx((2.59, 0.56))]


class LabelsAlwaysSeeTheFridge(SimRobot):
    """A robot whose labels see the fridge where the map has it in every frame (as a model that
    takes other furniture for it does): the map's estimate never moves, only its sightings count."""

    def __init__(self, sim, semantic_map):
        super().__init__(sim)
        self.semantic_map = semantic_map

    def perceive(self, frames, context):
        for _ in range(frames):
            while (frame := self.sim.step(render=True)) is None:
                pass
            self.semantic_map.track(FRIDGE).saw(frame.stamp)
        return frames


@pytest.mark.parametrize("seed, furniture, estimate_xy_yaw", [
    (3803, "bookshelf", (4.70, 2.60, -151.0)),  # seen through where the fridge would stand
    (3781, "bookshelf", (5.25, 2.55, -133.0)),  # against the wall: the fridge's face fits its side
    (3807, "room73b2-hrp2-parts-drawer", (1.00, 2.15, -30.0)),
])
def test_furniture_the_labels_take_for_the_fridge_is_refuted_by_its_shape(world, seed, furniture, estimate_xy_yaw):
    """Regression (the candidate RGB-D model, tuning layouts 3780-3819): the labels took a bookshelf
    or the drawer for the fridge, from afar and from close alike, and the robot tried the fridge's
    door there until the task's failures ran out.  The labels confirm the estimate here at every
    frame; the fridge's shape, which the depth contradicts from its spot or which fits only where
    its top is not at the fridge's height, refutes it."""
    from semantic_map_navigation.coverage import coverage_waypoints
    from semantic_map_navigation.rearrange import rearrange
    from semantic_map_navigation.tasks.fetch_actions import FetchActions

    real = rearrange(world, seed)
    x, y, yaw = estimate_xy_yaw
    assert np.hypot(*(real.object_pose(furniture).position[:2] - [x, y])) < 0.25
    estimate = world.copy()
    estimate.object(FRIDGE).pose = Pose.from_xyz_yaw(x, y, 0.0, np.radians(yaw))  # the false relocation
    semantic_map = SemanticMap(estimate)
    sim = Simulator(real, load_profile("pr2"), SimConfig(width=320, height=240, seed=3))
    actions = FetchActions(LabelsAlwaysSeeTheFridge(sim, semantic_map), semantic_map, look_places=coverage_waypoints(world, step=1.0))
    ok, message = actions.approach_to(FRIDGE, "fridge-front-spot", _NeverStop())
    assert not ok, message
    assert len(semantic_map.track(FRIDGE).refuted) == 1, message
    assert np.hypot(*(np.array(semantic_map.track(FRIDGE).refuted[0]) - [x, y])) < 0.3


@pytest.mark.parametrize("labels", ["truth", "the fridge"])
def test_the_real_fridge_estimated_turned_is_not_refuted(world, labels):
    """Regression (tuning layouts 3709 and 3735): the fridge relocated near where it stands but
    turned 90 deg; from its spot the handle said this was its back, the approach failed, and the
    search from there saw too little to tell a pose, or could not reach its views.  Views that tell
    nothing refute nothing: the real fridge's estimate was refuted, and the robot searched the room
    for it (the task failed in 3709 and took 348 s in 3735)."""
    from semantic_map_navigation.coverage import coverage_waypoints
    from semantic_map_navigation.localisation.pipeline import Localiser
    from semantic_map_navigation.rearrange import rearrange
    from semantic_map_navigation.semantic_map.perception import Perception
    from semantic_map_navigation.tasks.fetch_actions import FetchActions

    real = rearrange(world, 3709)
    assert np.hypot(*(real.object_pose(FRIDGE).position[:2] - [4.94, 2.21])) < 0.25
    real.robot_start = Pose.from_xyz_yaw(4.19, 1.44, 0.0, np.radians(45.0))  # where the look-around saw it
    estimate = world.copy()
    estimate.object(FRIDGE).pose = Pose.from_xyz_yaw(4.94, 2.21, 0.0, np.radians(16.0))  # as relocated, turned
    semantic_map = SemanticMap(estimate)
    sim = Simulator(real, load_profile("pr2"), SimConfig(width=320, height=240, seed=3))
    if labels == "truth":
        perception = Perception(semantic_map, Localiser(class_shapes(world), label_count=len(world.classes)), sim.camera)
        robot = SimRobot(sim, perception, labels="truth")
    else:
        robot = LabelsAlwaysSeeTheFridge(sim, semantic_map)
    actions = FetchActions(robot, semantic_map, look_places=coverage_waypoints(world, step=1.0))
    ok, message = actions.approach_to(FRIDGE, "fridge-front-spot", _NeverStop())
    assert semantic_map.track(FRIDGE).refuted == [], message


@pytest.mark.parametrize("search", [False, True])
def test_a_spot_from_which_nothing_of_the_object_is_in_view_is_no_stance_to_act_from(world, search):
    """Regression (fresh layout 3630): the fridge was estimated turned 90 deg from where it stands,
    its stand-off blocked, so the robot went straight to its spot, from which nothing of the
    fridge's size was in view around the estimate, and the door was then tried from there, more
    than a metre off.  Such a stance is no stance to act from: the approach fails, and the search
    of its shape then brings the robot to its real spot."""
    from semantic_map_navigation.coverage import coverage_waypoints
    from semantic_map_navigation.localisation.pipeline import Localiser
    from semantic_map_navigation.rearrange import rearrange
    from semantic_map_navigation.semantic_map.perception import Perception
    from semantic_map_navigation.sim.manipulation import ManipulationTolerance
    from semantic_map_navigation.tasks.fetch_actions import FetchActions, FetchOptions
    real = rearrange(world, 3630)
    real.robot_start = Pose.from_xyz_yaw(4.35, 1.68, 0.0, 0.0)
    estimate = world.copy()
    estimate.object(FRIDGE).pose = Pose.from_xyz_yaw(5.49, 1.66, 0.0, np.pi)
    semantic_map = SemanticMap(estimate)
    sim = Simulator(real, load_profile("pr2"), SimConfig(width=320, height=240, seed=3))
    perception = Perception(semantic_map, Localiser(class_shapes(world), label_count=len(world.classes)), sim.camera)
    actions = FetchActions(SimRobot(sim, perception, labels="truth"), semantic_map,
                           options=FetchOptions(search_shape=search), look_places=coverage_waypoints(world, step=1.0))
    ok, message = actions.approach_to(FRIDGE, "fridge-front-spot", _NeverStop())
    if not search:
        assert not ok and "nothing of its shape in view from its spot" in message, message
        return
    spot = real.spot_pose("fridge-front-spot")
    tolerance = ManipulationTolerance()
    off = np.hypot(*(sim.true_pose[:2] - spot.position[:2]))
    turned = abs(np.arctan2(np.sin(sim.true_pose[2] - spot.yaw), np.cos(sim.true_pose[2] - spot.yaw)))
    assert ok and off <= tolerance.xy and turned <= tolerance.yaw, (message, off, np.degrees(turned))
