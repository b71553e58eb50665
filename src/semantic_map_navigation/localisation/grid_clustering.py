"""Euclidean clustering whose partition is exactly pcl::EuclideanClusterExtraction's on the full cloud
(single linkage: two points are linked when they are within the tolerance), without a radius search
per point.

Points are binned into cubic cells of side tolerance / sqrt(3), so any two points of one cell are
within the tolerance: a cell is linked inside.  Two points within the tolerance lie at most two cells
apart along each axis, so only those cell pairs are candidates.  A candidate pair is linked when some
point of one is within the tolerance of some point of the other:
1. first looked for among a few representatives of each cell (one point per octant): a hit links the
   pair, as those are real points;
2. then, for pairs still in different clusters, among all their points near the other cell (exact).
Distances are computed in float32, as PCL computes them.  Sizes count points and clusters outside
[min_size, max_size] are dropped whole, as PCL drops them.
"""
import numpy as np
from scipy.cluster.hierarchy import DisjointSet
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

SQRT3 = np.sqrt(3.0)
_ADJACENT = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1) if (dx, dy, dz) > (0, 0, 0)]
_TWO_APART = [(dx, dy, dz) for dx in range(-2, 3) for dy in range(-2, 3) for dz in range(-2, 3)
              if (dx, dy, dz) > (0, 0, 0) and max(abs(dx), abs(dy), abs(dz)) == 2
              and sum(abs(v) == 2 for v in (dx, dy, dz)) < 3]  # three axes two apart: farther than the tolerance
_CERTIFY_CHUNK = 20000


class _Cells:
    """The occupied cells of side `size`: each point's cell, and each cell's points in a sorted order."""

    def __init__(self, points, size):
        coords = np.floor(points / size).astype(np.int64)
        low = coords.min(axis=0) - 2
        span = coords.max(axis=0) - low + 3  # room for offsets of +-2 without wrapping
        self.strides = np.array([span[1] * span[2], span[2], 1], dtype=np.int64)
        keys = (coords - low) @ self.strides
        self.order = np.argsort(keys, kind="stable")
        sorted_keys = keys[self.order]
        starts = np.flatnonzero(np.r_[True, sorted_keys[1:] != sorted_keys[:-1]])
        self.keys = sorted_keys[starts]
        self.starts = np.r_[starts, len(keys)]
        self.of_point = np.empty(len(keys), dtype=np.int64)
        self.of_point[self.order] = np.repeat(np.arange(len(self.keys)), np.diff(self.starts))

    def __len__(self):
        return len(self.keys)

    def members(self, cell):
        return self.order[self.starts[cell]:self.starts[cell + 1]]

    def pairs(self, offsets):
        """(i, j) of occupied cells j = i + offset, for each offset."""
        firsts, seconds = [], []
        for offset in offsets:
            wanted = self.keys + int(np.dot(offset, self.strides))
            found = np.searchsorted(self.keys, wanted)
            found = np.minimum(found, len(self.keys) - 1)
            hit = self.keys[found] == wanted
            firsts.append(np.flatnonzero(hit))
            seconds.append(found[hit])
        return np.concatenate(firsts), np.concatenate(seconds)


def _extents(points, cells):
    """(cells, 3) lowest and highest coordinates of each cell's points."""
    ordered = points[cells.order]
    starts = cells.starts[:-1]
    return np.minimum.reduceat(ordered, starts, axis=0), np.maximum.reduceat(ordered, starts, axis=0)


def _may_link(low, high, first, second, tolerance):
    """False where the two cells' point extents are farther apart than the tolerance (so no two of
    their points can be linked); True where they might be."""
    gap = np.maximum(np.maximum(low[first] - high[second], low[second] - high[first]), 0.0)
    return np.sum(gap.astype(np.float64) ** 2, axis=1) <= tolerance * tolerance * (1.0 + 1e-6)


def _representatives(points, cells, size):
    """(cells, 8, 3) float32: one point per octant of each cell (NaN where an octant is empty: a NaN
    distance links nothing)."""
    octant = np.floor(points / (size / 2.0)).astype(np.int64) % 2
    slot = octant @ np.array([4, 2, 1])
    reps = np.full((len(cells), 8, 3), np.nan, dtype=np.float32)
    reps[cells.of_point, slot] = points  # any point of the octant will do: the last written stays
    return reps


def _linked_by_representatives(reps, first, second, limit):
    """True where a representative of one cell is within the tolerance of one of the other's: first
    the two cells' first representatives alone (enough on a dense surface), then all 8 x 8."""
    a, b = _first_present(reps[first]), _first_present(reps[second])
    linked = np.sum((a - b) ** 2, axis=1, dtype=np.float32) <= limit
    rest = np.flatnonzero(~linked)
    linked[rest] = _all_representatives_linked(reps, first[rest], second[rest], limit)
    return linked


def _first_present(cell_reps):
    present = ~np.isnan(cell_reps[:, :, 0])
    return cell_reps[np.arange(len(cell_reps)), np.argmax(present, axis=1)]


def _all_representatives_linked(reps, first, second, limit):
    linked = np.zeros(len(first), dtype=bool)
    for begin in range(0, len(first), _CERTIFY_CHUNK):
        a = reps[first[begin:begin + _CERTIFY_CHUNK]][:, :, None, :]
        b = reps[second[begin:begin + _CERTIFY_CHUNK]][:, None, :, :]
        squared = np.sum((a - b) ** 2, axis=-1, dtype=np.float32)
        linked[begin:begin + _CERTIFY_CHUNK] = (squared <= limit).any(axis=(1, 2))
    return linked


def _near(points, other, tolerance):
    """The rows of `points` within the tolerance of the box around `other`."""
    low, high = other.min(axis=0) - tolerance, other.max(axis=0) + tolerance
    return points[np.all((points >= low) & (points <= high), axis=1)]


def _exactly_linked(points_a, points_b, tolerance, limit):
    near_a, near_b = _near(points_a, points_b, tolerance), _near(points_b, points_a, tolerance)
    if not len(near_a) or not len(near_b):
        return False
    # the nearest neighbour in float64, then the candidates' distances in float32 as PCL has them
    distance, index = cKDTree(near_b.astype(np.float64)).query(near_a.astype(np.float64), k=1,
                                                               distance_upper_bound=tolerance * 1.0001)
    found = np.isfinite(distance)
    if not found.any():
        return False
    squared = np.sum((near_a[found] - near_b[index[found]]) ** 2, axis=1, dtype=np.float32)
    return bool((squared <= limit).any())


def grid_clusters(points, tolerance=0.1, min_size=10, max_size=25000):
    """Lists of indices into `points` (N, 3), largest first: pcl::EuclideanClusterExtraction's
    clusters of the whole cloud, with its min and max sizes."""
    if len(points) < max(min_size, 1):
        return []
    points = np.ascontiguousarray(points, dtype=np.float32)
    limit = np.float32(tolerance) * np.float32(tolerance)
    size = tolerance / SQRT3
    cells = _Cells(points, size)
    reps = _representatives(points, cells, size)
    low, high = _extents(points, cells)

    # neighbouring cells first, certified by their representatives
    first, second = cells.pairs(_ADJACENT)
    keep = _may_link(low, high, first, second, tolerance)
    first, second = first[keep], second[keep]
    linked = _linked_by_representatives(reps, first, second, limit)
    graph = coo_matrix((np.ones(int(linked.sum())), (first[linked], second[linked])), shape=(len(cells),) * 2)
    _, labels = connected_components(graph, directed=False)
    # cells two apart only where they are still in different clusters
    far_first, far_second = cells.pairs(_TWO_APART)
    apart = labels[far_first] != labels[far_second]
    far_first, far_second = far_first[apart], far_second[apart]
    keep = _may_link(low, high, far_first, far_second, tolerance)
    far_first, far_second = far_first[keep], far_second[keep]
    far_linked = _linked_by_representatives(reps, far_first, far_second, limit)
    if far_linked.any():
        graph = coo_matrix((np.ones(int(linked.sum() + far_linked.sum())),
                            (np.r_[first[linked], far_first[far_linked]], np.r_[second[linked], far_second[far_linked]])),
                           shape=(len(cells),) * 2)
        _, labels = connected_components(graph, directed=False)

    # the rest exactly, skipping pairs an earlier link already joined
    unions = DisjointSet(range(labels.max() + 1))
    rest_first = np.r_[first[~linked], far_first[~far_linked]]
    rest_second = np.r_[second[~linked], far_second[~far_linked]]
    undecided = labels[rest_first] != labels[rest_second]
    for cell_a, cell_b in zip(rest_first[undecided], rest_second[undecided]):
        if unions.connected(labels[cell_a], labels[cell_b]):
            continue
        if _exactly_linked(points[cells.members(cell_a)], points[cells.members(cell_b)], tolerance, limit):
            unions.merge(labels[cell_a], labels[cell_b])
    roots = np.array([unions[label] for label in range(labels.max() + 1)])
    point_cluster = roots[labels][cells.of_point]

    order = np.argsort(point_cluster, kind="stable")
    boundaries = np.flatnonzero(np.r_[True, np.diff(point_cluster[order]) != 0, True])
    clusters = [order[boundaries[k]:boundaries[k + 1]] for k in range(len(boundaries) - 1)]
    clusters = [np.sort(c) for c in clusters if min_size <= len(c) <= max_size]
    return sorted(clusters, key=len, reverse=True)
