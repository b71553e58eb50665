"""A 2-D occupancy grid of a world's obstacles, inflated by the robot's radius."""
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..footprint import part_rectangles


@dataclass
class OccupancyGrid:
    occupied: np.ndarray  # (rows, cols) bool: something stands there; rows are y, columns x
    origin: np.ndarray  # world (x, y) of cell (0, 0)'s corner
    resolution: float  # m per cell
    clearance: np.ndarray = None  # (rows, cols) metres from each cell to the nearest occupied cell

    def __post_init__(self):
        if self.clearance is None:
            self.clearance = ndimage.distance_transform_edt(~self.occupied) * self.resolution

    @property
    def shape(self):
        return self.occupied.shape

    def cell_of(self, xy):
        """(row, col) of world points (..., 2); may lie outside the grid."""
        index = np.floor((np.asarray(xy) - self.origin) / self.resolution).astype(int)
        return index[..., ::-1]

    def centre_of(self, cells):
        cells = np.asarray(cells)
        return self.origin + (cells[..., ::-1] + 0.5) * self.resolution

    def inside(self, cells):
        cells = np.asarray(cells)
        return (cells[..., 0] >= 0) & (cells[..., 0] < self.shape[0]) & (cells[..., 1] >= 0) & (cells[..., 1] < self.shape[1])

    def free_for(self, radius):
        """Cells where a disc of `radius` centred in the cell touches nothing."""
        return self.clearance > radius

    def clearance_at(self, xy):
        """Clearance at world points; 0 outside the grid."""
        cells = self.cell_of(xy)
        inside = self.inside(cells)
        out = np.zeros(cells.shape[:-1])
        out[inside] = self.clearance[cells[inside][:, 0], cells[inside][:, 1]]
        return out

    def reachable_from(self, xy, radius):
        """Cells a disc of `radius` can drive to from world point `xy` (8-connected)."""
        free = self.free_for(radius)
        components, _ = ndimage.label(free, structure=np.ones((3, 3)))
        row, col = self.cell_of(xy)
        if not self.inside(np.array([row, col])) or not free[row, col]:
            return np.zeros_like(free)
        return components == components[row, col]


def occupancy_grid(world, resolution=0.05, margin=0.2):
    """Rasterise every obstacle part of the world onto a grid spanning its bounds plus `margin`."""
    origin = world.bounds_min - margin
    size = np.ceil((world.bounds_max + margin - origin) / resolution).astype(int)
    occupied = np.zeros((size[1], size[0]), dtype=bool)
    rows, cols = np.mgrid[0:size[1], 0:size[0]]
    centres = origin + (np.stack([cols, rows], axis=-1) + 0.5) * resolution
    # A cell counts as occupied when a rectangle grown by half a cell covers its centre, so thin
    # parts (legs, wall panels) are never lost between cell centres.
    for obj in world.objects:
        for rectangle in part_rectangles(world, obj):
            low = rectangle.corners().min(axis=0) - resolution
            high = rectangle.corners().max(axis=0) + resolution
            lo_cell = np.clip(np.floor((low - origin) / resolution).astype(int), 0, size - 1)
            hi_cell = np.clip(np.ceil((high - origin) / resolution).astype(int), 0, size - 1)
            window = (slice(lo_cell[1], hi_cell[1] + 1), slice(lo_cell[0], hi_cell[0] + 1))
            occupied[window] |= rectangle.grown(resolution / 2.0).contains(centres[window])
    # Outside the walls is never free floor.
    outside = np.any(centres < world.bounds_min - 1e-9, axis=-1) | np.any(centres > world.bounds_max + 1e-9, axis=-1)
    return OccupancyGrid(occupied | outside, origin, resolution)
