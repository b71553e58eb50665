"""Where exactly is the object?  Its known shape, registered to the depth points around the current
estimate, independently of the segmentation's labels.

The shape is the object's parts as the annotated world gives them (boxes in the object's frame:
the fridge's door, sides and top; the table's top and legs).  An ICP moves the object on the floor
(x, y and yaw; objects stand on the floor): every point is matched with the nearest point of the
parts' surfaces, the planar rigid motion that best brings the matched pairs together is solved in
a Gauss-Newton step on the point-to-surface distances, and points farther than a shrinking trim distance (other
furniture, the wall behind) are left out.  Points on a top face pull only where they overhang its
edges, so a top seen from above fixes the object sideways, as the ends of a face seen from the
front do.  A near-square footprint is also tried turned by 90 degrees; hypotheses are compared on
the same points with a truncated quadratic.  A turn by 180 degrees is a different front but the
same shape, so which way the object faces stays the caller's (the map's) decision.
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..geometry import Pose, turned_about, wrap_angle


@dataclass
class RegistrationOptions:
    crop_margin: float = 0.2  # m around the estimated box (in its frame) where points are taken
    floor_clearance: float = 0.05  # m: points lower than this are floor
    trims: tuple = (0.2, 0.1, 0.05, 0.03)  # m: points farther from the shape are left out, stage by stage
    iterations: int = 10  # per trim stage
    min_points: int = 150  # fewer matched points: the object is not (or hardly) in view
    max_residual: float = 0.02  # m, RMS of the matched points: worse is a failed registration
    max_correction: float = 0.35  # m: a fit farther from the estimate than this is another object
    min_matched_share: float = 0.5  # of the cropped points: fewer fitting means something else stands there
    square_ratio: float = 0.8  # footprints whose short/long side exceed this also get 90-degree hypotheses
    # A single face fits a longer side as well as its own: a turn must fit clearly better than the
    # estimate's own facing to be taken.
    turn_score_ratio: float = 0.6
    max_points: int = 1500  # subsampled above this, for speed


@dataclass
class Registration:
    pose: Optional[Pose]  # the object's origin pose (facing as estimated), or None when it failed
    residual: float  # m, RMS distance of the matched points to the shape
    points: int  # points matched at the last trim
    correction: float  # m the box centre moved from the estimate
    turned: float  # rad the result is turned from the estimate
    reason: str = ""  # why it failed


def shape_boxes(world_object, small_share=0.05, closed_coverage=0.5):
    """(lows, highs), each (P, 3): boxes whose outer surfaces are what a depth camera sees of the
    object.  A closed cabinet (its parts cover most of each vertical side of their envelope: the
    fridge's back, sides and door) is its envelope, one box: its parts' inner faces (the door's
    back, 4 cm behind its front) would offer false fits exactly a part's thickness off.  An open
    frame (the table's top and legs) is its parts.  Parts too small to matter (a handle) are left
    out, and so is an open hinged part and what it carries: it no longer stands where its box says."""
    open_parts = {p.name for p in world_object.parts if p.hinge is not None and p.hinge.angle > 0.05}
    parts = [p for p in world_object.parts if p.name not in open_parts and p.attached_to not in open_parts]
    def largest_face(size):
        return max(size[0] * size[1], size[0] * size[2], size[1] * size[2])
    whole = largest_face(world_object.dimensions)
    parts = [p for p in parts if largest_face(p.box_max - p.box_min) >= small_share * whole] or parts
    if not parts:
        return world_object.box_min[None].astype(float), world_object.box_max[None].astype(float)
    lows, highs = np.array([p.box_min for p in parts], float), np.array([p.box_max for p in parts], float)
    low, high = lows.min(axis=0), highs.max(axis=0)
    if all(_side_coverage(lows, highs, low, high, axis, side) >= closed_coverage for axis in (0, 1) for side in (0, 1)):
        return low[None], high[None]
    return lows, highs


def _side_coverage(lows, highs, low, high, axis, side, tolerance=0.01):
    """Share of the envelope's vertical side (axis 0 or 1, low or high side) that parts lying on it cover."""
    bound = (low, high)[side][axis]
    on_side = np.abs((lows, highs)[side][:, axis] - bound) < tolerance
    other = 1 - axis
    widths = np.clip(np.minimum(highs[on_side, other], high[other]) - np.maximum(lows[on_side, other], low[other]), 0, None)
    heights = np.clip(np.minimum(highs[on_side, 2], high[2]) - np.maximum(lows[on_side, 2], low[2]), 0, None)
    return float(np.sum(widths * heights) / ((high[other] - low[other]) * (high[2] - low[2])))


def closest_on_boxes(points, lows, highs):
    """For points (N, 3), their nearest points on the surfaces of boxes (P, 3) and the distances."""
    p = points[None]  # (1, N, 3)
    lo, hi = lows[:, None], highs[:, None]  # (P, 1, 3)
    clamped = np.clip(p, lo, hi)
    inside = np.all((p > lo) & (p < hi), axis=2)  # (P, N)
    # A point inside a box goes to the nearest of its six faces.
    to_low, to_high = p - lo, hi - p  # (P, N, 3)
    face_distance = np.concatenate([to_low, to_high], axis=2)  # (P, N, 6)
    face = np.argmin(face_distance, axis=2)
    axis, high_side = face % 3, face >= 3
    projected = np.array(np.broadcast_to(p, clamped.shape))
    box_index, point_index = np.nonzero(inside)
    chosen_axis = axis[box_index, point_index]
    bound = np.where(high_side[box_index, point_index], hi[box_index, 0, chosen_axis], lo[box_index, 0, chosen_axis])
    projected[box_index, point_index, chosen_axis] = bound
    candidates = np.where(inside[..., None], projected, clamped)
    distance = np.linalg.norm(candidates - p, axis=2)  # (P, N)
    nearest = np.argmin(distance, axis=0)
    columns = np.arange(points.shape[0])
    return candidates[nearest, columns], distance[nearest, columns]


def _planar_step(points, targets, distance, damping=1e-4):
    """Gauss-Newton step (angle, shift) moving points (N, 3) on the floor plane to reduce their
    distances to `targets` (their nearest points on the shape).  Point-to-surface: a point on a face
    pulls along the face's normal only, a point overhanging a face's end pulls along the face, so a
    shift along a face is solved at once and not averaged away by the points already on it."""
    normal = (points - targets)[:, :2] / np.maximum(distance, 1e-9)[:, None]
    perpendicular = np.stack([-points[:, 1], points[:, 0]], axis=1)
    jacobian = np.stack([np.sum(normal * perpendicular, axis=1), normal[:, 0], normal[:, 1]], axis=1)
    step = np.linalg.solve(jacobian.T @ jacobian + damping * np.eye(3), -jacobian.T @ distance)
    return step[0], step[1:]


def _rotate(xy, angle):
    c, s = np.cos(angle), np.sin(angle)
    return xy @ np.array([[c, s], [-s, c]])  # rows rotated by +angle


def _fit(points, lows, highs, options):
    """ICP of the shape to `points` given in the hypothesised object frame.  Returns the points'
    correction (angle, shift: p' = R p + t), the RMS and count of the matched points and a score."""
    angle, shift = 0.0, np.zeros(2)
    current = points.copy()
    for trim in options.trims:
        for _ in range(options.iterations):
            target, distance = closest_on_boxes(current, lows, highs)
            matched = distance < trim
            if matched.sum() < 3:
                return angle, shift, np.inf, 0, np.inf
            step_angle, step_shift = _planar_step(current[matched], target[matched], distance[matched])
            current[:, :2] = _rotate(current[:, :2], step_angle) + step_shift
            angle, shift = angle + step_angle, _rotate(shift[None], step_angle)[0] + step_shift
            if abs(step_angle) < 1e-5 and np.linalg.norm(step_shift) < 1e-5:
                break
    _, distance = closest_on_boxes(current, lows, highs)
    matched = distance < options.trims[-1]
    rms = float(np.sqrt(np.mean(distance[matched] ** 2))) if matched.any() else np.inf
    # A hypothesis that leaves points unmatched (a face longer than the side it was put on) pays
    # for each of them.
    score = float(np.mean(np.minimum(distance, options.trims[-2]) ** 2))
    return angle, shift, rms, int(matched.sum()), score


def register_box(points, world_object, estimate, viewpoint=None, options=None):
    """Register `world_object`'s shape (its parts) to `points` (N, 3) in the map, starting from
    `estimate` (its origin pose in the map).  Returns a Registration; on failure its pose is None
    and `reason` says why (too few points, a poor fit, or a fit too far from the estimate or
    explaining too few of the points there: the object is not there).

    A near-square object found turned by 90 degrees could face either way along its new axis (the
    two fit alike); `viewpoint` (x, y of the camera in the map) decides: the robot looks at it from
    in front, so the front faces the camera."""
    options = options or RegistrationOptions()
    lows, highs = shape_boxes(world_object)
    box_min, box_max = world_object.box_min.astype(float), world_object.box_max.astype(float)
    points = np.asarray(points, float).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    local = estimate.inverse().transform_points(points)
    local[:, 2] = points[:, 2] - estimate.position[2]
    margin = options.crop_margin
    inside = (np.all(local[:, :2] > box_min[:2] - margin, axis=1) & np.all(local[:, :2] < box_max[:2] + margin, axis=1)
              & (points[:, 2] > options.floor_clearance) & (local[:, 2] < box_max[2] + margin))
    chosen = local[inside]
    if len(chosen) > options.max_points:
        chosen = chosen[np.random.default_rng(0).choice(len(chosen), options.max_points, replace=False)]
    if len(chosen) < options.min_points:
        return Registration(None, np.inf, len(chosen), 0.0, 0.0,
                            f"{len(chosen)} points near the estimate (need {options.min_points})")
    # Turns are about the shape's own centre, about which it is symmetric (not the object's box's,
    # which a handle may stretch).
    envelope_low, envelope_high = lows.min(axis=0)[:2], highs.max(axis=0)[:2]
    half = (envelope_high - envelope_low) / 2.0
    centre = (envelope_low + envelope_high) / 2.0
    turns = [0.0]
    if min(half) / max(half) > options.square_ratio:
        turns.append(np.pi / 2)  # -90 deg fits as +90 does: the envelope is the same turned 180 deg
    best = None
    for turn in turns:
        hypothesis = chosen.copy()  # points in the frame of the object turned by `turn` about its box centre
        hypothesis[:, :2] = _rotate(chosen[:, :2] - centre, -turn) + centre
        fit = (turn,) + _fit(hypothesis, lows, highs, options)
        if best is None or fit[-1] < options.turn_score_ratio * best[-1]:
            best = fit
    turn, angle, shift, rms, matched, _ = best
    # Object frame of the result, in the estimate's frame: turned by `turn` about the box centre,
    # then moved by the inverse of the points' correction.
    yaw_local = wrap_angle(turn - angle)
    origin_turned = centre - _rotate(centre[None], turn)[0]  # where the turned frame's origin lies
    origin = origin_turned + _rotate(-_rotate(shift[None], -angle), turn)[0]
    pose = estimate.compose(Pose.from_xyz_yaw(origin[0], origin[1], 0.0, yaw_local))
    pose = Pose.from_xyz_yaw(pose.position[0], pose.position[1], estimate.position[2], pose.yaw)
    if turn != 0.0 and viewpoint is not None:
        towards = np.arctan2(viewpoint[1] - pose.position[1], viewpoint[0] - pose.position[0])
        if abs(wrap_angle(pose.yaw - towards)) > np.pi / 2:
            pose = turned_about(pose, centre, np.pi)  # the same fit, its front towards the camera
    moved_centre = pose.transform_points(np.r_[centre, 0.0][None])[0, :2]
    correction = float(np.linalg.norm(moved_centre - estimate.transform_points(np.r_[centre, 0.0][None])[0, :2]))
    turned = wrap_angle(pose.yaw - estimate.yaw)
    if matched < options.min_points:
        return Registration(None, rms, matched, correction, turned, f"only {matched} points fit its shape")
    if rms > options.max_residual:
        return Registration(None, rms, matched, correction, turned, f"poor fit (RMS {rms * 100:.1f} cm)")
    if correction > options.max_correction:
        return Registration(None, rms, matched, correction, turned,
                            f"the best fit lies {correction:.2f} m from the estimate: another object")
    if matched < options.min_matched_share * len(chosen):
        return Registration(None, rms, matched, correction, turned,
                            f"its shape explains only {matched} of {len(chosen)} points there")
    return Registration(pose, rms, matched, correction, turned)


def front_features(world_object):
    """(x of the shape's front face, the small parts standing out of it: the fridge's handle), the
    parts as boxes (low, high) in the object's frame; none for an object without."""
    front = float(shape_boxes(world_object)[1][:, 0].max())
    parts = [p for p in world_object.parts if p.box_max[0] > front + 0.005 and p.box_min[0] >= front - 0.01]
    return front, [(p.box_min.astype(float), p.box_max.astype(float)) for p in parts]


def front_evidence(points, world_object, pose, min_points=15, margin=0.01):
    """Does the face of the registered object (`pose`) that its +x points to carry its front
    features?  Points where a feature would be either stand out of the face (it is the front:
    +1), or lie in the face's plane (it is the back, seen where the front was expected: -1); 0
    when the features are not in view, or the object has none."""
    face, features = front_features(world_object)
    if not features:
        return 0
    local = pose.inverse().transform_points(np.asarray(points, float).reshape(-1, 3))
    local = local[np.all(np.isfinite(local), axis=1)]
    standing_out = in_plane = 0
    for low, high in features:
        window = (np.all(local[:, 1:] >= low[1:] - margin, axis=1) & np.all(local[:, 1:] <= high[1:] + margin, axis=1))
        x = local[window, 0]
        standing_out += int(np.sum((x > face + 0.5 * (high[0] - face)) & (x < high[0] + 2 * margin)))
        in_plane += int(np.sum((x > face - 2 * margin) & (x <= face + 0.5 * (high[0] - face))))
    if standing_out + in_plane < min_points:
        return 0
    return 1 if standing_out > in_plane else -1
