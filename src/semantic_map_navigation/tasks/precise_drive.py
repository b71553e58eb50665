"""The last stretch to a spot, on odometry.  The goal is given in the map as the robot believes it
at the start; it is turned into the odometry frame once, and a proportional controller, limited to
the base's speeds and slowed near the goal, steers the (holonomic) base there.  Corrections the
localiser makes to map -> odom on the way do not move the goal; odometry drifts little over less
than a metre.  Pure functions: the simulated and the ROS robot run the same steps."""
import numpy as np

from ..geometry import pose2d_to_matrix, wrap_angle

XY_TOLERANCE = 0.008  # m
YAW_TOLERANCE = np.radians(0.5)
GAIN = 1.5  # 1/s
MIN_SPEED = 0.02  # m/s: slower and the base would creep forever


def precise_goal_in_odom(goal_in_map, base_in_map, base_in_odom):
    """(x, y, yaw) of a map goal in the odometry frame, from where the base is in both now."""
    odom_in_map = pose2d_to_matrix(*base_in_map) @ np.linalg.inv(pose2d_to_matrix(*base_in_odom))
    goal = np.linalg.inv(odom_in_map) @ pose2d_to_matrix(*goal_in_map)
    return np.array([goal[0, 2], goal[1, 2], np.arctan2(goal[1, 0], goal[0, 0])])


def precise_step(goal_in_odom, base_in_odom, profile):
    """(base-frame velocity command (vx, vy, wz), done)."""
    dx, dy = goal_in_odom[0] - base_in_odom[0], goal_in_odom[1] - base_in_odom[1]
    yaw_error = wrap_angle(goal_in_odom[2] - base_in_odom[2])
    distance = float(np.hypot(dx, dy))
    if distance <= XY_TOLERANCE and abs(yaw_error) <= YAW_TOLERANCE:
        return np.zeros(3), True
    c, s = np.cos(base_in_odom[2]), np.sin(base_in_odom[2])
    body = np.array([c * dx + s * dy, -s * dx + c * dy])
    max_xy = min(profile.max_velocity[0], profile.max_velocity[1])
    speed = min(max_xy, max(GAIN * distance, MIN_SPEED)) if distance > XY_TOLERANCE else 0.0
    linear = body / max(distance, 1e-9) * speed
    wz = np.clip(GAIN * yaw_error, -profile.max_velocity[2], profile.max_velocity[2]) if abs(yaw_error) > YAW_TOLERANCE else 0.0
    return np.array([linear[0], linear[1], wz]), False
