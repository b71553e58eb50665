import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from semantic_map_navigation.dataset.writer import DatasetError, DatasetWriter
from semantic_map_navigation.segmentation.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from semantic_map_navigation.segmentation.data import load_frames, split
from semantic_map_navigation.segmentation.inference import Segmenter
from semantic_map_navigation.segmentation.metrics import confusion_histogram, label_accuracy_score
from semantic_map_navigation.segmentation.models import MODELS, make_model
from semantic_map_navigation.segmentation.train import Trainer, TrainOptions, clip_gradients

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_metrics_by_hand():
    truth = np.array([0, 0, 1, 1, 2, 2, 2, -1])
    prediction = np.array([0, 1, 1, 1, 2, 0, 2, 2])
    histogram = confusion_histogram(truth, prediction, 3)
    np.testing.assert_array_equal(histogram, [[1, 1, 0], [0, 2, 0], [1, 0, 2]])
    acc, acc_cls, mean_iu, fwavacc = label_accuracy_score(histogram)
    assert acc == pytest.approx(5 / 7)
    assert acc_cls == pytest.approx(np.mean([1 / 2, 1.0, 2 / 3]))
    iu = [1 / (2 + 2 - 1), 2 / (2 + 3 - 2), 2 / (3 + 2 - 2)]
    assert mean_iu == pytest.approx(np.mean(iu))
    assert fwavacc == pytest.approx(np.dot([2 / 7, 2 / 7, 3 / 7], iu))
    perfect = label_accuracy_score(confusion_histogram(truth, np.where(truth < 0, 0, truth), 3))
    assert perfect == pytest.approx((1.0, 1.0, 1.0, 1.0))


@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_model_keeps_odd_input_sizes(name):
    model = make_model(name, 5).eval()
    with torch.no_grad():
        for height, width in ((37, 53), (65, 31)):
            assert model(torch.zeros(1, 3, height, width)).shape == (1, 5, height, width)


def synthetic_frames(count=6, size=48, seed=0):
    """Images with a red square (class 1) and a blue bar (class 2) on grey, at random places."""
    rng = np.random.default_rng(seed)
    frames = []
    for i in range(count):
        bgr = np.full((size, size, 3), 120, np.uint8) + rng.integers(0, 10, (size, size, 3), dtype=np.uint8)
        labels = np.zeros((size, size), np.uint8)
        r, c = rng.integers(4, size - 20, 2)
        bgr[r:r + 14, c:c + 14] = (30, 30, 220)
        labels[r:r + 14, c:c + 14] = 1
        col = rng.integers(0, size - 6)
        bgr[:, col:col + 5] = (220, 40, 40)
        labels[:, col:col + 5] = 2
        labels[0, :] = 255  # an ignored row
        frames.append((f"f{i}", bgr, labels))
    return frames


def test_compact_model_overfits_a_tiny_dataset(tmp_path):
    frames = synthetic_frames()
    options = TrainOptions(model="compact", iterations=150, interval=150, batch_size=6, lr=3e-3, jitter=0.0, flip=False)
    trainer = Trainer(options, frames, frames, ["background", "square", "bar"], str(tmp_path), progress=False)
    best = trainer.run()
    assert best > 0.9
    assert os.path.exists(tmp_path / "best.pt") and os.path.exists(tmp_path / "learning_curve.png")
    assert "val" in (tmp_path / "log.csv").read_text()


def test_a_weight_average_is_what_best_pt_keeps_and_resume_goes_on_with_it(tmp_path):
    frames, classes = synthetic_frames(), ["background", "square", "bar"]
    options = TrainOptions(model="compact", iterations=40, interval=40, batch_size=6, lr=3e-3, average_decay=0.9)
    trainer = Trainer(options, frames, frames, classes, str(tmp_path), progress=False)
    trainer.run()
    best = load_checkpoint(str(tmp_path / "best.pt"))[1]["state_dict"]
    averaged, last = trainer.average.module.state_dict(), trainer.model.state_dict()
    for name in ("stem.0.0.weight", "stem.0.1.running_mean"):
        torch.testing.assert_close(best[name], averaged[name])
        assert not torch.allclose(best[name], last[name])
    resumed = Trainer(TrainOptions(**{**options.__dict__, "iterations": 60}), frames, frames, classes, str(tmp_path),
                      resume=True, progress=False)
    assert int(resumed.average.n_averaged) == 40
    torch.testing.assert_close(resumed.average.module.state_dict()["stem.0.0.weight"], averaged["stem.0.0.weight"])
    resumed.run()
    assert int(resumed.average.n_averaged) == 60


def test_resuming_with_a_weight_average_refuses_a_run_written_without_one(tmp_path):
    frames, classes = synthetic_frames(), ["background", "square", "bar"]
    Trainer(TrainOptions(model="compact", iterations=5, interval=5, batch_size=2), frames, frames, classes, str(tmp_path),
            progress=False).run()
    with pytest.raises(CheckpointError, match="last.pt: written without a weight average"):
        Trainer(TrainOptions(model="compact", iterations=10, interval=5, batch_size=2, average_decay=0.9), frames, frames,
                classes, str(tmp_path), resume=True, progress=False)


def test_clipping_holds_the_gradient_norm_at_five():
    model = make_model("compact", 3)
    loss = model(torch.randn(2, 3, 32, 32)).pow(2).sum() * 1e4
    loss.backward()
    before = clip_gradients(model, 5.0)
    after = torch.norm(torch.stack([p.grad.norm() for p in model.parameters() if p.grad is not None]))
    assert before > 5.0
    assert float(after) == pytest.approx(5.0, rel=1e-4)


def test_checkpoint_round_trip_and_bad_files(tmp_path):
    model = make_model("compact", 3).eval()
    path = str(tmp_path / "m.pt")
    save_checkpoint(path, model, "compact", ["background", "a", "b"], {"lr": 1e-3})
    loaded, state = load_checkpoint(path)
    x = torch.randn(1, 3, 40, 40)
    with torch.no_grad():
        torch.testing.assert_close(loaded(x), model(x))
    assert state["class_names"] == ["background", "a", "b"] and state["training"]["lr"] == 1e-3
    with pytest.raises(CheckpointError, match="not b, a"):
        Segmenter.from_checkpoint(path, target_names=["not b, a"])
    with pytest.raises(CheckpointError, match="no such checkpoint"):
        load_checkpoint(str(tmp_path / "missing.pt"))
    (tmp_path / "corrupt.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="not a readable checkpoint"):
        load_checkpoint(str(tmp_path / "corrupt.pt"))
    labels = Segmenter.from_checkpoint(path).predict(np.zeros((30, 41, 3), np.uint8))
    assert labels.shape == (30, 41) and labels.dtype == np.int32


def write_dataset(directory, frames):
    writer = DatasetWriter(str(directory), ["background", "square", "bar"])
    for i, (_, bgr, labels) in enumerate(frames):
        writer.write(i + 1, bgr, labels, np.ones(labels.shape, np.float32), {})


def test_dataset_loading_split_and_errors(tmp_path):
    write_dataset(tmp_path / "ds", synthetic_frames(10))
    frames, classes = load_frames([str(tmp_path / "ds")])
    train, val = split(frames)
    assert len(train) == 8 and len(val) == 2 and classes == ["background", "square", "bar"]
    assert split(frames)[1][0][0] == val[0][0]  # fixed seed
    (tmp_path / "empty").mkdir()
    with pytest.raises(DatasetError, match="not a dataset"):
        load_frames([str(tmp_path / "empty")])
    os.remove(tmp_path / "ds" / "3" / "label.png")
    with pytest.raises(DatasetError, match="missing label.png"):
        load_frames([str(tmp_path / "ds")])


def test_two_process_gloo_training(tmp_path):
    write_dataset(tmp_path / "ds", synthetic_frames(10))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    run = subprocess.run([sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node", "2",
                          os.path.join(ROOT, "scripts", "train_fcn"), str(tmp_path / "ds"), "-o", str(tmp_path / "out"),
                          "--iterations", "6", "--interval", "3", "--batch-size", "2"],
                         capture_output=True, text=True, timeout=240, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "2 process(es)" in run.stdout
    rows = (tmp_path / "out" / "log.csv").read_text().splitlines()
    assert len([r for r in rows if ",val," in r]) == 2
    _, state = load_checkpoint(str(tmp_path / "out" / "last.pt"))
    assert state["iteration"] == 6
