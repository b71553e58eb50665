#!/usr/bin/env python3
"""rostest: the fetch-can task ends as expected (~expect: succeeded | failed) within ~max_sim_time
seconds of sim time; on success the real (simulated) world has the can on the table and the map's
fridge stands where the real one does; the semantic map's services answer for the fridge and its
spot.  ~expect_in_steps: words that some step's outcome message must hold (why it failed)."""
import json
import sys
import unittest

import rospy
import rostest
import yaml
from std_msgs.msg import String

from semantic_map_navigation.srv import GetObjectPose, GetSpotPose, ListObjects

CAN, TABLE, FRIDGE = "georgia-coffee-can", "room73b2-karimoku-table", "room73b2-hitachi-fiesta-refrigerator"


class FetchCanTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fetch_can_test")
        cls.result, cls.world = None, None
        rospy.Subscriber("/task_executor/result", String, cls.on_result)
        rospy.Subscriber("/sim/ground_truth/world", String, cls.on_world)
        limit = float(rospy.get_param("~max_sim_time", 600.0))
        while cls.result is None and not rospy.is_shutdown() and rospy.get_time() < limit:
            rospy.sleep(0.5)
        rospy.sleep(1.0)  # the world republished after the last manipulation

    @classmethod
    def on_result(cls, msg):
        cls.result = json.loads(msg.data)

    @classmethod
    def on_world(cls, msg):
        cls.world = yaml.safe_load(msg.data)

    def test_task_outcome(self):
        self.assertIsNotNone(self.result, "no result on /task_executor/result within the sim-time limit")
        expect = rospy.get_param("~expect", "succeeded")
        steps = "\n".join(" ".join([s[0], s[2], s[3]]) for s in self.result.get("steps", []))
        self.assertEqual(self.result["status"], expect, f"{self.result['message']}\n{steps}")
        words = rospy.get_param("~expect_in_steps", "")
        if words:
            self.assertIn(words, steps)
        can = next((o for o in self.world["objects"] if o["name"] == CAN), None)
        on_table = can is not None and can.get("parent") == TABLE
        self.assertEqual(on_table, expect == "succeeded", f"can in the real world: {can}")

    def test_map_services_answer(self):
        rospy.wait_for_service("/semantic_map/get_object_pose", 10.0)
        fridge = rospy.ServiceProxy("/semantic_map/get_object_pose", GetObjectPose)(FRIDGE)
        self.assertTrue(fridge.found and fridge.class_name == "refrigerator")
        spot = rospy.ServiceProxy("/semantic_map/get_spot_pose", GetSpotPose)("fridge-front-spot")
        self.assertTrue(spot.found and spot.object_name == FRIDGE)
        self.assertFalse(rospy.ServiceProxy("/semantic_map/get_spot_pose", GetSpotPose)("no-such-spot").found)
        listing = rospy.ServiceProxy("/semantic_map/list_objects", ListObjects)()
        self.assertIn(FRIDGE, listing.names)
        if rospy.get_param("~expect", "succeeded") == "succeeded":
            # the map's fridge is where its shape was registered, not where views during the grasp,
            # with its door open, put it
            real = next(o for o in self.world["objects"] if o["name"] == FRIDGE)["pose"]["position"]
            position = fridge.pose.pose.position
            off = ((position.x - real[0]) ** 2 + (position.y - real[1]) ** 2) ** 0.5
            self.assertLess(off, 0.25, f"the map's fridge is {off:.2f} m from the real one")
        self.assertEqual(len(listing.names), len(listing.beliefs))


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "fetch_can", FetchCanTest, sys.argv)
