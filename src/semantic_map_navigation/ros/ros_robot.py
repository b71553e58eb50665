"""The fetch task's Robot and semantic-map interfaces over ROS: move_base, the head trajectory
topic, the semantic map node's services and a manipulation service."""
import threading

import numpy as np
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from sensor_msgs.msg import CameraInfo, Image
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ..camera_geometry import depth_to_points
from ..geometry import Pose, turned_about
from ..tasks.precise_drive import precise_goal_in_odom, precise_step
from .recognition_msgs import BoundingBoxArray
from ..srv import AdjustObject, GetObjectPose, GetSpotPose, Manipulate
from . import messages
from .action_goal import PolledActionClient
from .validation import InputRejected, check_camera_info, check_image


class RosRobot:
    def __init__(self, profile, tf_buffer, map_frame="map", move_base="move_base", map_objects="semantic_map/output/objects",
                 manipulation_service="/sim/manipulate", service_timeout=10.0, frame_timeout=5.0,
                 depth_topic="depth_registered/image_rect", depth_info_topic="depth_registered/camera_info",
                 cmd_vel="/cmd_vel"):
        self.profile, self.tf_buffer, self.map_frame = profile, tf_buffer, map_frame
        self.depth_topic, self.depth_info_topic = depth_topic, depth_info_topic
        self.cmd_vel_pub = rospy.Publisher(cmd_vel, Twist, queue_size=1)
        self.frame_timeout, self.service_timeout = frame_timeout, service_timeout
        self.move_base = PolledActionClient(move_base, MoveBaseAction)
        self.head_pub = rospy.Publisher(profile.head_command_topic, JointTrajectory, queue_size=1)
        self.manipulation_service = manipulation_service
        self.update_stamps = []  # stamps of the frames the semantic map was updated from
        self.updated = threading.Condition()
        rospy.Subscriber(map_objects, BoundingBoxArray, self._on_map_update, queue_size=5)

    def _on_map_update(self, msg):
        with self.updated:
            self.update_stamps = self.update_stamps[-50:] + [msg.header.stamp.to_sec()]
            self.updated.notify_all()

    def now(self):
        return rospy.Time.now().to_sec()

    def base_pose(self):
        pose = messages.lookup_pose(self.tf_buffer, self.map_frame, self.profile.frames["base"], rospy.Time(0), 1.0)
        if pose is None:
            raise RuntimeError(f"no TF {self.map_frame} -> {self.profile.frames['base']}")
        return float(pose.position[0]), float(pose.position[1]), pose.yaw

    def move_to(self, x, y, yaw, context):
        if not self.move_base.wait_for_server(rospy.Duration(self.service_timeout)):
            return False, f"no move_base action server at {rospy.resolve_name('move_base')}"
        goal = MoveBaseGoal()
        goal.target_pose.header = messages.header(self.map_frame, rospy.Time.now().to_sec())
        goal.target_pose.pose = messages.pose_to_msg(Pose.from_xyz_yaw(x, y, 0.0, yaw))
        self.move_base.send_goal(goal)
        while not rospy.is_shutdown():
            if self.move_base.wait_for_result(rospy.Duration(0.2)):
                break
            if context.should_stop():
                messages.cancel_and_wait(self.move_base)
                return False, "stopped (timeout or preemption)"
        state = self.move_base.get_state()
        return state == GoalStatus.SUCCEEDED, self.move_base.get_goal_status_text() or messages.goal_status_name(state)

    def look_at(self, point, context):
        x, y, yaw = self.base_pose()
        in_base = Pose.from_xyz_yaw(x, y, 0.0, yaw).inverse().transform_points(np.asarray(point, float)[None])[0]
        pan, tilt = self.profile.look_at_angles(in_base)
        trajectory = JointTrajectory(joint_names=[self.profile.pan.joint, self.profile.tilt.joint])
        duration = 0.3 + max(abs(pan), abs(tilt)) / min(self.profile.pan.max_velocity, self.profile.tilt.max_velocity)
        trajectory.points = [JointTrajectoryPoint(positions=[pan, tilt], time_from_start=rospy.Duration(duration))]
        self.head_pub.publish(trajectory)
        end = rospy.Time.now() + rospy.Duration(duration + 0.3)
        while rospy.Time.now() < end and not context.should_stop() and not rospy.is_shutdown():
            rospy.sleep(0.05)
        return True

    def perceive(self, frames, context):
        """Waits until the semantic map has been updated from this many frames taken from now on
        (frames stamped earlier, still in the pipeline, do not count)."""
        start = self.now()
        deadline = rospy.get_time() + self.frame_timeout * frames
        with self.updated:
            def fresh():
                return sum(stamp >= start for stamp in self.update_stamps)
            while fresh() < frames and not context.should_stop() and not rospy.is_shutdown():
                if rospy.get_time() > deadline:
                    raise RuntimeError(f"the semantic map got {fresh()} of {frames} frames in "
                                       f"{self.frame_timeout * frames:.0f} s: is the camera or the localisation silent?")
                self.updated.wait(0.2)
            return fresh()

    def _pose2d(self, target, source):
        pose = messages.lookup_pose(self.tf_buffer, target, source, rospy.Time(0), 1.0)
        return None if pose is None else np.array([pose.position[0], pose.position[1], pose.yaw])

    def _command(self, velocity):
        twist = Twist()
        twist.linear.x, twist.linear.y, twist.angular.z = (float(v) for v in velocity)
        self.cmd_vel_pub.publish(twist)

    def drive_precisely(self, x, y, yaw, context, timeout=15.0):
        """The last stretch with velocity commands, the loop closed on TF odom -> base."""
        odom, base = self.profile.frames["odom"], self.profile.frames["base"]
        base_in_odom = self._pose2d(odom, base)
        if base_in_odom is None:
            return False, f"no TF {odom} -> {base}"
        goal = precise_goal_in_odom((x, y, yaw), self.base_pose(), base_in_odom)
        end = rospy.get_time() + timeout
        rate = rospy.Rate(20.0)
        try:
            while rospy.get_time() < end and not context.should_stop() and not rospy.is_shutdown():
                current = self._pose2d(odom, base)
                if current is None:
                    return False, f"TF {odom} -> {base} stopped"
                command, done = precise_step(goal, current, self.profile)
                if done:
                    return True, "at the goal (odometry)"
                self._command(command)
                rate.sleep()
        finally:
            self._command(np.zeros(3))
        return False, "stopped" if context.should_stop() else "did not reach the goal in time"

    def observe_points(self, context):
        """The points of the next registered depth image and the camera's position, in the map as
        TF has the camera then; None when no valid frame came within the frame timeout."""
        try:
            depth_msg = rospy.wait_for_message(self.depth_topic, Image, self.frame_timeout)
            info_msg = rospy.wait_for_message(self.depth_info_topic, CameraInfo, self.frame_timeout)
            check_image(depth_msg, ("32FC1",))
            check_camera_info(info_msg)
        except (rospy.ROSException, InputRejected) as error:
            rospy.logwarn("no depth frame for the close look (%s, %s): %s", self.depth_topic, self.depth_info_topic, error)
            return None
        camera_pose = messages.lookup_pose(self.tf_buffer, self.map_frame, depth_msg.header.frame_id,
                                           depth_msg.header.stamp, 1.0)
        if camera_pose is None or context.should_stop():
            return None
        depth = messages.image_from_msg(depth_msg).astype(np.float32)
        points = depth_to_points(depth, messages.camera_from_info(info_msg))
        return camera_pose.transform_points(points.reshape(-1, 3)), camera_pose.position.copy()

    def manipulate(self, action, target, furniture, spot, context):
        try:
            rospy.wait_for_service(self.manipulation_service, self.service_timeout)
        except rospy.ROSException:
            return False, f"no manipulation service {self.manipulation_service}"
        response = rospy.ServiceProxy(self.manipulation_service, Manipulate)(action, target or "", furniture, spot)
        return response.success, response.message


class _TrackView:
    def __init__(self, belief, last_seen):
        self.belief, self.last_seen = belief, last_seen


class SemanticMapClient:
    """The part of SemanticMap the fetch actions use, answered by the semantic map node."""

    def __init__(self, world, namespace="semantic_map", timeout=10.0):
        self.world = world  # the annotated world: boxes and spot offsets, which do not change
        self.timeout = timeout
        for name in ("get_object_pose", "get_spot_pose", "adjust_object"):
            rospy.wait_for_service(f"{namespace}/{name}", timeout)
        self._object = rospy.ServiceProxy(f"{namespace}/get_object_pose", GetObjectPose)
        self._spot = rospy.ServiceProxy(f"{namespace}/get_spot_pose", GetSpotPose)
        self._adjust = rospy.ServiceProxy(f"{namespace}/adjust_object", AdjustObject)

    def _get(self, name):
        response = self._object(name)
        if not response.found:
            raise KeyError(response.message)
        return response

    def object_pose(self, name):
        return messages.pose_from_msg(self._get(name).pose.pose)

    def spot_pose(self, name):
        response = self._spot(name)
        if not response.found:
            raise KeyError(response.message)
        return messages.pose_from_msg(response.pose.pose)

    def track(self, name):
        response = self._get(name)
        seen = response.last_seen.to_sec()
        return _TrackView(response.belief, seen if seen > 0 else -np.inf)

    def soften(self, name):
        self._adjust(name=name, operation="soften")

    def place_measured(self, name, pose):
        response = self._adjust(name=name, operation="place_measured", pose=messages.pose_to_msg(pose))
        if not response.success:
            raise ValueError(f"semantic map refused the measured pose of {name}: {response.message}")

    def mark_missing(self, name):
        self._adjust(name=name, operation="mark_missing")

    def refute(self, name):
        self._adjust(name=name, operation="refute")

    def forget_refuted(self, name):
        return self._adjust(name=name, operation="forget_refuted").success

    def turn_symmetric(self, name):
        return self._adjust(name=name, operation="turn_symmetric").success

    def turn_around(self, name):
        return self._adjust(name=name, operation="turn_around").success

    def facing_decided(self, name):
        return self._get(name).facing_decided

    def decide_facing(self, name):
        self._adjust(name=name, operation="decide_facing")

    def reopen_facing(self, name):
        self._adjust(name=name, operation="reopen_facing")

    def door_opened(self, name):
        self._adjust(name=name, operation="door_opened")

    def door_closed(self, name):
        self._adjust(name=name, operation="door_closed")

    def spot_pose_turned(self, spot_name):
        """Where the spot would be with its object's estimate turned by 180 deg about its box centre
        (asked of the map's current estimate; nothing changes)."""
        spot = self.world.spot(spot_name)
        obj = self.world.object(spot.object_name)
        pose = self.object_pose(spot.object_name)
        return turned_about(pose, (obj.box_min + obj.box_max) / 2.0, np.pi).compose(spot.pose)
