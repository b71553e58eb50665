#!/usr/bin/env python3
"""rostest: rviz (under Xvfb, with config/sim.rviz) is up and stays up; robot_state_publisher
publishes the head chain from /joint_states with the URDF of the robot profile, so the camera's
optical frame is where the profile puts it."""
import sys
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import JointState

from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.ros import messages


class RvizTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rviz_test")
        cls.buffer = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.buffer)

    def node_up(self, name):
        try:
            rosgraph.Master("/rviz_test").lookupNode(name)
            return True
        except (rosgraph.MasterError, rosgraph.masterapi.Error):
            return False

    def test_rviz_stays_up_and_subscribes_its_displays(self):
        deadline = rospy.get_time() + 40.0
        while rospy.get_time() < deadline and not self.node_up("/rviz"):
            rospy.sleep(0.5)
        self.assertTrue(self.node_up("/rviz"), "rviz did not come up under Xvfb")

        def rviz_topics():
            _, subscribers, _ = rosgraph.Master("/rviz_test").getSystemState()
            return {topic for topic, nodes in subscribers if "/rviz" in nodes}
        deadline = rospy.get_time() + 30.0  # rviz registers first, then loads its displays
        while rospy.get_time() < deadline and "/tf" not in rviz_topics():
            rospy.sleep(0.5)
        self.assertIn("/tf", rviz_topics())
        rospy.sleep(10.0)
        self.assertTrue(self.node_up("/rviz"), "rviz died")

    def test_the_head_chain_comes_from_robot_state_publisher(self):
        profile = load_profile("pr2")
        self.assertTrue(rospy.has_param("/robot_description"))
        deadline = rospy.get_time() + 30.0
        pose = None
        while rospy.get_time() < deadline and pose is None:
            pose = messages.lookup_pose(self.buffer, profile.frames["base"], profile.frames["optical"], rospy.Time(0), 1.0)
        self.assertIsNotNone(pose, "no TF from the base to the optical frame")
        joints = rospy.wait_for_message("/joint_states", JointState, 10.0)
        pan, tilt = (joints.position[joints.name.index(j)] for j in (profile.pan.joint, profile.tilt.joint))
        expected = profile.optical_in_base(pan, tilt)
        self.assertLess(np.linalg.norm(pose.position - expected.position), 0.01)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "rviz_config", RvizTest, sys.argv)
