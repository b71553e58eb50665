"""What a task waits for on a real robot, asked of ROS: a TF between two frames, an action server, a
topic that has published, a service.  ReadinessWait (the core) does the waiting and reporting;
`readiness_from_params` reads the node's ~wait_* parameters and offers the ~start service."""
import threading
import time

import rospy
from std_srvs.srv import Trigger, TriggerResponse

from ..arguments import non_negative_float, positive_float
from ..readiness import ReadinessWait, Requirement
from . import params


def tf_requirement(tf_buffer, target_frame, source_frame):
    def present():
        return tf_buffer.can_transform(target_frame, source_frame, rospy.Time(0))
    return Requirement(f"TF {target_frame} -> {source_frame}", present)


def action_server_requirement(client, name):
    def present():
        return client.wait_for_server(rospy.Duration(0.05))
    return Requirement(f"action server {rospy.resolve_name(name)}", present)


def topic_requirement(topic):
    """Present once `topic` has published one message (of any type) since the wait began."""
    seen = threading.Event()
    subscriber = {}

    def on_message(_msg):
        seen.set()
        subscriber["sub"].unregister()

    subscriber["sub"] = rospy.Subscriber(topic, rospy.AnyMsg, on_message, queue_size=1)
    return Requirement(f"topic {rospy.resolve_name(topic)}", seen.is_set)


def service_requirement(name):
    def present():
        try:
            rospy.wait_for_service(name, timeout=0.05)
        except rospy.ROSException:
            return False
        return True
    return Requirement(f"service {rospy.resolve_name(name)}", present)


def readiness_from_params(requirements):
    """A ReadinessWait configured by ~wait_timeout (s, 0: no bound), ~wait_report_every (s) and
    ~wait_for_start (then ~start, a std_srvs/Trigger, gives the go).  It runs on the wall clock:
    on a real robot there is no simulated time, and a missing /clock must not freeze the wait."""
    wait = ReadinessWait(requirements, timeout=params.optional("~wait_timeout", 120.0, non_negative_float),
                         report_every=params.optional("~wait_report_every", 5.0, positive_float),
                         wait_for_start=bool(rospy.get_param("~wait_for_start", False)),
                         now=time.monotonic, sleep=time.sleep, report=rospy.loginfo, stopped=rospy.is_shutdown)
    if wait.wait_for_start:
        def on_start(_request):
            wait.start()
            return TriggerResponse(True, "starting once every input is present")
        rospy.Service("~start", Trigger, on_start)
    return wait
