"""The core library logs with Python's logging, since it knows nothing of ROS.  In a node its
records go to rosout at their own level, like the node's own lines, so the core's reasons (why
an action took the path it took) reach the node's log file, the screen and /rosout."""
import logging

import rospy

CORE_LOGGER = "semantic_map_navigation"


class RosoutHandler(logging.Handler):
    """Hands each record to rospy's logging call for its level."""

    def emit(self, record):
        try:
            message = self.format(record)
        except Exception:  # logging's own convention: report a bad record, never raise from a log call
            self.handleError(record)
            return
        if record.levelno >= logging.ERROR:
            rospy.logerr(message)
        elif record.levelno >= logging.WARNING:
            rospy.logwarn(message)
        elif record.levelno >= logging.INFO:
            rospy.loginfo(message)
        else:
            rospy.logdebug(message)


def forward_core_logs(level=logging.INFO):
    """Send the core library's records of `level` and above to rosout (once per process)."""
    logger = logging.getLogger(CORE_LOGGER)
    if not any(isinstance(handler, RosoutHandler) for handler in logger.handlers):
        logger.addHandler(RosoutHandler())
    logger.setLevel(level)
    logger.propagate = False  # one way out: the root logger would print them a second time
    return logger
