"""Waypoints that take the robot around a room ("moving around"), from the annotated world."""
import numpy as np

from .sim.grid import occupancy_grid

# The lattices the package moves around on: evaluate_fcn's 0.7 m, the acquisition's and the
# fetch-can look-around's 1.0 m.  A rearranged world must offer a waypoint on each (rearrange.py).
COVERAGE_STEPS = (0.7, 1.0)
MARGIN = 0.15  # m of clearance beyond the robot's radius that a waypoint keeps from furniture


class NoWaypoint(ValueError):
    """The robot can reach no point of the lattice from its start."""


def coverage_waypoints(world, step=1.0, robot_radius=0.35, margin=MARGIN, seed=0):
    """Reachable free points on a `step` lattice, visited nearest-first from the robot's start,
    each facing the centre of the room so the head sweep sees furniture rather than walls."""
    grid = occupancy_grid(world)
    reachable = grid.reachable_from(world.robot_start.position[:2], robot_radius + margin)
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
    points = points + rng.uniform(-0.1 * step, 0.1 * step, points.shape)
    cells = grid.cell_of(points)
    points = points[reachable[cells[:, 0], cells[:, 1]]]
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
