import os

import numpy as np
import pytest

from semantic_map_navigation.dataset.boxes import LabelBox, world_label_boxes
from semantic_map_navigation.dataset.frame_filter import (DUPLICATE, KEEP, MOVING, FilterOptions, FrameFilter,
                                                           camera_moving)
from semantic_map_navigation.dataset.labeller import (IGNORE, LabellerOptions, box_projection_labels, fill_holes,
                                                      label_frame, point_labels, project_labels)
from semantic_map_navigation.dataset.quality import grade
from semantic_map_navigation.dataset.voc import export_voc, split_frames
from semantic_map_navigation.dataset.writer import DatasetError, DatasetWriter, read_dataset
from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.robot_profile import CameraModel, load_profile
from semantic_map_navigation.sim.render import Renderer

from semantic_map_navigation.camera_geometry import depth_to_points

CAMERA = CameraModel(8, 6, 10.0, 10.0, 3.5, 2.5, 0.1, 10.0)


def test_points_in_rotated_box_by_hand():
    # A 2 x 1 x 1 box at (1, 1, 0.5) turned 90 deg: in the map it spans x 0.5..1.5, y 0..2.
    box = LabelBox(Pose.from_xyz_yaw(1.0, 1.0, 0.5, np.pi / 2), np.array([2.0, 1.0, 1.0]), 3)
    points = np.array([[1.0, 1.9, 0.5], [1.4, 1.0, 0.9], [1.6, 1.0, 0.5], [1.0, 2.1, 0.5], [1.0, 1.0, 1.1]])
    np.testing.assert_array_equal(box.contains(points), [True, True, False, False, False])
    labels = point_labels(points, [box], LabellerOptions(floor_height=0.0))
    np.testing.assert_array_equal(labels, [3, 3, 0, 0, 0])


def test_overlapping_boxes_of_two_classes_are_ignored_nan_points_too():
    a = LabelBox(Pose([0.0, 0.0, 0.5]), np.ones(3), 1)
    b = LabelBox(Pose([0.8, 0.0, 0.5]), np.ones(3), 2)
    points = np.array([[-0.2, 0, 0.5], [0.4, 0, 0.5], [1.1, 0, 0.5], [np.nan, 0, 0], [0.0, 0.0, 0.01]])
    np.testing.assert_array_equal(point_labels(points, [a, b]), [1, IGNORE, 2, IGNORE, 0])
    first_wins = point_labels(points, [a, b], LabellerOptions(ignore_ambiguous=False))
    assert first_wins[1] == 1


def test_projection_by_hand_nearest_point_wins():
    points = np.array([[0.0, 0.0, 1.0],    # -> pixel (u 3.5 -> 4, v 2.5 -> 2)
                       [0.0, 0.0, 2.0],    # same pixel, farther: loses
                       [-0.35, -0.25, 1.0],  # -> (0, 0)
                       [0.0, 0.0, -1.0]])  # behind the camera: dropped
    labels = np.array([1, 2, 3, 4], dtype=np.uint8)
    image = project_labels(points, labels, CAMERA, fill_radius=0)
    assert image[2, 4] == 1 and image[0, 0] == 3
    assert (image == IGNORE).sum() == image.size - 2


def test_fill_holes_only_fills_holes_from_nearest_label():
    image = np.full((5, 5), IGNORE, dtype=np.uint8)
    image[2, 1], image[2, 3], image[0, 0] = 1, 2, 0
    filled = fill_holes(image, radius=1)
    assert filled[2, 0] == 1 and filled[2, 4] == 2 and filled[1, 0] == 0
    assert filled[2, 1] == 1 and filled[2, 3] == 2  # labelled pixels keep their label
    assert filled[4, 4] == IGNORE  # too far from any label


def test_labels_from_sim_frame_match_ground_truth_and_handle_occlusion(room):
    profile = load_profile("pr2")
    camera = profile.camera.scaled(160, 120)
    camera_pose = Pose.from_xyz_yaw(3.2, 0.9, 0.0, 0.35).compose(profile.optical_in_base(0.0, 0.3))
    frame = Renderer(room, camera).render(camera_pose, np.random.default_rng(0))
    # Padded by 1.2 as JSK did: depth noise pushes surface points a little outside the true box.
    boxes = world_label_boxes(room, 1.2)
    labels = label_frame(depth_to_points(frame.depth, camera), camera_pose, boxes, camera)
    result = grade([(labels, frame.labels)], len(room.classes))
    assert result["iou"][1] > 0.93 and result["iou"][3] > 0.93
    assert result["precision"][1] > 0.99 and result["precision"][3] > 0.99
    naive = box_projection_labels(camera_pose, world_label_boxes(room, 1.2), camera)
    naive_result = grade([(naive, frame.labels)], len(room.classes))
    assert naive_result["iou"][1] < result["iou"][1]


def pose_at(x, yaw=0.0):
    return Pose.from_xyz_yaw(x, 0.0, 1.0, yaw)


def test_filter_on_synthetic_trajectories():
    f = FrameFilter()
    assert f.decide(pose_at(0.0), pose_at(0.0), 0.1) == KEEP  # still, first frame
    assert f.decide(pose_at(0.0), pose_at(0.0), 0.1) == DUPLICATE  # same pose again
    assert f.decide(pose_at(0.5), pose_at(0.45), 0.1) == MOVING  # 0.5 m/s
    assert f.decide(pose_at(0.5, 0.3), pose_at(0.5, 0.25), 0.1) == MOVING  # 0.5 rad/s
    assert f.decide(pose_at(0.02), pose_at(0.02), 0.1) == DUPLICATE  # 2 cm only
    assert f.decide(pose_at(0.1), pose_at(0.1), 0.1) == KEEP  # still and 10 cm on
    # Turning the head in place gives a new view under "or" but not under JSK's "and".
    assert f.decide(pose_at(0.1, 0.2), pose_at(0.1, 0.2), 0.1) == KEEP
    strict = FrameFilter(FilterOptions(rule="and"))
    assert strict.decide(pose_at(0.0), pose_at(0.0), 0.1) == KEEP
    assert strict.decide(pose_at(0.0, 0.2), pose_at(0.0, 0.2), 0.1) == DUPLICATE
    assert strict.decide(pose_at(0.1, 0.2), pose_at(0.1, 0.2), 0.1) == KEEP
    assert FrameFilter(FilterOptions(enabled=False)).decide(pose_at(1), pose_at(0), 0.1) == KEEP


def test_camera_moving_is_the_filters_speed_test_without_its_novelty_test():
    # the semantic map node folds in repeats of one pose: only the speed matters to it
    assert not camera_moving(pose_at(0.0), pose_at(0.0), 0.1)
    assert not camera_moving(pose_at(0.0005), pose_at(0.0), 0.1)  # 5 mm/s
    assert camera_moving(pose_at(0.002), pose_at(0.0), 0.1)  # 2 cm/s
    assert camera_moving(pose_at(0.0, 0.002), pose_at(0.0), 0.1)  # 0.02 rad/s
    assert not camera_moving(pose_at(0.002), pose_at(0.0), 0.1, FilterOptions(max_speed=0.05))


def test_quaternion_l2_metric_as_jsk():
    f = FrameFilter(FilterOptions(rotation_metric="quaternion_l2", min_translation=10.0))
    assert f.decide(pose_at(0.0), pose_at(0.0), 1.0) == KEEP
    # 0.05 rad about z: the quaternion moves by about 0.025, under JSK's 0.03
    assert f.decide(pose_at(0.0, 0.05), pose_at(0.0, 0.05), 1.0) == DUPLICATE
    assert f.decide(pose_at(0.0, 0.07), pose_at(0.0, 0.07), 1.0) == KEEP
    with pytest.raises(ValueError, match="rule"):
        FilterOptions(rule="xor")


def frame_arrays(value=1):
    bgr = np.full((6, 8, 3), 100, dtype=np.uint8)
    labels = np.zeros((6, 8), dtype=np.uint8)
    labels[:3] = value
    return bgr, labels, np.ones((6, 8), dtype=np.float32)


def test_writer_counts_resumes_and_skips_duplicates(tmp_path):
    classes = ["background", "refrigerator", "table"]
    writer = DatasetWriter(str(tmp_path), classes, FilterOptions(), source="test")
    assert writer.write(100, *frame_arrays(1), {"frame_id": "cam"})
    assert writer.write(200, *frame_arrays(2), {"frame_id": "cam"})
    assert not writer.write(100, *frame_arrays(1), {"frame_id": "cam"})
    again = DatasetWriter(str(tmp_path), classes, FilterOptions(), source="test")
    assert not again.write(200, *frame_arrays(2), {})
    assert again.write(300, *frame_arrays(1), {})
    meta, frames = read_dataset(str(tmp_path))
    assert frames == ["100", "200", "300"]
    assert meta["class_counts"]["refrigerator"] == {"images": 2, "rate": round(2 / 3, 4)}
    assert meta["class_counts"]["table"]["images"] == 1
    assert meta["class_counts"]["background"]["images"] == 3
    assert meta["filter"]["rule"] == "or"


def test_writer_interrupted_mid_frame_leaves_no_frame(tmp_path, monkeypatch):
    classes = ["background", "refrigerator"]
    writer = DatasetWriter(str(tmp_path), classes)
    import semantic_map_navigation.dataset.writer as writer_module
    real_save = np.save

    def killed(*args, **kwargs):
        raise KeyboardInterrupt  # the run is killed while writing depth

    monkeypatch.setattr(writer_module.np, "save", killed)
    with pytest.raises(KeyboardInterrupt):
        writer.write(100, *frame_arrays(), {})
    monkeypatch.setattr(writer_module.np, "save", real_save)
    assert any(name.startswith(".tmp-") for name in os.listdir(tmp_path))  # half-written, hidden
    resumed = DatasetWriter(str(tmp_path), classes)
    assert not any(name.startswith(".tmp-") for name in os.listdir(tmp_path))
    assert read_dataset(str(tmp_path))[1] == []
    assert resumed.write(100, *frame_arrays(), {})
    assert read_dataset(str(tmp_path))[1] == ["100"]


def test_writer_refuses_other_classes_and_mismatched_sizes(tmp_path):
    DatasetWriter(str(tmp_path), ["background", "a"])
    with pytest.raises(DatasetError, match="holds classes"):
        DatasetWriter(str(tmp_path), ["background", "b"])
    writer = DatasetWriter(str(tmp_path), ["background", "a"])
    bgr, labels, depth = frame_arrays()
    with pytest.raises(DatasetError, match="differ"):
        writer.write(5, bgr, labels[:3], depth, {})


def test_unwritable_directory_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(DatasetError, match="cannot create"):
        DatasetWriter(str(blocker / "sub"), ["background"])


def test_voc_export_and_split(tmp_path):
    writer = DatasetWriter(str(tmp_path / "ds"), ["background", "a"])
    for stamp in range(10):
        writer.write(stamp + 1, *frame_arrays(), {})
    counts = export_voc(str(tmp_path / "ds"), str(tmp_path / "voc"))
    assert counts == {"train": 8, "val": 2, "trainval": 10}
    from PIL import Image
    label = np.array(Image.open(tmp_path / "voc" / "SegmentationClass" / "1.png"))
    assert label.shape == (6, 8) and label[0, 0] == 1 and label[5, 0] == 0
    assert split_frames(list("abcdefghij")) == split_frames(list("abcdefghij"))
