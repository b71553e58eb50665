"""Every frame callback of a node runs through InputHealth.guard: nothing a message does can raise
out of it (an exception leaving a message_filters synchronizer callback keeps the synchronizer's
lock held, and the node never sees another frame), a bad message is dropped with a throttled
warning naming the topic and what was wrong, and the node's input rates, frames dropped by reason
and last error go to /diagnostics through diagnostic_updater."""
import functools
import traceback

import diagnostic_updater
import rospy
from diagnostic_msgs.msg import DiagnosticStatus

from ..input_tally import InputTally
from .validation import InputRejected

# A node with drops this recent reports WARN.
RECENT_FAILURE_S = 10.0


class InputHealth:
    def __init__(self, name, hardware_id="none", warn_every=10.0):
        self.name = name
        self.tally = InputTally(warn_every=warn_every)
        self.updater = diagnostic_updater.Updater()
        self.updater.setHardwareID(hardware_id)
        self.updater.add("inputs", self.fill_status)  # published as "NODE: inputs"
        self._timer = rospy.Timer(rospy.Duration(0.5), lambda _event: self.updater.update())

    def guard(self, callback, topics):
        """`callback` wrapped for messages from `topics` (resolved names, in the callback's argument
        order).  It counts each message, and a callback that returns counts as a processed frame."""
        topics = list(topics)

        @functools.wraps(callback)
        def guarded(*msgs):
            for topic in topics[:len(msgs)]:
                self.tally.receive(topic)
            try:
                callback(*msgs)
            except InputRejected as rejected:
                self.drop(rejected.topic or topics[0], rejected.reason, rejected.detail)
            except rospy.ROSInterruptException:
                # ROS shut down while the callback waited (a TF lookup sleeps in sim time): the
                # frame goes with the node; neither a bad message nor a fault.
                rospy.logdebug("%s: a frame abandoned at shutdown", self.name)
            except Exception as error:  # any other fault is a bug: counted, logged with its trace, survived
                if self.drop(topics[0], "internal_error", f"{type(error).__name__}: {error}"):
                    rospy.logerr("%s: %s", self.name, traceback.format_exc())
            else:
                self.tally.process()

        return guarded

    def drop(self, topic, reason, detail):
        """Count a dropped frame and warn when the tally says so; True when it warned."""
        text = self.tally.drop(topic, reason, detail, rospy.get_time())
        if text is not None:
            rospy.logwarn(text)
        return text is not None

    def fill_status(self, stat):
        now = rospy.get_time()
        if self.tally.recently_failed(now, RECENT_FAILURE_S):
            stat.summary(DiagnosticStatus.WARN, f"dropping input: {self.tally.last_error}")
        elif self.tally.processed == 0:
            stat.summary(DiagnosticStatus.OK, "waiting for input")
        else:
            stat.summary(DiagnosticStatus.OK, f"{self.tally.processed} frames processed")
        for key, value in self.tally.values(now):
            stat.add(key, value)
        return stat
