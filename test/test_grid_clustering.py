"""The exact grid clustering gives python3-pcl's EuclideanClusterExtraction partition of the full
cloud, min and max sizes included, on clouds built to be hard: box surfaces with Kinect-like noise
whose gaps lie within +-3 cm of the tolerance, and random points near percolation."""
import numpy as np
import pytest

from semantic_map_navigation.localisation.clustering import euclidean_clusters, voxel_clusters
from semantic_map_navigation.localisation.grid_clustering import grid_clusters
from semantic_map_navigation.localisation.pipeline import LocaliserOptions

TOLERANCE = 0.1


def boxes_with_gaps(rng, boxes=6, density=800.0):
    """Points on the faces of boxes in a row, 2 mm noise, each gap tolerance +- 3 cm."""
    clouds, x = [], 0.0
    for _ in range(boxes):
        size = rng.uniform(0.2, 0.7, 3)
        centre = np.array([x + size[0] / 2, rng.uniform(-0.05, 0.05), size[2] / 2])
        x += size[0] + TOLERANCE + rng.uniform(-0.03, 0.03)
        count = int(density * 2 * (size[0] * size[1] + size[1] * size[2] + size[0] * size[2]))
        face = rng.integers(0, 3, count)
        local = rng.uniform(-0.5, 0.5, (count, 3)) * size
        local[np.arange(count), face] = rng.choice([-0.5, 0.5], count) * size[face]
        clouds.append(local + centre + rng.normal(0.0, 0.002, (count, 3)))
    return np.vstack(clouds).astype(np.float32)


def partition(clusters):
    return {frozenset(c.tolist()) for c in clusters}


@pytest.mark.parametrize("seed", range(8))
def test_the_partition_is_pcls_on_boxes_with_gaps_near_the_tolerance(seed):
    rng = np.random.default_rng(seed)
    points = boxes_with_gaps(rng, density=rng.uniform(300, 2500))
    max_size = int(rng.integers(2000, 20000))  # some boxes over it: dropped whole, as PCL drops them
    assert partition(grid_clusters(points, TOLERANCE, 10, max_size)) == \
        partition(euclidean_clusters(points, TOLERANCE, 10, max_size))


@pytest.mark.parametrize("seed", range(4))
def test_the_partition_is_pcls_on_random_points_near_percolation(seed):
    rng = np.random.default_rng(100 + seed)
    count = int(rng.uniform(2000, 12000))
    side = (count * TOLERANCE ** 3 / rng.uniform(0.3, 1.5)) ** (1 / 3)
    points = rng.uniform(0.0, side, (count, 3)).astype(np.float32)
    grid = grid_clusters(points, TOLERANCE, 3, 1500)
    assert partition(grid) == partition(euclidean_clusters(points, TOLERANCE, 3, 1500))
    assert [len(c) for c in grid] == sorted((len(c) for c in grid), reverse=True)


def test_the_voxel_approximation_can_split_what_pcl_joins():
    """Why it is only a named option: a voxel's first point stands for it."""
    splits = 0
    for seed in range(8):
        points = boxes_with_gaps(np.random.default_rng(seed), density=400)
        exact = partition(euclidean_clusters(points, TOLERANCE, 1, 10 ** 7))
        splits += partition(voxel_clusters(points, TOLERANCE, 1, 10 ** 7, 0.05)) != exact
        assert partition(grid_clusters(points, TOLERANCE, 1, 10 ** 7)) == exact
    assert splits >= 1


def test_small_inputs_and_unknown_methods():
    assert grid_clusters(np.zeros((3, 3)), TOLERANCE, 10, 100) == []
    (only,) = grid_clusters(np.zeros((12, 3)), TOLERANCE, 10, 100)
    assert len(only) == 12
    with pytest.raises(ValueError, match="clustering must be one of grid, pcl, open3d"):
        LocaliserOptions(clustering="kmeans")


def test_a_vga_sized_cloud():
    points = boxes_with_gaps(np.random.default_rng(42), boxes=8, density=11000)
    assert len(points) > 100000
    assert partition(grid_clusters(points, TOLERANCE, 10, 25000)) == \
        partition(euclidean_clusters(points, TOLERANCE, 10, 25000))


def test_box_labels_as_this_package_or_as_jsks_decomposer_gives_them():
    from semantic_map_navigation.localisation.indices import box_label
    assert [box_label(c) for c in (1, 2, 4)] == [1, 2, 4]
    assert [box_label(c, "jsk") for c in (1, 2, 4)] == [0, 1, 3]  # the background's cluster left out
    with pytest.raises(ValueError, match="expected one of class, jsk"):
        box_label(1, "index")
