"""Every launch file parses and names nodes that exist (roslaunch's own checker)."""
import glob
import os
import shutil

import pytest

roslaunch = pytest.importorskip("roslaunch.rlutil")
LAUNCH_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "launch")


@pytest.mark.skipif(shutil.which("rospack") is None, reason="needs the ROS tools (./setup.sh)")
@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(LAUNCH_DIR, "*.launch"))), ids=os.path.basename)
def test_launch_file_checks(path):
    problems = roslaunch.check_roslaunch(path)
    assert problems is None, problems


def test_every_script_is_executable():
    root = os.path.dirname(LAUNCH_DIR)
    for path in glob.glob(os.path.join(root, "scripts", "*")) + glob.glob(os.path.join(root, "test", "rostest_*.py")):
        assert os.access(path, os.X_OK), f"{path} is not executable"
