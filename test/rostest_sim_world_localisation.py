#!/usr/bin/env python3
"""rostest: with world_localisation, the simulated humanoid's map -> odom is corrected from its still
depth frames, so that the TF pose of its base is within 3 cm and 1 deg of the truth after a walk
whose odometry alone drifted.

Walking drift is a random walk, and the simulator's random stream depends on how many frames it
rendered, so one walk's drift differs from run to run and may stay small.  The test walks on
(back to the start and to the corner again) until odometry alone is off by 5 cm or 2 deg."""
import sys
import unittest

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from sensor_msgs.msg import Image

from semantic_map_navigation.geometry import Pose, matrix_to_pose2d, pose2d_to_matrix, wrap_angle
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.ros import messages
from semantic_map_navigation.world import load_world

CORNER = (1.2, 2.4, 3 * np.pi / 4)  # room 73B2's north-west corner in view
MAX_ROUNDS = 6  # walks to the corner; one walk's drift stays under the bound in about 1 run of 3


def yaw_of(q):
    return float(np.arctan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y ** 2 + q.z ** 2)))


class SimWorldLocalisationTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("sim_world_localisation_test")
        cls.profile = load_profile(rospy.get_param("~robot", "hrp2"))
        cls.world = load_world(rospy.get_param("~world"))
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(30.0)), "no move_base server"
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        # The simulator renders (and so localises) only while someone takes its frames.
        cls.depth = rospy.Subscriber(f"{cls.profile.camera_namespace}/depth_registered/image_rect", Image,
                                     lambda msg: None, queue_size=1)

    def pose2d(self, parent, child):
        transform = self.tf_buffer.lookup_transform(parent, child, rospy.Time(0), rospy.Duration(5.0))
        t = transform.transform
        return np.array([t.translation.x, t.translation.y, yaw_of(t.rotation)])

    def walk_to(self, x, y, yaw):
        goal = MoveBaseGoal()
        goal.target_pose.header = messages.header(self.profile.frames["map"], rospy.get_time())
        goal.target_pose.pose = messages.pose_to_msg(Pose.from_xyz_yaw(x, y, 0.0, yaw))
        self.client.send_goal(goal)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(90.0)), "no result in time")
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, self.client.get_goal_status_text())

    def errors_standing(self, start):
        """(odometry alone, believed) errors against the truth, (metres, degrees) each, after
        standing long enough for still frames."""
        frames = self.profile.frames
        rospy.sleep(3.0)
        believed = self.pose2d(frames["map"], frames["base"])
        odometry_only = matrix_to_pose2d(pose2d_to_matrix(*start) @ pose2d_to_matrix(*self.pose2d(frames["odom"],
                                                                                                frames["base"])))
        true = messages.pose_from_msg(rospy.wait_for_message("/sim/ground_truth/base_pose", PoseStamped,
                                                             rospy.Duration(5.0)).pose)
        truth = np.array([true.position[0], true.position[1], true.yaw])

        def error(pose):
            return float(np.hypot(*(pose[:2] - truth[:2]))), abs(np.degrees(wrap_angle(pose[2] - truth[2])))
        return error(odometry_only), error(believed), (believed, truth)

    def test_the_belief_after_a_walk_is_the_truth(self):
        start = self.world.robot_start  # map -> odom where odometry alone keeps it
        start = (start.position[0], start.position[1], start.yaw)
        for _ in range(MAX_ROUNDS):
            self.walk_to(*CORNER)
            drift, corrected, (believed, truth) = self.errors_standing(start)
            rospy.loginfo("at the corner: odometry alone off by %.3f m, %.2f deg; believed off by %.3f m, %.2f deg",
                          *drift, *corrected)
            if drift[0] > 0.05 or drift[1] > 2.0:
                break
            self.walk_to(*start)
        self.assertTrue(drift[0] > 0.05 or drift[1] > 2.0,
                        f"odometry alone drifted only {drift} after {MAX_ROUNDS} walks: nothing to correct")
        self.assertLess(corrected[0], 0.03, f"believed {believed}, true {truth}")
        self.assertLess(corrected[1], 1.0, f"believed {believed}, true {truth}")


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "sim_world_localisation", SimWorldLocalisationTest, sys.argv)
