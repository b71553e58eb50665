import numpy as np
import pytest

from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.rearrange import RearrangeOptions, rearrange, validity_problems
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.sim.base import BaseDrive, integrate
from semantic_map_navigation.sim.grid import OccupancyGrid, occupancy_grid
from semantic_map_navigation.sim.head import Head
from semantic_map_navigation.sim.planner import PlanningError, plan_path
from semantic_map_navigation.sim.simulator import SimConfig, Simulator


def test_grid_marks_furniture_and_walls(room):
    grid = occupancy_grid(room)
    assert grid.occupied[tuple(grid.cell_of([5.72, 1.48]))]  # the fridge
    assert grid.occupied[tuple(grid.cell_of([3.1, 1.6]))]  # under the table top
    assert grid.occupied[tuple(grid.cell_of([6.15, 0.0]))]  # east wall
    assert not grid.occupied[tuple(grid.cell_of([1.5, 0.5]))]  # the robot's start


def test_planned_path_keeps_clear_of_obstacles(room):
    grid = occupancy_grid(room)
    goal = room.spot_pose("fridge-front-spot").position[:2]
    path = plan_path(grid, room.robot_start.position[:2], goal, 0.33)
    np.testing.assert_allclose(path[0], room.robot_start.position[:2])
    np.testing.assert_allclose(path[-1], goal)
    samples = np.vstack([a + (b - a) * t for a, b in zip(path[:-1], path[1:]) for t in np.linspace(0, 1, 20)[:, None]])
    assert grid.clearance_at(samples).min() > 0.33 - grid.resolution


def test_blocked_and_enclosed_goals_raise_with_reason(room):
    grid = occupancy_grid(room)
    with pytest.raises(PlanningError, match="blocked"):
        plan_path(grid, [1.5, 0.5], [5.72, 1.48], 0.33)
    with pytest.raises(PlanningError, match="outside the map"):
        plan_path(grid, [1.5, 0.5], [30.0, 0.0], 0.33)
    walled = grid.occupied.copy()
    cell = grid.cell_of([1.0, 2.0])
    walled[cell[0] - 12:cell[0] + 13, cell[1] - 12] = True
    walled[cell[0] - 12:cell[0] + 13, cell[1] + 12] = True
    walled[cell[0] - 12, cell[1] - 12:cell[1] + 13] = True
    walled[cell[0] + 12, cell[1] - 12:cell[1] + 13] = True
    from semantic_map_navigation.sim.grid import OccupancyGrid
    boxed = OccupancyGrid(walled, grid.origin, grid.resolution)
    with pytest.raises(PlanningError, match="no route"):
        plan_path(boxed, [1.5, 0.0], [1.0, 2.0], 0.2)


def test_shipped_worlds_are_valid(root, room):
    from semantic_map_navigation.world import load_world
    assert validity_problems(room) == []
    rearranged = load_world(f"{root}/worlds/room73b2_rearranged.yaml")
    assert validity_problems(rearranged) == []
    moved = np.linalg.norm(rearranged.object_pose("room73b2-hitachi-fiesta-refrigerator").position
                           - room.object_pose("room73b2-hitachi-fiesta-refrigerator").position)
    assert moved > 1.0


@pytest.mark.parametrize("seed", range(12))
def test_rearrangements_are_valid_and_reproducible(room, seed):
    world = rearrange(room, seed)
    assert validity_problems(world) == []
    again = rearrange(room, seed)
    for a, b in zip(world.objects, again.objects):
        np.testing.assert_allclose(a.pose.matrix(), b.pose.matrix())
    # Fixed things stay put; the can stays inside the fridge because its pose is relative to it.
    np.testing.assert_allclose(world.object_pose("room73b2-door-left").position, [0.0, 0.405, 0.0])
    assert world.object("georgia-coffee-can").pose.position == pytest.approx(room.object("georgia-coffee-can").pose.position)


def test_validity_catches_overlap_and_blocked_door(room):
    world = room.copy()
    world.object("room73b2-karimoku-table").pose = Pose.from_xyz_yaw(5.3, 1.48, 0.0, 0.0)
    problems = validity_problems(world)
    assert any("overlaps" in p for p in problems)
    assert any("cannot open" in p for p in problems)


def test_jitter_moves_objects_a_little(room):
    world = rearrange(room, 3, RearrangeOptions(jitter=(0.05, np.radians(3))))
    shift = np.linalg.norm(world.object_pose("room73b2-karimoku-table").position - [3.1, 1.6, 0.0])
    assert 0.0 < shift < 0.3


def run_to_goal(sim, goal, limit=120.0):
    sim.base.set_goal(sim.believed_pose(), np.asarray(goal), sim.time)
    while sim.base.goal.status == "active" and sim.time < limit:
        sim.step(render=False)
    return sim.base.goal


def test_a_goal_whose_plan_first_leads_away_from_it_is_reached():
    """The goal is 1.2 m away behind a wall 4 m long: the plan goes round it, for a long while
    farther from the goal than at the start.  move_base follows such a plan; it must not count as
    no progress."""
    resolution = 0.05
    occupied = np.zeros((120, 120), dtype=bool)  # 6 x 6 m, origin (0, 0); rows are y
    occupied[[0, -1], :] = occupied[:, [0, -1]] = True
    occupied[58:62, 0:80] = True  # the wall, y 2.9-3.1 m, x 0-4 m
    grid = OccupancyGrid(occupied, np.zeros(2), resolution)
    profile = load_profile("hrp2")
    base = BaseDrive(profile, grid)
    pose, goal = np.array([1.0, 2.4, 0.0]), np.array([1.0, 3.6, 0.0])
    state = base.set_goal(pose, goal, 0.0)
    farthest = 0.0
    now, dt = 0.0, 0.05
    while state.status == "active" and now < 200.0:
        pose = integrate(pose, base.step(pose, pose, now, dt), dt)
        farthest = max(farthest, float(np.hypot(*(pose[:2] - goal[:2]))))
        now += dt
    assert state.status == "succeeded", state.text
    assert farthest > 3.0  # it did go the long way round
    assert np.hypot(*(pose[:2] - goal[:2])) <= base.tolerance.xy + 1e-9


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
def test_base_reaches_spot_within_tolerance_of_its_belief(room, robot):
    sim = Simulator(room, load_profile(robot), SimConfig(width=80, height=60))
    spot = room.spot_pose("fridge-front-spot")
    goal = run_to_goal(sim, [spot.position[0], spot.position[1], spot.yaw])
    assert goal.status == "succeeded", goal.text
    believed = sim.believed_pose()
    assert np.hypot(*(believed[:2] - spot.position[:2])) <= sim.config.tolerance.xy + 1e-9
    true_error = np.hypot(*(sim.true_pose[:2] - spot.position[:2]))
    if robot == "pr2":
        assert true_error < 0.15  # localised: the truth stays near the belief
    assert sim.grid.clearance_at(sim.true_pose[None, :2])[0] > 0.2


def test_turning_on_the_spot(room):
    sim = Simulator(room, load_profile("pr2"), SimConfig(width=80, height=60))
    start = sim.believed_pose()
    goal = run_to_goal(sim, [start[0], start[1], start[2] + 1.5])
    assert goal.status == "succeeded", goal.text
    path = plan_path(sim.grid, start[:2], start[:2] + 0.01, 0.33)
    assert len(path) == 2


def test_velocity_and_acceleration_limits_hold(room):
    profile = load_profile("pr2")
    sim = Simulator(room, profile, SimConfig(width=80, height=60, odometry_drift=False))
    spot = room.spot_pose("table-front-spot")
    sim.base.set_goal(sim.believed_pose(), np.array([spot.position[0], spot.position[1], spot.yaw]), sim.time)
    previous = np.zeros(3)
    while sim.base.goal.status == "active" and sim.time < 60:
        sim.step(render=False)
        velocity = sim.base.velocity
        assert np.all(np.abs(velocity) <= profile.max_velocity + 1e-9)
        assert np.all(np.abs(velocity - previous) <= profile.max_acceleration * sim.config.step + 1e-9)
        previous = velocity.copy()
    assert sim.base.goal.status == "succeeded"


def test_cmd_vel_drives_and_stops_at_walls(room):
    sim = Simulator(room, load_profile("pr2"), SimConfig(width=80, height=60, odometry_drift=False))
    for _ in range(400):  # 8 s of "drive backwards" towards the west wall at x = 0
        sim.base.set_cmd_vel([-0.5, 0.0, 0.0], sim.time)
        sim.step(render=False)
    assert sim.true_pose[0] < 1.0
    assert sim.grid.clearance_at(sim.true_pose[None, :2])[0] > load_profile("pr2").base_radius - 0.1
    assert "collide" in sim.base.blocked


def test_head_follows_trajectory_within_limits():
    profile = load_profile("pr2")
    head = Head(profile)
    head.command(["head_pan_joint", "head_tilt_joint"], [(1.0, [0.5, 0.0]), (2.0, [5.0, 0.8])], 0.0)
    now, dt, peak = 0.0, 0.01, 0.0
    while now < 6.0:
        head.step(now, dt)
        peak = max(peak, abs(head.velocity[0]))
        now += dt
    assert head.position[0] == pytest.approx(profile.pan.limits[1])  # 5 rad is clamped to the limit
    assert head.position[1] == pytest.approx(0.8)
    assert peak <= profile.pan.max_velocity + 1e-9
    assert head.command(["neck"], [(1.0, [0.1])], now) == ["neck"]


def test_hrp2_without_localisation_drifts_pr2_does_not(room):
    errors = {}
    for robot in ("pr2", "hrp2"):
        sim = Simulator(room, load_profile(robot), SimConfig(width=80, height=60, seed=4))
        for spot_name in ("fridge-front-spot", "door-front-spot"):
            spot = room.spot_pose(spot_name)
            run_to_goal(sim, [spot.position[0], spot.position[1], spot.yaw], limit=sim.time + 120)
        errors[robot] = np.hypot(*(sim.believed_pose()[:2] - sim.true_pose[:2]))
    assert errors["pr2"] < 0.1
    assert errors["hrp2"] > errors["pr2"]
