"""Does a detection fit its class?  A 0.9 m white cabinet, or a wall, labelled refrigerator must
not become a 1.45 m fridge.  The observed cluster's box is checked against the class's known size,
only where a view can tell:
- too tall: its top rises well above the class's (a wall); nothing in front makes a thing taller;
- too low: its top lies well under the class's, it is wider than a sliver, and the top is confirmed: just above the cluster
  the camera sees something farther away (background), not something nearer (a chair in front
  hiding the rest), not nothing (no depth there, or the image's border);
- too wide: its footprint is far larger than the class's;
- floating: a closed cabinet (the fridge, a drawer) whose lowest seen part is higher than a table
  in front could hide; open frames (a table, seen as its top) are not checked for it.
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np


@dataclass
class ClassCheckOptions:
    top_tolerance: float = 0.2  # m the observed top may lie under (or over) the class's
    floating_share: float = 0.75  # of a closed class's height: a bottom higher than this floats
    width_factor: float = 1.3  # the observed footprint may exceed the class's diagonal by this factor ...
    width_margin: float = 0.2  # ... plus this (m)
    background_gap: float = 0.15  # m farther than the cluster that counts as background above it
    confirmed_share: float = 0.6  # of the cluster's columns that must show background above its top
    min_width: float = 0.25  # m: a narrower cluster (a sliver seen past something) is no evidence of a height


def shape_problem(observed, shape, top_confirmed, options=None) -> Optional[str]:
    """Why the observed box (localisation.box_fit.Box, floor at z = 0) cannot be an object of the
    class `shape` (completion.ClassShape), as a short reason key, or None when it can."""
    options = options or ClassCheckOptions()
    height = float(shape.dimensions[2])
    top = float(observed.centre[2] + observed.dimensions[2] / 2.0)
    bottom = float(observed.centre[2] - observed.dimensions[2] / 2.0)
    if top > height + options.top_tolerance:
        return "too_tall"
    wide_enough = float(np.max(observed.dimensions[:2])) >= options.min_width
    if top_confirmed and wide_enough and top < height - options.top_tolerance:
        return "too_low"
    if shape.closed and bottom > options.floating_share * height:
        return "floating"
    diagonal = float(np.hypot(shape.dimensions[0], shape.dimensions[1]))
    if float(np.max(observed.dimensions[:2])) > options.width_factor * diagonal + options.width_margin:
        return "too_wide"
    return None


def pinhole_from_cloud(points, samples=2000):
    """(fx, fy, cx, cy) of the camera an organized cloud (H, W, 3, optical frame) came from, by
    least squares of its pixels against x/z and y/z (the localiser is given points, not a camera)."""
    height, width = points.shape[:2]
    v, u = np.divmod(np.arange(height * width), width)
    flat = points.reshape(-1, 3)
    valid = np.flatnonzero(np.isfinite(flat).all(axis=1) & (flat[:, 2] > 1e-3))
    if len(valid) < 10:
        return None
    valid = valid[np.linspace(0, len(valid) - 1, min(samples, len(valid))).astype(int)]
    x, y = flat[valid, 0] / flat[valid, 2], flat[valid, 1] / flat[valid, 2]
    fx, cx = np.linalg.lstsq(np.stack([x, np.ones_like(x)], axis=1), u[valid], rcond=None)[0]
    fy, cy = np.linalg.lstsq(np.stack([y, np.ones_like(y)], axis=1), v[valid], rcond=None)[0]
    return fx, fy, cx, cy


def top_confirmed(observed, class_height, points, camera_pose, camera, options=None):
    """Whether the view shows the space where the rest of the object would be if it were as tall
    as its class, and shows it empty: points sampled in that space (above the observed top, over its
    footprint) project to pixels whose depth lies beyond them.  Something nearer in front, no
    reading, the image's border, or a surface there (the object continuing, unlabelled) confirm
    nothing.  `points` is the frame's organized cloud (optical frame), `camera_pose` puts it in the map,
    `camera` is pinhole_from_cloud(points) (fitted once per frame)."""
    options = options or ClassCheckOptions()
    top = float(observed.centre[2] + observed.dimensions[2] / 2.0)
    if camera is None or class_height - top < options.top_tolerance:
        return False
    fx, fy, cx, cy = camera
    fractions = np.array([-0.3, 0.0, 0.3])
    heights = top + (class_height - top) * np.array([0.35, 0.65, 0.95])
    local = np.array([[a * observed.dimensions[0], b * observed.dimensions[1], 0.0]
                      for a in fractions for b in fractions])
    footprint = observed.pose.transform_points(local)[:, :2]
    samples = np.array([[x, y, z] for x, y in footprint for z in heights])
    optical = camera_pose.inverse().transform_points(samples)
    ahead = optical[:, 2] > 0.3
    u = np.round(optical[:, 0] / np.maximum(optical[:, 2], 1e-6) * fx + cx).astype(int)
    v = np.round(optical[:, 1] / np.maximum(optical[:, 2], 1e-6) * fy + cy).astype(int)
    height, width = points.shape[:2]
    inside = ahead & (u >= 0) & (u < width) & (v >= 0) & (v < height)
    if inside.sum() < 0.5 * len(samples):
        return False  # that space is mostly out of the view
    seen = points[v[inside], u[inside], 2]
    with np.errstate(invalid="ignore"):
        beyond = np.isfinite(seen) & (seen > optical[inside, 2] + options.background_gap)
    return bool(beyond.sum() >= options.confirmed_share * len(samples))
