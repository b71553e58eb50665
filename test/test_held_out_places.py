"""Held-out places: a round's frames grouped by where they were taken, every n-th place held out,
and the fine-tune judged on those frames' labels against the model before."""
import numpy as np
import pytest
import yaml

from semantic_map_navigation.dataset.writer import DatasetError
from semantic_map_navigation.segmentation.held_out_places import (PlaceCheck, camera_positions, frame_places,
                                                                  held_out_mask, held_out_mean_iu)


def test_frames_within_the_radius_of_a_place_belong_to_it():
    positions = [(0.0, 0.0), (0.05, 0.02), (1.0, 0.0), (1.02, 0.01), (0.0, 0.1), (2.0, 0.0), (1.4, 0.0)]
    assert frame_places(positions, 0.6).tolist() == [0, 0, 1, 1, 0, 2, 1]
    assert frame_places(positions, 0.01).tolist() == [0, 1, 2, 3, 4, 5, 6]


def test_every_nth_place_from_the_second_is_held_out():
    places = np.array([0, 0, 1, 1, 2, 3, 4, 4, 5])
    assert held_out_mask(places, 3).tolist() == [False, False, True, True, False, False, True, True, False]
    assert held_out_mask(places, 2).tolist() == [False, False, True, True, False, True, False, False, True]


def test_nothing_is_held_out_from_one_place_or_when_off():
    assert not held_out_mask(np.zeros(5, dtype=int), 3).any(), "one place leaves nothing to train on"
    assert not held_out_mask(np.array([0, 1, 2]), 0).any()
    assert held_out_mask(np.array([], dtype=int), 3).shape == (0,)


def test_the_fine_tune_is_kept_only_when_it_gains_on_the_held_out_places():
    assert PlaceCheck(5, 40, 0.70, 0.71).passed
    assert not PlaceCheck(5, 40, 0.70, 0.70).passed, "no gain keeps the model before"
    assert not PlaceCheck(5, 40, 0.70, 0.61).passed
    assert "keeps the model it started from" in PlaceCheck(5, 40, 0.70, 0.61).line()


def test_a_tolerance_keeps_a_fine_tune_that_loses_less_than_it_on_the_held_out_places():
    assert PlaceCheck(4, 16, 0.890, 0.882, tolerance=0.03).passed, "a loss of 0.008 within 0.03"
    assert not PlaceCheck(4, 16, 0.791, 0.718, tolerance=0.03).passed, "a loss of 0.073 is not"
    assert "a loss of up to 0.030 allowed" in PlaceCheck(4, 16, 0.890, 0.882, tolerance=0.03).line()
    assert not PlaceCheck(3, 1, float("nan"), float("nan"), tolerance=0.03).passed, "nothing graded keeps the model"


class Echo:
    """A segmenter that predicts a fixed label image, or the frame's own labels."""

    def __init__(self, prediction=None):
        self.prediction = prediction

    def predict_network_image(self, image):
        return image if self.prediction is None else self.prediction


def test_held_out_mean_iu_grades_predictions_against_the_labels_ignoring_unlabelled_pixels():
    labels = np.array([[0, 0, 1, 1], [0, 0, 1, 255]], dtype=np.uint8)
    frames = [("a/1", labels.astype(np.int64), labels)]
    assert held_out_mean_iu(Echo(), [("a/1", np.where(labels == 255, 0, labels), labels)], 2) == pytest.approx(1.0)
    all_background = np.zeros_like(labels, dtype=np.int64)
    # background: 4 right of 7 predicted (IoU 4/7); the class: none of 3 (IoU 0); the 255 pixel counts for nothing
    assert held_out_mean_iu(Echo(all_background), frames, 2) == pytest.approx((4 / 7 + 0.0) / 2)


def test_a_class_the_labels_do_not_show_is_not_judged_but_its_pixels_count_against_the_truth():
    # vetting ignored class 2 (IGNORE where the map or the model before had it): the labels show 0 and 1
    labels = np.array([[0, 0, 0, 1], [0, 0, 1, 255]], dtype=np.uint8)
    frames = [("a/1", None, labels)]
    calls_two = np.array([[0, 0, 2, 1], [0, 0, 1, 2]], dtype=np.int64)
    # class 2 is not judged (fcn's score would count its IU as 0, a third of the mean);
    # its pixel on the background is one background pixel missed: 4 of 5; the class: 2 of 2
    assert held_out_mean_iu(Echo(calls_two), frames, 3) == pytest.approx((4 / 5 + 1.0) / 2)
    assert held_out_mean_iu(Echo(np.where(labels == 255, 0, labels).astype(np.int64)), frames, 3) == pytest.approx(1.0)


def test_held_out_frames_with_nothing_labelled_judge_nothing_and_keep_the_model():
    ignored = np.full((2, 3), 255, dtype=np.uint8)
    score = held_out_mean_iu(Echo(np.zeros((2, 3), dtype=np.int64)), [("a/1", None, ignored)], 3)
    assert np.isnan(score)
    assert not PlaceCheck(3, 1, score, score).passed
    assert not PlaceCheck(3, 1, 0.5, score).passed


def test_a_frame_without_a_camera_pose_is_named(tmp_path):
    good, bad = tmp_path / "101", tmp_path / "102"
    good.mkdir(), bad.mkdir()
    (good / "info.yaml").write_text(yaml.safe_dump({"camera_pose": {"position": [1.0, 2.0, 1.3], "orientation": [0.0, 0.0, 0.0, 1.0]}}))
    (bad / "info.yaml").write_text(yaml.safe_dump({"stamp": 1.0}))
    assert camera_positions(str(tmp_path), ["101"]).tolist() == [[1.0, 2.0]]
    with pytest.raises(DatasetError, match=r"102: holding out places needs camera_pose in info.yaml"):
        camera_positions(str(tmp_path), ["101", "102"])
