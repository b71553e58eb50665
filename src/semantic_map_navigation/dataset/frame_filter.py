"""Which camera frames to keep, from the camera's pose alone (TF).

A frame is kept when the camera is *still* and the view is *new*:
- still: translational speed < max_speed (0.01 m/s) and rotational speed < max_angular_speed
  (0.01 rad/s), both, as the paper and JSK's camera_coords_change_trigger.py do;
- new: since the last kept frame the camera moved more than min_translation (0.03 m)
  `rule` ("or", the default) / ("and") it turned more than min_rotation (0.03).

JSK's code used AND and measured rotation as the L2 norm of the quaternion component
difference. The paper describes a rule that keeps any "different pose", i.e. OR. We default to
OR with a true angle (rad), because the robot often only turns its head: under AND, a head sweep
from a standing base never yields a new frame. Both the rule and the rotation measure
("angle" or "quaternion_l2") are options, so JSK's exact behaviour is one setting away.
"""
from dataclasses import asdict, dataclass

import numpy as np

KEEP = "kept"
MOVING = "moving"
DUPLICATE = "duplicate"


@dataclass
class FilterOptions:
    max_speed: float = 0.01  # m/s
    max_angular_speed: float = 0.01  # rad/s
    min_translation: float = 0.03  # m since the last kept frame
    min_rotation: float = 0.03  # rad (or quaternion L2 units) since the last kept frame
    rule: str = "or"  # "or" | "and": how the two novelty thresholds combine
    rotation_metric: str = "angle"  # "angle" | "quaternion_l2"
    enabled: bool = True  # False keeps every frame (for comparisons)

    def __post_init__(self):
        if self.rule not in ("or", "and"):
            raise ValueError(f"frame filter rule must be 'or' or 'and', got '{self.rule}'")
        if self.rotation_metric not in ("angle", "quaternion_l2"):
            raise ValueError(f"rotation_metric must be 'angle' or 'quaternion_l2', got '{self.rotation_metric}'")

    def as_dict(self):
        return asdict(self)


def rotation_between(a, b, metric="angle"):
    if metric == "quaternion_l2":
        qa, qb = a.orientation, b.orientation
        return float(min(np.linalg.norm(qa - qb), np.linalg.norm(qa + qb)))
    return float((a.rotation.inv() * b.rotation).magnitude())


class FrameFilter:
    def __init__(self, options=None):
        self.options = options or FilterOptions()
        self.last_kept = None

    def speeds(self, pose, previous_pose, dt):
        translation = np.linalg.norm(pose.position - previous_pose.position) / dt
        rotation = float((previous_pose.rotation.inv() * pose.rotation).magnitude()) / dt
        return translation, rotation

    def decide(self, pose, previous_pose, dt):
        """Keep or drop the frame whose camera is at `pose`, having been at `previous_pose` dt
        seconds before.  Returns KEEP, MOVING or DUPLICATE; a kept frame becomes the reference."""
        options = self.options
        if not options.enabled:
            self.last_kept = pose
            return KEEP
        speed, angular_speed = self.speeds(pose, previous_pose, dt)
        if speed >= options.max_speed or angular_speed >= options.max_angular_speed:
            return MOVING
        if self.last_kept is not None:
            moved = np.linalg.norm(pose.position - self.last_kept.position) > options.min_translation
            turned = rotation_between(pose, self.last_kept, options.rotation_metric) > options.min_rotation
            new = (moved or turned) if options.rule == "or" else (moved and turned)
            if not new:
                return DUPLICATE
        self.last_kept = pose
        return KEEP
