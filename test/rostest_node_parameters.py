#!/usr/bin/env python3
"""rostest: a node given a bad ~parameter, or missing a required one, stops at once with exit status 1
and one fatal line naming the parameter (never a traceback, never a silent default)."""
import os
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

SCRIPTS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts")
WORLD = os.path.join(os.path.dirname(SCRIPTS), "worlds", "room73b2.yaml")


class NodeParametersTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("node_parameters_test")

    def start(self, node, name, *params):
        args = [sys.executable, os.path.join(SCRIPTS, node), f"__name:={name}"] + list(params)
        return subprocess.run(args, capture_output=True, text=True, timeout=90)

    def assert_stops(self, result, *words):
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 1, output[-2000:])
        self.assertNotIn("Traceback", output, output[-2000:])
        for word in words:
            self.assertIn(word, output)

    def test_sim_refuses_a_zero_width(self):
        self.assert_stops(self.start("sim_node", "sim_a", f"_world:={WORLD}", "_width:=0"),
                          "/sim_a/width", "positive integer")

    def test_sim_refuses_a_zero_camera_rate(self):
        self.assert_stops(self.start("sim_node", "sim_b", f"_world:={WORLD}", "_camera_rate:=0"),
                          "/sim_b/camera_rate", "positive number")

    def test_sim_refuses_a_nan_colour_noise(self):
        self.assert_stops(self.start("sim_node", "sim_c", f"_world:={WORLD}", "_color_noise:=.nan"),
                          "/sim_c/color_noise", "finite")

    def test_segmentation_names_its_missing_model_file(self):
        self.assert_stops(self.start("fcn_object_segmentation", "seg_a"), "/seg_a/model_file is not set")

    def test_localiser_refuses_a_zero_max_size(self):
        self.assert_stops(self.start("object_localiser", "loc_a", f"_world:={WORLD}", "_max_size:=0"),
                          "/loc_a/max_size", "positive integer")

    def test_segmentation_refuses_the_chainer_backend(self):
        model = os.path.join(os.path.dirname(SCRIPTS), "models", "compact_room73b2.pt")
        self.assert_stops(self.start("fcn_object_segmentation", "seg_b", f"_model_file:={model}", "_backend:=chainer"),
                          "/seg_b/backend", "'chainer' is not available")

    def rgbd_model(self, directory):
        sys.path.insert(0, os.path.join(os.path.dirname(SCRIPTS), "src"))
        from semantic_map_navigation.segmentation.checkpoint import save_checkpoint
        from semantic_map_navigation.segmentation.models import make_model
        path = os.path.join(directory, "rgbd.pt")
        classes = ["background", "refrigerator", "table", "drawer", "door"]
        save_checkpoint(path, make_model("compact", len(classes), in_channels=5), "compact", classes, {},
                        model_kwargs={"in_channels": 5}, input_kind="rgbd")
        return path

    def test_segmentation_refuses_an_rgbd_model_without_a_depth_topic(self):
        with tempfile.TemporaryDirectory() as directory:
            model = self.rgbd_model(directory)
            self.assert_stops(self.start("fcn_object_segmentation", "seg_c", f"_model_file:={model}"),
                              "an RGB-D model needs the registered depth", "/seg_c/input/depth")
            # Given the depth topic, the same model starts and keeps running.
            args = [sys.executable, os.path.join(SCRIPTS, "fcn_object_segmentation"), "__name:=seg_d",
                    f"_model_file:={model}", "~input/depth:=/camera/depth_registered/image_rect"]
            process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            try:
                with self.assertRaises(subprocess.TimeoutExpired):
                    process.wait(timeout=15)
            finally:
                process.terminate()
                output = process.communicate(timeout=30)[0]
            self.assertNotIn("Traceback", output)

    def test_localiser_refuses_unknown_box_labels_and_clustering(self):
        self.assert_stops(self.start("object_localiser", "loc_b", f"_world:={WORLD}", "_box_labels:=index"),
                          "/loc_b/box_labels", "expected one of class, jsk")
        self.assert_stops(self.start("object_localiser", "loc_c", f"_world:={WORLD}", "_clustering:=kmeans"),
                          "clustering must be one of grid, pcl, open3d")

    def test_collector_refuses_an_unknown_frame_filter_preset(self):
        with tempfile.TemporaryDirectory() as directory:
            result = self.start("dataset_collector", "col_a", f"_world:={WORLD}", f"_save_dir:={directory}/ds",
                                "_preset:=ros")
        self.assert_stops(result, "/col_a", "preset must be one of package, jsk")

    def test_collector_refuses_a_rule_that_is_no_rule(self):
        with tempfile.TemporaryDirectory() as directory:
            result = self.start("dataset_collector", "col_b", f"_world:={WORLD}", f"_save_dir:={directory}/ds",
                                "_preset:=jsk", "_rule:=xor")
        self.assert_stops(result, "/col_b", "rule must be 'or' or 'and'")

    def test_collector_refuses_pose_correction_without_a_world(self):
        with tempfile.TemporaryDirectory() as directory:
            result = self.start("dataset_collector", "col_c", "_class_names:=[background, thing]",
                                f"_save_dir:={directory}/ds", "_correct_pose:=true")
        self.assert_stops(result, "/col_c", "~correct_pose needs ~world")

    def test_collector_refuses_pose_correction_for_an_unknown_robot(self):
        with tempfile.TemporaryDirectory() as directory:
            result = self.start("dataset_collector", "col_d", f"_world:={WORLD}", f"_save_dir:={directory}/ds",
                                "_correct_pose:=true", "_robot:=no_such_robot")
        self.assert_stops(result, "/col_d/robot", "no_such_robot: no such robot profile")


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "node_parameters", NodeParametersTest, sys.argv)
