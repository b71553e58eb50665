"""Rigid transforms in the conventions of REP-103: metres, radians, quaternions as (x, y, z, w)."""
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation


def _identity_quaternion():
    return np.array([0.0, 0.0, 0.0, 1.0])


@dataclass
class Pose:
    """A frame: where its origin is and how it is turned, in its parent frame."""

    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    orientation: np.ndarray = field(default_factory=_identity_quaternion)

    def __post_init__(self):
        self.position = np.asarray(self.position, dtype=float).reshape(3)
        self.orientation = np.asarray(self.orientation, dtype=float).reshape(4)

    @classmethod
    def from_xyz_yaw(cls, x, y, z=0.0, yaw=0.0):
        return cls([x, y, z], Rotation.from_euler("z", yaw).as_quat())

    @classmethod
    def from_xyz_rpy(cls, xyz, rpy):
        return cls(xyz, Rotation.from_euler("xyz", rpy).as_quat())

    @classmethod
    def from_matrix(cls, matrix):
        matrix = np.asarray(matrix, dtype=float)
        return cls(matrix[:3, 3], Rotation.from_matrix(matrix[:3, :3]).as_quat())

    @property
    def rotation(self):
        return Rotation.from_quat(self.orientation)

    @property
    def yaw(self):
        return float(self.rotation.as_euler("zyx")[0])

    def matrix(self):
        out = np.eye(4)
        out[:3, :3] = self.rotation.as_matrix()
        out[:3, 3] = self.position
        return out

    def compose(self, child):
        """This pose followed by `child`, which is given in this pose's frame."""
        return Pose(self.position + self.rotation.apply(child.position),
                    (self.rotation * child.rotation).as_quat())

    def inverse(self):
        inverse_rotation = self.rotation.inv()
        return Pose(-inverse_rotation.apply(self.position), inverse_rotation.as_quat())

    def transform_points(self, points):
        """Points (N, 3) given in this pose's frame, expressed in its parent frame."""
        return np.asarray(points, dtype=float) @ self.rotation.as_matrix().T + self.position

    def is_yaw_only(self, tolerance=1e-9):
        roll_pitch = self.rotation.as_euler("zyx")[1:]
        return bool(np.all(np.abs(roll_pitch) < tolerance))


def wrap_angle(angle):
    """Angle in (-pi, pi]."""
    return float(np.pi - np.mod(np.pi - angle, 2.0 * np.pi))


def pose2d_to_matrix(x, y, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])


def matrix_to_pose2d(matrix):
    """x, y, yaw of a planar (3, 3) transform."""
    return np.array([matrix[0, 2], matrix[1, 2], np.arctan2(matrix[1, 0], matrix[0, 0])])


def turned_about(pose, point, angle):
    """A yaw-only `pose` turned by `angle` about `point` (x, y in the pose's own frame, e.g. an
    object's box centre), which stays where it was; the height is kept."""
    x, y = float(point[0]), float(point[1])
    turned = (pose.compose(Pose.from_xyz_yaw(x, y, 0.0, angle)).compose(Pose.from_xyz_yaw(-x, -y, 0.0, 0.0)))
    return Pose.from_xyz_yaw(turned.position[0], turned.position[1], pose.position[2], turned.yaw)


def ray_box_crossings(origins, directions, low, high):
    """Where rays `origins + t * directions` enter and leave the axis-aligned box [low, high]: the
    parameters (enter, leave), broadcast over the leading axes (the last is x, y, z).  A ray misses
    the box where enter > leave; a component of 0 is parallel to that pair of faces."""
    with np.errstate(divide="ignore", invalid="ignore"):
        to_low, to_high = (low - origins) / directions, (high - origins) / directions
    return np.nanmax(np.minimum(to_low, to_high), axis=-1), np.nanmin(np.maximum(to_low, to_high), axis=-1)
