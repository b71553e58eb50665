"""Pinhole geometry shared by the renderer, the labeller and the localiser (optical frame: z
forward, x right, y down; `camera` is a robot_profile.CameraModel)."""
import numpy as np


def pixel_rays(camera):
    """(H, W, 3) ray directions with unit z, so a ray's hit distance along it is the pixel's depth."""
    u, v = np.meshgrid(np.arange(camera.width), np.arange(camera.height))
    return np.stack([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, np.ones(u.shape)], axis=-1)


def depth_to_points(depth, camera):
    """Organized XYZ (H, W, 3) in the optical frame from a depth image; NaN where depth is NaN."""
    rays = pixel_rays(camera).astype(np.float32)
    return rays * np.asarray(depth, dtype=np.float32)[..., None]


def project_to_pixels(points, camera):
    """For points (N, 3) in the optical frame: (which points land in the image, their flat pixel
    index in row-major order, their depth)."""
    z = points[:, 2]
    with np.errstate(invalid="ignore"):
        ahead = np.isfinite(z) & (z > 1e-6)
    u = np.round(points[ahead, 0] / z[ahead] * camera.fx + camera.cx).astype(np.int64)
    v = np.round(points[ahead, 1] / z[ahead] * camera.fy + camera.cy).astype(np.int64)
    inside = (u >= 0) & (u < camera.width) & (v >= 0) & (v < camera.height)
    chosen = np.flatnonzero(ahead)[inside]
    return chosen, (v * camera.width + u)[inside], z[chosen]
