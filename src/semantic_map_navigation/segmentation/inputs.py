"""What a segmentation model sees: its input kind, and the network image made for it.

"rgb" is the paper's input, the colour image alone.  "rgbd" adds two channels: the registered depth
(m) and each pixel's height above the floor (m), computed from the depth and the camera's pose in a
floor frame (the map, or base_footprint on a robot without map localisation).  The height is what
tells a 1.45 m fridge from a 0.9 m white cabinet, whatever their colour."""
import numpy as np

from ..camera_geometry import depth_to_points

INPUT_KINDS = {"rgb": 3, "rgbd": 5}  # kind -> input channels
# Normalisation of the depth and height channels (m): about the room's range at a Kinect's distances.
DEPTH_HEIGHT_MEAN = (2.0, 0.6)
DEPTH_HEIGHT_STD = (1.2, 0.5)


def check_input_kind(kind, where):
    if kind not in INPUT_KINDS:
        raise ValueError(f"{where}: input kind must be one of {', '.join(INPUT_KINDS)}, got '{kind}'")
    return kind


def heights_above_floor(depth, camera, camera_pose):
    """(H, W) float32: the height above the floor (z = 0 of the pose's frame) of each pixel's depth
    point; NaN where there is no depth."""
    points = depth_to_points(depth, camera).reshape(-1, 3)
    return camera_pose.transform_points(points)[:, 2].astype(np.float32).reshape(np.shape(depth))


def network_image(bgr, kind, depth=None, heights=None):
    """The image the network is fed before normalisation: the BGR image for "rgb"; for "rgbd" an
    (H, W, 5) float32 of BGR (0..255), depth and height, with 0 where the depth has no reading."""
    if kind == "rgb":
        return bgr
    if depth is None or heights is None:
        raise ValueError("an RGB-D model needs the registered depth and the heights above the floor")
    if np.shape(depth) != bgr.shape[:2] or np.shape(heights) != bgr.shape[:2]:
        raise ValueError(f"depth {np.shape(depth)} and heights {np.shape(heights)} differ from the image's "
                         f"{bgr.shape[:2]}")
    extra = np.stack([np.asarray(depth, np.float32), np.asarray(heights, np.float32)], axis=-1)
    extra[~np.isfinite(extra)] = 0.0
    return np.concatenate([bgr.astype(np.float32), extra], axis=-1)


def normalisation(kind, mean_bgr, std_bgr):
    """(mean, std) per input channel."""
    if kind == "rgb":
        return tuple(mean_bgr), tuple(std_bgr)
    return tuple(mean_bgr) + DEPTH_HEIGHT_MEAN, tuple(std_bgr) + DEPTH_HEIGHT_STD
