#!/usr/bin/env python3
"""rostest: fcn_object_segmentation takes what JSK's node takes. Images in any encoding cv_bridge
turns into bgr8 are labelled at their own size; with ~use_mask the pixels outside ~input/mask are
background; ~model_h5 names the model; the input is subscribed only while an output is, unless
~always_subscribe."""
import sys
import threading
import unittest

import numpy as np
import rosgraph
import rospy
import rostest
from cv_bridge import CvBridge
from sensor_msgs.msg import Image

BRIDGE = CvBridge()


def subscribers_of(topic):
    _, subscribers, _ = rosgraph.Master("/segmentation_inputs_test").getSystemState()
    return dict(subscribers).get(topic, [])


def wait_for(condition, timeout=20.0):
    deadline = rospy.get_time() + timeout
    while rospy.get_time() < deadline and not rospy.is_shutdown():
        if condition():
            return True
        rospy.sleep(0.1)
    return condition()


class SegmentationInputsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("segmentation_inputs_test")
        cls.lock = threading.Lock()

    def collect(self, topic):
        got = []
        subscriber = rospy.Subscriber(topic, Image, lambda msg: got.append(msg))
        return got, subscriber

    def image(self, encoding, width=96, height=72):
        rng = np.random.default_rng(0)
        channels = {"mono8": 1, "mono16": 1, "bgr8": 3, "rgb8": 3, "bgra8": 4, "rgba8": 4}[encoding]
        dtype = np.uint16 if encoding == "mono16" else np.uint8
        array = rng.integers(0, 255, (height, width, channels)).astype(dtype)
        msg = BRIDGE.cv2_to_imgmsg(array[..., 0] if channels == 1 else array, encoding)
        msg.header.frame_id = "camera"
        return msg

    def test_1_the_input_is_subscribed_only_while_an_output_is(self):
        self.assertTrue(wait_for(lambda: "/seg_always" in subscribers_of("/test_inputs/always")),
                        "~always_subscribe: the input is subscribed with no output subscriber")
        self.assertFalse(wait_for(lambda: "/seg_lazy" in subscribers_of("/test_inputs/image"), 2.0))
        got, subscriber = self.collect("/seg_lazy/output")
        self.assertTrue(wait_for(lambda: "/seg_lazy" in subscribers_of("/test_inputs/image")))
        subscriber.unregister()
        self.assertTrue(wait_for(lambda: "/seg_lazy" not in subscribers_of("/test_inputs/image")))

    def test_2_any_colour_encoding_is_labelled_at_its_size(self):
        publisher = rospy.Publisher("/test_inputs/image", Image, queue_size=1)
        got, subscriber = self.collect("/seg_lazy/output")
        self.assertTrue(wait_for(lambda: publisher.get_num_connections() > 0))
        for encoding in ("mono8", "bgra8", "rgba8", "rgb8", "mono16"):
            got.clear()
            msg = self.image(encoding)
            self.assertTrue(wait_for(lambda: (publisher.publish(msg), got)[1], 20.0), encoding)
            self.assertEqual((got[-1].width, got[-1].height, got[-1].encoding), (96, 72, "32SC1"), encoding)
        subscriber.unregister()

    def test_3_pixels_outside_the_mask_are_background(self):
        images = rospy.Publisher("/test_inputs/masked_image", Image, queue_size=1)
        masks = rospy.Publisher("/test_inputs/mask", Image, queue_size=1)
        got, subscriber = self.collect("/seg_masked/output")
        probas, proba_subscriber = self.collect("/seg_masked/output/proba_image")
        self.assertTrue(wait_for(lambda: images.get_num_connections() and masks.get_num_connections()))
        mask = np.zeros((72, 96), np.uint8)
        mask[10:40, 20:70] = 255

        def send():
            image = self.image("bgr8")
            image.header.stamp = rospy.Time.now()
            mask_msg = BRIDGE.cv2_to_imgmsg(mask, "mono8")
            mask_msg.header = image.header
            images.publish(image)
            masks.publish(mask_msg)
            return got and probas
        self.assertTrue(wait_for(send, 30.0))
        labels = BRIDGE.imgmsg_to_cv2(got[-1])
        self.assertTrue(np.all(labels[mask == 0] == 0))
        proba = BRIDGE.imgmsg_to_cv2(probas[-1])
        self.assertEqual(probas[-1].encoding, "32FC5")
        self.assertTrue(np.allclose(proba[mask == 0, 0], 1.0))
        subscriber.unregister()
        proba_subscriber.unregister()


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "segmentation_inputs", SegmentationInputsTest, sys.argv)
