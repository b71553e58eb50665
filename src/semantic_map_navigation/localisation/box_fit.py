"""Gravity-aligned boxes around clusters (ClusterPointIndicesDecomposer with align_boxes):
z up, yaw from the footprint by PCA or a minimum-area rectangle, centre and full dimensions."""
from dataclasses import dataclass

import cv2
import numpy as np

from ..geometry import Pose


@dataclass
class Box:
    centre: np.ndarray  # (3,) in the target frame
    yaw: float  # rad about z
    dimensions: np.ndarray  # (3,) full lengths along the box's x, y (yaw-turned) and z

    @property
    def pose(self):
        return Pose.from_xyz_yaw(*self.centre, yaw=self.yaw)

    def is_valid(self):
        return bool(np.all(np.isfinite(self.centre)) and np.isfinite(self.yaw) and np.all(self.dimensions > 0)
                    and np.all(np.isfinite(self.dimensions)))


def organized_normals(points, max_jump=0.05):
    """Unit normals (H, W, 3) of an organized cloud from central differences; NaN at borders,
    where a neighbour is missing, and across depth jumps (a difference along the line of sight
    over max_jump m plus 3x the spacing): a normal spanning two surfaces is garbage."""
    normals = np.full(points.shape, np.nan, dtype=np.float32)
    across = points[1:-1, 2:] - points[1:-1, :-2]
    down = points[2:, 1:-1] - points[:-2, 1:-1]
    cross = np.cross(across, down)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = cross / np.linalg.norm(cross, axis=-1, keepdims=True)
        spacing = np.maximum(np.hypot(across[..., 0], across[..., 1]), np.hypot(down[..., 0], down[..., 1]))
        jump = np.maximum(np.abs(across[..., 2]), np.abs(down[..., 2])) > max_jump + 3.0 * spacing
    unit[jump] = np.nan
    normals[1:-1, 1:-1] = unit
    return normals


def normals_yaw(normals, max_vertical=0.5, min_count=20, min_share=0.2):
    """Yaw (mod pi/2) of the vertical faces whose normals (N, 3, z up) are given, or None when
    fewer than min_count (or min_share of the points) face sideways, e.g. a table seen from
    above.  Each face votes with angle 4 * theta, so the four faces of a box agree."""
    count = len(normals)
    normals = normals[np.all(np.isfinite(normals), axis=1)]
    sideways = normals[np.abs(normals[:, 2]) < max_vertical]
    if len(sideways) < max(min_count, min_share * count):
        return None
    theta = np.arctan2(sideways[:, 1], sideways[:, 0])
    weight = np.hypot(sideways[:, 0], sideways[:, 1])
    vote = np.sum(weight * np.exp(4j * theta))
    return float(np.angle(vote) / 4.0)


def footprint_yaw(xy, method="min_area"):
    if method == "pca":
        centred = xy - xy.mean(axis=0)
        _, vectors = np.linalg.eigh(centred.T @ centred)
        major = vectors[:, -1]
        return float(np.arctan2(major[1], major[0]))
    if method == "min_area":
        # The rectangle's own corners give the edge direction in our frame, whatever angle
        # convention this OpenCV version reports.
        corners = cv2.boxPoints(cv2.minAreaRect(xy.astype(np.float32)))
        edge = corners[1] - corners[0]
        return float(np.arctan2(edge[1], edge[0]))
    raise ValueError(f"box yaw method must be 'pca' or 'min_area', got '{method}'")


def fit_box(points, method="min_area", min_extent=1e-3, normals=None):
    """The box of points (N, 3) in a z-up frame; yaw in [-pi/2, pi/2).

    With `normals` (N, 3) the yaw comes from the vertical faces' normals when there are enough:
    a partial view hides a corner of the footprint, and the minimum-area rectangle of what is
    left can turn by tens of degrees at almost the same area."""
    points = np.asarray(points, dtype=np.float64)
    finite = np.all(np.isfinite(points), axis=1)
    points = points[finite]
    if len(points) < 3:
        raise ValueError(f"a box needs at least 3 finite points, got {len(points)}")
    yaw = normals_yaw(np.asarray(normals)[finite]) if normals is not None else None
    if yaw is None:
        yaw = footprint_yaw(points[:, :2], method)
    yaw = float(np.mod(yaw + np.pi / 2, np.pi) - np.pi / 2)
    c, s = np.cos(yaw), np.sin(yaw)
    local = points[:, :2] @ np.array([[c, -s], [s, c]])
    low = np.append(local.min(axis=0), points[:, 2].min())
    high = np.append(local.max(axis=0), points[:, 2].max())
    middle = (low + high) / 2.0
    centre = np.array([c * middle[0] - s * middle[1], s * middle[0] + c * middle[1], middle[2]])
    return Box(centre, yaw, np.maximum(high - low, min_extent))
