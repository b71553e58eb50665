"""Odometry that drifts with distance driven, and a localiser (map -> odom) with a small error.

A robot with localisation (the PR2 with amcl) believes a pose close to the truth: like amcl, it
re-estimates map -> odom only after the base has moved (0.2 m or 0.5 rad, amcl's update_min_d and
update_min_a). Between updates map -> odom holds still, so a standing robot's camera stands still
in the map too. The error it leaves wanders from update to update.  A robot without it (the
humanoid) keeps map -> odom where it started, so its walking drift shows in full.
"""
import numpy as np

from ..geometry import matrix_to_pose2d, pose2d_to_matrix, wrap_angle


class Odometry:
    def __init__(self, profile, start_pose, rng, drift=True, localisation_error=True):
        self.profile = profile
        self.rng = rng
        self.drift = drift
        self.localisation_error = localisation_error
        self.odom_pose = np.zeros(3)  # base in the odom frame; odom starts at the robot's start
        self.map_to_odom = np.asarray(start_pose, dtype=float).copy()
        self.error = np.zeros(3)  # believed minus true, for the localised robot
        self.motion_since_update = np.zeros(2)  # metres, radians
        self.update_distance, self.update_angle = 0.2, 0.5

    def update(self, true_pose, body_velocity, dt):
        """Integrate one step of true base-frame motion into the odometry."""
        distance = np.hypot(body_velocity[0], body_velocity[1]) * dt
        turn = abs(body_velocity[2]) * dt
        noisy = body_velocity * dt
        if self.drift and (distance > 0 or turn > 0):
            noisy = noisy + np.array([
                self.rng.normal(0.0, self.profile.drift_per_metre * np.sqrt(distance)),
                self.rng.normal(0.0, self.profile.drift_per_metre * np.sqrt(distance)),
                self.rng.normal(0.0, self.profile.yaw_drift_per_radian * np.sqrt(turn) + 0.2 *
                                self.profile.drift_per_metre * np.sqrt(distance)),
            ])
        c, s = np.cos(self.odom_pose[2]), np.sin(self.odom_pose[2])
        self.odom_pose = np.array([self.odom_pose[0] + c * noisy[0] - s * noisy[1],
                                   self.odom_pose[1] + s * noisy[0] + c * noisy[1],
                                   wrap_angle(self.odom_pose[2] + noisy[2])])
        self.motion_since_update += [distance, turn]
        if self.profile.localised and (self.motion_since_update[0] >= self.update_distance or
                                       self.motion_since_update[1] >= self.update_angle):
            self.motion_since_update[:] = 0.0
            self._localise(true_pose)

    def _localise(self, true_pose, decay=0.5):
        if self.localisation_error:
            sigma_xy, sigma_yaw = self.profile.localisation_stddev
            spread = np.sqrt(1.0 - decay ** 2)
            self.error = self.error * decay + spread * self.rng.normal(0.0, 1.0, 3) * [sigma_xy, sigma_xy, sigma_yaw]
        believed = np.asarray(true_pose) + self.error
        believed[2] = wrap_angle(believed[2])
        odom = pose2d_to_matrix(*self.odom_pose)
        self.map_to_odom = matrix_to_pose2d(pose2d_to_matrix(*believed) @ np.linalg.inv(odom))

    def believed_pose(self):
        """The base in the map frame as the robot believes it: map -> odom -> base."""
        return matrix_to_pose2d(pose2d_to_matrix(*self.map_to_odom) @ pose2d_to_matrix(*self.odom_pose))
