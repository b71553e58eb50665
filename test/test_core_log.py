"""The core library's logging records reach rospy's logging calls at their own level, once."""
import logging

import rospy

from semantic_map_navigation.ros import core_log


def test_core_records_go_to_rospy_at_their_level(monkeypatch):
    heard = []
    for level in ("logdebug", "loginfo", "logwarn", "logerr"):
        monkeypatch.setattr(rospy, level, lambda message, level=level: heard.append((level, message)))
    logger = core_log.forward_core_logs()
    core_log.forward_core_logs()  # a second call adds no second handler
    try:
        child = logging.getLogger("semantic_map_navigation.tasks.fetch_actions")
        child.debug("below the level")
        child.info("find-object %s: no view", "fridge")
        child.warning("a warning")
        child.error("an error")
        logging.getLogger("elsewhere").warning("not the core's")
    finally:
        for handler in [h for h in logger.handlers if isinstance(h, core_log.RosoutHandler)]:
            logger.removeHandler(handler)
        logger.setLevel(logging.NOTSET)
        logger.propagate = True
    assert heard == [("loginfo", "find-object fridge: no view"), ("logwarn", "a warning"), ("logerr", "an error")]
