"""Every layout rearrange writes can be moved around in: the validity check asks the coverage
lattices the package uses (evaluate_fcn's 0.7 m, the acquisition's 1.0 m) for a waypoint, with the
same clearance the waypoints keep, so the two never disagree."""
import pytest

from semantic_map_navigation.coverage import COVERAGE_STEPS, NoWaypoint, coverage_waypoints
from semantic_map_navigation.rearrange import rearrange, validity_problems
from semantic_map_navigation.world import world_from_dict


@pytest.mark.parametrize("seed", [101, 106, 107, 111])  # 107: the layout whose acquisition saved one frame
def test_a_rearranged_layout_has_waypoints_on_every_lattice(room, seed):
    world = rearrange(room, seed)
    for step in COVERAGE_STEPS:
        assert coverage_waypoints(world, step, 0.35)


def test_a_start_with_room_for_the_robot_but_not_for_a_waypoint_is_no_valid_layout():
    """A 0.9 m pocket: the robot (radius 0.35) fits at its centre, a waypoint (0.35 + 0.15) does not."""
    pocket = world_from_dict({"format_version": 1, "name": "pocket", "frame_id": "map", "classes": ["background"],
                              "bounds": {"min": [0.0, 0.0], "max": [0.9, 0.9]}, "objects": [],
                              "robot_start": {"position": [0.45, 0.45, 0.0], "yaw": 0.0}})
    with pytest.raises(NoWaypoint):
        coverage_waypoints(pocket, 0.7, 0.35)
    problems = validity_problems(pocket)
    assert "the robot's start pose is blocked" not in problems
    assert "the robot reaches no waypoint of the 0.7 m coverage lattice from its start" in problems
