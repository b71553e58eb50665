"""The planar registration of a frame's cloud to the annotated world (localisation/world_matching),
and the acquisition that labels at the corrected pose."""
import numpy as np
import pytest

from semantic_map_navigation.camera_geometry import depth_to_points
from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.localisation.world_matching import (PoseCorrection, WorldMatcher, WorldMatchOptions,
                                                                 carries_over, planar_pose)
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.sim.render import Renderer
from semantic_map_navigation.world import world_from_dict


# Sim seconds of walking after which the humanoid's drift spoils its labels (seed 7, the original room).
DRIFT_SECONDS = 200.0


def camera_at(robot, x, y, yaw, pan=0.0, tilt=0.4):
    profile = load_profile(robot)
    return profile, Pose.from_xyz_yaw(x, y, 0.0, yaw).compose(profile.optical_in_base(pan, tilt))


def frame_points(world, robot, camera_pose, seed=0):
    """The noisy organized cloud (optical frame) the robot's QVGA camera sees from `camera_pose`."""
    camera = load_profile(robot).camera.scaled(320, 240)
    frame = Renderer(world, camera).render(camera_pose, np.random.default_rng(seed))
    return depth_to_points(frame.depth, camera)


def drifted(camera_pose, dx, dy, dyaw_deg):
    """The pose a drifting belief gives: the true one moved in the map's plane."""
    return Pose.from_xyz_yaw(dx, dy, 0.0, np.radians(dyaw_deg)).compose(camera_pose)


def planar_error(pose, truth):
    """(x, y offset in metres, yaw offset in degrees) of `pose` from `truth`."""
    offset = pose.position - truth.position
    return offset[0], offset[1], np.degrees((pose.rotation * truth.rotation.inv()).magnitude())


def one_wall_world():
    """A floor and one wall, at x = 3 m, facing -x: a view of it says nothing about y."""
    return world_from_dict({
        "format_version": 1, "name": "wall", "frame_id": "map", "classes": ["background", "thing"],
        "bounds": {"min": [-5, -5], "max": [5, 5]},
        "objects": [{"name": "room", "class": None, "pose": {"position": [0, 0, 0]},
                     "box": {"min": [-5, -5, -0.02], "max": [3.1, 5, 2.6]},
                     "parts": [{"name": "floor", "box": {"min": [-5, -5, -0.02], "max": [3.1, 5, 0.0]}},
                               {"name": "wall", "box": {"min": [3.0, -5, 0.0], "max": [3.1, 5, 2.6]}}]}],
    })


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
def test_a_drifted_belief_looking_into_a_corner_is_corrected_within_2_cm_and_half_a_degree(room, robot):
    _, truth = camera_at(robot, 1.3, 2.3, np.radians(140.0))
    points = frame_points(room, robot, truth)
    matcher = WorldMatcher(room)
    for dx, dy, dyaw in [(0.15, -0.1, 3.0), (-0.12, 0.08, -2.0)]:
        believed = drifted(truth, dx, dy, dyaw)
        match = matcher.match(believed.transform_points(matcher.sample(points)), believed.position)
        assert match is not None
        x, y, yaw = planar_error(planar_pose(match.correction).compose(believed), truth)
        assert np.hypot(x, y) < 0.02 and yaw < 0.5, (dx, dy, dyaw, x, y, yaw)
        assert match.rms < 0.02


def test_a_lone_wall_corrects_the_distance_to_it_and_holds_the_rest():
    world = one_wall_world()
    _, truth = camera_at("hrp2", 1.0, 0.0, 0.0, tilt=0.3)
    matcher = WorldMatcher(world)
    points = matcher.sample(frame_points(world, "hrp2", truth))
    believed = drifted(truth, 0.12, 0.2, 0.0)
    match = matcher.match(believed.transform_points(points), believed.position)
    assert match is not None
    x, y, yaw = planar_error(planar_pose(match.correction).compose(believed), truth)
    assert abs(x) < 0.02 and yaw < 0.3  # the wall fixes its distance
    assert abs(y - 0.2) < 0.02  # along the wall nothing is seen, so nothing moves
    turned = drifted(truth, 0.0, 0.0, 2.0)
    match = matcher.match(turned.transform_points(points), turned.position)
    assert planar_error(planar_pose(match.correction).compose(turned), truth)[2] < 0.3  # and its direction


def test_a_view_of_no_surface_is_no_correction(room):
    matcher = WorldMatcher(room)
    _, pose = camera_at("pr2", 3.0, 1.0, 0.0)
    nothing = np.full((240, 320, 3), np.nan, dtype=np.float32)
    correction = PoseCorrection(matcher)
    assert correction.update(nothing, pose) is None
    np.testing.assert_allclose(correction.correction, np.eye(3))
    floating = np.tile(np.array([0.0, 0.0, 1.5], dtype=np.float32), (240, 320, 1))  # 1.5 m ahead, mid-room
    floating += np.random.default_rng(0).normal(0, 0.01, floating.shape).astype(np.float32)
    assert correction.update(floating, Pose.from_xyz_yaw(3.0, 1.0, 1.0, 0.0).compose(load_profile("pr2")
                                                                                    .optical_in_base(0.0, 0.0))) is None
    assert correction.counts["unmatched"] == 2 and correction.counts["corrected"] == 0


def test_the_correction_is_kept_from_frame_to_frame_and_a_jump_is_refused(room):
    _, truth = camera_at("hrp2", 1.3, 2.3, np.radians(140.0))
    points = frame_points(room, "hrp2", truth)
    correction = PoseCorrection(WorldMatcher(room, WorldMatchOptions(max_step=0.3)))
    believed = drifted(truth, 0.1, -0.08, 1.5)
    assert correction.update(points, believed) is not None
    x, y, yaw = planar_error(correction.corrected(believed), truth)
    assert np.hypot(x, y) < 0.02 and yaw < 0.5
    # The belief drifts on by 5 cm: the kept correction starts from the last one, so the step is small.
    further = drifted(believed, 0.05, 0.0, 0.0)
    match = correction.update(points, further)
    assert match is not None and match.step[0] < 0.08
    x, y, yaw = planar_error(correction.corrected(further), truth)
    assert np.hypot(x, y) < 0.02
    # A belief 0.6 m off in one frame is not drift: refused, and the last correction stays.
    kept = correction.correction.copy()
    assert correction.update(points, drifted(truth, 0.6, 0.0, 0.0)) is None
    np.testing.assert_allclose(correction.correction, kept)
    assert correction.counts["refused"] >= 1


@pytest.mark.parametrize("carry_over", [True, False])
def test_a_localised_belief_is_matched_from_its_own_pose_in_every_frame(room, carry_over):
    _, truth = camera_at("pr2", 1.3, 2.3, np.radians(140.0))
    correction = PoseCorrection(WorldMatcher(room), carry_over=carry_over)
    believed = drifted(truth, 0.1, -0.08, 1.5)
    assert correction.update(frame_points(room, "pr2", truth), believed) is not None
    assert np.hypot(*planar_error(correction.corrected(believed), truth)[:2]) < 0.02
    # The next frame sees nothing to match, at a belief that is right.
    _, elsewhere = camera_at("pr2", 3.0, 1.0, 0.0)
    assert correction.update(np.full((240, 320, 3), np.nan, dtype=np.float32), elsewhere) is None
    x, y, _ = planar_error(correction.corrected(elsewhere), elsewhere)
    if carry_over:  # a drifting belief keeps the correction it had
        assert np.hypot(x, y) > 0.05
    else:  # a localised one is taken as it is
        np.testing.assert_allclose(correction.correction, np.eye(3))


def test_the_correction_carries_over_only_without_map_localisation_unless_told():
    assert not carries_over(load_profile("pr2"))
    assert carries_over(load_profile("hrp2"))
    assert carries_over(load_profile("pr2"), override=True)
    assert not carries_over(load_profile("hrp2"), override=False)


def test_the_humanoid_labels_its_frames_where_the_objects_are_when_its_pose_is_corrected(tmp_path, root):
    """The humanoid walks on odometry alone; labelled at its drifting belief, its frames' labels
    slide off the objects.  Matched to the world, they stay on them (graded against the truth)."""
    from semantic_map_navigation.closed_loop import RoundOptions, acquire_from_map
    from semantic_map_navigation.dataset.quality import grade_dataset
    from semantic_map_navigation.dataset.sim_acquisition import AcquisitionOptions
    world = f"{root}/worlds/room73b2.yaml"
    quality = {}
    for correct in (False, True):
        options = RoundOptions(acquisition=AcquisitionOptions(duration=DRIFT_SECONDS, seed=7, correct_pose=correct))
        directory = str(tmp_path / f"corrected_{correct}")
        report = acquire_from_map(world, world, "hrp2", directory, options)
        quality[correct] = float(np.nanmean(grade_dataset(directory)["iou"]))
        if correct:
            assert report.counts["pose_corrected"] >= 0.8 * report.kept
    assert quality[True] > 0.9 and quality[True] > quality[False] + 0.1, quality
