"""Waypoints that take the robot around a room ("moving around"), from the annotated world."""
from dataclasses import dataclass

import numpy as np

from .sim.grid import occupancy_grid

# The lattices the package moves around on: evaluate_fcn's 0.7 m, the acquisition's and the
# fetch-can look-around's 1.0 m.  A rearranged world must offer a waypoint on each (rearrange.py).
COVERAGE_STEPS = (0.7, 1.0)
MARGIN = 0.15  # m of clearance beyond the robot's radius that a waypoint keeps from furniture


class NoWaypoint(ValueError):
    """The robot can reach no point of the lattice from its start."""


def coverage_waypoints(world, step=1.0, robot_radius=0.35, margin=MARGIN, seed=0, reachable_only=True):
    """Reachable free points on a `step` lattice, visited nearest-first from the robot's start,
    each facing the centre of the room so the head sweep sees furniture rather than walls.
    With `reachable_only` False, every point free for the robot counts, reachable or not."""
    grid = occupancy_grid(world)
    clearance = robot_radius + margin
    reachable = (grid.reachable_from(world.robot_start.position[:2], clearance) if reachable_only
                 else grid.free_for(clearance))
    xs = np.arange(world.bounds_min[0] + step / 2, world.bounds_max[0], step)
    ys = np.arange(world.bounds_min[1] + step / 2, world.bounds_max[1], step)
    candidates = np.array([[x, y] for x in xs for y in ys])
    cells = grid.cell_of(candidates)
    ok = grid.inside(cells)
    ok[ok] = reachable[cells[ok][:, 0], cells[ok][:, 1]]
    points = candidates[ok]
    if len(points) == 0:
        raise NoWaypoint(f"{world.source}: no reachable waypoint on a {step} m lattice")
    rng = np.random.default_rng(seed)
    jittered = points + rng.uniform(-0.1 * step, 0.1 * step, points.shape)
    cells = grid.cell_of(jittered)
    kept = jittered[reachable[cells[:, 0], cells[:, 1]]]
    # A start in a pocket of moved furniture may reach few lattice points, which the jitter can all
    # push off the free cells (layout 3810, the humanoid): then the lattice points themselves.
    points = kept if len(kept) else points
    order, here, left = [], world.robot_start.position[:2], list(range(len(points)))
    while left:
        nearest = min(left, key=lambda i: np.linalg.norm(points[i] - here))
        order.append(nearest)
        left.remove(nearest)
        here = points[nearest]
    centre = (world.bounds_min + world.bounds_max) / 2.0
    out = []
    for i in order:
        to_centre = centre - points[i]
        yaw = np.arctan2(to_centre[1], to_centre[0]) + rng.uniform(-0.5, 0.5)
        out.append((float(points[i][0]), float(points[i][1]), float(yaw)))
    return out


def moving_around_waypoints(world, step=1.0, robot_radius=0.35, seed=0):
    """The waypoints moving around drives to in `world`, its annotated world.  A semantic map saved
    after a task (the closed loop) may put an object, wrongly, where the robot starts; then every
    point free in the map is taken, and move_base, which sees the real room, skips those it cannot
    reach.  NoWaypoint only when the map has no free point at all."""
    try:
        return coverage_waypoints(world, step, robot_radius, seed=seed)
    except NoWaypoint:
        return coverage_waypoints(world, step, robot_radius, seed=seed, reachable_only=False)


@dataclass
class MovingAroundOptions:
    """How the robot moves around (moving_around's ~params): waypoints on a `grid_step` lattice,
    `headings` base turns at each, and at each turn a head sweep over `tilt_angles` x `pan_angles`
    with a `pause` so that still frames exist."""
    grid_step: float = 1.0
    headings: int = 4
    pan_angles: tuple = (-0.5, 0.5)
    tilt_angles: tuple = (0.25, 0.55)
    pause: float = 1.0  # s the head stays still after each move
    goal_timeout: float = 90.0  # s a base goal may take


def waypoint_views(yaw, lap, options):
    """At one waypoint: [(base heading, [(pan, tilt), ...]), ...].  The pan order alternates from
    one heading and lap to the next, so the head carries on from where it stopped."""
    views = []
    for turn in range(options.headings):
        pans = list(options.pan_angles) if (lap + turn) % 2 == 0 else list(options.pan_angles)[::-1]
        views.append((yaw + 2.0 * np.pi * turn / options.headings,
                      [(pan, tilt) for tilt in options.tilt_angles for pan in pans]))
    return views


def head_move_time(profile, head, pan, tilt):
    """Seconds the head's trajectory to (pan, tilt) takes from `head` (pan, tilt), within its speed
    limits and never under 0.3 s."""
    travel = max(abs(pan - head[0]) / profile.pan.max_velocity, abs(tilt - head[1]) / profile.tilt.max_velocity)
    return max(0.3, 1.2 * travel)
