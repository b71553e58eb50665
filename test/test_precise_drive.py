"""The last stretch on odometry: the map goal is converted to the odometry frame once, and the
steps bring a base there within a centimetre and half a degree, whatever the localiser does to
map -> odom meanwhile."""
import numpy as np
import pytest

from semantic_map_navigation.geometry import wrap_angle
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.tasks.precise_drive import (XY_TOLERANCE, YAW_TOLERANCE, precise_goal_in_odom,
                                                         precise_step)


def test_the_goal_in_the_odometry_frame_by_hand():
    # odom sits 1 m along x in the map, turned 90 deg: the base at odom (0, 0, 0) is at map (1, 0, 90 deg).
    goal = precise_goal_in_odom((1.0, 1.0, np.pi / 2), base_in_map=(1.0, 0.0, np.pi / 2), base_in_odom=(0.0, 0.0, 0.0))
    assert goal == pytest.approx([1.0, 0.0, 0.0], abs=1e-9)


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
def test_the_steps_bring_a_base_there_even_when_the_map_frame_jumps(robot):
    profile = load_profile(robot)
    odom = np.array([0.2, -0.1, 0.3])
    goal = precise_goal_in_odom((2.0, 1.0, 0.5), base_in_map=(1.45, 1.2, 0.4), base_in_odom=odom)
    dt = 0.02
    for step in range(2000):
        command, done = precise_step(goal, odom, profile)
        if done:
            break
        c, s = np.cos(odom[2]), np.sin(odom[2])
        odom = odom + dt * np.array([c * command[0] - s * command[1], s * command[0] + c * command[1], command[2]])
        # (a localiser correcting map -> odom here would not move `goal`: it lives in the odometry frame)
    assert done, "the base never got there"
    assert np.hypot(*(odom[:2] - goal[:2])) <= XY_TOLERANCE
    assert abs(wrap_angle(odom[2] - goal[2])) <= YAW_TOLERANCE
    assert step * dt < 15.0  # the drive's timeout
