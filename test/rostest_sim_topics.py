#!/usr/bin/env python3
"""rostest: every sim topic publishes at its rate, with matching stamps and sizes; TF resolves."""
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, Vector3
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from semantic_map_navigation.ros.recognition_msgs import BoundingBoxArray
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.srv import Manipulate
from semantic_map_navigation.ros import messages


class Recorder:
    def __init__(self, topic, msg_type):
        self.messages = []
        self.lock = threading.Lock()
        self.subscriber = rospy.Subscriber(topic, msg_type, self.callback, queue_size=50)

    def callback(self, msg):
        with self.lock:
            self.messages.append(msg)


class SimTopicsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("sim_topics_test")
        cls.profile = load_profile(rospy.get_param("~robot", "pr2"))
        cls.width, cls.height = rospy.get_param("~width"), rospy.get_param("~height")
        cls.camera_rate = rospy.get_param("~camera_rate")
        ns = cls.profile.camera_namespace
        cls.topics = {
            "rgb": Recorder(f"{ns}/rgb/image_rect_color", Image),
            "rgb_info": Recorder(f"{ns}/rgb/camera_info", CameraInfo),
            "depth": Recorder(f"{ns}/depth_registered/image_rect", Image),
            "cloud": Recorder(f"{ns}/depth_registered/points", PointCloud2),
            "label": Recorder("/sim/ground_truth/label", Image),
            "objects": Recorder("/sim/ground_truth/objects", BoundingBoxArray),
            "joints": Recorder("/joint_states", JointState),
            "clock": Recorder("/clock", Clock),
        }
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        deadline = rospy.get_time() + 6.0  # sim seconds
        while not rospy.is_shutdown() and rospy.get_time() < deadline:
            rospy.sleep(0.1)

    def sim_rate(self, msgs):
        stamps = np.array([m.header.stamp.to_sec() for m in msgs])
        return (len(stamps) - 1) / (stamps[-1] - stamps[0])

    def test_camera_topics_publish_at_rate(self):
        for name in ("rgb", "rgb_info", "depth", "cloud", "label"):
            msgs = self.topics[name].messages
            self.assertGreater(len(msgs), 5, f"{name}: only {len(msgs)} messages")
            self.assertAlmostEqual(self.sim_rate(msgs), self.camera_rate, delta=0.2 * self.camera_rate, msg=name)

    def test_sizes_and_encodings(self):
        rgb, label = (self.topics[n].messages[-1] for n in ("rgb", "label"))
        # a depth image and the cloud of the same frame (the recorders keep recording meanwhile)
        clouds = {m.header.stamp: m for m in list(self.topics["cloud"].messages)}
        depth = next(m for m in reversed(list(self.topics["depth"].messages)) if m.header.stamp in clouds)
        cloud = clouds[depth.header.stamp]
        for msg, encoding in ((rgb, "bgr8"), (depth, "32FC1"), (label, "mono8")):
            self.assertEqual((msg.width, msg.height, msg.encoding), (self.width, self.height, encoding))
        self.assertEqual((cloud.width, cloud.height), (self.width, self.height))
        points = messages.cloud_xyz_from_msg(cloud)
        depth_image = messages.image_from_msg(depth)
        valid = np.isfinite(depth_image)
        self.assertGreater(valid.mean(), 0.5)
        np.testing.assert_allclose(points[..., 2][valid], depth_image[valid], atol=1e-5)
        info = self.topics["rgb_info"].messages[-1]
        self.assertEqual((info.width, info.height), (self.width, self.height))
        self.assertEqual(rgb.header.frame_id, self.profile.frames["optical"])

    def test_stamps_match(self):
        rgb_stamps = {m.header.stamp for m in self.topics["rgb"].messages}
        info_stamps = {m.header.stamp for m in self.topics["rgb_info"].messages}
        label_stamps = {m.header.stamp for m in self.topics["label"].messages}
        self.assertTrue(rgb_stamps & info_stamps and rgb_stamps & label_stamps)
        rgb_sorted = np.array(sorted(s.to_sec() for s in rgb_stamps))
        # Subscriptions start at different moments: judge only depth frames inside the RGB span.
        for depth in self.topics["depth"].messages:
            if not rgb_sorted[0] + 0.01 < depth.header.stamp.to_sec() < rgb_sorted[-1] - 0.01:
                continue
            nearest = np.min(np.abs(rgb_sorted - depth.header.stamp.to_sec()))
            self.assertLessEqual(nearest, 0.0041)  # the configured stamp jitter

    def test_ground_truth_objects(self):
        boxes = self.topics["objects"].messages[-1].boxes
        labels = sorted({b.label for b in boxes})
        self.assertEqual(labels, [1, 2, 3, 4])
        for box in boxes:
            self.assertTrue(all(np.isfinite([box.pose.position.x, box.dimensions.x, box.dimensions.y, box.dimensions.z])))
            self.assertGreater(min(box.dimensions.x, box.dimensions.y, box.dimensions.z), 0.0)

    def test_clock_and_joint_states(self):
        self.assertGreater(len(self.topics["clock"].messages), 100)
        joints = self.topics["joints"].messages[-1]
        self.assertEqual(joints.name, [self.profile.pan.joint, self.profile.tilt.joint])
        self.assertGreater(self.sim_rate(self.topics["joints"].messages), 20.0)

    def test_tf_chain_resolves(self):
        frames = self.profile.frames
        transform = self.tf_buffer.lookup_transform(frames["map"], frames["optical"], rospy.Time(0), rospy.Duration(2.0))
        height = transform.transform.translation.z
        expected = self.profile.optical_in_base(self.profile.pan.initial, self.profile.tilt.initial).position[2]
        self.assertAlmostEqual(height, expected, delta=0.01)
        for parent, child in (("map", "odom"), ("odom", "base"), ("base", "base_link"), ("base_link", "head_pan"),
                              ("head_pan", "head_tilt"), ("head_tilt", "camera"), ("camera", "optical")):
            self.tf_buffer.lookup_transform(frames[parent], frames[child], rospy.Time(0), rospy.Duration(1.0))

    def test_a_manipulation_answers_after_its_sim_time(self):
        """/sim/manipulate answers after the attempt's sim time (~manipulation_time), as the
        in-process robot's attempt takes; here it fails (the robot is at its start, far from the
        fridge's spot), which takes the same time."""
        rospy.wait_for_service("/sim/manipulate", 10.0)
        call = rospy.ServiceProxy("/sim/manipulate", Manipulate)
        start = rospy.get_time()
        response = call("open-door", "", "room73b2-hitachi-fiesta-refrigerator", "fridge-front-spot")
        elapsed = rospy.get_time() - start
        self.assertFalse(response.success)
        self.assertIn("from the real 'fridge-front-spot'", response.message)
        self.assertGreaterEqual(elapsed, rospy.get_param("/sim/manipulation_time", 4.0) - 0.05)

    def test_zz_non_finite_commands_are_dropped_and_counted(self):
        """Runs last (the sim goes on afterwards, but its base must not have moved to NaN)."""
        statuses = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray,
                         lambda msg: statuses.update({s.name: {v.key: v.value for v in s.values} for s in msg.status}))
        cmd_vel = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
        head = rospy.Publisher(self.profile.head_command_topic, JointTrajectory, queue_size=1)
        goal = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1)
        deadline = rospy.get_time() + 10.0
        while (cmd_vel.get_num_connections() == 0 or head.get_num_connections() == 0) and rospy.get_time() < deadline:
            rospy.sleep(0.1)
        for _ in range(3):
            cmd_vel.publish(Twist(linear=Vector3(float("nan"), 0.0, 0.0)))
            head.publish(JointTrajectory(joint_names=[self.profile.pan.joint, self.profile.tilt.joint],
                                         points=[JointTrajectoryPoint(positions=[float("nan"), 0.0])]))
            rospy.sleep(0.3)
        nan_goal = PoseStamped(header=messages.header("map", rospy.get_time()))
        nan_goal.pose.position.x = float("inf")
        goal.publish(nan_goal)
        rospy.sleep(2.0)
        base = self.tf_buffer.lookup_transform(self.profile.frames["map"], self.profile.frames["base"], rospy.Time(0),
                                               rospy.Duration(2.0)).transform
        self.assertTrue(np.all(np.isfinite([base.translation.x, base.translation.y, base.rotation.z, base.rotation.w])))
        self.assertGreater(int(statuses.get("sim: inputs", {}).get("dropped: not_finite", 0)), 0, statuses)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "sim_topics", SimTopicsTest, sys.argv)
