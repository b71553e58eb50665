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


@pytest.mark.skipif(shutil.which("rosrun") is None, reason="needs the ROS tools (./setup.sh)")
def test_rosrun_walks_no_file_system_loop():
    import subprocess
    run = subprocess.run(["rosrun", "semantic_map_navigation", "task_graph", "--help"], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    assert "File system loop" not in run.stderr


@pytest.mark.skipif(shutil.which("rospack") is None, reason="needs the ROS tools (./setup.sh)")
def test_a_real_robot_launch_has_no_simulator_defaults():
    from roslaunch.config import load_config_default
    launch = os.path.join(LAUNCH_DIR, "fetch_can.launch")
    real = load_config_default([(launch, ["sim:=false"])], None).params
    assert real["/task_executor/manipulation_service"].value == ""
    assert real["/task_executor/wait_for_inputs"].value is True
    assert "/sim/world" not in real
    simulated = load_config_default([(launch, [])], None).params
    assert simulated["/task_executor/manipulation_service"].value == "/sim/manipulate"
    assert simulated["/task_executor/wait_for_inputs"].value is False
    acquisition = load_config_default([(os.path.join(LAUNCH_DIR, "acquisition.launch"),
                                        ["sim:=false", "move_base:=/robot/move_base"])], None).params
    assert acquisition["/moving_around/move_base"].value == "/robot/move_base"
