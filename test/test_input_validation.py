"""Incoming-message checks and the input tally (no ROS master needed)."""
import numpy as np
import pytest

validation = pytest.importorskip("semantic_map_navigation.ros.validation")
messages = pytest.importorskip("semantic_map_navigation.ros.messages")

from semantic_map_navigation.geometry import Pose  # noqa: E402
from semantic_map_navigation.input_tally import InputTally  # noqa: E402
from semantic_map_navigation.robot_profile import CameraModel  # noqa: E402

HEADER = messages.header("cam", 1.0)


def reason_of(check, *args):
    with pytest.raises(validation.InputRejected) as caught:
        check(*args)
    return caught.value.reason


def test_image_shorter_than_its_size_is_rejected():
    msg = messages.image_msg(np.zeros((4, 5, 3), np.uint8), "bgr8", HEADER)
    validation.check_image(msg, ("bgr8",))
    msg.data = bytes(msg.data)[:-1]
    assert reason_of(validation.check_image, msg) == "short_data"


def test_image_step_encoding_and_size_are_checked():
    msg = messages.image_msg(np.zeros((4, 5), np.int32), "32SC1", HEADER)
    assert reason_of(validation.check_image, msg, ("bgr8", "rgb8")) == "bad_encoding"
    msg.step = 5  # 5 bytes cannot hold 5 int32 pixels
    assert reason_of(validation.check_image, msg) == "bad_size"
    msg.step, msg.width = 20, 0
    assert reason_of(validation.check_image, msg) == "bad_size"


def test_cloud_checks_fields_and_length():
    points = np.ones((3, 4, 3), np.float32)
    msg = messages.cloud_msg(points, np.zeros((3, 4, 3), np.uint8), HEADER)
    validation.check_cloud(msg)
    short = messages.cloud_msg(points, np.zeros((3, 4, 3), np.uint8), HEADER)
    short.data = bytes(short.data)[:10]
    assert reason_of(validation.check_cloud, short) == "short_data"
    msg.fields = [f for f in msg.fields if f.name != "y"]
    assert reason_of(validation.check_cloud, msg) == "bad_fields"


def test_padded_cloud_rows_are_read_point_by_point():
    points = np.arange(2 * 3 * 3, dtype=np.float32).reshape(2, 3, 3)
    msg = messages.cloud_msg(points, np.zeros((2, 3, 3), np.uint8), HEADER)
    rows = np.frombuffer(msg.data, np.uint8).reshape(2, -1)
    msg.row_step += 8
    msg.data = np.hstack([rows, np.zeros((2, 8), np.uint8)]).tobytes()
    validation.check_cloud(msg)
    np.testing.assert_array_equal(messages.cloud_xyz_from_msg(msg), points)


def test_camera_info_with_zero_k_is_rejected():
    info = messages.camera_info_msg(CameraModel(64, 48, 50.0, 50.0, 32.0, 24.0, 0.0, 10.0), HEADER)
    validation.check_camera_info(info)
    info.K = [0.0] * 9
    assert reason_of(validation.check_camera_info, info) == "bad_camera_info"
    info.K = [float("nan")] * 9
    assert reason_of(validation.check_camera_info, info) == "bad_camera_info"


def test_boxes_with_nan_zero_quaternion_or_zero_size_are_not_usable():
    def box():
        return messages.bounding_box_msg(Pose.from_xyz_yaw(1, 2, 0.5, 0.3), [1.0, 0.5, 1.0], 1, 0.8, HEADER)
    nan_q, zero_q, flat, nan_value = box(), box(), box(), box()
    nan_q.pose.orientation.w = float("nan")
    zero_q.pose.orientation.x = zero_q.pose.orientation.y = zero_q.pose.orientation.z = 0.0
    zero_q.pose.orientation.w = 0.0
    flat.dimensions.z = 0.0
    nan_value.value = float("nan")
    good = box()
    kept, problems = validation.usable_boxes([good, nan_q, zero_q, flat, nan_value])
    assert kept == [good]
    assert [p.split(":")[0] for p in problems] == ["box 1", "box 2", "box 3", "box 4"]


def test_on_topic_names_the_topic_of_a_rejection():
    with pytest.raises(validation.InputRejected) as caught:
        with validation.on_topic("/camera/info"):
            raise validation.InputRejected("bad_camera_info", "K is zero")
    assert caught.value.topic == "/camera/info"


def test_tally_throttles_warnings_and_counts_every_drop():
    tally = InputTally(warn_every=10.0)
    assert tally.drop("/in", "short_data", "too short", now=0.0) == "/in: too short; message dropped"
    assert tally.drop("/in", "short_data", "too short", now=1.0) is None
    assert tally.drop("/in", "bad_size", "0x0", now=1.5) is not None  # another reason warns at once
    assert tally.drop("/in", "short_data", "too short", now=2.0) is None
    later = tally.drop("/in", "short_data", "too short", now=11.0)
    assert later.endswith("(3 such since the last warning)")
    assert tally.dropped == {"short_data": 4, "bad_size": 1}
    assert tally.recently_failed(15.0, 10.0) and not tally.recently_failed(30.0, 10.0)


def test_tally_rates_and_status_rows():
    tally = InputTally()
    tally.receive("/in")
    tally.rates(0.0)
    for _ in range(10):
        tally.receive("/in")
    tally.process()
    tally.count("detections rejected: too_low", 2)
    rows = dict(tally.values(2.0))
    assert rows["detections rejected: too_low"] == "2"
    assert rows["/in rate (Hz)"] == "5.00"
    assert rows["/in received"] == "11" and rows["frames processed"] == "1"
    assert rows["last error"] == "none"
