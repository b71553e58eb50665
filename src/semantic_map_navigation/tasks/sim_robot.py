"""The Robot interface on the simulator itself, stepping it in sim time (no ROS): what the benchmark
and the unit tests run.  The ROS node drives the same actions through move_base and topics."""
import numpy as np

from ..camera_geometry import depth_to_points
from ..geometry import Pose
from .precise_drive import precise_goal_in_odom, precise_step
from ..sim.manipulation import Manipulator
from ..sim.planner import PlanningError


class SimRobot:
    def __init__(self, sim, perception=None, manipulator=None, labels="model", move_timeout=120.0):
        self.sim, self.perception = sim, perception
        self.manipulator = manipulator or Manipulator()
        self.labels = labels  # model | truth: the FCN, or the simulator's true labels (an oracle)
        self.move_timeout = move_timeout

    def now(self):
        return self.sim.time

    def base_pose(self):
        return tuple(float(v) for v in self.sim.believed_pose())

    def _believed_camera_pose(self):
        x, y, yaw = self.sim.believed_pose()
        return Pose.from_xyz_yaw(x, y, 0.0, yaw).compose(self.sim.profile.optical_in_base(*self.sim.head.position))

    def _run(self, seconds, context, until=None):
        end = self.sim.time + seconds
        while self.sim.time < end and not context.should_stop():
            self.sim.step(render=False)
            if until is not None and until():
                return True
        return until() if until is not None else True

    def move_to(self, x, y, yaw, context):
        """The simulator's move_base (goal tolerance and recovery included, as sim_node serves it)."""
        try:
            goal = self.sim.base.set_goal(self.sim.believed_pose(), np.array([x, y, yaw]), self.sim.time,
                                          self.sim.true_pose)
        except PlanningError as error:
            return False, f"no path: {error}"
        self._run(self.move_timeout, context, until=lambda: goal.status != "active")
        if goal.status == "active":
            self.sim.base.cancel_goal()
            return False, "timed out" if not context.should_stop() else "stopped"
        return goal.status == "succeeded", goal.text or goal.status

    def look_at(self, point, context):
        x, y, yaw = self.sim.believed_pose()
        in_base = Pose.from_xyz_yaw(x, y, 0.0, yaw).inverse().transform_points(np.asarray(point, float)[None])[0]
        pan, tilt = self.sim.profile.look_at_angles(in_base)
        head = self.sim.head
        head.command(head.joint_names, [(0.0, [pan, tilt])], self.sim.time)
        return self._run(4.0, context, until=lambda: not head.targets)

    def perceive(self, frames, context):
        if self.perception is None:
            raise RuntimeError("this SimRobot has no perception")
        done = 0
        while done < frames and not context.should_stop():
            frame = self.sim.step(render=True)
            if frame is None:
                continue
            truth = frame.frame.labels if self.labels == "truth" else None
            self.perception.process(frame.frame.bgr, frame.frame.depth, self._believed_camera_pose(), frame.stamp, truth)
            done += 1
        return done

    def drive_precisely(self, x, y, yaw, context, timeout=15.0):
        """The goal is converted to the odometry frame once, then the base is steered there with
        velocity commands (the base refuses steps into obstacles, as on the real robot)."""
        goal_in_odom = precise_goal_in_odom((x, y, yaw), self.sim.believed_pose(), self.sim.odometry.odom_pose)
        end = self.sim.time + timeout
        while self.sim.time < end and not context.should_stop():
            command, done = precise_step(goal_in_odom, self.sim.odometry.odom_pose, self.sim.profile)
            if done:
                self.sim.base.set_cmd_vel(np.zeros(3), self.sim.time)
                return True, "at the goal (odometry)"
            self.sim.base.set_cmd_vel(command, self.sim.time, timeout=0.2)
            self.sim.step(render=False)
        self.sim.base.set_cmd_vel(np.zeros(3), self.sim.time)
        return False, "stopped" if context.should_stop() else "did not reach the goal in time"

    def observe_points(self, context):
        """The depth points of the next frame and the camera's position, in the map as the robot
        believes its camera stands."""
        while not context.should_stop():
            frame = self.sim.step(render=True)
            if frame is not None:
                points = depth_to_points(frame.frame.depth, self.sim.camera)
                camera = self._believed_camera_pose()
                return camera.transform_points(points.reshape(-1, 3)), camera.position.copy()
        return None

    def manipulate(self, action, target, furniture, spot, context):
        ok, message = self.manipulator.attempt(self.sim, action, target, furniture, spot)
        self._run(self.manipulator.duration, context)
        return ok, message
