"""InputHealth.guard without a ROS master: a rejected message and a fault are counted as drops,
a shutdown that interrupts a callback is neither."""
import pytest
import rospy

from semantic_map_navigation.ros import input_health
from semantic_map_navigation.ros.validation import InputRejected


class FakeUpdater:
    def setHardwareID(self, hardware_id):
        self.hardware_id = hardware_id

    def add(self, name, fill):
        self.fill = fill


@pytest.fixture
def health(monkeypatch):
    logged = {"error": [], "warn": []}
    monkeypatch.setattr(input_health.diagnostic_updater, "Updater", FakeUpdater)
    monkeypatch.setattr(input_health.rospy, "Timer", lambda *args, **kwargs: None)
    monkeypatch.setattr(input_health.rospy, "get_time", lambda: 100.0)
    monkeypatch.setattr(input_health.rospy, "logerr", lambda text, *args: logged["error"].append(text % args))
    monkeypatch.setattr(input_health.rospy, "logwarn", lambda text, *args: logged["warn"].append(text % args))
    checker = input_health.InputHealth("test_node", warn_every=0.0)
    checker.logged = logged
    return checker


def test_a_callback_that_returns_counts_as_processed(health):
    health.guard(lambda msg: None, ["/camera/image"])("message")
    assert health.tally.processed == 1
    assert not health.logged["error"] and not health.logged["warn"]


def test_a_rejected_message_is_dropped_with_a_warning_naming_the_topic(health):
    def reject(msg):
        raise InputRejected("bad_size", "image is 0x0", "/camera/image")

    health.guard(reject, ["/camera/image"])("message")
    assert health.tally.processed == 0
    assert len(health.logged["warn"]) == 1 and "/camera/image" in health.logged["warn"][0]
    assert not health.logged["error"]


def test_a_fault_is_dropped_and_logged_with_its_trace(health):
    def fault(msg):
        raise ZeroDivisionError("division by zero")

    health.guard(fault, ["/camera/image"])("message")
    assert health.tally.processed == 0
    assert len(health.logged["error"]) == 1 and "ZeroDivisionError" in health.logged["error"][0]


def test_a_shutdown_during_a_callback_is_neither_a_drop_nor_a_fault(health):
    def interrupted(msg):
        raise rospy.ROSInterruptException("ROS shutdown request")

    health.guard(interrupted, ["/camera/image"])("message")
    assert health.tally.processed == 0
    assert not health.logged["error"] and not health.logged["warn"]
    assert health.tally.last_error == ""
