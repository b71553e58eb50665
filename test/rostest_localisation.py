#!/usr/bin/env python3
"""rostest: fed the sim's true labels, object_localiser publishes completed boxes near the true
object poses, with no NaN, zero-size or unnormalised box."""
import sys
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

from semantic_map_navigation.ros.recognition_msgs import BoundingBoxArray
from semantic_map_navigation.ros import messages
from semantic_map_navigation.world import load_world


class LocalisationTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("localisation_test")
        cls.world = load_world(rospy.get_param("~world"))
        cls.latest = None
        rospy.Subscriber("/object_localiser/output/objects", BoundingBoxArray, cls.on_objects)
        client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert client.wait_for_server(rospy.Duration(30.0))
        goal = MoveBaseGoal()
        goal.target_pose.header = messages.header("map", rospy.get_time())
        goal.target_pose.pose = messages.pose_to_msg(cls.world.spot_pose("fridge-front-spot"))
        client.send_goal(goal)
        assert client.wait_for_result(rospy.Duration(90.0)) and client.get_state() == GoalStatus.SUCCEEDED
        cls.arrived = rospy.get_time()

    @classmethod
    def on_objects(cls, msg):
        cls.latest = msg

    def wait_for_objects_after_arrival(self):
        deadline = rospy.get_time() + 20.0
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            if self.latest is not None and self.latest.header.stamp.to_sec() > self.arrived + 1.0:
                return self.latest
            rospy.sleep(0.2)
        self.fail("no objects published after arriving")

    def test_fridge_found_near_its_true_pose(self):
        objects = self.wait_for_objects_after_arrival()
        fridge_id = self.world.classes.index("refrigerator")
        fridges = [b for b in objects.boxes if b.label == fridge_id]
        self.assertTrue(fridges, f"labels seen: {[b.label for b in objects.boxes]}")
        truth = self.world.object("room73b2-hitachi-fiesta-refrigerator")
        centre = self.world.object_pose(truth.name).transform_points(((truth.box_min + truth.box_max) / 2)[None])[0]
        best = min(np.hypot(b.pose.position.x - centre[0], b.pose.position.y - centre[1]) for b in fridges)
        self.assertLess(best, 0.1)

    def test_boxes_are_never_garbage(self):
        objects = self.wait_for_objects_after_arrival()
        self.assertEqual(objects.header.frame_id, "map")
        for box in objects.boxes:
            values = [box.pose.position.x, box.pose.position.y, box.pose.position.z, box.dimensions.x,
                      box.dimensions.y, box.dimensions.z, box.value]
            self.assertTrue(np.all(np.isfinite(values)))
            self.assertGreater(min(box.dimensions.x, box.dimensions.y, box.dimensions.z), 0.0)
            q = box.pose.orientation
            self.assertAlmostEqual(np.linalg.norm([q.x, q.y, q.z, q.w]), 1.0, places=5)
            self.assertTrue(0.0 <= box.value <= 1.0)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "localisation", LocalisationTest, sys.argv)
