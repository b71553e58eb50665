"""Message helpers shared by the nodes (no ROS master needed)."""
import numpy as np
import pytest

messages = pytest.importorskip("semantic_map_navigation.ros.messages")

from semantic_map_navigation.geometry import Pose  # noqa: E402


def test_box_markers_one_cube_and_label_per_box():
    header = messages.header("map", 1.0)
    boxes = messages.BoundingBoxArray(header=header, boxes=[
        messages.bounding_box_msg(Pose.from_xyz_yaw(1, 2, 0.5, 0.3), [1.0, 0.5, 1.0], 1, 0.8, header),
        messages.bounding_box_msg(Pose.from_xyz_yaw(3, 0, 0.4, 0.0), [0.4, 0.4, 0.8], 2, 0.5, header)])
    markers = messages.box_markers(boxes, ["fridge", "table"], (1.0, 0.5, 0.1, 0.4), header).markers
    assert markers[0].action == markers[0].DELETEALL
    cubes = [m for m in markers[1:] if m.type == m.CUBE]
    labels = [m for m in markers[1:] if m.type == m.TEXT_VIEW_FACING]
    assert [c.scale.x for c in cubes] == [1.0, 0.4]
    assert [t.text for t in labels] == ["fridge", "table"]
    # The label floats above its box and leaves the box's own pose untouched.
    assert labels[0].pose.position.z == pytest.approx(0.5 + 0.5 + 0.15)
    assert boxes.boxes[0].pose.position.z == pytest.approx(0.5)


def test_float_image_round_trip_with_many_channels():
    proba = np.random.default_rng(0).random((4, 6, 5)).astype(np.float32)
    msg = messages.float_image_msg(proba, messages.header("cam", 2.0))
    assert msg.encoding == "32FC5" and msg.step == 6 * 4 * 5
    back = np.frombuffer(msg.data, dtype="<f4").reshape(4, 6, 5)
    np.testing.assert_array_equal(back, proba)


def test_goal_status_names_words_for_every_actionlib_state():
    from actionlib_msgs.msg import GoalStatus
    assert messages.goal_status_name(GoalStatus.SUCCEEDED) == "succeeded"
    assert messages.goal_status_name(GoalStatus.ABORTED) == "aborted"
    assert messages.goal_status_name(GoalStatus.LOST) == "lost"
    assert messages.goal_status_name(42) == "status 42"
