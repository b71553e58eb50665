"""Which camera frames to keep, from the camera's pose alone (TF).

A frame is kept when the camera is *still* and the view is *new*:
- still: translational speed < max_speed (0.01 m/s) and rotational speed < max_angular_speed
  (0.01), both, as the paper and JSK's camera_coords_change_trigger.py do;
- new: since the last kept frame the camera moved more than min_translation (0.03 m)
  `rule` ("or", the default) / ("and") it turned more than min_rotation (0.03).

Rotation, and rotational speed, are measured by `rotation_metric`:
- "angle" (the default): the true rotation angle in rad;
- "quaternion_l2": the L2 norm of the quaternion difference, q and -q taken as the same rotation;
- "quaternion_l2_signed": the same on the raw 4-vectors, as JSK's node computes it: q and -q (one
  rotation) differ by 2, so a yaw wrap past +-pi counts as a large turn.

JSK's rule is the preset "jsk": AND, the signed quaternion difference for both the novelty and the
speed test, and the first frame kept whatever the speed. The paper describes a rule that keeps
any "different pose", i.e. OR, and the package's own preset ("package") uses OR with a true angle,
because the robot often only turns its head: under AND a head sweep from a standing base never
yields a new frame, and a quaternion's sign is a representation detail, not a turn.
"""
from dataclasses import asdict, dataclass, replace

import numpy as np

KEEP = "kept"
MOVING = "moving"
DUPLICATE = "duplicate"

RULES = ("or", "and")
ROTATION_METRICS = ("angle", "quaternion_l2", "quaternion_l2_signed")


@dataclass
class FilterOptions:
    max_speed: float = 0.01  # m/s
    max_angular_speed: float = 0.01  # per second, in rotation_metric's unit
    min_translation: float = 0.03  # m since the last kept frame
    min_rotation: float = 0.03  # in rotation_metric's unit, since the last kept frame
    rule: str = "or"  # "or" | "and": how the two novelty thresholds combine
    rotation_metric: str = "angle"
    keep_first: bool = False  # the first frame is kept even while the camera moves (JSK's first tick)
    enabled: bool = True  # False keeps every frame (for comparisons)

    def __post_init__(self):
        if self.rule not in RULES:
            raise ValueError(f"frame filter rule must be 'or' or 'and', got '{self.rule}'")
        if self.rotation_metric not in ROTATION_METRICS:
            raise ValueError(f"rotation_metric must be one of {', '.join(ROTATION_METRICS)}, "
                             f"got '{self.rotation_metric}'")

    def as_dict(self):
        return asdict(self)


# Settings each preset gives; parameters given explicitly override them.
PRESETS = {
    "package": {},
    "jsk": {"rule": "and", "rotation_metric": "quaternion_l2_signed", "keep_first": True},
}


def preset_options(name, **overrides):
    """FilterOptions of preset `name` ("package" or "jsk"), with `overrides` (those not None) applied."""
    if name not in PRESETS:
        raise ValueError(f"frame filter preset must be one of {', '.join(PRESETS)}, got '{name}'")
    given = {key: value for key, value in overrides.items() if value is not None}
    return replace(FilterOptions(**PRESETS[name]), **given)


def rotation_between(a, b, metric="angle"):
    if metric == "quaternion_l2_signed":
        return float(np.linalg.norm(a.orientation - b.orientation))
    if metric == "quaternion_l2":
        qa, qb = a.orientation, b.orientation
        return float(min(np.linalg.norm(qa - qb), np.linalg.norm(qa + qb)))
    return float((a.rotation.inv() * b.rotation).magnitude())


def camera_moving(pose, previous_pose, dt, options=None):
    """Whether the camera, at `pose` now and at `previous_pose` dt seconds before, moves too fast
    for a still frame (options' max_speed or max_angular_speed reached): the dataset's filter and
    the semantic map both take only still frames."""
    options = options or FilterOptions()
    speed = np.linalg.norm(pose.position - previous_pose.position) / dt
    angular_speed = rotation_between(pose, previous_pose, options.rotation_metric) / dt
    return bool(speed >= options.max_speed or angular_speed >= options.max_angular_speed)


class FrameFilter:
    def __init__(self, options=None):
        self.options = options or FilterOptions()
        self.last_kept = None

    def decide(self, pose, previous_pose, dt):
        """Keep or drop the frame whose camera is at `pose`, having been at `previous_pose` dt
        seconds before.  Returns KEEP, MOVING or DUPLICATE; a kept frame becomes the reference."""
        options = self.options
        if not options.enabled or (options.keep_first and self.last_kept is None):
            self.last_kept = pose
            return KEEP
        if camera_moving(pose, previous_pose, dt, options):
            return MOVING
        if self.last_kept is not None:
            moved = np.linalg.norm(pose.position - self.last_kept.position) > options.min_translation
            turned = rotation_between(pose, self.last_kept, options.rotation_metric) > options.min_rotation
            new = (moved or turned) if options.rule == "or" else (moved and turned)
            if not new:
                return DUPLICATE
        self.last_kept = pose
        return KEEP
