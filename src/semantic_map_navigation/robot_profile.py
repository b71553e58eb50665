"""Robot profiles (config/robots/*.yaml): frame names, head kinematics, camera, base limits and how
the robot localises.  Nothing outside a profile names a robot's frames or topics."""
import os
from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from .geometry import Pose
from .package_paths import data_path

FRAME_KEYS = ("map", "odom", "base", "base_link", "head_pan", "head_tilt", "camera", "optical")
LINK_KEYS = ("base_link", "head_pan", "head_tilt", "camera")
# Camera link (x forward, z up) to optical frame (z forward, x right, y down), REP-103.
OPTICAL_IN_CAMERA = Pose([0.0, 0.0, 0.0], [-0.5, 0.5, -0.5, 0.5])


class ProfileError(ValueError):
    pass


@dataclass
class HeadJoint:
    joint: str
    limits: Tuple[float, float]
    max_velocity: float
    initial: float

    def clamp(self, angle):
        return float(np.clip(angle, self.limits[0], self.limits[1]))


@dataclass
class CameraModel:
    """A pinhole camera at the given resolution; intrinsics scale with it."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    min_range: float
    max_range: float

    def scaled(self, width, height):
        sx, sy = width / self.width, height / self.height
        return CameraModel(width, height, self.fx * sx, self.fy * sy, (self.cx + 0.5) * sx - 0.5,
                           (self.cy + 0.5) * sy - 0.5, self.min_range, self.max_range)

    def matrix(self):
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass
class RobotProfile:
    name: str
    frames: Dict[str, str]
    links: Dict[str, np.ndarray]
    head_command_topic: str
    pan: HeadJoint
    tilt: HeadJoint
    camera_namespace: str
    camera: CameraModel
    base_radius: float
    max_velocity: np.ndarray  # vx, vy, wz
    max_acceleration: np.ndarray
    localised: bool
    localisation_stddev: Tuple[float, float]  # position (m), yaw (rad)
    drift_per_metre: float
    yaw_drift_per_radian: float
    odometry_topic: str
    source: str = "<memory>"

    def head_transforms(self, pan, tilt):
        """(parent frame, child frame, Pose) from the base footprint to the optical frame."""
        f, links = self.frames, self.links
        return [
            (f["base"], f["base_link"], Pose(links["base_link"])),
            (f["base_link"], f["head_pan"], Pose(links["head_pan"], Rotation.from_euler("z", pan).as_quat())),
            (f["head_pan"], f["head_tilt"], Pose(links["head_tilt"], Rotation.from_euler("y", tilt).as_quat())),
            (f["head_tilt"], f["camera"], Pose(links["camera"])),
            (f["camera"], f["optical"], OPTICAL_IN_CAMERA),
        ]

    def look_at_angles(self, point_in_base):
        """(pan, tilt) within limits that point the camera's optical axis at a point given in the
        base frame (the camera sits a few cm off the joint axes, so the angles are refined twice)."""
        point = np.asarray(point_in_base, dtype=float)
        pan, tilt = 0.0, 0.0
        for _ in range(3):
            camera = self.optical_in_base(pan, tilt)
            offset = camera.inverse().transform_points(point[None])[0]  # optical: z forward, x right, y down
            pan = self.pan.clamp(pan - np.arctan2(offset[0], offset[2]))
            tilt = self.tilt.clamp(tilt + np.arctan2(offset[1], np.hypot(offset[0], offset[2])))
        return pan, tilt

    def optical_in_base(self, pan, tilt):
        pose = Pose()
        for _, _, link in self.head_transforms(pan, tilt):
            pose = pose.compose(link)
        return pose


def _get(data, path, source):
    node = data
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            raise ProfileError(f"{source}: missing field '{path}'")
        node = node[key]
    return node


def _vector(data, path, source, length):
    value = np.asarray(_get(data, path, source), dtype=float)
    if value.shape != (length,) or not np.all(np.isfinite(value)):
        raise ProfileError(f"{source}: field '{path}' must be {length} finite numbers")
    return value


def _head_joint(data, key, source):
    joint = _get(data, f"head.{key}", source)
    limits = tuple(_vector(data, f"head.{key}.limits", source, 2))
    head_joint = HeadJoint(str(_get(data, f"head.{key}.joint", source)), limits,
                           float(_get(data, f"head.{key}.max_velocity", source)),
                           float(joint.get("initial", 0.0)))
    if not limits[0] <= head_joint.initial <= limits[1]:
        raise ProfileError(f"{source}: head.{key}.initial lies outside its limits")
    return head_joint


def profile_from_dict(data, source="<memory>"):
    frames = {key: str(_get(data, f"frames.{key}", source)) for key in FRAME_KEYS}
    links = {key: _vector(data, f"links.{key}", source, 3) for key in LINK_KEYS}
    width, height = int(_get(data, "camera.width", source)), int(_get(data, "camera.height", source))
    camera = CameraModel(width, height, float(_get(data, "camera.fx", source)), float(_get(data, "camera.fy", source)),
                         (width - 1) / 2.0, (height - 1) / 2.0, float(_get(data, "camera.min_range", source)),
                         float(_get(data, "camera.max_range", source)))
    return RobotProfile(
        name=str(_get(data, "name", source)), frames=frames, links=links,
        head_command_topic=str(_get(data, "head.command_topic", source)),
        pan=_head_joint(data, "pan", source), tilt=_head_joint(data, "tilt", source),
        camera_namespace=str(_get(data, "camera.namespace", source)), camera=camera,
        base_radius=float(_get(data, "base.radius", source)),
        max_velocity=_vector(data, "base.max_velocity", source, 3),
        max_acceleration=_vector(data, "base.max_acceleration", source, 3),
        localised=bool(_get(data, "localisation.enabled", source)),
        localisation_stddev=(float(_get(data, "localisation.position_stddev", source)),
                             float(_get(data, "localisation.yaw_stddev", source))),
        drift_per_metre=float(_get(data, "odometry.drift_per_metre", source)),
        yaw_drift_per_radian=float(_get(data, "odometry.yaw_drift_per_radian", source)),
        odometry_topic=str(_get(data, "odometry.topic", source)),
        source=source)


def profiles_dir():
    return str(data_path("config", "robots"))


def load_profile(name_or_path):
    """A profile by name (config/robots/NAME.yaml) or by path."""
    path = name_or_path
    if not os.path.exists(path):
        path = os.path.join(profiles_dir(), f"{name_or_path}.yaml")
    try:
        with open(path, encoding="utf-8") as stream:
            data = yaml.safe_load(stream)
    except OSError as error:
        raise ProfileError(f"{name_or_path}: no such robot profile ({error.strerror}); "
                           f"known: {', '.join(sorted(p[:-5] for p in os.listdir(profiles_dir())))}") from error
    return profile_from_dict(data, source=str(path))
