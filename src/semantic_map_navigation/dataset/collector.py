"""One frame in, a kept/dropped decision and (when kept) a labelled frame on disk.

Shared by the online node and the offline bag converter: the decision needs only the camera's
poses (TF), and the frame's images are decoded only for frames that are kept.
"""
from collections import Counter
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ..camera_geometry import project_to_pixels
from .frame_filter import KEEP, FrameFilter
from .labeller import IGNORE, LabellerOptions, box_projection_labels, label_frame

NO_TF = "no_tf"
BAD_INPUT = "bad_input"
NO_BOXES = "no_boxes"


@dataclass
class DecodedFrame:
    bgr: np.ndarray  # (H, W, 3) uint8, the RGB camera's image
    points: np.ndarray  # (N, 3) or (h, w, 3) points in the RGB camera's optical frame
    camera: object  # robot_profile.CameraModel of the RGB image
    ground_truth: Optional[np.ndarray] = None  # (H, W) uint8 true labels, simulator only


class FrameInputError(ValueError):
    """A frame that cannot be labelled (sizes, encodings): dropped and counted, never a crash."""


def project_depth(points, camera):
    """Depth image of `camera` from points in its optical frame; nearest point per pixel, NaN elsewhere."""
    _, pixel, z = project_to_pixels(points.reshape(-1, 3), camera)
    depth = np.full(camera.width * camera.height, np.inf, dtype=np.float32)
    np.minimum.at(depth, pixel, z.astype(np.float32))
    depth[~np.isfinite(depth)] = np.nan
    return depth.reshape(camera.height, camera.width)


def aligned_depth(points, camera):
    """The depth image the writer stores: the cloud itself when it is organized like the image."""
    if points.ndim == 3 and points.shape[:2] == (camera.height, camera.width):
        return points[..., 2].astype(np.float32)
    return project_depth(points, camera)


class Collector:
    def __init__(self, writer, frame_filter=None, labeller_options=None, method="points", pose_correction=None):
        """`pose_correction` (world_matching.PoseCorrection, optional): a drifting robot's camera
        pose is corrected from each kept frame's cloud before the frame is labelled."""
        if method not in ("points", "boxes"):
            raise ValueError(f"labelling method must be 'points' or 'boxes', got '{method}'")
        self.writer = writer
        self.filter = frame_filter or FrameFilter()
        self.labeller_options = labeller_options or LabellerOptions()
        self.method = method
        self.pose_correction = pose_correction
        self.counts = Counter()
        self.last_labels = None  # label image of the last kept frame

    def drop(self, reason):
        self.counts[reason] += 1
        return reason

    def decide(self, stamp_ns, camera_pose, previous_pose, dt, boxes):
        """The keep/drop decision from poses alone; returns KEEP or the reason for dropping."""
        self.counts["read"] += 1
        if camera_pose is None or previous_pose is None:
            return self.drop(NO_TF)
        if not boxes:
            return self.drop(NO_BOXES)
        if self.writer.has(stamp_ns):
            return self.drop("already_written")
        decision = self.filter.decide(camera_pose, previous_pose, dt)
        return decision if decision == KEEP else self.drop(decision)

    def store(self, stamp_ns, camera_pose, boxes, frame, info):
        """Label and write a frame that `decide` kept."""
        if self.pose_correction is not None:
            self.pose_correction.update(frame.points, camera_pose)
            camera_pose = self.pose_correction.corrected(camera_pose)
        try:
            labels = self.label(frame, camera_pose, boxes)
        except FrameInputError:
            self.counts[BAD_INPUT] += 1
            raise
        depth = aligned_depth(frame.points, frame.camera)
        info = dict(info, intrinsics={"width": frame.camera.width, "height": frame.camera.height,
                                      "K": frame.camera.matrix().flatten().tolist()},
                    camera_pose={"position": camera_pose.position.tolist(),
                                 "orientation": camera_pose.orientation.tolist()})
        self.writer.write(stamp_ns, frame.bgr, labels, depth, info, frame.ground_truth)
        self.last_labels = labels
        self.counts[KEEP] += 1

    def process(self, stamp_ns, camera_pose, previous_pose, dt, boxes, decode: Callable[[], DecodedFrame], info):
        """Decide on one frame; decode and write it only when kept.  Returns KEEP or the reason."""
        reason = self.decide(stamp_ns, camera_pose, previous_pose, dt, boxes)
        if reason != KEEP:
            return reason
        try:
            frame = decode()
        except FrameInputError:
            self.counts[BAD_INPUT] += 1
            raise
        self.store(stamp_ns, camera_pose, boxes, frame, info)
        return KEEP

    def label(self, frame, camera_pose, boxes):
        camera = frame.camera
        if frame.bgr.shape[:2] != (camera.height, camera.width):
            raise FrameInputError(f"image is {frame.bgr.shape[1]}x{frame.bgr.shape[0]} but its camera_info says "
                                  f"{camera.width}x{camera.height}")
        if frame.ground_truth is not None and frame.ground_truth.shape != frame.bgr.shape[:2]:
            raise FrameInputError("ground-truth label and image differ in size")
        if self.method == "boxes":
            return box_projection_labels(camera_pose, boxes, camera)
        labels = label_frame(frame.points, camera_pose, boxes, camera, self.labeller_options)
        return labels

    def summary(self):
        """Frames read, kept and dropped by reason; with a pose correction, its frames corrected,
        unmatched and refused (pose_*)."""
        counts = dict(self.counts)
        if self.pose_correction is not None:
            counts.update({f"pose_{outcome}": n for outcome, n in self.pose_correction.counts.items()})
        return counts


__all__ = ["Collector", "DecodedFrame", "FrameInputError", "IGNORE", "NO_TF", "BAD_INPUT", "NO_BOXES"]
