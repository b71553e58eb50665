"""Per-class logit offsets: fitted on self-labelled frames, stored in the checkpoint, checked at
load and added to the logits by inference (calibrate_fcn)."""
import os
import re
import subprocess
import sys

import numpy as np
import pytest
import torch

from semantic_map_navigation.dataset.writer import DatasetWriter
from semantic_map_navigation.segmentation.calibration import (fit_class_offsets, histograms_over_grid, predictions_with,
                                                              sampled_log_probabilities)
from semantic_map_navigation.segmentation.checkpoint import (CheckpointError, load_checkpoint, save_calibrated,
                                                             save_checkpoint)
from semantic_map_navigation.segmentation.data import IGNORE, load_frames
from semantic_map_navigation.segmentation.inference import Segmenter
from semantic_map_navigation.segmentation.metrics import confusion_histogram, label_accuracy_score
from semantic_map_navigation.segmentation.models import make_model

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLASSES = ["background", "square", "bar"]


def over_predicting_scores(count=20000, shift=1.5, seed=0):
    """(log-probability-like scores, labels) of three classes where class 1's score is raised by
    `shift` on every pixel, as class-balanced training raises a rare class's posterior."""
    rng = np.random.default_rng(seed)
    labels = rng.choice(3, count, p=[0.8, 0.1, 0.1])
    scores = rng.normal(0.0, 1.0, (count, 3)).astype(np.float32)
    scores[np.arange(count), labels] += 2.0
    scores[:, 1] += shift
    return scores, labels


def test_the_offsets_undo_a_class_that_is_over_predicted():
    scores, labels = over_predicting_scores()
    calibration = fit_class_offsets(scores, labels)
    assert calibration.offsets[0] == 0.0
    assert calibration.offsets[1] < -0.75  # the mean-IU optimum need not be exactly -shift
    assert calibration.mean_iu_after > calibration.mean_iu_before + 0.05
    assert calibration.class_iu_after[1] > calibration.class_iu_before[1]
    unshifted = scores.copy()
    unshifted[:, 1] -= 1.5
    as_drawn = label_accuracy_score(confusion_histogram(labels, unshifted.argmax(1), 3))[2]
    assert calibration.mean_iu_after >= as_drawn - 0.005


def test_the_histograms_over_the_grid_are_those_of_each_offset_tried_alone():
    scores, labels = over_predicting_scores(3000)
    offsets = np.array([0.0, 0.3, -0.2], np.float32)
    grid = np.linspace(-2.0, 2.0, 9, dtype=np.float32)
    for c in range(3):
        at_once = histograms_over_grid(scores, labels, offsets, c, grid)
        for i, value in enumerate(grid):
            trial = offsets.copy()
            trial[c] = value
            np.testing.assert_array_equal(at_once[i], confusion_histogram(labels, predictions_with(scores, trial), 3))


def test_no_pixels_or_labels_beyond_the_classes_are_refused():
    with pytest.raises(ValueError, match="no labelled pixels"):
        fit_class_offsets(np.zeros((0, 3)), np.zeros(0, int))
    with pytest.raises(ValueError, match="beyond the 3 classes"):
        fit_class_offsets(np.zeros((2, 3)), np.array([0, 3]))


def biased_checkpoint(path, class_bias=3.0):
    """An untrained compact model whose classifier favours class 1 by `class_bias` on every pixel."""
    torch.manual_seed(0)
    model = make_model("compact", len(CLASSES))
    with torch.no_grad():
        model.classifier.bias[1] += class_bias
    save_checkpoint(path, model, "compact", CLASSES, {})
    return path


def test_a_calibrated_checkpoint_round_trips_and_its_offsets_change_the_labels(tmp_path):
    path = biased_checkpoint(str(tmp_path / "raw.pt"))
    _, state = load_checkpoint(path)
    image = np.random.default_rng(1).integers(0, 255, (24, 32, 3), dtype=np.uint8)
    assert (Segmenter.from_checkpoint(path).predict(image) == 1).all()
    calibrated = str(tmp_path / "calibrated.pt")
    save_calibrated(calibrated, state, [0.0, -50.0, 50.0], {"datasets": ["a"]})
    segmenter = Segmenter.from_checkpoint(calibrated)
    assert segmenter.logit_offsets == [0.0, -50.0, 50.0]
    assert load_checkpoint(calibrated)[1]["calibration"] == {"datasets": ["a"]}
    assert (segmenter.predict(image) == 2).all()
    frames = [("f", image, np.zeros((24, 32), np.uint8))]
    log_probabilities, _ = sampled_log_probabilities(segmenter, frames, stride=1)
    assert (log_probabilities.argmax(1) == 1).all()  # fitted on the network as trained
    assert segmenter.logit_offsets == [0.0, -50.0, 50.0]
    with pytest.raises(CheckpointError, match="only .* checkpoints carry class offsets, not a torchfcn one"):
        save_calibrated(str(tmp_path / "torchfcn.pt"), dict(state, format="torchfcn"), [0.0, 0.0, 0.0], {})
    assert not (tmp_path / "torchfcn.pt").exists()


@pytest.mark.parametrize("offsets", [[0.0, 1.0], [0.0, float("nan"), 1.0], ["a", "b", "c"], 3.0])
def test_offsets_that_are_not_one_finite_number_per_class_are_refused_at_load(tmp_path, offsets):
    path = biased_checkpoint(str(tmp_path / "raw.pt"))
    state = torch.load(path, weights_only=False)
    state["logit_offsets"] = offsets
    torch.save(state, path)
    with pytest.raises(CheckpointError, match=re.escape(path) + ": logit_offsets must be 3 finite numbers"):
        load_checkpoint(path)


def square_dataset(directory, count=4):
    writer = DatasetWriter(str(directory), CLASSES)
    rng = np.random.default_rng(2)
    for i in range(count):
        labels = np.zeros((24, 32), np.uint8)
        labels[4:12, 4 + i:14 + i] = 1
        labels[:, 25:28] = 2
        labels[0, :] = IGNORE
        writer.write(i + 1, rng.integers(0, 255, (24, 32, 3), dtype=np.uint8), labels,
                     np.ones((24, 32), np.float32), {})
    return str(directory)


def pooled_mean_iu(segmenter, frames):
    histogram = sum(confusion_histogram(np.where(labels == IGNORE, -1, labels),
                                        segmenter.predict_network_image(image), len(CLASSES))
                    for _, image, labels in frames)
    return label_accuracy_score(histogram)[2]


def test_calibrate_fcn_writes_a_checkpoint_that_labels_its_frames_better(tmp_path):
    raw = biased_checkpoint(str(tmp_path / "raw.pt"))
    dataset = square_dataset(tmp_path / "ds")
    output = tmp_path / "calibrated.pt"
    result = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "calibrate_fcn"), raw, dataset,
                             "-o", str(output), "--stride", "1"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-1500:]
    before, after = (float(m) for m in re.findall(r"mean_iu (\d\.\d+)", result.stdout))
    frames, _ = load_frames([dataset])
    assert pooled_mean_iu(Segmenter.from_checkpoint(raw), frames) == pytest.approx(before, abs=1e-4)
    calibrated = Segmenter.from_checkpoint(str(output))
    assert pooled_mean_iu(calibrated, frames) == pytest.approx(after, abs=1e-4)
    assert after > before
    assert calibrated.logit_offsets[1] < -1.0
    assert load_checkpoint(str(output))[1]["calibration"]["frames"] == 4


def test_calibrate_fcn_refuses_a_missing_dataset_and_writes_nothing(tmp_path):
    raw = biased_checkpoint(str(tmp_path / "raw.pt"))
    output = tmp_path / "calibrated.pt"
    result = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "calibrate_fcn"), raw,
                             str(tmp_path / "nowhere"), "-o", str(output)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 1
    assert result.stderr.startswith("calibrate_fcn: ") and "nowhere" in result.stderr
    assert "Traceback" not in result.stderr
    assert not output.exists()
