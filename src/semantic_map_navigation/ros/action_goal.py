"""An action client that polls its goal's state instead of following it through callbacks.

actionlib's SimpleActionClient follows its goal through a transition callback, and learns which
goal is its own only when ActionClient.send_goal has returned the goal's handle.  A server that
answers at once (move_base refusing a blocked goal, or taking the next goal the moment the last one
ended) reports the first transitions before that: the client logs "Got a transition callback on a
goal handle that we're not tracking" and misses them.  Asking the handle for its state has no such
window.  The methods are SimpleActionClient's that the package's nodes use.
"""
import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus

POLL = 0.02  # s


class PolledActionClient:
    def __init__(self, name, action_spec):
        self.client = actionlib.ActionClient(name, action_spec)
        self.handle = None

    def wait_for_server(self, timeout=rospy.Duration()):
        return self.client.wait_for_server(timeout)

    def send_goal(self, goal):
        self.handle = self.client.send_goal(goal)

    def done(self):
        return self.handle is None or self.handle.get_comm_state() == actionlib.CommState.DONE

    def wait_for_result(self, timeout=rospy.Duration()):
        """True once the goal has ended; False after `timeout` (zero: no bound) or at shutdown."""
        end = rospy.get_rostime() + timeout
        while not self.done():
            if rospy.is_shutdown() or (not timeout.is_zero() and rospy.get_rostime() >= end):
                return False
            rospy.sleep(POLL)
        return True

    def get_state(self):
        return GoalStatus.LOST if self.handle is None else self.handle.get_goal_status()

    def get_goal_status_text(self):
        return "" if self.handle is None else self.handle.get_goal_status_text()

    def cancel_goal(self):
        if self.handle is not None:
            self.handle.cancel()
