#!/usr/bin/env python3
"""rostest: move_base reaches a spot within tolerance, aborts an unreachable goal; the head moves the
camera; the package's action client follows goals that end at once without losing one."""
import logging
import sys
import unittest

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.ros import messages
from semantic_map_navigation.ros.action_goal import PolledActionClient
from semantic_map_navigation.world import load_world


class SimNavigationTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("sim_navigation_test")
        cls.profile = load_profile(rospy.get_param("~robot", "pr2"))
        cls.world = load_world(rospy.get_param("~world"))
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(30.0)), "no move_base server"
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)

    def send(self, pose, timeout=90.0):
        goal = MoveBaseGoal()
        goal.target_pose.header = messages.header(self.world.frame_id, rospy.get_time())
        goal.target_pose.pose = messages.pose_to_msg(pose)
        self.client.send_goal(goal)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(timeout)), "no result in time")
        return self.client.get_state(), self.client.get_goal_status_text()

    def base_in_map(self):
        # The pose now, not the buffer's latest, which may predate the result: at 4x real time a
        # listener 50 ms behind sees the base 0.2 s before it stopped turning to the goal's yaw.
        transform = self.tf_buffer.lookup_transform(self.profile.frames["map"], self.profile.frames["base"],
                                                    rospy.Time.now(), rospy.Duration(5.0))
        q = transform.transform.rotation
        yaw = np.arctan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2))
        return transform.transform.translation.x, transform.transform.translation.y, yaw

    def test_1_goal_reached_within_tolerance(self):
        spot = self.world.spot_pose("fridge-front-spot")
        state, text = self.send(spot)
        self.assertEqual(state, GoalStatus.SUCCEEDED, text)
        x, y, yaw = self.base_in_map()
        self.assertLess(np.hypot(x - spot.position[0], y - spot.position[1]), 0.06)
        self.assertLess(abs(np.arctan2(np.sin(yaw - spot.yaw), np.cos(yaw - spot.yaw))), 0.06)

    def test_2_unreachable_goal_is_aborted(self):
        inside_fridge = self.world.object_pose("room73b2-hitachi-fiesta-refrigerator")
        state, text = self.send(inside_fridge, timeout=10.0)
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertIn("blocked", text)

    def test_3_back_to_back_goals_preempt_cleanly(self):
        # Goals arriving while the server reports results once deadlocked the node; send many.
        spots = [self.world.spot_pose(name) for name in ("table-front-spot", "door-front-spot", "table-front-spot")]
        states = []
        for spot in spots:
            goal = MoveBaseGoal()
            goal.target_pose.header = messages.header(self.world.frame_id, rospy.get_time())
            goal.target_pose.pose = messages.pose_to_msg(spot)
            client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
            client.wait_for_server(rospy.Duration(5.0))
            client.send_goal(goal)
            rospy.sleep(0.3)
            states.append(client)
        self.assertTrue(states[-1].wait_for_result(rospy.Duration(90.0)), "the node stopped answering")
        self.assertEqual(states[-1].get_state(), GoalStatus.SUCCEEDED, states[-1].get_goal_status_text())
        for client in states[:-1]:
            self.assertIn(client.get_state(), (GoalStatus.PREEMPTED, GoalStatus.RECALLED))

    def test_2b_goals_refused_at_once_are_followed_to_their_end(self):
        """move_base refusing a blocked goal answers before send_goal has returned; SimpleActionClient
        then logs "Got a transition callback on a goal handle that we're not tracking".  (Runs after
        test_2, from the spot where that goal is refused: from elsewhere, a goal in an obstacle may
        be moved to free space nearby and driven to.)"""
        class Errors(logging.Handler):
            def __init__(self):
                super().__init__(logging.ERROR)
                self.lines = []

            def emit(self, record):
                self.lines.append(record.getMessage())
        errors = Errors()
        logging.getLogger("rosout").addHandler(errors)
        try:
            client = PolledActionClient("move_base", MoveBaseAction)
            self.assertTrue(client.wait_for_server(rospy.Duration(5.0)))
            inside_fridge = self.world.object_pose("room73b2-hitachi-fiesta-refrigerator")
            for _ in range(30):
                goal = MoveBaseGoal()
                goal.target_pose.header = messages.header(self.world.frame_id, rospy.get_time())
                goal.target_pose.pose = messages.pose_to_msg(inside_fridge)
                client.send_goal(goal)
                self.assertTrue(client.wait_for_result(rospy.Duration(10.0)), "no result in time")
                self.assertEqual(client.get_state(), GoalStatus.ABORTED, client.get_goal_status_text())
        finally:
            logging.getLogger("rosout").removeHandler(errors)
        self.assertEqual([line for line in errors.lines if "not tracking" in line], [])

    def test_4_head_command_moves_camera_frame(self):
        frames = self.profile.frames
        before = self.tf_buffer.lookup_transform(frames["base"], frames["optical"], rospy.Time(0), rospy.Duration(1.0))
        publisher = rospy.Publisher(self.profile.head_command_topic, JointTrajectory, queue_size=1, latch=True)
        trajectory = JointTrajectory(joint_names=[self.profile.pan.joint, self.profile.tilt.joint])
        trajectory.points = [JointTrajectoryPoint(positions=[0.5, self.profile.tilt.initial],
                                                  time_from_start=rospy.Duration(1.0))]
        publisher.publish(trajectory)
        rospy.sleep(3.0)
        after = self.tf_buffer.lookup_transform(frames["base"], frames["optical"], rospy.Time(0), rospy.Duration(1.0))
        moved = np.hypot(after.transform.translation.x - before.transform.translation.x,
                         after.transform.translation.y - before.transform.translation.y)
        self.assertGreater(moved, 0.02)
        pan = np.arctan2(after.transform.translation.y, after.transform.translation.x - self.profile.links["head_pan"][0])
        self.assertGreater(pan, 0.2)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "sim_navigation", SimNavigationTest, sys.argv)
