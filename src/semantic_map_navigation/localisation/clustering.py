"""Euclidean clustering of points: the exact grid method (grid_clustering.py, the default), PCL
(Debian's python3-pcl) on the full cloud, Open3D's DBSCAN, and the voxel approximation.

All but the approximation give pcl::EuclideanClusterExtraction's partition of the full cloud."""
import numpy as np

from .grid_clustering import grid_clusters


def euclidean_clusters(points, tolerance=0.1, min_size=10, max_size=25000):
    """Lists of indices into `points` (N, 3), largest first, as pcl::EuclideanClusterExtraction."""
    import pcl
    if len(points) < min_size:
        return []
    cloud = pcl.PointCloud(np.ascontiguousarray(points, dtype=np.float32))
    tree = cloud.make_kdtree()
    extraction = cloud.make_EuclideanClusterExtraction()
    extraction.set_ClusterTolerance(float(tolerance))
    extraction.set_MinClusterSize(int(min_size))
    extraction.set_MaxClusterSize(int(max_size))
    extraction.set_SearchMethod(tree)
    clusters = [np.asarray(c, dtype=np.int64) for c in extraction.Extract()]
    return sorted(clusters, key=len, reverse=True)


def dbscan_clusters(points, tolerance=0.1, min_size=10, max_size=25000):
    """The same with Open3D's cluster_dbscan (eps = tolerance, min_points 1 so single linkage)."""
    import open3d as o3d
    if len(points) < min_size:
        return []
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=np.float64)))
    labels = np.asarray(cloud.cluster_dbscan(eps=float(tolerance), min_points=1))
    clusters = [np.flatnonzero(labels == k) for k in range(labels.max() + 1)] if len(labels) else []
    clusters = [c for c in clusters if min_size <= len(c) <= max_size]
    return sorted(clusters, key=len, reverse=True)


def voxel_downsample(points, leaf_size):
    """Indices of one point per occupied voxel (the first in scan order), so clusters can be
    mapped back to the original points."""
    keys = np.floor(points / leaf_size).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    return np.sort(first)


def voxel_clusters(points, tolerance=0.1, min_size=10, max_size=25000, leaf=None, cluster=euclidean_clusters):
    """An approximation, kept as a named option (LocaliserOptions.cluster_leaf > 0): cluster one
    point per voxel of `leaf` (default tolerance / 2), then give every point its voxel's cluster.
    A voxel's first point stands for it, so two representatives across a gap can be farther apart
    than the closest points: it never merges what PCL splits, but may split what PCL joins, and
    with max_size it then keeps pieces PCL would drop.  Sizes count the original points."""
    if len(points) < min_size:
        return []
    leaf = leaf or tolerance / 2.0
    keys = np.floor(points / leaf).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    voxel_clusters_ = cluster(points[first], tolerance, 1, len(first))
    voxel_label = np.full(len(first), -1)
    for k, members in enumerate(voxel_clusters_):
        voxel_label[members] = k
    point_label = voxel_label[inverse]
    out = [np.flatnonzero(point_label == k) for k in range(len(voxel_clusters_))]
    out = [c for c in out if min_size <= len(c) <= max_size]
    return sorted(out, key=len, reverse=True)


CLUSTERINGS = {"grid": grid_clusters, "pcl": euclidean_clusters, "open3d": dbscan_clusters}
