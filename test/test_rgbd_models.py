"""RGB-D segmentation models: depth and height above the floor as input channels, the input kind
stored in the checkpoint and checked at load, and the data path that feeds them."""
import numpy as np
import pytest
import torch

from semantic_map_navigation.closed_loop import RoundOptions, acquire_from_map
from semantic_map_navigation.dataset.sim_acquisition import AcquisitionOptions
from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.segmentation.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from semantic_map_navigation.segmentation.data import IGNORE, Augmenter, load_frames
from semantic_map_navigation.segmentation.inference import Segmenter
from semantic_map_navigation.segmentation.inputs import heights_above_floor, network_image
from semantic_map_navigation.segmentation.models import make_model
from semantic_map_navigation.segmentation.train import Trainer, TrainOptions

CLASSES = ["background", "refrigerator", "table", "drawer", "door"]


def rgbd_checkpoint(path, input_kind="rgbd", in_channels=5):
    model = make_model("compact", len(CLASSES), in_channels=in_channels)
    save_checkpoint(path, model, "compact", CLASSES, {}, model_kwargs={"in_channels": in_channels}, input_kind=input_kind)
    return path


def test_the_input_kind_is_stored_and_checked_at_load(tmp_path, root):
    path = rgbd_checkpoint(str(tmp_path / "rgbd.pt"))
    _, state = load_checkpoint(path)
    assert state["input_kind"] == "rgbd"
    assert Segmenter.from_checkpoint(path).needs_depth
    with pytest.raises(CheckpointError, match="takes 'rgbd' input, not 'rgb'"):
        load_checkpoint(path, input_kind="rgb")
    shipped = f"{root}/models/compact_room73b2.pt"  # from before RGB-D models: colour only
    assert not Segmenter.from_checkpoint(shipped).needs_depth
    with pytest.raises(CheckpointError, match="takes 'rgb' input, not 'rgbd'"):
        load_checkpoint(shipped, input_kind="rgbd")
    lying = rgbd_checkpoint(str(tmp_path / "lying.pt"), input_kind="rgbd", in_channels=3)
    with pytest.raises(CheckpointError, match="input kind is 'rgbd' .5 channels. but its network takes 3"):
        load_checkpoint(lying)


def test_an_rgbd_model_refuses_a_colour_image_alone(tmp_path):
    segmenter = Segmenter.from_checkpoint(rgbd_checkpoint(str(tmp_path / "rgbd.pt")))
    bgr = np.zeros((24, 32, 3), np.uint8)
    with pytest.raises(ValueError, match="needs the registered depth"):
        segmenter.predict(bgr)
    depth = np.full((24, 32), 2.0, np.float32)
    depth[0, 0] = np.nan  # no reading: fed as 0, never NaN
    labels = segmenter.predict(bgr, depth=depth, heights=np.full((24, 32), 0.5, np.float32))
    assert labels.shape == (24, 32)
    assert np.isfinite(network_image(bgr, "rgbd", depth, depth)).all()


def test_heights_above_the_floor_of_a_level_camera():
    camera = load_profile("pr2").camera.scaled(64, 48)
    # Optical frame: z ahead, y down.  A camera 1.2 m up looking along the map's x axis.
    level = Pose.from_xyz_yaw(0.0, 0.0, 1.2, 0.0).compose(
        Pose([0, 0, 0], [-0.5, 0.5, -0.5, 0.5]))
    depth = np.full((48, 64), 3.0, np.float32)
    heights = heights_above_floor(depth, camera, level)
    centre_row = int(round(camera.cy))
    assert heights[centre_row].mean() == pytest.approx(1.2, abs=0.05)
    assert heights[0].mean() > 1.2 > heights[-1].mean(), "rows above the centre are higher"


def test_scale_augmentation_keeps_the_size_and_ignores_the_padding():
    image = np.full((40, 60, 5), 100.0, np.float32)
    labels = np.ones((40, 60), np.uint8)
    augment = Augmenter(flip=False, jitter=0.0, seed=0)
    small_image, small_labels = augment.rescale(image, labels, 0.5)
    assert small_image.shape == image.shape and small_labels.shape == labels.shape
    assert (small_labels == IGNORE).mean() == pytest.approx(0.75, abs=0.05)
    large_image, large_labels = augment.rescale(image, labels, 1.5)
    assert large_image.shape == image.shape and (large_labels == 1).all()


def test_an_rgbd_model_trains_on_acquired_frames_and_says_so(tmp_path, root):
    world = f"{root}/worlds/room73b2.yaml"
    frames_dir = str(tmp_path / "frames")
    acquire_from_map(world, world, "pr2", frames_dir, RoundOptions(acquisition=AcquisitionOptions(duration=30.0)))
    frames, classes = load_frames([frames_dir], max_size=96, input_kind="rgbd")
    assert frames[0][1].shape[2] == 5 and np.isfinite(frames[0][1]).all()
    heights = frames[0][1][..., 4]
    assert 0.0 <= np.median(heights[heights != 0]) < 2.5, "heights of a room's points"
    options = TrainOptions(model="compact", iterations=2, interval=2, batch_size=2, lr=1e-3, input_kind="rgbd",
                           scale=(0.8, 1.2))
    (tmp_path / "run").mkdir()
    Trainer(options, frames[:-2], frames[-2:], classes, str(tmp_path / "run"), progress=False).run()
    _, state = load_checkpoint(str(tmp_path / "run" / "best.pt"), input_kind="rgbd")
    assert state["normalisation"]["mean_depth_height"]
    with pytest.raises(CheckpointError, match="takes 'rgb' input, not 'rgbd'"):
        Trainer(TrainOptions(model="compact", input_kind="rgbd", fine_tune=f"{root}/models/compact_room73b2.pt"),
                frames[:-2], frames[-2:], classes, str(tmp_path / "run2"), progress=False)


def test_median_frequency_balancing_weights_the_small_classes_up():
    from semantic_map_navigation.segmentation.train import median_frequency_weights
    labels = np.zeros((10, 10), np.uint8)
    labels[:, 8:] = 1  # 20 px
    labels[0, :2] = 2  # 2 px
    labels[9, :] = IGNORE  # not counted
    frames = [("f", None, labels)]
    frequency = np.array([70, 18, 2]) / 90.0  # row 9 ignored: class 0 keeps 70 px, class 1 18
    expected = np.median(frequency) / frequency
    assert median_frequency_weights(frames, 3).numpy() == pytest.approx(expected, rel=1e-5)
    assert median_frequency_weights(frames, 3, power=0.5).numpy() == pytest.approx(np.sqrt(expected), rel=1e-5)


def test_sample_weights_decide_which_frames_a_batch_draws(tmp_path):
    frames = [(f"f{i}", np.full((16, 16, 3), 10 * i, np.uint8), np.zeros((16, 16), np.uint8)) for i in range(4)]
    trainer = Trainer(TrainOptions(model="compact", batch_size=64, lr=1e-3), frames, frames[:1], CLASSES,
                      str(tmp_path), progress=False, sample_weights=[0.0, 0.0, 0.0, 1.0])
    drawn = np.random.default_rng(0).choice(len(frames), 64, p=trainer.sample_p)
    assert set(drawn) == {3}
