"""The base of nodes that transform topics, as jsk_topic_tools' ConnectionBasedTransport is JSK's.

Such a node subscribes to its inputs only while one of its outputs has a subscriber, so that an
idle pipeline costs nothing and never works through a stale backlog; `~always_subscribe: true`
subscribes at once and for good.  While subscribed it warns, throttled, when its inputs have not
arrived for `~vital_timeout` seconds (0 turns the check off), naming the topics it waits on.
"""
import threading

import rospy

from ..arguments import boolean, non_negative_float
from . import params


class LazyTransport:
    def __init__(self, always_subscribe=False, vital_timeout=5.0):
        """The node's defaults for ~always_subscribe (a node that keeps state, like the semantic map,
        must see every frame whoever listens to it) and ~vital_timeout."""
        self.always_subscribe = params.optional("~always_subscribe", always_subscribe, boolean)
        self.vital_timeout = params.optional("~vital_timeout", vital_timeout, non_negative_float)
        self._lock = threading.RLock()
        self._publishers = []
        self._subscribed = False
        self._since = None  # when the node subscribed, or last heard from its inputs
        self._timer = None
        self._started = False  # a peer may connect while the publishers are still being made

    # ------------------------------------------------------------------ what a node provides
    def subscribe(self):
        """Subscribe to the inputs."""
        raise NotImplementedError

    def unsubscribe(self):
        """Unregister the input subscribers."""
        raise NotImplementedError

    def input_topics(self):
        """The input topic names, for the vital check's warning."""
        return []

    # ------------------------------------------------------------------ for the node to call
    def advertise(self, topic, msg_type, **kwargs):
        publisher = rospy.Publisher(topic, msg_type, subscriber_listener=self, **kwargs)
        self._publishers.append(publisher)
        return publisher

    def start(self):
        """After the publishers are made: subscribe now if asked to, and start the vital check."""
        self._started = True
        self._follow_demand()
        if self.vital_timeout > 0 and self._timer is None:
            self._timer = rospy.Timer(rospy.Duration(min(1.0, self.vital_timeout)), self._check_vital)

    def heard(self):
        """An input arrived (call it from the input callback)."""
        self._since = rospy.get_time()

    @property
    def subscribed(self):
        return self._subscribed

    # ------------------------------------------------------------------ rospy.SubscribeListener
    def peer_subscribe(self, topic_name, topic_publish, peer_publish):
        self._follow_demand()

    def peer_unsubscribe(self, topic_name, num_peers):
        self._follow_demand()

    def _follow_demand(self):
        with self._lock:
            if not self._started:
                return
            wanted = self.always_subscribe or any(p.get_num_connections() for p in self._publishers)
            if wanted and not self._subscribed:
                self.subscribe()
                self._subscribed, self._since = True, rospy.get_time()
            elif not wanted and self._subscribed:
                self.unsubscribe()
                self._subscribed = False

    def _check_vital(self, _event):
        with self._lock:
            if not self._subscribed or self._since is None:
                return
            quiet = rospy.get_time() - self._since
        if quiet > self.vital_timeout:
            rospy.logwarn_throttle(max(self.vital_timeout, 10.0), "%s: no input on %s for %.0f s",
                                   rospy.get_name(), ", ".join(self.input_topics()) or "its inputs", quiet)
