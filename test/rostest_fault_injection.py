#!/usr/bin/env python3
"""rostest: each frame node gets valid frames, then every kind of malformed message, then valid
frames again.  The later valid frames must be processed (no wedged synchronizer), nothing
published may hold a NaN or zero-size box, and /diagnostics must count the drops by reason.

The frames are rendered here from the package's own room at the fridge's front spot."""
import copy
import math
import shutil
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import CameraInfo, Image, PointCloud2

from semantic_map_navigation.camera_geometry import depth_to_points
from semantic_map_navigation.ros.recognition_msgs import BoundingBoxArray
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.ros import messages
from semantic_map_navigation.ros.validation import box_problem
from semantic_map_navigation.sim.render import Renderer
from semantic_map_navigation.world import load_world

CAMERA_FRAME = "fault_camera_optical"


class Recorder:
    """The messages seen on a topic, newest last."""

    def __init__(self, topic, msg_type):
        self.messages, self.lock = [], threading.Lock()
        rospy.Subscriber(topic, msg_type, self.on_msg, queue_size=20)

    def on_msg(self, msg):
        with self.lock:
            self.messages.append(msg)

    def after(self, stamp):
        with self.lock:
            return [m for m in self.messages if m.header.stamp >= stamp]

    def all(self):
        with self.lock:
            return list(self.messages)


def short_data(msg):
    broken = copy.deepcopy(msg)
    broken.data = bytes(msg.data)[:len(msg.data) // 2]
    return broken


class FaultInjectionTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fault_injection_test")
        cls.world = load_world(rospy.get_param("~world"))
        profile = load_profile("pr2")
        cls.camera = profile.camera.scaled(320, 240)
        camera_pose = cls.world.spot_pose("fridge-front-spot").compose(profile.optical_in_base(0.0, 0.3))
        frame = Renderer(cls.world, cls.camera).render(camera_pose, np.random.default_rng(0))
        cls.bgr, cls.labels, cls.depth = frame.bgr, frame.labels.astype(np.int32), frame.depth
        cls.points = depth_to_points(frame.depth, cls.camera)
        broadcaster = tf2_ros.StaticTransformBroadcaster()
        broadcaster.sendTransform(messages.transform_msg("map", CAMERA_FRAME, camera_pose, 0.0))
        cls.broadcaster = broadcaster
        names = ("image", "label", "cloud", "depth", "info", "boxes", "world_boxes")
        types = (Image, Image, PointCloud2, Image, CameraInfo, BoundingBoxArray, BoundingBoxArray)
        cls.pub = {name: rospy.Publisher(f"/fault/{name}", msg_type, queue_size=10)
                   for name, msg_type in zip(names, types)}
        cls.diagnostics = {}
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diagnostics, queue_size=50)
        cls.outputs = {
            "segmentation": Recorder("/fcn_object_segmentation/output", Image),
            "localiser": Recorder("/object_localiser/output/objects", BoundingBoxArray),
            "localiser_boxes": Recorder("/object_localiser/output/boxes", BoundingBoxArray),
            "map": Recorder("/semantic_map/output/objects", BoundingBoxArray),
            "collector": Recorder("/dataset_collector/output/label", Image)}
        cls.wait_for_subscribers()
        cls.world_boxes_msg = messages.world_object_boxes(cls.world, messages.header("map", 0.0), padding_factor=1.2)
        cls.pub["world_boxes"].publish(cls.world_boxes_msg)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(rospy.get_param("~dataset_dir"), ignore_errors=True)

    @classmethod
    def on_diagnostics(cls, msg):
        for status in msg.status:
            cls.diagnostics[status.name] = {v.key: v.value for v in status.values}

    @classmethod
    def wait_for_subscribers(cls):
        needs = {"image": 2, "label": 1, "cloud": 2, "depth": 1, "info": 2, "boxes": 1, "world_boxes": 1}
        deadline = rospy.get_time() + 60.0
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            if all(cls.pub[n].get_num_connections() >= k for n, k in needs.items()):
                rospy.sleep(1.0)  # the nodes' own subscriptions settle
                return
            rospy.sleep(0.2)
        raise AssertionError("the nodes never subscribed: " +
                             ", ".join(f"{n} {cls.pub[n].get_num_connections()}" for n in needs))

    # ------------------------------------------------------------------ frames
    def fresh_header(self, frame_id=CAMERA_FRAME):
        # Frames a second apart, so the 0.1 s synchronizers never pair a broken part with a good one.
        rospy.sleep(1.0)
        return messages.header(frame_id, rospy.get_time())

    def image_msg(self, header):
        return messages.image_msg(self.bgr, "bgr8", header)

    def label_msg(self, header):
        return messages.image_msg(self.labels, "32SC1", header)

    def cloud_msg(self, header):
        return messages.cloud_msg(self.points, self.bgr, header)

    def depth_msg(self, header):
        return messages.image_msg(self.depth.astype(np.float32), "32FC1", header)

    def info_msg(self, header):
        return messages.camera_info_msg(self.camera, header)

    def boxes_msg(self, header):
        return messages.world_object_boxes(self.world, messages.header("map", header.stamp.to_sec()))

    def wait_for_output(self, name, stamp, timeout=20.0):
        deadline = rospy.get_time() + timeout
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            seen = self.outputs[name].after(stamp)
            if seen:
                return seen
            rospy.sleep(0.1)
        self.fail(f"{name}: no output for the frame stamped {stamp.to_sec():.2f} within {timeout:.0f} s")

    def assert_dropped(self, status_name, reasons, timeout=5.0):
        deadline = rospy.get_time() + timeout
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            values = self.diagnostics.get(status_name, {})
            if all(int(values.get(f"dropped: {reason}", 0)) > 0 for reason in reasons):
                return values
            rospy.sleep(0.2)
        self.fail(f"/diagnostics '{status_name}' does not count drops for {reasons}: "
                  f"{self.diagnostics.get(status_name)}")

    def assert_no_garbage(self, name):
        for msg in self.outputs[name].all():
            for box in msg.boxes:
                self.assertIsNone(box_problem(box), f"{name} published a broken box: {box}")
                q = box.pose.orientation
                self.assertAlmostEqual(math.sqrt(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2), 1.0, places=4)

    # ------------------------------------------------------------------ one test per node
    def test_segmentation_survives_malformed_images(self):
        self.pub["image"].publish(self.image_msg(self.fresh_header()))
        before = self.fresh_header()
        self.pub["image"].publish(self.image_msg(before))
        self.wait_for_output("segmentation", before.stamp)
        good = self.image_msg(self.fresh_header())
        self.pub["image"].publish(short_data(good))
        wrong = self.image_msg(self.fresh_header())
        wrong.encoding = "32FC1"
        self.pub["image"].publish(wrong)
        empty = self.image_msg(self.fresh_header())
        empty.width = 0
        self.pub["image"].publish(empty)
        after = self.fresh_header()
        self.pub["image"].publish(self.image_msg(after))
        self.wait_for_output("segmentation", after.stamp)
        self.assert_dropped("fcn_object_segmentation: inputs", ["short_data", "bad_encoding", "bad_size"])

    def test_localiser_survives_malformed_frames(self):
        def publish(label, cloud):
            self.pub["label"].publish(label)
            self.pub["cloud"].publish(cloud)

        header = self.fresh_header()
        publish(self.label_msg(header), self.cloud_msg(header))
        self.assertTrue(self.wait_for_output("localiser", header.stamp)[0].boxes, "no object in the valid frame")
        header = self.fresh_header()
        publish(short_data(self.label_msg(header)), self.cloud_msg(header))
        header = self.fresh_header()
        publish(self.label_msg(header), short_data(self.cloud_msg(header)))
        header = self.fresh_header()
        no_z = self.cloud_msg(header)
        no_z.fields = [f for f in no_z.fields if f.name != "z"]
        publish(self.label_msg(header), no_z)
        header = self.fresh_header()
        publish(messages.image_msg(self.labels[:100], "32SC1", header), self.cloud_msg(header))
        header = self.fresh_header()
        nan_cloud = self.points.copy()
        nan_cloud[:] = np.nan
        publish(self.label_msg(header), messages.cloud_msg(nan_cloud, self.bgr, header))
        header = self.fresh_header()
        publish(self.label_msg(header), self.cloud_msg(header))
        self.assertTrue(self.wait_for_output("localiser", header.stamp)[0].boxes, "no object after the faults")
        self.assert_dropped("object_localiser: inputs", ["short_data", "bad_fields", "size_mismatch"])
        self.assert_no_garbage("localiser")
        self.assert_no_garbage("localiser_boxes")

    def test_semantic_map_survives_malformed_frames(self):
        def publish(boxes, depth, info):
            self.pub["boxes"].publish(boxes)
            self.pub["depth"].publish(depth)
            self.pub["info"].publish(info)

        header = self.fresh_header()
        publish(self.boxes_msg(header), self.depth_msg(header), self.info_msg(header))
        self.wait_for_output("map", header.stamp)
        header = self.fresh_header()
        nan_boxes = self.boxes_msg(header)
        nan_boxes.boxes[0].pose.orientation.w = float("nan")
        nan_boxes.boxes[1].pose.orientation.x = nan_boxes.boxes[1].pose.orientation.y = 0.0
        nan_boxes.boxes[1].pose.orientation.z = nan_boxes.boxes[1].pose.orientation.w = 0.0
        nan_boxes.boxes[2].dimensions.z = 0.0
        publish(nan_boxes, self.depth_msg(header), self.info_msg(header))
        header = self.fresh_header()
        publish(self.boxes_msg(header), short_data(self.depth_msg(header)), self.info_msg(header))
        header = self.fresh_header()
        zero_k = self.info_msg(header)
        zero_k.K = [0.0] * 9
        publish(self.boxes_msg(header), self.depth_msg(header), zero_k)
        header = self.fresh_header()
        publish(self.boxes_msg(header), self.depth_msg(header), self.info_msg(header))
        self.wait_for_output("map", header.stamp)
        self.assert_dropped("semantic_map: inputs", ["bad_box", "short_data", "bad_camera_info"])
        self.assert_no_garbage("map")

    def test_collector_survives_malformed_frames(self):
        def publish(image, cloud, info):
            self.pub["image"].publish(image)
            self.pub["cloud"].publish(cloud)
            self.pub["info"].publish(info)

        header = self.fresh_header()
        publish(self.image_msg(header), self.cloud_msg(header), self.info_msg(header))
        self.wait_for_output("collector", header.stamp)
        broken_boxes = copy.deepcopy(self.world_boxes_msg)
        broken_boxes.boxes[0].pose.orientation.w = float("nan")
        self.pub["world_boxes"].publish(broken_boxes)
        header = self.fresh_header()
        publish(short_data(self.image_msg(header)), self.cloud_msg(header), self.info_msg(header))
        header = self.fresh_header()
        publish(self.image_msg(header), short_data(self.cloud_msg(header)), self.info_msg(header))
        header = self.fresh_header()
        zero_k = self.info_msg(header)
        zero_k.K = [0.0] * 9
        publish(self.image_msg(header), self.cloud_msg(header), zero_k)
        self.pub["world_boxes"].publish(self.world_boxes_msg)
        header = self.fresh_header()
        publish(self.image_msg(header), self.cloud_msg(header), self.info_msg(header))
        self.wait_for_output("collector", header.stamp)
        self.assert_dropped("dataset_collector: inputs", ["bad_box", "short_data", "bad_camera_info"])


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "fault_injection", FaultInjectionTest, sys.argv)
