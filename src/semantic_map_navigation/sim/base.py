"""The mobile base: follows a planned path (move_base) or velocity commands (cmd_vel) within
velocity and acceleration limits, and stops short of collisions with the real world."""
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..geometry import wrap_angle
from .planner import PlanningError, plan_path


@dataclass
class GoalTolerance:
    xy: float = 0.05  # m
    yaw: float = 0.05  # rad
    # s without progress before a goal is aborted.  Progress is along the plan, as move_base's
    # controller follows it: a plan around furniture may first lead away from the goal.
    stuck_after: float = 10.0
    planner: float = 0.25  # m: a goal inside an obstacle moves to free space this near (navfn's default_tolerance)
    recoveries: int = 2  # re-plans from where the base stopped before a blocked goal is aborted


@dataclass
class GoalState:
    goal: np.ndarray  # x, y, yaw in the map frame
    path: np.ndarray  # (N, 2) waypoints in the map frame
    status: str = "active"  # active | succeeded | aborted | preempted
    text: str = ""
    recoveries_left: int = 0
    best_distance: float = np.inf  # m: the least length of plan left so far
    best_yaw_error: float = np.inf
    last_progress: float = 0.0


def _limit(desired, current, max_velocity, max_acceleration, dt):
    desired = np.clip(desired, -max_velocity, max_velocity)
    return current + np.clip(desired - current, -max_acceleration * dt, max_acceleration * dt)


class BaseDrive:
    def __init__(self, profile, grid, tolerance=None, lookahead=0.3, safety_margin=0.1):
        self.profile = profile
        self.grid = grid
        self.tolerance = tolerance or GoalTolerance()
        self.lookahead = lookahead
        self.safety_margin = safety_margin
        self.velocity = np.zeros(3)  # vx, vy (base frame), wz
        self.goal: Optional[GoalState] = None
        self.cmd_vel = np.zeros(3)
        self.cmd_vel_until = -np.inf
        self.blocked = ""
        self.backing_time = 1.5  # s of backing off an obstacle before a recovery re-plan
        self.backing_until = -np.inf
        self.replan_after_backing = False

    # ------------------------------------------------------------------ commands
    def set_goal(self, believed_pose, goal, now, true_pose=None):
        """Plan to a goal in the believed map frame; raises PlanningError for unreachable goals.

        Obstacles are where the robot's sensors see them, relative to itself (as move_base's local
        costmap has them): the path is planned on the real world from the true pose, to the goal
        as the robot's belief places it, and handed to the controller in the believed frame.  A
        robot whose belief has drifted (the humanoid, odometry only) so reaches the goal it
        believes in without driving into what it can see.  Without `true_pose` the belief is
        taken as true."""
        goal = np.array(goal, dtype=float)
        true_pose = believed_pose if true_pose is None else true_pose
        try:
            path = self._plan(believed_pose, true_pose, goal)
        except PlanningError as error:
            free = self._free_point_near(_to_true(goal[None, :2], believed_pose, true_pose)[0]) \
                if "blocked" in str(error) else None
            if free is None:
                raise
            goal[:2] = _to_true(free[None], true_pose, believed_pose)[0]
            path = self._plan(believed_pose, true_pose, goal)
        self.goal = GoalState(goal, path, last_progress=now, recoveries_left=self.tolerance.recoveries)
        self.backing_until, self.replan_after_backing = -np.inf, False
        return self.goal

    def _plan(self, believed_pose, true_pose, goal):
        radius = self.profile.base_radius
        goal_true = _to_true(goal[None, :2], believed_pose, true_pose)[0]
        try:
            # Keep a margin from obstacles where there is room; tight spots get the bare radius.
            path = plan_path(self.grid, true_pose[:2], goal_true, radius + self.safety_margin)
        except PlanningError:
            path = plan_path(self.grid, true_pose[:2], goal_true, radius)
        path = _to_true(path, true_pose, believed_pose)
        path[0], path[-1] = believed_pose[:2], goal[:2]
        return path

    def _free_point_near(self, xy):
        cells = np.argwhere(self.grid.free_for(self.profile.base_radius + 0.02))
        if len(cells) == 0:
            return None
        centres = self.grid.centre_of(cells)
        distance = np.linalg.norm(centres - xy, axis=1)
        nearest = int(np.argmin(distance))
        return centres[nearest] if distance[nearest] <= self.tolerance.planner else None

    def cancel_goal(self):
        if self.goal is not None and self.goal.status == "active":
            self.goal.status = "preempted"

    def set_cmd_vel(self, velocity, now, timeout=0.5):
        self.cmd_vel = np.asarray(velocity, dtype=float)
        self.cmd_vel_until = now + timeout

    # ------------------------------------------------------------------ control
    def _desired_velocity(self, believed, now):
        goal = self.goal
        position, yaw = believed[:2], believed[2]
        to_goal = goal.goal[:2] - position
        distance = np.linalg.norm(to_goal)
        yaw_error = wrap_angle(goal.goal[2] - yaw)
        # The nearest point on the plan, found once per step for both the progress and the lookahead.
        nearest = self._nearest_on_path(position) if len(goal.path) >= 2 else None
        left = self._plan_left(position, nearest)
        if left < goal.best_distance - 0.02 or abs(yaw_error) < goal.best_yaw_error - 0.05:
            goal.best_distance = min(goal.best_distance, left)
            goal.best_yaw_error = min(goal.best_yaw_error, abs(yaw_error))
            goal.last_progress = now
        if distance <= self.tolerance.xy and abs(yaw_error) <= self.tolerance.yaw:
            goal.status, goal.text = "succeeded", "goal reached"
            return np.zeros(3)
        if now - goal.last_progress > self.tolerance.stuck_after:
            goal.status, goal.text = "aborted", f"no progress for {self.tolerance.stuck_after:.0f} s"
            return np.zeros(3)
        target = self._lookahead_point(nearest)
        direction = target - position
        max_speed = self.profile.max_velocity[0]
        # Slow down near the goal so the acceleration limit can stop the base in time.
        speed = min(max_speed, np.sqrt(2.0 * self.profile.max_acceleration[0] * 0.5 * distance), 1.5 * distance)
        world_velocity = direction / max(np.linalg.norm(direction), 1e-9) * speed if distance > self.tolerance.xy * 0.5 else np.zeros(2)
        # Face the direction of travel (the camera looks where it goes), then the goal's yaw at the end.
        heading = np.arctan2(direction[1], direction[0]) if distance > 0.5 else goal.goal[2]
        wz = np.clip(2.0 * wrap_angle(heading - yaw), -self.profile.max_velocity[2], self.profile.max_velocity[2])
        c, s = np.cos(yaw), np.sin(yaw)
        body = np.array([c * world_velocity[0] + s * world_velocity[1], -s * world_velocity[0] + c * world_velocity[1]])
        return np.array([body[0], body[1], wz])

    def _nearest_on_path(self, position):
        """The index of the path segment nearest `position`, and the nearest point on it."""
        path = self.goal.path
        starts, ends = path[:-1], path[1:]
        seg = ends - starts
        lengths = np.maximum(np.linalg.norm(seg, axis=1), 1e-9)
        along = np.clip(np.einsum("ij,ij->i", position - starts, seg) / lengths ** 2, 0.0, 1.0)
        nearest = starts + seg * along[:, None]
        index = int(np.argmin(np.linalg.norm(nearest - position, axis=1)))
        return index, nearest[index]

    def _plan_left(self, position, nearest):
        """Metres of plan left from `position`: to the `nearest` (index, point) on it, then along it
        to the goal."""
        path = self.goal.path
        if nearest is None:
            return float(np.linalg.norm(path[-1] - position))
        index, point = nearest
        rest = np.vstack([point, path[index + 1:]])
        return float(np.linalg.norm(point - position) + np.sum(np.linalg.norm(np.diff(rest, axis=0), axis=1)))

    def _lookahead_point(self, nearest):
        """From the `nearest` (index, point) on the plan, `lookahead` metres further along it."""
        path = self.goal.path
        if nearest is None:
            return path[-1]
        index, point = nearest
        ends = path[1:]
        remaining = self.lookahead
        for i in range(index, len(ends)):
            segment_left = np.linalg.norm(ends[i] - point)
            if segment_left >= remaining:
                return point + (ends[i] - point) / max(segment_left, 1e-9) * remaining
            remaining -= segment_left
            point = ends[i]
        return path[-1]

    def _away_from_obstacles(self, true_pose, speed=0.1, probe=0.03):
        """A slow base-frame velocity up the clearance gradient (directly away from the nearest obstacle)."""
        offsets = np.array([[probe, 0.0], [-probe, 0.0], [0.0, probe], [0.0, -probe]])
        values = self.grid.clearance_at(true_pose[:2] + offsets)
        gradient = np.array([values[0] - values[1], values[2] - values[3]])
        norm = np.linalg.norm(gradient)
        if norm < 1e-9:
            return np.zeros(3)
        world = gradient / norm * speed
        c, s = np.cos(true_pose[2]), np.sin(true_pose[2])
        return np.array([c * world[0] + s * world[1], -s * world[0] + c * world[1], 0.0])

    def step(self, true_pose, believed_pose, now, dt):
        """Advance one step: returns the base-frame velocity to apply to the true pose this step."""
        desired = np.zeros(3)
        if self.goal is not None and self.goal.status == "active" and now < self.backing_until:
            desired = self._away_from_obstacles(true_pose)
        elif self.goal is not None and self.goal.status == "active":
            if self.replan_after_backing:
                self.replan_after_backing = False
                try:
                    self.goal.path, self.goal.last_progress = self._plan(believed_pose, true_pose, self.goal.goal), now
                    self.goal.best_distance = np.inf  # progress along the new plan
                except PlanningError as error:
                    self.goal.status, self.goal.text = "aborted", f"{self.blocked}; then {error}"
                    return np.zeros(3)
            desired = self._desired_velocity(believed_pose, now)
        elif now < self.cmd_vel_until:
            desired = self.cmd_vel
        self.velocity = _limit(desired, self.velocity, self.profile.max_velocity, self.profile.max_acceleration, dt)
        # A step that would bring the base into an obstacle is refused; an active goal is aborted.
        next_pose = integrate(true_pose, self.velocity, dt)
        clearance = float(self.grid.clearance_at(next_pose[None, :2])[0])
        moving_closer = clearance < float(self.grid.clearance_at(true_pose[None, :2])[0])
        if clearance < self.profile.base_radius - 0.05 and moving_closer:
            self.velocity = np.zeros(3)
            self.blocked = f"the base would collide at ({next_pose[0]:.2f}, {next_pose[1]:.2f})"
            goal = self.goal
            if goal is not None and goal.status == "active" and now >= self.backing_until:
                if goal.recoveries_left > 0:  # move_base's recovery: back off the obstacle, re-plan
                    goal.recoveries_left -= 1
                    self.backing_until, self.replan_after_backing = now + self.backing_time, True
                    goal.last_progress = now + self.backing_time
                else:
                    goal.status, goal.text = "aborted", self.blocked
            return np.zeros(3)
        self.blocked = ""
        return self.velocity.copy()


def _to_true(points, believed_pose, true_pose):
    """Points (N, 2) given in the frame where the robot believes it is at `believed_pose`, expressed
    where it truly is at `true_pose` (both x, y, yaw); swap the poses for the way back."""
    turn = true_pose[2] - believed_pose[2]
    c, s = np.cos(turn), np.sin(turn)
    relative = np.asarray(points, dtype=float) - believed_pose[:2]
    rotated = np.stack([c * relative[:, 0] - s * relative[:, 1], s * relative[:, 0] + c * relative[:, 1]], axis=1)
    return rotated + true_pose[:2]


def integrate(pose, velocity, dt):
    """x, y, yaw after moving with a base-frame velocity (vx, vy, wz) for dt."""
    x, y, yaw = pose
    mid = yaw + velocity[2] * dt / 2.0
    c, s = np.cos(mid), np.sin(mid)
    return np.array([x + (c * velocity[0] - s * velocity[1]) * dt, y + (s * velocity[0] + c * velocity[1]) * dt,
                     wrap_angle(yaw + velocity[2] * dt)])


__all__ = ["BaseDrive", "GoalTolerance", "GoalState", "PlanningError", "integrate"]
