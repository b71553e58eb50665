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


def test_a_start_in_a_pocket_that_reaches_one_lattice_point_keeps_it(room):
    """Fresh layout 3810: the humanoid's start reaches few points of the 0.7 m lattice, and the
    jitter pushed them off the free cells; evaluate_fcn then failed with a traceback (no waypoint)."""
    from semantic_map_navigation.robot_profile import load_profile
    world = rearrange(room, 3810)
    radius = load_profile("hrp2").base_radius
    for seed in (0, 7):
        assert coverage_waypoints(world, 0.7, radius, seed=seed)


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


def test_evaluate_fcn_grades_several_worlds_and_cameras_in_one_table(root):
    import subprocess
    from pathlib import Path
    root = Path(root)
    out = subprocess.run(["rosrun", "semantic_map_navigation", "evaluate_fcn",
                          str(root / "models" / "compact_room73b2.pt"), "--sim-world",
                          str(root / "worlds" / "room73b2.yaml"), str(root / "worlds" / "room73b2_rearranged.yaml"),
                          "--robot", "pr2", "hrp2", "--frames", "1", "--width", "80", "--height", "60"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    rows = [line for line in out.stdout.splitlines() if line.startswith("| room73b2") or line.startswith("| all")]
    assert [r.split(" | ")[0:2] for r in rows] == [["| room73b2.yaml", "pr2"], ["| room73b2.yaml", "hrp2"],
                                                   ["| room73b2_rearranged.yaml", "pr2"],
                                                   ["| room73b2_rearranged.yaml", "hrp2"], ["| all", "all"]]
    assert "| world | camera | frames | mean IU | background | refrigerator | table | drawer | door |" in out.stdout
