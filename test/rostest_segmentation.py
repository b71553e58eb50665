#!/usr/bin/env python3
"""rostest: the segmentation node labels sim images: 32SC1 of the input's size and header, a
32FC<n> probability image, and labels that mostly agree with the sim's ground truth."""
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import Image

from semantic_map_navigation.ros import messages
from semantic_map_navigation.segmentation.metrics import confusion_histogram, label_accuracy_score


class SegmentationTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("segmentation_test")
        cls.lock = threading.Lock()
        cls.inputs, cls.outputs, cls.probas, cls.truth = {}, [], [], {}
        rospy.Subscriber("/kinect_head/rgb/image_rect_color", Image, cls.keep(cls.inputs))
        rospy.Subscriber("/sim/ground_truth/label", Image, cls.keep(cls.truth))
        rospy.Subscriber("/fcn_object_segmentation/output", Image, cls.append(cls.outputs))
        rospy.Subscriber("/fcn_object_segmentation/output/proba_image", Image, cls.append(cls.probas))
        deadline = rospy.get_time() + 15.0
        while rospy.get_time() < deadline and len(cls.outputs) < 5 and not rospy.is_shutdown():
            rospy.sleep(0.2)

    @classmethod
    def keep(cls, store):
        def callback(msg):
            with cls.lock:
                store[msg.header.stamp] = msg
        return callback

    @classmethod
    def append(cls, store):
        def callback(msg):
            with cls.lock:
                store.append(msg)
        return callback

    def test_labels_have_the_input_size_encoding_and_header(self):
        self.assertGreaterEqual(len(self.outputs), 5)
        matched = 0
        for out in self.outputs:
            self.assertEqual(out.encoding, "32SC1")
            source = self.inputs.get(out.header.stamp)
            if source is None:
                continue
            matched += 1
            self.assertEqual((out.width, out.height), (source.width, source.height))
            self.assertEqual(out.header.frame_id, source.header.frame_id)
        self.assertGreater(matched, 0, "no output carries an input's stamp")
        self.assertTrue(self.probas)
        self.assertEqual(self.probas[-1].encoding, "32FC5")

    def test_labels_agree_with_ground_truth(self):
        histogram = np.zeros((5, 5), dtype=np.int64)
        for out in self.outputs:
            truth = self.truth.get(out.header.stamp)
            if truth is not None:
                histogram += confusion_histogram(messages.image_from_msg(truth), messages.image_from_msg(out), 5)
        self.assertGreater(histogram.sum(), 0)
        acc, _, mean_iu, _ = label_accuracy_score(histogram)
        self.assertGreater(acc, 0.8)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "segmentation", SegmentationTest, sys.argv)
