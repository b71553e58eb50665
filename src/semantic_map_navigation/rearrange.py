"""Random valid rearrangements of a world's movable furniture, reproducible from a seed.

Valid means: every movable object inside the walls, no two objects' floor rectangles closer than
`clearance`, every hinged door free to swing open, every spot free for the robot's base and
reachable from the robot's start pose.
"""
from dataclasses import dataclass

import numpy as np

from .footprint import object_rectangle, part_rectangles, rectangles_overlap, swing_rectangles
from .geometry import Pose, wrap_angle
from .coverage import COVERAGE_STEPS, NoWaypoint, coverage_waypoints
from .sim.grid import occupancy_grid


class RearrangementError(RuntimeError):
    pass


@dataclass
class RearrangeOptions:
    robot_radius: float = 0.35
    clearance: float = 0.1  # m between any two objects' footprints
    yaw_step: float = 0.0  # rad; 0 draws any yaw, else multiples of this
    jitter: tuple = None  # (position m, yaw rad): small perturbations instead of a full shuffle
    max_attempts: int = 400


def validity_problems(world, robot_radius=0.35, clearance=0.1):
    """Every reason the world is not a valid arrangement (empty when valid)."""
    problems = []
    movable = world.movable_objects()
    moved_names = {obj.name for obj in movable}
    for obj in movable:
        corners = object_rectangle(world, obj).corners()
        if np.any(corners < world.bounds_min - 1e-6) or np.any(corners > world.bounds_max + 1e-6):
            problems.append(f"object '{obj.name}' sticks out of the room bounds")
    for i, obj in enumerate(movable):
        mine = object_rectangle(world, obj).grown(clearance / 2.0)
        for other in world.objects:
            if other.name == obj.name or other.parent is not None or (other.name in moved_names and
                                                                     movable.index(other) < i):
                continue
            rectangles = [object_rectangle(world, other)] if other.name in moved_names else part_rectangles(world, other)
            if any(rectangles_overlap(mine, r.grown(clearance / 2.0)) for r in rectangles):
                problems.append(f"object '{obj.name}' overlaps '{other.name}'")
    for obj in world.objects:
        for swing in swing_rectangles(world, obj):
            for other in world.objects:
                if other.name == obj.name or other.parent == obj.name:
                    continue
                if any(rectangles_overlap(swing, r) for r in part_rectangles(world, other)):
                    problems.append(f"a door of '{obj.name}' cannot open: '{other.name}' is in its way")
    grid = occupancy_grid(world)
    reachable = grid.reachable_from(world.robot_start.position[:2], robot_radius)
    if not reachable.any():
        problems.append("the robot's start pose is blocked")
    for step in COVERAGE_STEPS:  # the moving around of an acquisition or an evaluation must work here
        try:
            coverage_waypoints(world, step, robot_radius)
        except NoWaypoint:
            problems.append(f"the robot reaches no waypoint of the {step} m coverage lattice from its start")
    for spot in world.spots:
        xy = world.spot_pose(spot.name).position[:2]
        cell = grid.cell_of(xy)
        if not grid.inside(cell) or not reachable[cell[0], cell[1]]:
            problems.append(f"spot '{spot.name}' is not reachable from the robot's start")
    return problems


def _draw_pose(rng, world, obj, original, options):
    if options.jitter is not None:
        position_sigma, yaw_sigma = options.jitter
        xy = original.position[:2] + rng.normal(0.0, position_sigma, 2)
        yaw = original.yaw + rng.normal(0.0, yaw_sigma)
    else:
        radius = np.linalg.norm(obj.dimensions[:2]) / 2.0
        xy = rng.uniform(world.bounds_min + radius * 0.5, world.bounds_max - radius * 0.5)
        yaw = rng.uniform(-np.pi, np.pi)
        if options.yaw_step > 0:
            yaw = np.round(yaw / options.yaw_step) * options.yaw_step
    return Pose.from_xyz_yaw(xy[0], xy[1], original.position[2], wrap_angle(yaw))


def rearrange(world, seed, options=None):
    """A rearranged copy of `world`; raises RearrangementError when no valid layout was found."""
    options = options or RearrangeOptions()
    rng = np.random.default_rng(seed)
    original = world
    for _ in range(options.max_attempts):
        candidate = world.copy()
        placed = []
        ok = True
        for obj in candidate.movable_objects():
            for _ in range(60):
                obj.pose = _draw_pose(rng, candidate, obj, original.object(obj.name).pose, options)
                if _fits(candidate, obj, placed, options):
                    break
            else:
                ok = False
                break
            placed.append(obj)
        if ok and not validity_problems(candidate, options.robot_radius, options.clearance):
            candidate.name = f"{world.name}-rearranged-{seed}"
            return candidate
    raise RearrangementError(f"no valid rearrangement of '{world.name}' found for seed {seed} "
                             f"in {options.max_attempts} attempts")


def _fits(world, obj, placed, options):
    """Cheap checks against what is already placed and the fixed structure."""
    rectangle = object_rectangle(world, obj)
    corners = rectangle.corners()
    if np.any(corners < world.bounds_min) or np.any(corners > world.bounds_max):
        return False
    mine = rectangle.grown(options.clearance / 2.0)
    swings = swing_rectangles(world, obj)
    for other in world.objects:
        if other.name == obj.name or other.parent is not None:
            continue
        if other.movable and other not in placed:
            continue
        others = [object_rectangle(world, other)] if other.movable else part_rectangles(world, other)
        others += swing_rectangles(world, other)
        for r in others:
            if rectangles_overlap(mine, r.grown(options.clearance / 2.0)):
                return False
            if any(rectangles_overlap(swing, r) for swing in swings):
                return False
    return True
