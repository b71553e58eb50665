"""Label vetting: a class whose map labels the current model does not see is doubted, and its
labels and the pixels the model calls by it or gives it some probability are ignored."""
import numpy as np
import pytest

from semantic_map_navigation.dataset.labeller import IGNORE
from semantic_map_navigation.segmentation.label_vetting import (doubted_classes, doubted_pixels, label_recall,
                                                                map_agreement, without_classes)


def test_recall_is_the_share_of_each_classs_labelled_pixels_the_model_calls_by_it():
    labels = np.array([[0, 0, 1, 1], [2, 2, 2, 2], [IGNORE, IGNORE, 0, 0]], dtype=np.uint8)
    predicted = np.array([[0, 1, 1, 0], [2, 0, 0, 0], [2, 2, 0, 0]], dtype=np.int32)
    recall = label_recall([(labels, predicted), (labels, predicted)], 4)
    assert recall[0] == pytest.approx(3 / 4)  # the ignored pixels count for nothing
    assert recall[1] == pytest.approx(1 / 2)
    assert recall[2] == pytest.approx(1 / 4)
    assert np.isnan(recall[3]), "a class nobody labelled has no recall"


def test_only_labelled_object_classes_under_the_share_are_doubted():
    assert doubted_classes(np.array([0.01, 0.9, 0.05, np.nan, 0.1]), 0.1) == [2]
    assert doubted_classes(np.array([0.01, 0.9, 0.05]), 0.0) == [], "a share of 0 doubts nothing"


def softmax_calling(called, share_of, share, class_count):
    """(H, W, classes) probabilities that call `called` (H, W) and give class `share_of` `share`
    wherever it is not called (the rest shared by the called class)."""
    probabilities = np.zeros(called.shape + (class_count,), dtype=np.float32)
    probabilities[..., share_of] = np.where(called == share_of, 1.0, share)
    rows, columns = np.indices(called.shape)
    probabilities[rows, columns, called] += np.where(called == share_of, 0.0, 1.0 - share)
    return probabilities


def test_a_doubted_class_is_ignored_where_labelled_and_where_the_model_calls_it():
    labels = np.array([[0, 1, 1], [2, 2, 0]], dtype=np.uint8)
    predicted = np.array([[1, 0, 1], [2, 0, 0]], dtype=np.int32)
    probabilities = softmax_calling(predicted, 1, 0.0, 3)
    kept = without_classes(labels, probabilities, [1], min_probability=2.0)
    assert kept.tolist() == [[IGNORE, IGNORE, IGNORE], [2, 2, 0]]
    assert labels.tolist() == [[0, 1, 1], [2, 2, 0]], "the labels given are left as they were"
    assert without_classes(labels, probabilities, [], min_probability=0.05).tolist() == labels.tolist()


def test_a_doubted_class_is_ignored_too_where_the_model_gives_it_some_probability():
    labels = np.array([[0, 0, 0], [2, 2, 0]], dtype=np.uint8)
    predicted = np.array([[1, 0, 0], [2, 2, 0]], dtype=np.int32)
    probabilities = softmax_calling(predicted, 1, 0.1, 3)  # the rest of the image gives the class 0.1
    probabilities[0, 2] = [0.98, 0.01, 0.01]  # one background pixel gives it less
    assert doubted_pixels(probabilities, [1], 0.05).tolist() == [[True, True, False], [True, True, True]]
    kept = without_classes(labels, probabilities, [1], min_probability=0.05)
    assert kept.tolist() == [[IGNORE, IGNORE, 0], [IGNORE, IGNORE, IGNORE]]
    assert without_classes(labels, probabilities, [1], min_probability=0.2).tolist() == [[IGNORE, 0, 0], [2, 2, 0]], \
        "under the threshold only where the model calls it"


def test_the_agreement_is_the_mean_iu_over_the_classes_the_labels_show():
    labels = np.array([[0, 0, 1, 1], [0, 0, 1, IGNORE]], dtype=np.uint8)
    predicted = np.array([[0, 2, 1, 1], [0, 0, 0, 2]], dtype=np.int32)
    # background: 3 right of 4 labelled, 1 more predicted -> 3/5; class 1: 2 right of 3, none more -> 2/3;
    # class 2, predicted but never labelled, is not judged, and the ignored pixel counts for nothing
    assert map_agreement([(labels, predicted)], 3) == pytest.approx((3 / 5 + 2 / 3) / 2)
    assert map_agreement([(labels, labels.astype(np.int32))], 3) == pytest.approx(1.0)
    assert np.isnan(map_agreement([(np.full((2, 2), IGNORE, np.uint8), np.zeros((2, 2), np.int32))], 3))


def test_labels_and_prediction_of_other_sizes_are_refused():
    with pytest.raises(ValueError, match="differ in size"):
        label_recall([(np.zeros((2, 3), np.uint8), np.zeros((3, 2), np.int32))], 2)
    with pytest.raises(ValueError, match="differ in size"):
        map_agreement([(np.zeros((2, 3), np.uint8), np.zeros((3, 2), np.int32))], 2)
