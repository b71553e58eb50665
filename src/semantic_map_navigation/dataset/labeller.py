"""Label images from an annotated world: the points of the registered cloud that lie inside an
object's box get that object's class, and are projected into the RGB image.

Only points the sensor sees are labelled, so occlusion is handled for free.  Label values:
0 background, i the class i, IGNORE (255) where the label is unknown:
- a pixel with no depth reading (NaN) and no labelled neighbour: the sensor says nothing there;
- a point inside boxes of two different classes (overlapping padded boxes): ambiguous.
The projection is sparse where the cloud is thinner than the image (another resolution, another
camera, dropouts).  It is made dense by filling holes, and only holes, from their nearest
labelled pixel within `fill_radius` pixels.  Pixels that already hold a projected point keep
their own label.

`box_projection_labels` is the naive method the paper rejected: each whole box is projected, the
nearest box winning per pixel, with no regard for what the sensor actually sees.
"""
from dataclasses import dataclass

import cv2
import numpy as np

from ..camera_geometry import pixel_rays, project_to_pixels
from ..geometry import ray_box_crossings

IGNORE = 255


@dataclass
class LabellerOptions:
    floor_height: float = 0.02  # m: points below this (map z) are floor, never an object
    fill_radius: int = 2  # px: holes filled from labelled pixels this close
    ignore_ambiguous: bool = True  # False: the box listed first wins


def point_labels(points_map, boxes, options=None):
    """Class per point (N,) for map-frame points (N, 3); NaN points get IGNORE."""
    options = options or LabellerOptions()
    valid = np.all(np.isfinite(points_map), axis=1)
    labels = np.zeros(len(points_map), dtype=np.uint8)
    labels[~valid] = IGNORE
    claimed = np.zeros(len(points_map), dtype=np.uint8)  # first class whose box holds the point
    ambiguous = np.zeros(len(points_map), dtype=bool)
    with np.errstate(invalid="ignore"):
        index = np.flatnonzero(valid & (points_map[:, 2] >= options.floor_height))
    columns = np.ascontiguousarray(points_map.T, dtype=np.float32)
    for box in boxes:
        hit = box.inside_indices(columns, index)
        ambiguous[hit] |= (claimed[hit] != 0) & (claimed[hit] != box.label)
        claimed[hit] = np.where(claimed[hit] == 0, box.label, claimed[hit])
    labels[claimed > 0] = claimed[claimed > 0]
    if options.ignore_ambiguous:
        labels[ambiguous] = IGNORE
    return labels


def project_labels(points_camera, labels, camera, fill_radius=2):
    """Label image (H, W) of `camera` from points in its optical frame (N, 3) and their labels.

    Nearest point wins per pixel (a z-buffer by sorting); unlabelled holes are filled from the
    nearest labelled pixel within fill_radius; what stays empty is IGNORE."""
    image = np.full(camera.height * camera.width, IGNORE, dtype=np.uint8)
    chosen, pixel, depth = project_to_pixels(points_camera, camera)
    # Far to near, so that the last write per pixel (numpy keeps the last) is the nearest point.
    order = np.argsort(-depth, kind="stable")
    image[pixel[order]] = labels[chosen][order]
    image = image.reshape(camera.height, camera.width)
    if fill_radius > 0:
        image = fill_holes(image, fill_radius)
    return image


def fill_holes(image, radius):
    """Give IGNORE pixels the label of the nearest labelled pixel within `radius`."""
    holes = image == IGNORE
    if not holes.any() or holes.all():
        return image
    # Distance transform with labels: for every pixel, the nearest non-hole pixel.
    distance, nearest = cv2.distanceTransformWithLabels(holes.astype(np.uint8), cv2.DIST_L2, 3,
                                                        labelType=cv2.DIST_LABEL_PIXEL)
    source_rows, source_cols = np.nonzero(~holes)
    # cv2 numbers the zero (non-hole) pixels 1..K in row-major order of their positions.
    lookup = np.zeros(len(source_rows) + 1, dtype=np.uint8)
    lookup[1:] = image[source_rows, source_cols]
    filled = lookup[nearest]
    out = image.copy()
    fill = holes & (distance <= radius)
    out[fill] = filled[fill]
    return out


def label_frame(points_optical, camera_pose, boxes, camera, options=None):
    """Label image for one frame: points (H, W, 3) or (N, 3) in the optical frame of `camera`,
    `camera_pose` the optical frame's pose in the map."""
    options = options or LabellerOptions()
    points = points_optical.reshape(-1, 3)
    rotation = camera_pose.rotation.as_matrix().astype(np.float32)
    points_map = points.astype(np.float32) @ rotation.T + camera_pose.position.astype(np.float32)
    labels = point_labels(points_map, boxes, options)
    if points_optical.shape[:2] == (camera.height, camera.width):
        # An organized cloud registered to this image: each point already sits on its own pixel.
        image = labels.reshape(camera.height, camera.width)
        return fill_holes(image, options.fill_radius) if options.fill_radius > 0 else image
    return project_labels(points, labels, camera, options.fill_radius)


def box_projection_labels(camera_pose, boxes, camera):
    """The naive label image: every box drawn whole, nearest box in front; background elsewhere."""
    directions = pixel_rays(camera).reshape(-1, 3) @ camera_pose.rotation.as_matrix().T
    nearest = np.full(len(directions), np.inf)
    labels = np.zeros(len(directions), dtype=np.uint8)
    for box in boxes:
        axes = box.pose.rotation.as_matrix()
        origin = (camera_pose.position - box.pose.position) @ axes
        direction = directions @ axes
        half = box.dimensions / 2.0
        t_near, t_far = ray_box_crossings(origin, direction, -half, half)
        hit = (t_far >= np.maximum(t_near, 0.0)) & (t_near < nearest)
        nearest[hit] = np.maximum(t_near[hit], 0.0)
        labels[hit] = box.label
    return labels.reshape(camera.height, camera.width)
