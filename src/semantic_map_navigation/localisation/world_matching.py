"""Where the camera really is, from what it sees of the annotated world: a planar (x, y, yaw)
point-to-plane registration of the depth cloud to the world's box surfaces.

A robot without map localisation (the humanoid) walks on odometry alone, and its belief drifts
0.5-0.7 m within minutes.  Frames labelled from the annotated world at that belief get their
labels shifted by as much.  The room's walls and furniture are in the annotated world, so the cloud
itself says how far the belief is off.  The drift is planar (the base walks on the floor), so only
x, y and yaw are corrected; floor and ceiling points, which say nothing about those, are left out.

For a belief that drifts, `PoseCorrection` keeps the correction from frame to frame, as a localiser
keeps map -> odom: drift grows slowly, so each frame needs only a small step from the last
correction, and a frame whose match is poor (too few points near the world's surfaces or agreeing
with them at the end, a step larger than drift could make) leaves it unchanged.  Directions the
view does not constrain (along a lone wall) are held by a small damping, so they stay where they
were instead of sliding.

A localised belief (the PR2's amcl) is right to a few centimetres in every frame, and there the
correction does not carry over: each frame is matched from its own believed pose.  Carried over,
a correction can walk away from a belief that was never wrong.  Labelling from a map with one
object misplaced (a closed-loop round, layout 3959), one frame's match stepped it 0.25 m along x
(just inside the step allowed) while the belief was 1 cm off, and later frames took it to 0.65 m;
the views of the wall across that direction, which would have pulled it back, asked for too large
a step or agreed too little and were refused, and the door lost its labels in every frame.
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np
import open3d as o3d

from ..geometry import Pose, pose2d_to_matrix
from ..sim.scene import RaycastScene


@dataclass
class WorldMatchOptions:
    max_distance: float = 0.25  # m: a point farther from every surface is no evidence
    sample_stride: int = 4  # px: every stride-th row and column of an organized cloud
    min_points: int = 300  # matched points below this: no correction from the frame
    iterations: int = 12
    horizontal_normal: float = 0.7  # a surface counts when its normal's xy part is at least this
    damping: float = 0.02  # per point: holds the directions the view does not constrain
    # What is held: the points' centre (False), or the camera (True).  Facing a lone wall, a turn
    # about the points and a shift along the wall fit alike; held at the points, a turn that
    # corrects the yaw carries the camera along the wall by its distance times the angle.
    turn_about_camera: bool = False
    huber_scale: float = 0.02  # m: residuals beyond this weigh less, so moved furniture does not outvote the walls
    max_step: float = 0.25  # m: a frame's step from the last correction (at the camera) beyond this is refused
    max_step_angle: float = 0.15  # rad, likewise
    max_rms: float = 0.05  # m: the matched points' residual must end below this
    inlier_distance: float = 0.06  # m: a point this close to its surface at the end agrees with the world
    min_inlier_share: float = 0.7  # of the points on walls and furniture or near none, those that must agree
    floor_ceiling: tuple = (0.05, 2.5)  # m: map heights between which a point can be on a wall or furniture


@dataclass
class WorldMatch:
    correction: np.ndarray  # (3, 3) planar transform of map x, y, applied to the believed pose
    points: int  # points matched at the end
    rms: float  # their point-to-plane residual (m)
    inlier_share: float  # of the points on wall-like surfaces or near none, those within inlier_distance
    step: tuple  # (m, rad): how far the correction moves the camera, and turns it


def planar_pose(correction):
    """The (3, 3) planar transform as a map-frame Pose (z and the tilt untouched)."""
    matrix = np.eye(4)
    matrix[:2, :2] = correction[:2, :2]
    matrix[:2, 3] = correction[:2, 2]
    return Pose.from_matrix(matrix)


def _turn_about(angle, pivot, translation):
    """(3, 3): a turn by `angle` about the map point `pivot`, then a shift by `translation`."""
    return pose2d_to_matrix(pivot[0] + translation[0], pivot[1] + translation[1], angle) @ \
        pose2d_to_matrix(-pivot[0], -pivot[1], 0.0)


class WorldMatcher:
    """The annotated world's surfaces, and the planar registration of map-frame points to them."""

    def __init__(self, world, options=None):
        self.options = options or WorldMatchOptions()
        self.scene = RaycastScene(world).scene

    def sample(self, points_optical):
        """The finite points of a frame's cloud, thinned to every stride-th pixel when organized."""
        stride = self.options.sample_stride
        if points_optical.ndim == 3:
            points_optical = points_optical[::stride, ::stride]
        points = points_optical.reshape(-1, 3)
        return points[np.all(np.isfinite(points), axis=1)]

    def _correspondences(self, points, camera):
        """Each point's surface: the nearest one, unless that is a face turned away from the camera
        (a point that went into a 10 cm wall is nearest its back face), then the first surface on the
        ray from the camera through the point.  Returns the normals and signed residuals of the
        points matched to a wall-like surface, which points those are, and how many points off the
        floor and the ceiling matched no surface at all."""
        closest = self.scene.compute_closest_points(o3d.core.Tensor(points.astype(np.float32)))
        nearest, normals = closest["points"].numpy().astype(float), closest["primitive_normals"].numpy().astype(float)
        behind = np.einsum("ij,ij->i", normals, camera - nearest) < 0
        if behind.any():
            rays = points[behind] - camera
            length = np.linalg.norm(rays, axis=1, keepdims=True)
            hits = self.scene.cast_rays(o3d.core.Tensor(np.hstack([np.broadcast_to(camera, rays.shape),
                                                                   rays / length]).astype(np.float32)))
            t_hit = hits["t_hit"].numpy()[:, None]
            nearest[behind] = camera + rays / length * np.where(np.isfinite(t_hit), t_hit, np.inf)
            normals[behind] = hits["primitive_normals"].numpy()
        with np.errstate(invalid="ignore"):
            residual = np.einsum("ij,ij->i", points - nearest, normals)
            distance = np.linalg.norm(points - nearest, axis=1)
            keep = (distance <= self.options.max_distance) & (np.hypot(normals[:, 0], normals[:, 1]) >=
                                                             self.options.horizontal_normal)
        low, high = self.options.floor_ceiling
        far = ~(distance <= self.options.max_distance) & (points[:, 2] > low) & (points[:, 2] < high)
        return normals[keep], residual[keep], keep, int(far.sum())

    def match(self, points_map, camera):
        """The planar correction that brings map-frame points (N, 3), seen from `camera` (the optical
        frame's map position), onto the world's surfaces, or None when too few points lie near a
        wall-like surface."""
        options = self.options
        points = np.array(points_map, dtype=float)  # a copy: it is moved in place below
        camera = start_camera = np.asarray(camera, dtype=float)
        correction = np.eye(3)
        for _ in range(options.iterations):
            normals, residual, keep, _ = self._correspondences(points, camera)
            if len(residual) < options.min_points:
                return None
            pivot = camera[:2] if options.turn_about_camera else points[keep, :2].mean(axis=0)
            offset = points[keep, :2] - pivot
            # d(residual)/d(tx, ty, angle) for a small turn about the pivot and a shift.
            jacobian = np.column_stack([normals[:, 0], normals[:, 1],
                                        normals[:, 1] * offset[:, 0] - normals[:, 0] * offset[:, 1]])
            weights = np.minimum(1.0, options.huber_scale / np.maximum(np.abs(residual), 1e-9))  # Huber's
            hessian = jacobian.T @ (jacobian * weights[:, None]) + options.damping * len(residual) * np.eye(3)
            delta = np.linalg.solve(hessian, -jacobian.T @ (weights * residual))
            update = _turn_about(delta[2], pivot, delta[:2])
            points[:, :2] = points[:, :2] @ update[:2, :2].T + update[:2, 2]
            camera = np.append(update[:2, :2] @ camera[:2] + update[:2, 2], camera[2])
            correction = update @ correction
            if np.hypot(delta[0], delta[1]) < 1e-4 and abs(delta[2]) < 1e-4:
                break
        _, residual, _, unmatched = self._correspondences(points, camera)
        if len(residual) < options.min_points:
            return None
        inliers = np.abs(residual) <= options.inlier_distance
        rms = float(np.sqrt(np.mean(residual[inliers] ** 2))) if inliers.any() else float("inf")
        # The step is measured at the camera: a small turn about the map's origin is a long way there.
        shift = float(np.linalg.norm(camera[:2] - start_camera[:2]))
        turn = float(abs(np.arctan2(correction[1, 0], correction[0, 0])))
        return WorldMatch(correction, int(len(residual)), rms, float(inliers.sum() / (len(residual) + unmatched)),
                          (shift, turn))


def carries_over(profile, override=None):
    """Whether a correction carries from frame to frame for robot `profile`: only where it has no map
    localisation (its TF drifts), unless `override` (True or False) says otherwise."""
    return not profile.localised if override is None else override


class PoseCorrection:
    """The correction of the believed camera pose, updated from each labelled frame: carried from
    frame to frame for a belief that drifts (`carry_over`), matched anew from each frame's own
    believed pose for a localised one."""

    def __init__(self, matcher, carry_over=True):
        self.matcher = matcher
        self.carry_over = carry_over
        self.correction = np.eye(3)
        self.counts = {"corrected": 0, "unmatched": 0, "refused": 0}

    def corrected(self, camera_pose):
        """The believed camera pose with the current correction applied."""
        return planar_pose(self.correction).compose(camera_pose)

    def update(self, points_optical, camera_pose) -> Optional[WorldMatch]:
        """Match one frame (points in its optical frame, the believed camera pose in the map); returns
        the match when it was accepted.  Either way `corrected` then gives the best pose known."""
        options = self.matcher.options
        if not self.carry_over:
            self.correction = np.eye(3)
        start = self.corrected(camera_pose)
        match = self.matcher.match(start.transform_points(self.matcher.sample(points_optical)), start.position)
        if match is None:
            self.counts["unmatched"] += 1
            return None
        distance, angle = match.step
        if (distance > options.max_step or angle > options.max_step_angle or match.rms > options.max_rms or
                match.inlier_share < options.min_inlier_share):
            self.counts["refused"] += 1
            return None
        self.correction = match.correction @ self.correction
        self.counts["corrected"] += 1
        return match
