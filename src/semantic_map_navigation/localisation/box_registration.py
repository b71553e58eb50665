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
same shape, so which way the object faces stays the caller's (the map's) decision.  With the
camera's position, the rays to the points it saw count as well: a shape that the camera saw the
floor through does not stand there.
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..geometry import Pose, ray_box_crossings, turned_about, wrap_angle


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
    # A search (`register_box(..., search=True)`), for an estimate that may be far off (a spot that
    # cannot be reached is the sign): fits start from yaws every `search_step` over a half turn, each
    # also shifted by `search_shift` on a 3 x 3 grid, on points from a disc around the estimate that
    # holds the object however it is turned and moved; fits are accepted this much farther away.
    search_step: float = np.pi / 4
    search_shift: float = 0.25  # m: fits also start this far to each side of the estimate
    search_max_correction: float = 0.6  # m
    # Fits scoring within this factor of the best are its rivals; a rival whose centre lies
    # farther than this from the best's makes the view ambiguous.
    search_ambiguity: float = 1.1
    search_agreement: float = 0.1  # m
    # See-through: with the camera's height known, a ray from the camera to a point it saw that
    # passes through the shape (its boxes shrunk by `see_through_margin`, so that a ray grazing an
    # edge does not count) says the shape does not stand there.  Each such point costs a hypothesis
    # what a point left unmatched does; a fit that more than `max_see_through` of the points
    # around it see past is refused.
    see_through_margin: float = 0.02  # m
    max_see_through: float = 0.03
    max_rays: int = 2000  # subsampled above this, for speed


@dataclass
class Registration:
    pose: Optional[Pose]  # the object's origin pose (facing as estimated), or None when it failed
    residual: float  # m, RMS distance of the matched points to the shape
    points: int  # points matched at the last trim
    correction: float  # m the box centre moved from the estimate
    turned: float  # rad the result is turned from the estimate
    reason: str = ""  # why it failed
    see_through: float = 0.0  # points the camera saw through the fit's shape, per point around it
    # Failed because too few points lay around the estimate at all: nothing of that size stands
    # there in view (as against points there that no pose of the shape fits).
    nothing_near: bool = False
    # Failed because points stand around the estimate that no pose of the shape explains, or that
    # the camera saw through where it would stand: something else is there (a bookshelf the labels
    # took for the fridge), as against too few points, or a view that fits several poses alike.
    contradicted: bool = False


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


def is_closed(lows, floor=0.05):
    """Whether shape_boxes gave a closed cabinet: one box down to the floor (the fridge), not an
    open frame (the table's top)."""
    return len(lows) == 1 and lows[0, 2] < floor


def shape_centre(lows, highs):
    """(half extents, centre) on the floor of the shape's envelope, in the object's frame: turns are
    about this centre, about which the shape is symmetric (not the object's box's, which a handle
    may stretch)."""
    low, high = lows.min(axis=0)[:2], highs.max(axis=0)[:2]
    return (high - low) / 2.0, (low + high) / 2.0


def _centre_in_map(pose, centre):
    return pose.transform_points(np.r_[centre, 0.0][None])[0, :2]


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
    return candidates[nearest, columns], distance[nearest, columns], nearest


def surface_normals(points, radius=0.06, neighbours=20):
    """Unit normals (N, 3) of points (N, 3) from their neighbours (Open3D), sign arbitrary."""
    import open3d as o3d
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, float)))
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=neighbours))
    return np.asarray(cloud.normals)


def seen_matches(targets, boxes, lows, highs, camera_xy, normals, tolerance=1e-6, min_alignment=np.cos(np.radians(45.0))):
    """Whether each point may be matched with its nearest point on the shape, `targets` (N, 3) on
    the surface of box `boxes` (N,): one face that target lies on (an edge has two) must be turned
    towards the camera (x, y in the same frame; the top and bottom count, the camera's height is
    not known here) and lie about parallel to the point's own surface (`normals`, N x 3).
    Otherwise a wall 17 cm beside a fridge is matched to the fridge's hidden side, or to the edge
    of its front, and pulls the fridge against it."""
    low, high = lows[boxes], highs[boxes]
    on_low, on_high = np.abs(targets - low) < tolerance, np.abs(targets - high) < tolerance
    camera = np.append(np.asarray(camera_xy, float)[:2], np.nan)
    with np.errstate(invalid="ignore"):
        towards_low, towards_high = camera < low, camera > high  # (N, 3)
    towards_low[:, 2] = towards_high[:, 2] = True
    aligned = np.abs(normals) >= min_alignment  # (N, 3): the point's surface faces along that axis
    return np.any(((on_low & towards_low) | (on_high & towards_high)) & aligned, axis=1)


def seen_through(points, camera, lows, highs, margin=0.02):
    """Whether the camera's ray to each point (N, 3; camera (3,), in the shape's frame) passes
    through one of the boxes (P, 3), each shrunk by `margin` (at most a third of its size), before
    it reaches the point: the camera saw past where the shape would be."""
    shrink = np.minimum(margin, (highs - lows) / 3.0)
    low, high = (lows + shrink)[:, None], (highs - shrink)[:, None]  # (P, 1, 3)
    # rays from the camera that reach their point at 1: (P, N) fractions where they cross each box
    enters, leaves = ray_box_crossings(camera, np.asarray(points, float) - camera, low, high)
    return np.any((enters < leaves) & (leaves > 0.0) & (enters < 1.0), axis=0)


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


def _seen_distances(current, lows, highs, camera, normals):
    """Nearest points on the shape, their distances where the match can be what the camera saw
    (seen_matches; infinite elsewhere; without a camera every match counts), and all distances."""
    target, distance, boxes = closest_on_boxes(current, lows, highs)
    seen = distance if camera is None else \
        np.where(seen_matches(target, boxes, lows, highs, camera, normals), distance, np.inf)
    return target, seen, distance


def _fit(points, lows, highs, options, camera=None, normals=None):
    """ICP of the shape to `points` given in the hypothesised object frame, seen from `camera` (x, y
    in that frame, or None) with the points' surface `normals`.  Returns the points' correction
    (angle, shift: p' = R p + t), the RMS and count of the matched points and a score.

    Points of a neighbour flush with a face, overhanging its end, pull the shape along that face in
    the wide trims, and can drag a start that fitted off the object (tuning seed 1075: the fridge's
    true pose slid 1.3 m towards the bookshelf beside its side, to no match at all; a start 5 cm
    off slid until a face 90 deg off fitted better).  So for a closed shape the ICP also runs from
    the narrow trims alone, and the better of the two, by score, is the fit.  An open frame (the
    table: its top and legs) keeps the wide trims only: with both, three tuning layouts (1049,
    1055, 1063) newly failed to place the can (1049 and 1055: 19-71 cm off the table's spot)."""
    if camera is not None:
        camera, normals = np.asarray(camera, float), np.asarray(normals, float)
    stages = (options.trims, options.trims[-2:]) if is_closed(lows) else (options.trims,)
    fits = [_icp(points, lows, highs, options, trims, camera, normals) for trims in stages]
    return min(fits, key=lambda fit: fit[-1])


def _icp(points, lows, highs, options, trims, camera, normals):
    """_fit's ICP through the trims given, wide to narrow; returns what _fit does."""
    angle, shift = 0.0, np.zeros(2)
    current = points.copy()
    if camera is not None:
        camera, normals = camera.copy(), normals.copy()
    for trim in trims:
        for _ in range(options.iterations):
            target, distance, _ = _seen_distances(current, lows, highs, camera, normals)
            matched = distance < trim
            if matched.sum() < 3:  # run off the points
                return angle, shift, np.inf, 0, np.inf
            step_angle, step_shift = _planar_step(current[matched], target[matched], distance[matched])
            current[:, :2] = _rotate(current[:, :2], step_angle) + step_shift
            if camera is not None:  # the camera and the surfaces turn with the points they saw
                camera = _rotate(camera[None], step_angle)[0] + step_shift
                normals[:, :2] = _rotate(normals[:, :2], step_angle)
            angle, shift = angle + step_angle, _rotate(shift[None], step_angle)[0] + step_shift
            if abs(step_angle) < 1e-5 and np.linalg.norm(step_shift) < 1e-5:
                break
    _, distance, any_face = _seen_distances(current, lows, highs, camera, normals)
    matched = distance < options.trims[-1]
    rms = float(np.sqrt(np.mean(distance[matched] ** 2))) if matched.any() else np.inf
    # A hypothesis that leaves points unmatched (a face longer than the side it was put on) pays
    # for each of them; the points by any face, seen or not, so that hypotheses compare alike.
    score = float(np.mean(np.minimum(any_face, options.trims[-2]) ** 2))
    return angle, shift, rms, int(matched.sum()), score


def _near_box(local, heights, box_min, box_max, options):
    """Which points (in an object frame, `heights` above the floor) lie around its box."""
    margin = options.crop_margin
    return (np.all(local[:, :2] > box_min[:2] - margin, axis=1) & np.all(local[:, :2] < box_max[:2] + margin, axis=1)
            & (heights > options.floor_clearance) & (local[:, 2] < box_max[2] + margin))


def _hypotheses(half, options, search):
    """(yaw turn about the shape's centre, shift (2,) in the estimate's frame) to start fits from.
    A box shape is the same turned by 180 degrees, so a half turn covers every axis."""
    if search:
        shifts = [np.array([dx, dy]) for dx in (0.0, -options.search_shift, options.search_shift)
                  for dy in (0.0, -options.search_shift, options.search_shift)]
        return [(turn, shift) for turn in np.arange(0.0, np.pi - 1e-9, options.search_step) for shift in shifts]
    hypotheses = [(0.0, np.zeros(2))]
    if min(half) / max(half) > options.square_ratio:
        hypotheses.append((np.pi / 2, np.zeros(2)))  # -90 deg fits as +90 does: the envelope is the same turned 180 deg
    return hypotheses


def _rays(points, viewpoint, estimate, options):
    """(camera (3,), points (M, 3), how many of the `points` each of those stands for), in the
    estimate's frame, for the see-through check: the points around the estimate at any height, the
    floor included (the floor seen where a table's top would be tells most), subsampled; None
    without the camera's height (`viewpoint` x, y only)."""
    if viewpoint is None or len(viewpoint) < 3:
        return None
    camera = estimate.inverse().transform_points(np.asarray(viewpoint, float)[None, :3])[0]
    camera[2] = viewpoint[2] - estimate.position[2]
    weight = 1.0
    if len(points) > options.max_rays:
        weight = len(points) / options.max_rays
        points = points[np.random.default_rng(1).choice(len(points), options.max_rays, replace=False)]
    return camera, points, weight


def _with_see_through(fit, rays, around, lows, highs, centre, options):
    """The fit with the share of the `around` points whose rays pass through its shape put before
    its score, and the score raised by them, each costing what an unmatched point does."""
    if rays is None or around == 0:
        return fit[:-1] + (0.0, fit[-1])
    camera, points, weight = rays
    relative = _pose_of(fit, Pose(), centre)  # the fit in the estimate's frame
    to_fit = relative.inverse()
    through = seen_through(to_fit.transform_points(points), to_fit.transform_points(camera[None])[0], lows, highs,
                           options.see_through_margin)
    share = float(through.sum()) * weight / around
    return fit[:-1] + (share, fit[-1] + share * options.trims[-2] ** 2)


def _pose_of(fit, estimate, centre):
    """The object's origin pose in the map from a fit (turn, start, angle, shift, ...): moved by
    `start`, turned by `turn` about the shape's centre, then moved by the inverse of the points'
    correction, all in the estimate's frame."""
    turn, start, angle, shift = fit[:4]
    yaw_local = wrap_angle(turn - angle)
    origin_turned = start + centre - _rotate(centre[None], turn)[0]  # where the turned frame's origin lies
    origin = origin_turned + _rotate(-_rotate(shift[None], -angle), turn)[0]
    pose = estimate.compose(Pose.from_xyz_yaw(origin[0], origin[1], 0.0, yaw_local))
    return Pose.from_xyz_yaw(pose.position[0], pose.position[1], estimate.position[2], pose.yaw)


def _apart(a, b, centre, options):
    """Do two poses of a shape put its centre farther apart than the search tolerates?  (Their axes
    may differ: a near-square shape fits turned by 90 degrees almost alike, which the polishing
    registration decides.)"""
    return np.linalg.norm(_centre_in_map(a, centre) - _centre_in_map(b, centre)) > options.search_agreement


def register_box(points, world_object, estimate, viewpoint=None, options=None, search=False,
                 search_when_seen_through=True):
    """Register `world_object`'s shape (its parts) to `points` (N, 3) in the map, starting from
    `estimate` (its origin pose in the map).  Returns a Registration; on failure its pose is None
    and `reason` says why (too few points, a poor fit, or a fit too far from the estimate or
    explaining too few of the points there: the object is not there).

    A near-square object found turned by 90 degrees could face either way along its new axis (the
    two fit alike); `viewpoint` (x, y of the camera in the map, or x, y, z) decides: the robot looks
    at it from in front, so the front faces the camera.  `search` tries every axis (see
    RegistrationOptions) for an estimate that may be turned or moved well beyond what the ICP
    alone recovers.

    With the camera's height (`viewpoint` x, y, z), what the camera saw through also counts: a fit
    that the rays to the points around it pass through is refused, and a plain registration whose
    best fit is so refused searches instead (`search_when_seen_through`).  A view of the table's
    end, cut by the image border, shows a near-square part of its top, which the ICP fits turned
    by 90 degrees as well as its own way (layout 3542: the estimate was 90 deg off and every
    approach confirmed it); only the floor seen where that top would stand tells them apart."""
    options = options or RegistrationOptions()
    lows, highs = shape_boxes(world_object)
    box_min, box_max = world_object.box_min.astype(float), world_object.box_max.astype(float)
    points = np.asarray(points, float).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    local = estimate.inverse().transform_points(points)
    local[:, 2] = points[:, 2] - estimate.position[2]
    half, centre = shape_centre(lows, highs)
    # a disc holding the box whichever way it is turned, and moved as far as a search's starts go
    reach = (np.linalg.norm(np.maximum(np.abs(box_min[:2] - centre), np.abs(box_max[:2] - centre)))
             + options.crop_margin + options.search_shift)
    in_disc = (np.linalg.norm(local[:, :2] - centre, axis=1) < reach) & (local[:, 2] < box_max[2] + options.crop_margin)
    if search:
        inside = in_disc & (points[:, 2] > options.floor_clearance)
    else:
        inside = _near_box(local, points[:, 2], box_min, box_max, options)
    chosen = local[inside]
    around_estimate = len(chosen)
    if len(chosen) > options.max_points:
        chosen = chosen[np.random.default_rng(0).choice(len(chosen), options.max_points, replace=False)]
    if len(chosen) < options.min_points:
        return Registration(None, np.inf, len(chosen), 0.0, 0.0,
                            f"{len(chosen)} points near the estimate (need {options.min_points})", nothing_near=True)
    # Points are matched only where the shape's faces can be what the camera saw (seen_matches):
    # beside a wall the fridge's hidden side, or the table top's far edge, would take the wall.
    # A search of an open frame (the table's top) starts from poses so far off that the faces
    # turned to the camera are not yet known; the polishing registration after it matches so.
    camera = None if viewpoint is None or (search and not is_closed(lows)) else \
        estimate.inverse().transform_points(np.array([[viewpoint[0], viewpoint[1], 0.0]]))[0, :2]
    normals = surface_normals(chosen) if camera is not None else None
    rays = _rays(local[in_disc], viewpoint, estimate, options)
    best = unturned = None
    fits = []
    for turn, start in _hypotheses(half, options, search):
        # points in the frame of the object moved by `start` and turned by `turn` about its centre
        hypothesis = chosen.copy()
        hypothesis[:, :2] = _rotate(chosen[:, :2] - start - centre, -turn) + centre
        seen_from = turned_normals = None
        if camera is not None:
            seen_from = _rotate((camera - start - centre)[None], -turn)[0] + centre
            turned_normals = normals.copy()
            turned_normals[:, :2] = _rotate(normals[:, :2], -turn)
        fit = (turn, start) + _fit(hypothesis, lows, highs, options, seen_from, turned_normals)
        fit = _with_see_through(fit, rays, around_estimate, lows, highs, centre, options)
        fits.append(fit)
        if turn == 0.0 and (unturned is None or fit[-1] < unturned[-1]):
            unturned = fit
        # A turn must fit clearly better than the estimate's own axis, unless the estimate is in
        # doubt (a search); among turns, the best wins.
        if best is None or (fit[-1] < best[-1] and (turn == 0.0 or search
                                                    or fit[-1] < options.turn_score_ratio * unturned[-1])):
            best = fit
    turn, start, angle, shift, rms, matched, see_through, _ = best
    pose = _pose_of(best, estimate, centre)
    if search:
        # A view of part of the object (a corner of the table's top) fits several poses alike:
        # then it tells nothing, and another view must.
        rivals = [_pose_of(fit, estimate, centre) for fit in fits if fit[-1] <= options.search_ambiguity * best[-1]]
        if any(_apart(rival, pose, centre, options) for rival in rivals):
            return Registration(None, rms, matched, 0.0, 0.0, "several poses fit this view alike (it shows too little of it)")
    if turn != 0.0 and viewpoint is not None:
        towards = np.arctan2(viewpoint[1] - pose.position[1], viewpoint[0] - pose.position[0])
        if abs(wrap_angle(pose.yaw - towards)) > np.pi / 2:
            pose = turned_about(pose, centre, np.pi)  # the same fit, its front towards the camera
    correction = float(np.linalg.norm(_centre_in_map(pose, centre) - _centre_in_map(estimate, centre)))
    turned = wrap_angle(pose.yaw - estimate.yaw)
    if matched < options.min_points:
        return Registration(None, rms, matched, correction, turned, f"only {matched} points fit its shape",
                            contradicted=True)
    if rms > options.max_residual:
        return Registration(None, rms, matched, correction, turned, f"poor fit (RMS {rms * 100:.1f} cm)",
                            contradicted=True)
    max_correction = options.search_max_correction if search else options.max_correction
    if correction > max_correction:
        return Registration(None, rms, matched, correction, turned,
                            f"the best fit lies {correction:.2f} m from the estimate: another object", contradicted=True)
    if search:  # the share is of the points around the box where it was found, not of the whole disc
        found = pose.inverse().transform_points(estimate.transform_points(chosen))
        around = int(np.sum(_near_box(found, chosen[:, 2] + estimate.position[2], box_min, box_max, options)))
    else:
        around = len(chosen)
    if matched < options.min_matched_share * around:
        return Registration(None, rms, matched, correction, turned,
                            f"its shape explains only {matched} of {around} points there", contradicted=True)
    if see_through > options.max_see_through:
        why = f"the camera sees through where it would stand ({see_through:.0%} of the points there)"
        if search or not search_when_seen_through:
            return Registration(None, rms, matched, correction, turned, why, contradicted=True)
        found = register_box(points, world_object, estimate, viewpoint, options, search=True)
        if found.pose is None:
            # a search that found nothing better leaves the seen-through estimate contradicted
            found.reason, found.contradicted = f"{why}; searched: {found.reason}", True
        return found
    if search:  # polished as a plain registration from where it was found, on the points around it
        polished = register_box(points, world_object, pose, viewpoint, options, search_when_seen_through=False)
        if polished.pose is None:
            return polished
        correction = float(np.linalg.norm(_centre_in_map(polished.pose, centre) - _centre_in_map(estimate, centre)))
        return Registration(polished.pose, polished.residual, polished.points, correction,
                            wrap_angle(polished.pose.yaw - estimate.yaw), see_through=polished.see_through)
    return Registration(pose, rms, matched, correction, turned, see_through=see_through)


def front_features(world_object):
    """(x of the shape's front face, the small parts standing out of it: the fridge's handle), the
    parts as boxes (low, high) in the object's frame; none for an object without."""
    front = float(shape_boxes(world_object)[1][:, 0].max())
    parts = [p for p in world_object.parts if p.box_max[0] > front + 0.005 and p.box_min[0] >= front - 0.01]
    return front, [(p.box_min.astype(float), p.box_max.astype(float)) for p in parts]


def front_evidence(points, world_object, pose, min_points=15, margin=0.01, present=0.2, absent=0.05):
    """Does the face of the registered object (`pose`) that its +x points to carry its front
    features?  Of the points where a feature would be, a share of at least `present` stands out
    of the face (it is the front: +1), or at most `absent` does (the face is plain: it is the back,
    seen where the front was expected: -1); 0 in between, when the features are not in view, or
    when the object has none.  (The window around a thin handle holds the face beside it too, and
    an oblique view sees more of that face than of the handle: a majority would call it plain.)"""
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
    share = standing_out / (standing_out + in_plane)
    return 1 if share >= present else -1 if share <= absent else 0


def facing_evidence(points, world_object, pose):
    """Which way does the registered object (`pose`) face, by its front features?  +1: its +x face
    carries them (or the opposite face is seen plain where they would be); -1: the opposite face
    carries them (or its +x face is seen plain): it faces the other way; 0 when neither face shows."""
    here = front_evidence(points, world_object, pose)
    if here:
        return here
    _, centre = shape_centre(*shape_boxes(world_object))
    return -front_evidence(points, world_object, turned_about(pose, centre, np.pi))


def top_at_class_height(points, world_object, pose, tolerance=0.08, margin=0.05, above=0.5, min_points=50):
    """Whether the points on the registered object (`pose`: over its footprint grown by `margin`,
    up to `above` m over its class's height) top out at that height, within `tolerance`.  A face
    of a lower cabinet, or of a wall, fits a box face as well as the object's own; the top tells
    them apart.  False as well when too few points lie there or the top is out of view (nothing
    confirms it then): look at it with its top in view."""
    points = np.asarray(points, float).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    local = pose.inverse().transform_points(points)
    top = float(world_object.box_max[2])
    heights = points[:, 2] - pose.position[2]
    near = (np.all((local[:, :2] >= world_object.box_min[:2] - margin) &
                   (local[:, :2] <= world_object.box_max[:2] + margin), axis=1) & (heights <= top + above))
    if near.sum() < min_points:
        return False
    return bool(abs(np.percentile(heights[near], 99) - top) <= tolerance)
