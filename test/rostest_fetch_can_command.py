#!/usr/bin/env python3
"""rostest: `rosrun semantic_map_navigation fetch_can` runs fetch_can.launch to the task's end and
exits with its status: 0 with the success line in a rearranged room (the task given as a JSK roseus
script); non-zero in geometric mode (the baseline, which fails there), naming the failing action and
why."""
import glob
import os
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def fetch_can(*arguments):
    with tempfile.TemporaryDirectory() as scratch:
        command = [sys.executable, os.path.join(ROOT, "scripts", "fetch_can"),
                   f"real_world:={os.path.join(ROOT, 'worlds', 'room73b2_rearranged.yaml')}",
                   "real_time_factor:=0", *arguments]
        run = subprocess.run(command, capture_output=True, text=True, timeout=900,
                             env=dict(os.environ, ROS_HOME=scratch))
        return (run.returncode, run.stdout + run.stderr, os.path.exists(os.path.join(scratch, "semantic_map.yaml")),
                executor_log(scratch))


def executor_log(ros_home, tail=8000):
    """The end of the task executor's log (the actions' reasons: where it looked, what it refused),
    read before the run's ROS_HOME is deleted, so that a failure shows why it failed."""
    paths = glob.glob(os.path.join(ros_home, "log", "**", "task_executor*.log"), recursive=True)
    text = "".join(open(path, errors="replace").read() for path in sorted(paths))
    if text:
        return text[-tail:]
    found = sorted(os.path.relpath(path, ros_home) for path in glob.glob(os.path.join(ros_home, "**"), recursive=True))
    return f"(no task executor log; ROS_HOME held {', '.join(found) or 'nothing'})"


class FetchCanCommandTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fetch_can_command_test")

    def test_1_the_baseline_fails_with_its_reason_and_a_non_zero_status(self):
        code, output, saved, _ = fetch_can("mode:=geometric")
        self.assertNotEqual(code, 0, output[-3000:])
        self.assertRegex(output, r"task FAILED after \d+ actions in \d+ s: open-door failed \d+ times in this task: "
                                 r"robot is \d+ cm")
        self.assertIn("step 1: find-object", output)
        self.assertTrue(saved, "the updated map was not saved when the task ended")

    def test_2_the_semantic_map_succeeds_in_the_rearranged_room_with_status_0(self):
        # the task given as a JSK roseus script, as it is
        code, output, saved, log = fetch_can(f"task:={os.path.join(ROOT, 'test', 'euslisp', 'tasks', 'fetch-can-roseus.l')}")
        self.assertEqual(code, 0, f"{output[-3000:]}\n--- task executor log ---\n{log}")
        self.assertRegex(output, r"task SUCCEEDED after \d+ actions in \d+ s: goal reached")
        self.assertRegex(output, r"step \d+: place-object georgia-coffee-can room73b2-karimoku-table \S+: succeeded")
        self.assertTrue(saved)
        self.assertIn("skipped the '#!/usr/bin/env roseus' line", output)


if __name__ == "__main__":
    rostest.rosrun("semantic_map_navigation", "fetch_can_command", FetchCanCommandTest, sys.argv)
