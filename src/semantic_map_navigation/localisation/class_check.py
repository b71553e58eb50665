"""Does a detection fit its class?  A 0.9 m white cabinet, or a wall, labelled refrigerator must
not become a 1.45 m fridge.  The observed cluster's box is checked against the class's known size,
only where a view can tell:
- too tall: its top rises well above the class's (a wall); nothing in front makes a thing taller;
- too low: its top lies well under the class's, it is wider than a sliver, and the top is confirmed: just above the cluster
  the camera sees something farther away (background), not something nearer (a chair in front
  hiding the rest), not nothing (no depth there, or the image's border);
- too wide: its footprint is far larger than the class's;
- floating: a closed cabinet (the fridge, a drawer) whose lowest seen part is higher than a table
  in front could hide; open frames (a table, seen as its top) are not checked for it;
- continues above: the surface the cluster lies on goes on, in the same place, above the class's
  top (a wall, a tall cupboard).  A wall labelled fridge is completed behind the wall, and on a
  robot whose map pose drifts (the humanoid) that can put it inside the room; seen from the
  cluster's own points straight up, a fridge ends at 1.45 m and the camera sees past it there;
- continues sideways: a flat cluster whose surface goes on, on both sides, farther than the class
  is wide (the same wall seen from a camera tilted down, with the space above out of view).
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
    above_heights: tuple = (0.15, 0.3)  # m over the class's top where a continuing surface is looked for
    surface_tolerance: float = 0.08  # m: depth this near a sample's own depth is a surface there
    continues_share: float = 0.5  # of the samples in view that must lie on a surface
    min_above_samples: int = 12  # fewer samples in view tell nothing
    flat_thickness: float = 0.08  # m: a cluster this thin is one face seen
    # m past the widest the class's face can reach, where the sides are looked at: near, and far enough
    # that a wall square behind an object's side (the sample then lies in that wall) does not pass for
    # the side's own surface going on
    beyond_margins: tuple = (0.1, 0.4)
    sideways_share: float = 0.8  # of a side's samples that must lie on a surface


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


def continues_above(cluster_points, class_height, points, camera_pose, camera, options=None, samples=40):
    """Whether the surface under the cluster goes on above the class's top: the cluster's points
    (map frame), raised straight up to `above_heights` over `class_height`, project to pixels whose
    depth is their own (a surface is there).  Out of view, no reading, or background beyond them
    (what a fridge's top shows) is no continuation.  `points`, `camera_pose` and `camera` are as for
    top_confirmed."""
    options = options or ClassCheckOptions()
    if camera is None or len(cluster_points) == 0:
        return False
    chosen = cluster_points[np.linspace(0, len(cluster_points) - 1, min(samples, len(cluster_points))).astype(int)]
    raised = np.concatenate([np.column_stack([chosen[:, :2], np.full(len(chosen), class_height + above)])
                             for above in options.above_heights])
    return bool(_on_surface(raised, points, camera_pose, camera, options.surface_tolerance, options.continues_share,
                            options.min_above_samples))


def continues_sideways(observed, cluster_points, class_width, points, camera_pose, camera, options=None):
    """Whether a flat cluster (one face seen) lies on a surface that goes on beyond where any face of
    the class could end: seen from either end of the cluster, an object `class_width` wide stops
    within `class_width`.  Samples on the face's line, `beyond_margins` past that on each side, at
    the cluster's heights, must show a surface on every side in view; one side at least must be in
    view, all its samples (the other is often out of the image: a fridge's face cut by the border
    passes, since past its one seen end the camera sees beyond it)."""
    options = options or ClassCheckOptions()
    dimensions = np.asarray(observed.dimensions, float)
    if camera is None or len(cluster_points) < 10 or min(dimensions[:2]) > options.flat_thickness:
        return False
    yaw = observed.yaw + (0.0 if dimensions[0] >= dimensions[1] else np.pi / 2)
    direction = np.array([np.cos(yaw), np.sin(yaw)])
    centre = np.asarray(observed.centre[:2], float)
    along = (cluster_points[:, :2] - centre) @ direction
    low, high = float(along.min()), float(along.max())
    heights = np.percentile(cluster_points[:, 2], [25, 50, 75])
    sides = []
    for end, sign in ((max(high, low + class_width), 1.0), (min(low, high - class_width), -1.0)):
        xy = centre + np.array([end + sign * margin for margin in options.beyond_margins])[:, None] * direction
        samples = np.array([[x, y, z] for x, y in xy for z in heights])
        sides.append(_on_surface(samples, points, camera_pose, camera, options.surface_tolerance,
                                 options.sideways_share, min_samples=len(samples)))
    seen = [side for side in sides if side is not None]
    return bool(seen) and all(seen)


def _depths_in_view(samples, points, camera_pose, camera):
    """For map points `samples`: (their depths, the depths the camera measured at their pixels), of
    those in view (ahead of the camera and inside the image) only."""
    optical = camera_pose.inverse().transform_points(samples)
    fx, fy, cx, cy = camera
    depth = np.maximum(optical[:, 2], 1e-6)
    u = np.round(optical[:, 0] / depth * fx + cx).astype(int)
    v = np.round(optical[:, 1] / depth * fy + cy).astype(int)
    height, width = points.shape[:2]
    inside = (optical[:, 2] > 0.3) & (u >= 0) & (u < width) & (v >= 0) & (v < height)
    return optical[inside, 2], points[v[inside], u[inside], 2]


def _on_surface(samples, points, camera_pose, camera, tolerance, share, min_samples):
    """Whether map points lie on what the camera sees: `share` of those in view within `tolerance`
    of their own depth; None when fewer than `min_samples` are in view."""
    own, seen = _depths_in_view(samples, points, camera_pose, camera)
    if len(own) < min_samples:
        return None
    with np.errstate(invalid="ignore"):
        on_surface = np.isfinite(seen) & (np.abs(seen - own) <= tolerance)
    return bool(on_surface.sum() >= share * len(own))


def continues_beyond(observed, cluster_points, shape, points, camera_pose, camera, options=None) -> Optional[str]:
    """"continues_above" or "continues_sideways" when the surface under a closed class's cluster
    goes on where the class would have ended, else None."""
    if continues_above(cluster_points, float(shape.dimensions[2]), points, camera_pose, camera, options):
        return "continues_above"
    if continues_sideways(observed, cluster_points, float(np.max(shape.dimensions[:2])), points, camera_pose,
                          camera, options):
        return "continues_sideways"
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
    fractions = np.array([-0.3, 0.0, 0.3])
    heights = top + (class_height - top) * np.array([0.35, 0.65, 0.95])
    local = np.array([[a * observed.dimensions[0], b * observed.dimensions[1], 0.0]
                      for a in fractions for b in fractions])
    footprint = observed.pose.transform_points(local)[:, :2]
    samples = np.array([[x, y, z] for x, y in footprint for z in heights])
    own, seen = _depths_in_view(samples, points, camera_pose, camera)
    if len(own) < 0.5 * len(samples):
        return False  # that space is mostly out of the view
    with np.errstate(invalid="ignore"):
        beyond = np.isfinite(seen) & (seen > own + options.background_gap)
    return bool(beyond.sum() >= options.confirmed_share * len(samples))
