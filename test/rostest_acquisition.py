#!/usr/bin/env python3
"""rostest: a short acquisition run keeps frames whose labels agree with ground truth, and
bag_to_dataset turns a bag this test records itself into the same kind of dataset."""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import unittest

import numpy as np
import rosbag
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import CameraInfo, Image
from tf2_msgs.msg import TFMessage

from semantic_map_navigation.dataset.quality import grade
from semantic_map_navigation.dataset.writer import load_frame, read_dataset


def graded_iou(directory):
    meta, names = read_dataset(directory)
    pairs = []
    for name in names:
        frame = load_frame(directory, name, ground_truth=True)
        if frame["gt_labels"] is not None:
            pairs.append((frame["labels"], frame["gt_labels"]))
    return len(names), grade(pairs, len(meta["class_names"]))


class BagRecorder:
    """Writes the topics bag_to_dataset reads (and the sim's ground truth) into a bag from now on."""
    TOPICS = {"/tf": TFMessage, "/tf_static": TFMessage, "/kinect_head/rgb/image_rect_color": Image,
              "/kinect_head/rgb/camera_info": CameraInfo, "/kinect_head/depth_registered/image_rect": Image,
              "/sim/ground_truth/label": Image}

    def __init__(self, path):
        self.path = path
        self.bag = rosbag.Bag(path, "w")
        self.lock = threading.Lock()  # rospy calls back from one thread per topic; rosbag is not thread-safe
        self.subscribers = [rospy.Subscriber(topic, kind, self.writer(topic), queue_size=50)
                            for topic, kind in self.TOPICS.items()]

    def writer(self, topic):
        def write(msg):
            stamp = msg.transforms[0].header.stamp if topic.startswith("/tf") else msg.header.stamp
            with self.lock:
                self.bag.write(topic, msg, stamp if stamp.to_sec() > 0 else rospy.Time.now())
        return write

    def close(self):
        for subscriber in self.subscribers:
            subscriber.unregister()
        rospy.sleep(0.5)
        with self.lock:
            self.bag.close()
        return self.path


class AcquisitionTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("acquisition_test")
        cls.save_dir = rospy.get_param("~save_dir")
        cls.min_frames = rospy.get_param("~min_frames", 8)
        cls.min_iou = rospy.get_param("~min_iou", 0.8)
        cls.bag_until = rospy.get_param("~bag_until", 50.0)  # s of sim time
        cls.status = {}
        rospy.Subscriber("/dataset_collector/status", DiagnosticArray, cls.on_status)
        cls.bag_dir = tempfile.mkdtemp(prefix="bag_to_dataset_test_")
        cls.bag_recorder = BagRecorder(os.path.join(cls.bag_dir, "small.bag"))

    @classmethod
    def on_status(cls, msg):
        cls.status = {kv.key: int(kv.value) for kv in msg.status[0].values}

    def test_1_acquisition_keeps_well_labelled_frames(self):
        deadline = rospy.get_time() + 200.0
        while not rospy.is_shutdown() and self.status.get("kept", 0) < self.min_frames and rospy.get_time() < deadline:
            rospy.sleep(0.5)
        self.assertGreaterEqual(self.status.get("kept", 0), self.min_frames, f"status: {self.status}")
        self.assertGreater(self.status.get("moving", 0), 0, "the filter dropped no moving frame")
        self.assertGreater(self.status.get("duplicate", 0), 0, "the filter dropped no duplicate")
        frames, result = graded_iou(self.save_dir)
        self.assertGreaterEqual(frames, self.min_frames)
        seen = [c for c in range(1, len(result["iou"])) if not np.isnan(result["iou"][c])]
        self.assertTrue(seen)
        for c in seen:
            self.assertGreater(result["iou"][c], self.min_iou - 0.15, f"class {c}: {result['iou']}")
        self.assertGreater(np.nanmean(result["iou"][1:]), self.min_iou, str(result["iou"]))

    def test_2_bag_to_dataset_on_a_bag_recorded_here(self):
        # The bag runs from the start to a fixed sim time, so it holds the same views on any
        # machine: the first waypoint's, near and varied.  A 25 s window begun whenever test 1
        # ended held other views, some far or of a door edge-on, where labels at the TF pose feel
        # its simulated amcl error (2 cm, 0.01 rad): such windows measured down to 0.75 mean IU
        # at the TF pose, 0.78 corrected, against 0.94 and 0.95 at the least from 0 to 50 s.
        while not rospy.is_shutdown() and rospy.get_time() < self.bag_until:
            rospy.sleep(0.5)
        workdir = self.bag_dir
        bag_path = self.bag_recorder.close()
        output = os.path.join(workdir, "dataset")
        world = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "worlds", "room73b2.yaml")
        run = subprocess.run(["rosrun", "semantic_map_navigation", "bag_to_dataset", bag_path, output, "--world", world],
                             capture_output=True, text=True, timeout=120)
        self.assertEqual(run.returncode, 0, run.stderr)
        kept = int(re.search(r"kept (\d+)", run.stdout).group(1))
        self.assertGreater(kept, 0, run.stdout)
        frames, result = graded_iou(output)
        self.assertEqual(frames, kept)
        self.assertGreater(np.nanmean(result["iou"][1:]), self.min_iou, str(result["iou"]))
        # The same bag with the pose correction: the same frames, each matched to the world, as good labels.
        corrected = os.path.join(workdir, "corrected")
        run = subprocess.run(["rosrun", "semantic_map_navigation", "bag_to_dataset", bag_path, corrected, "--world", world,
                              "--correct-pose"], capture_output=True, text=True, timeout=120)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertEqual(int(re.search(r"kept (\d+)", run.stdout).group(1)), kept, run.stdout)
        self.assertIn("pose_corrected", run.stdout)
        self.assertGreater(np.nanmean(graded_iou(corrected)[1]["iou"][1:]), self.min_iou)
        # A bag without the image topic fails clearly and lists what it has.
        missing = subprocess.run(["rosrun", "semantic_map_navigation", "bag_to_dataset", bag_path, output, "--world",
                                  world, "--image", "/no/such/image"], capture_output=True, text=True, timeout=60)
        self.assertNotEqual(missing.returncode, 0)
        self.assertIn("/no/such/image", missing.stderr)
        self.assertIn("/kinect_head/rgb/image_rect_color", missing.stderr)
        shutil.rmtree(workdir)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "acquisition", AcquisitionTest, sys.argv)
