"""map -> odom for the humanoid from its own depth frames (localisation/world_localiser), and the
simulator that runs it."""
from pathlib import Path

import numpy as np
import pytest

from semantic_map_navigation.camera_geometry import depth_to_points
from semantic_map_navigation.geometry import Pose, matrix_to_pose2d, pose2d_to_matrix, wrap_angle
from semantic_map_navigation.localisation.world_localiser import WorldLocaliser, fixed_structure
from semantic_map_navigation.rearrange import rearrange
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.sim.render import Renderer
from semantic_map_navigation.sim.simulator import SimConfig, Simulator
from semantic_map_navigation.world import load_world

ROOT = Path(__file__).resolve().parents[1]
DRIFT = (0.25, -0.2, np.radians(8.0))  # map -> odom as a drifted belief has it; the truth is the identity


@pytest.fixture(scope="module")
def annotated():
    return load_world(ROOT / "worlds" / "room73b2.yaml")


def pose_error(pose, truth):
    """(m, deg) of a planar pose (x, y, yaw) from the true one."""
    return float(np.hypot(*(pose[:2] - truth[:2]))), abs(np.degrees(wrap_angle(pose[2] - truth[2])))


def believed_error(map_to_odom, base):
    """(m, deg) of the base pose believed through `map_to_odom` from the true `base` (odom = map)."""
    return pose_error(matrix_to_pose2d(pose2d_to_matrix(*map_to_odom) @ pose2d_to_matrix(*base)), np.asarray(base))


def localise_once(annotated, real, base, tilt=0.3):
    """A localiser that believes DRIFT, given one frame the humanoid's QVGA camera takes at the true `base`."""
    profile = load_profile("hrp2")
    camera = profile.camera.scaled(320, 240)
    optical = profile.optical_in_base(0.0, tilt)
    frame = Renderer(real, camera).render(Pose.from_xyz_yaw(base[0], base[1], 0.0, base[2]).compose(optical),
                                          np.random.default_rng(0))
    localiser = WorldLocaliser(annotated, DRIFT)
    return localiser, localiser.update(depth_to_points(frame.depth, camera), base, optical)


def test_the_fixed_structure_is_walls_doors_floor_and_ceiling(annotated):
    names = {obj.name for obj in fixed_structure(annotated).objects}
    assert names == {"floor", "ceiling", "walls", "room73b2-door-left", "room73b2-door-right"}


def test_a_still_view_into_a_corner_of_a_rearranged_room_corrects_the_belief(annotated):
    base = (1.2, 2.4, 3 * np.pi / 4)
    before = believed_error(DRIFT, base)
    localiser, map_to_odom = localise_once(annotated, rearrange(annotated, 1001), base)
    distance, angle = believed_error(map_to_odom, base)
    assert before[0] > 0.1 and before[1] > 7.0
    assert localiser.counts["corrected"] == 1
    assert distance < 0.02 and angle < 0.5, (distance, angle)


def test_facing_a_lone_wall_the_yaw_and_the_distance_to_it_are_corrected_and_the_rest_held(annotated):
    base = (3.0, 2.0, np.pi / 2)  # facing the wall at y = 3.4
    _, map_to_odom = localise_once(annotated, rearrange(annotated, 1001), base)
    believed = matrix_to_pose2d(pose2d_to_matrix(*map_to_odom) @ pose2d_to_matrix(*base))
    drifted = matrix_to_pose2d(pose2d_to_matrix(*DRIFT) @ pose2d_to_matrix(*base))
    assert abs(believed[1] - base[1]) < 0.02 and abs(np.degrees(wrap_angle(believed[2] - base[2]))) < 0.5
    # along the wall the view says nothing: the belief stays about where it was, not slid further
    assert abs(believed[0] - drifted[0]) < 0.05, (believed, drifted)


def test_a_view_of_furniture_that_may_have_moved_corrects_nothing(annotated):
    base = (1.5, 0.5, 0.0)  # the table and the fridge fill the view; furniture is not in the match
    localiser, map_to_odom = localise_once(annotated, rearrange(annotated, 1001), base)
    assert localiser.counts["corrected"] == 0
    assert map_to_odom == pytest.approx(np.array(DRIFT))


@pytest.mark.parametrize("localise", [False, True])
def test_the_simulated_humanoid_localises_from_its_still_frames(annotated, localise):
    """It walks 3 m, turning (its odometry drifts), then stands and looks at a corner: with world
    localisation its belief is within 3 cm and 1 deg of the truth; without, the drift stays."""
    sim = Simulator(annotated, load_profile("hrp2"), SimConfig(width=320, height=240, seed=5,
                                                               world_localisation=localise))
    sim.base.set_goal(sim.believed_pose(), np.array([1.2, 2.4, 3 * np.pi / 4]), sim.time, sim.true_pose)
    while sim.base.goal.status == "active" and sim.time < 120.0:
        sim.step(render=False)
    for _ in range(150):  # 3 s standing, a frame every 0.1 s
        sim.step(render=True)
    distance, angle = pose_error(sim.believed_pose(), sim.true_pose)
    assert sim.base.goal.status == "succeeded"
    if localise:
        assert distance < 0.03 and angle < 1.0, (distance, angle)
        assert sim.localiser.counts["corrected"] > 0
    else:
        assert sim.localiser is None
        assert distance > 0.05 or angle > 2.0, (distance, angle)
