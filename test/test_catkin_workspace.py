"""The package added to another catkin workspace, as a lab adds it: linked into its src, built there
with catkin_make by Debian's python3, and, after only `source devel/setup.bash` (no venv, no
with_env.sh), a rostest of nodes that import torch passes."""
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(shutil.which("catkin_make") is None, reason="catkin is not installed")


def clean_environment(tmp_path):
    """What a fresh shell of a lab's machine has: no venv, no ROS variables."""
    return {"HOME": os.environ.get("HOME", str(tmp_path)), "PATH": "/usr/bin:/bin", "LANG": "C.UTF-8",
            "ROS_HOME": str(tmp_path / "ros_home")}


def test_a_labs_workspace_builds_the_package_and_runs_its_rostest(tmp_path):
    workspace = tmp_path / "lab_ws"
    (workspace / "src").mkdir(parents=True)
    (workspace / "src" / "semantic_map_navigation").symlink_to(ROOT)
    env = clean_environment(tmp_path)
    build = subprocess.run(["catkin_make"], cwd=workspace, env=env, capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    run = subprocess.run(["bash", "-c", "source devel/setup.bash && rostest semantic_map_navigation node_parameters.test"],
                         cwd=workspace, env=env, capture_output=True, text=True, timeout=600)
    output = run.stdout + run.stderr
    assert run.returncode == 0, output[-4000:]
    assert "FAILURES: 0" in output and "ERRORS: 0" in output


def test_the_install_space_runs_a_node_and_a_launch(tmp_path):
    workspace = tmp_path / "lab_ws"
    (workspace / "src").mkdir(parents=True)
    (workspace / "src" / "semantic_map_navigation").symlink_to(ROOT)
    env = clean_environment(tmp_path)
    build = subprocess.run(["catkin_make", "install"], cwd=workspace, env=env, capture_output=True, text=True,
                           timeout=600)
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    share = workspace / "install" / "share" / "semantic_map_navigation"
    assert (share / "worlds" / "room73b2.yaml").is_file() and (share / "models" / "compact_room73b2.pt").is_file()
    # a node's data found through the share directory, not the sources: the task compiler reads its
    # domain from config/tasks, the URDF tool its profile from config/robots
    script = ("source install/setup.bash && cd / && "
              "rospack find semantic_map_navigation && "
              "rosrun semantic_map_navigation robot_urdf hrp2 | head -2 && "
              "python3 -c 'from semantic_map_navigation.tasks.fetch_can import TASKS_DIR; print(TASKS_DIR)' && "
              "roslaunch --nodes semantic_map_navigation fetch_can.launch && "
              "timeout 60 roslaunch semantic_map_navigation demo.launch width:=80 height:=60 "
              "> launch.log 2>&1 & sleep 40; source install/setup.bash; rostopic list; wait")
    run = subprocess.run(["bash", "-c", script], cwd=workspace, env=env, capture_output=True, text=True, timeout=300)
    output = run.stdout + run.stderr
    assert output.splitlines()[0] == str(share), output[-3000:]
    assert '<robot name="hrp2">' in output
    assert str(share / "config" / "tasks") in output
    assert "/task_executor" in output and "/sim" in output  # the launch file's nodes, from the share directory
    assert "/kinect_head/rgb/image_rect_color" in output, (workspace / "launch.log").read_text()[-3000:]
