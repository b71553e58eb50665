#!/usr/bin/env python3
"""rostest: fetch_can.launch sim:=false with wait_for_start waits for the robot.  The task must
not start while TF map -> base, move_base, the camera or the manipulation service is missing (and
says what is missing on the screen), nor once they are all there until /task_executor/start is
called; then it starts.  moving_around (acquisition) gives up after its bound with a clear line,
and labels:=truth is refused with sim:=false."""
import os
import subprocess
import sys
import threading
import unittest

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
from move_base_msgs.msg import MoveBaseAction
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import Image
from std_msgs.msg import String
from std_srvs.srv import Trigger

from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.ros import messages
from semantic_map_navigation.srv import Manipulate, ManipulateResponse

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class RealRobotWaitTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("real_robot_wait_test")
        cls.lock = threading.Lock()
        cls.states, cls.logs = [], []
        rospy.Subscriber("/task_executor/state", String, cls.on_state)
        rospy.Subscriber("/rosout", Log, cls.on_log)  # rostest runs no rosout node to aggregate

    @classmethod
    def on_state(cls, msg):
        with cls.lock:
            cls.states.append(msg.data)

    @classmethod
    def on_log(cls, msg):
        with cls.lock:
            cls.logs.append((msg.name, msg.msg))

    def logged(self, node, text):
        with self.lock:
            return [m for n, m in self.logs if n == node and text in m]

    def wait_until(self, condition, timeout, what):
        deadline = rospy.get_time() + timeout
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            if condition():
                return
            rospy.sleep(0.2)
        self.fail(f"{what} within {timeout:.0f} s")

    def bring_up_the_robot(self):
        """What a real robot provides, all of it trivially: TF, move_base, the camera, manipulation."""
        broadcaster = tf2_ros.StaticTransformBroadcaster()
        broadcaster.sendTransform(messages.transform_msg("map", "base_footprint", Pose([1.0, 1.0, 0.0]), 0.0))
        server = actionlib.SimpleActionServer("/move_base", MoveBaseAction,
                                              execute_cb=lambda goal: server.set_aborted(text="test robot"),
                                              auto_start=False)
        server.start()
        rospy.Service("/robot/manipulate", Manipulate, lambda request: ManipulateResponse(False, "test robot"))
        image = messages.image_msg(np.zeros((24, 32, 3), np.uint8), "bgr8", messages.header("camera", 0.0))
        depth = messages.image_msg(np.ones((24, 32), np.float32), "32FC1", messages.header("camera", 0.0))
        publishers = [(rospy.Publisher("/kinect_head/rgb/image_rect_color", Image, queue_size=1), image),
                      (rospy.Publisher("/kinect_head/depth_registered/image_rect", Image, queue_size=1), depth)]

        def publish(_event):
            for publisher, msg in publishers:
                msg.header.stamp = rospy.Time.now()
                publisher.publish(msg)
        self.keep = (broadcaster, server, rospy.Timer(rospy.Duration(0.2), publish))

    def test_1_the_task_waits_for_the_robot_and_then_for_start(self):
        self.wait_until(lambda: self.logged("/task_executor", "waiting"), 60.0,
                        "task_executor said what it waits for")
        message = self.logged("/task_executor", "waiting")[0]
        for missing in ("TF map -> base_footprint", "action server /move_base",
                        "topic /kinect_head/rgb/image_rect_color", "service /robot/manipulate"):
            self.assertIn(missing, message)
        rospy.sleep(3.0)
        self.assertEqual(self.states, [], "the task started without its robot")
        self.bring_up_the_robot()
        self.wait_until(lambda: any("waiting" in m and "TF" not in m and "start call" in m
                                    for m in self.logged("/task_executor", "waiting")), 30.0,
                        "task_executor waited for the start call alone")
        self.assertEqual(self.states, [], "the task started before /task_executor/start was called")
        rospy.wait_for_service("/task_executor/start", 10.0)
        self.assertTrue(rospy.ServiceProxy("/task_executor/start", Trigger)().success)
        self.wait_until(lambda: self.states, 30.0, "the task started after /task_executor/start")

    def test_2_moving_around_gives_up_after_its_bound(self):
        run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "moving_around"),
                              "__name:=moving_around_alone", f"_world:={os.path.join(ROOT, 'worlds', 'room73b2.yaml')}",
                              "_move_base:=/no_move_base", "_wait_timeout:=3", "_camera_topics:=[/no_camera/image]"],
                             capture_output=True, text=True, timeout=60)
        output = run.stdout + run.stderr
        self.assertEqual(run.returncode, 1, output[-2000:])
        # (TF map -> base_footprint is listed too unless the first test's static TF is still latched)
        self.assertRegex(output, r"moving_around: not started: gave up after 3 s waiting for: .*"
                                 r"action server /no_move_base, topic /no_camera/image\n")

    def test_3_true_labels_are_refused_on_a_real_robot(self):
        run = subprocess.run(["roslaunch", "semantic_map_navigation", "fetch_can.launch", "sim:=false",
                              "labels:=truth", "manipulation_service:=/robot/manipulate"],
                             capture_output=True, text=True, timeout=120,
                             env=dict(os.environ, ROS_NAMESPACE="/refused"))  # beside the launch under test
        self.assertIn("labels:=truth takes the simulator's true labels", run.stdout + run.stderr)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "real_robot_wait", RealRobotWaitTest, sys.argv)
