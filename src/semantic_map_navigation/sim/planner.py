"""Grid path planning for a disc-shaped base: A* on free cells, then line-of-sight shortcuts."""
import heapq

import numpy as np

_STEPS = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
CLEARANCE_BAND = 0.25  # m beyond the radius where cells cost extra
CLEARANCE_WEIGHT = 3.0  # extra cost per cell at the radius itself
SHORTCUT_MARGIN = 0.08  # m: shortcuts keep this much more than the radius from obstacles


class PlanningError(RuntimeError):
    """No path: the message says why (goal blocked, outside the map, no route)."""


def _segment_free(free, grid, a, b):
    """Is the straight segment between world points a and b on free cells all the way?"""
    length = np.linalg.norm(b - a)
    samples = max(2, int(np.ceil(length / (grid.resolution / 2.0))) + 1)
    points = a + (b - a) * np.linspace(0.0, 1.0, samples)[:, None]
    cells = grid.cell_of(points)
    if not np.all(grid.inside(cells)):
        return False
    return bool(np.all(free[cells[:, 0], cells[:, 1]]))


def plan_path(grid, start_xy, goal_xy, radius):
    """Waypoints (N, 2) in the world frame from start to goal for a disc of `radius`."""
    start_xy, goal_xy = np.asarray(start_xy, dtype=float), np.asarray(goal_xy, dtype=float)
    free = grid.free_for(radius)
    start, goal = tuple(grid.cell_of(start_xy)), tuple(grid.cell_of(goal_xy))
    if not grid.inside(np.array(goal)):
        raise PlanningError(f"goal ({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) lies outside the map")
    if not free[goal]:
        raise PlanningError(f"goal ({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) is blocked: "
                            f"{grid.clearance[goal]:.2f} m to the nearest obstacle, the base needs {radius:.2f} m")
    if not grid.inside(np.array(start)):
        raise PlanningError(f"start ({start_xy[0]:.2f}, {start_xy[1]:.2f}) lies outside the map")
    if not free[start]:
        if grid.clearance[start] <= 0.0:
            raise PlanningError(f"start ({start_xy[0]:.2f}, {start_xy[1]:.2f}) is inside an obstacle")
        # The base may start a little inside the inflated zone (after drift): near the start, let it
        # use cells no closer to obstacles than where it stands, so it can get out.
        rows, cols = np.indices(free.shape)
        near = np.hypot(rows - start[0], cols - start[1]) * grid.resolution <= radius
        free = free | (near & (grid.clearance >= grid.clearance[start]))

    if start == goal:  # e.g. turning on the spot
        return np.array([start_xy, goal_xy])
    goal_arr = np.array(goal)
    # Cells closer than radius + CLEARANCE_BAND to obstacles cost more, so paths keep off walls where
    # there is room and a controller cutting corners (and a base that is not quite where it
    # believes) does not scrape them.
    penalty = CLEARANCE_WEIGHT * np.clip((radius + CLEARANCE_BAND - grid.clearance) / CLEARANCE_BAND, 0.0, 1.0)
    best = {start: 0.0}
    came_from = {}
    frontier = [(0.0, 0.0, start)]
    while frontier:
        _, cost, cell = heapq.heappop(frontier)
        if cell == goal:
            break
        if cost > best.get(cell, np.inf):
            continue
        for dr, dc in _STEPS:
            nxt = (cell[0] + dr, cell[1] + dc)
            if not (0 <= nxt[0] < free.shape[0] and 0 <= nxt[1] < free.shape[1]) or not free[nxt]:
                continue
            step = 1.4142135623730951 if dr and dc else 1.0
            new_cost = cost + step * (1.0 + penalty[nxt])
            if new_cost < best.get(nxt, np.inf):
                best[nxt] = new_cost
                came_from[nxt] = cell
                remaining = np.abs(np.array(nxt) - goal_arr)
                heuristic = remaining.max() + 0.4142135623730951 * remaining.min()
                heapq.heappush(frontier, (new_cost + heuristic, new_cost, nxt))
    else:
        raise PlanningError(f"no route from ({start_xy[0]:.2f}, {start_xy[1]:.2f}) to "
                            f"({goal_xy[0]:.2f}, {goal_xy[1]:.2f}) for a base of radius {radius:.2f} m")

    cells = [goal]
    while cells[-1] != start:
        cells.append(came_from[cells[-1]])
    points = grid.centre_of(np.array(cells[::-1]))
    points[0], points[-1] = start_xy, goal_xy
    return _shortcut(points, grid.free_for(radius + SHORTCUT_MARGIN), grid)


def _shortcut(points, roomy, grid):
    """Drop waypoints that a straight segment with room to spare (`roomy` cells) can skip."""
    kept = [points[0]]
    index = 0
    while index < len(points) - 1:
        far = len(points) - 1
        while far > index + 1 and not _segment_free(roomy, grid, points[index], points[far]):
            far -= 1
        kept.append(points[far])
        index = far
    return np.array(kept)
