#!/usr/bin/env python3
"""rostest: the semantic map node folds in a frame only when TF shows its camera standing still.
A frame whose camera drives at 0.3 m/s is neither published nor folded in (the fridge it shows
0.4 m off does not move the estimate); frames from a still camera are.  And the fetch actions'
`refute` reaches the node's map: detections where the estimate was refuted are not taken until
`forget_refuted`."""
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import CameraInfo, Image

from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.ros import messages
from semantic_map_navigation.ros.recognition_msgs import BoundingBoxArray
from semantic_map_navigation.ros.ros_robot import SemanticMapClient
from semantic_map_navigation.world import load_world

FRIDGE = "room73b2-hitachi-fiesta-refrigerator"
STILL, MOVING = "still_camera_optical", "moving_camera_optical"
SPEED = 0.3  # m/s


class StillFramesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("semantic_map_still_frames_test")
        cls.world = load_world(rospy.get_param("~world"))
        cls.camera = load_profile("pr2").camera.scaled(320, 240)
        cls.camera_pose = cls.world.spot_pose("fridge-front-spot").compose(Pose.from_xyz_yaw(0.0, 0.0, 1.2, 0.0))
        cls.outputs, cls.lock = [], threading.Lock()
        rospy.Subscriber("/semantic_map/output/objects", BoundingBoxArray, cls.on_output, queue_size=20)
        cls.pub = {name: rospy.Publisher(f"/still/{name}", msg_type, queue_size=10)
                   for name, msg_type in (("boxes", BoundingBoxArray), ("depth", Image), ("info", CameraInfo))}
        cls.broadcaster = tf2_ros.TransformBroadcaster()
        cls.stop = threading.Event()
        threading.Thread(target=cls.broadcast, daemon=True).start()
        deadline = rospy.get_time() + 60.0
        while min(p.get_num_connections() for p in cls.pub.values()) < 1:
            if rospy.get_time() > deadline:
                raise AssertionError("the semantic map never subscribed to /still/*")
            rospy.sleep(0.2)
        rospy.sleep(1.0)  # TF history for the velocity window

    @classmethod
    def tearDownClass(cls):
        cls.stop.set()

    @classmethod
    def broadcast(cls):
        start = rospy.get_time()
        while not cls.stop.is_set() and not rospy.is_shutdown():
            now = rospy.get_time()
            moving = cls.camera_pose.compose(Pose.from_xyz_yaw(0.0, 0.0, SPEED * (now - start), 0.0))
            cls.broadcaster.sendTransform([messages.transform_msg("map", STILL, cls.camera_pose, now),
                                           messages.transform_msg("map", MOVING, moving, now)])
            rospy.sleep(0.02)

    @classmethod
    def on_output(cls, msg):
        with cls.lock:
            cls.outputs.append(msg)

    def output_at(self, stamp):
        with self.lock:
            return [m for m in self.outputs if m.header.stamp == stamp]

    def send(self, camera_frame, fridge_offset):
        """One frame: the world's boxes with the fridge `fridge_offset` m along x; its stamp."""
        rospy.sleep(0.3)
        stamp = rospy.get_time()
        world = self.world.copy()
        fridge = world.object(FRIDGE)
        fridge.pose = Pose.from_xyz_yaw(fridge.pose.position[0] + fridge_offset, fridge.pose.position[1], 0.0,
                                        fridge.pose.yaw)
        header = messages.header(camera_frame, stamp)
        self.pub["boxes"].publish(messages.world_object_boxes(world, messages.header("map", stamp)))
        self.pub["depth"].publish(messages.image_msg(np.full((240, 320), 2.0, np.float32), "32FC1", header))
        self.pub["info"].publish(messages.camera_info_msg(self.camera, header))
        return header.stamp

    def fridge_x(self, msg):
        fridge_class = self.world.class_id(self.world.object(FRIDGE).class_name)
        return next(box.pose.position.x for box in msg.boxes if box.label == fridge_class)

    def wait_for(self, stamp, timeout):
        deadline = rospy.get_time() + timeout
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            if self.output_at(stamp):
                return self.output_at(stamp)[-1]
            rospy.sleep(0.05)
        return None

    def test_a_moving_cameras_frame_is_not_folded_in_and_a_still_ones_is(self):
        first = self.wait_for(self.send(STILL, 0.0), 10.0)
        self.assertIsNotNone(first, "no map update for a frame from a still camera")
        before = self.fridge_x(first)
        moving_stamp = self.send(MOVING, 0.4)
        self.assertIsNone(self.wait_for(moving_stamp, 3.0), "the map published a frame its camera took on the move")
        after = self.wait_for(self.send(STILL, 0.0), 10.0)
        self.assertIsNotNone(after, "no map update for a still frame after the moving one")
        self.assertAlmostEqual(self.fridge_x(after), before, delta=0.01,
                               msg="the fridge seen 0.4 m off from a moving camera moved the estimate")
        # the same offset from a still camera does move it: the check above can fail
        moved = self.wait_for(self.send(STILL, 0.4), 10.0)
        self.assertGreater(abs(self.fridge_x(moved) - before), 0.05)

    def test_a_refuted_estimate_takes_no_detection_there_until_it_is_forgotten(self):
        client = SemanticMapClient(self.world, timeout=30.0)
        seen = self.wait_for(self.send(STILL, 0.0), 10.0)
        self.assertIsNotNone(seen, "no map update for a frame from a still camera")
        self.assertGreater(client.track(FRIDGE).belief, 0.5)
        client.refute(FRIDGE)
        missing = client.track(FRIDGE).belief
        self.assertLess(missing, 0.35, "refuting did not mark the fridge missing")
        stamp = self.send(STILL, 0.0)
        self.assertIsNotNone(self.wait_for(stamp, 10.0), "no map update after refuting")
        self.assertLessEqual(client.track(FRIDGE).belief, missing, "a detection where it was refuted was taken")
        self.assertTrue(client.forget_refuted(FRIDGE))
        self.assertFalse(client.forget_refuted(FRIDGE), "nothing was left to forget")
        self.assertIsNotNone(self.wait_for(self.send(STILL, 0.0), 10.0))
        self.assertGreater(client.track(FRIDGE).belief, missing, "the detection was not taken once forgotten")


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "semantic_map_still_frames", StillFramesTest, sys.argv)
