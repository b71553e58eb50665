#!/usr/bin/env python3
"""rostest: the main demo's spot tour drives to the annotated world's spots in turn and logs each result.

It listens on /rosout, which every node publishes to (rostest starts no rosout aggregator)."""
import re
import sys
import threading
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log

from semantic_map_navigation.world import load_world

RESULT_LINE = re.compile(r"^spot_tour: (?P<spot>\S+): (?P<state>[a-z ]+\w) \(")


class DemoTest(unittest.TestCase):
    def test_tour_visits_spots_in_world_order(self):
        rospy.init_node("demo_test")
        spots = [spot.name for spot in load_world(rospy.get_param("~world")).spots]
        wanted = min(int(rospy.get_param("~spots", 3)), len(spots))
        results, lines, done = [], [], threading.Event()

        def on_log(msg):
            if msg.name.lstrip("/") != "spot_tour":
                return
            lines.append(msg.msg)
            match = RESULT_LINE.match(msg.msg)
            if match and len(results) < wanted:
                results.append((match["spot"], match["state"]))
                if len(results) == wanted:
                    done.set()

        rospy.Subscriber("/rosout", Log, on_log)
        self.assertTrue(done.wait(220.0), f"the tour logged {len(results)} of {wanted} results: {lines}")
        # The first result may be missed while connecting; from there the tour follows the world's order.
        first = spots.index(results[0][0])
        self.assertEqual([spot for spot, _ in results], [spots[(first + i) % len(spots)] for i in range(wanted)])
        self.assertTrue(all(state == "succeeded" for _, state in results), results)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "demo", DemoTest, sys.argv)
