"""closed_loop_round.launch in the simulator, through ROS: acquisition labelled from the map, then,
when moving_around has ended, the fine-tune; the launch ends by itself with the next model written (here with its class offsets fitted on the
round's frames, calibrate:=true)."""
import os
import shutil
import socket
import subprocess

import pytest
import torch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def free_port():
    with socket.socket() as probe:
        probe.bind(("localhost", 0))
        return probe.getsockname()[1]


@pytest.mark.skipif(shutil.which("roslaunch") is None, reason="needs the ROS tools (./setup.sh)")
def test_the_round_launch_acquires_from_the_map_then_writes_the_next_model(tmp_path):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOME=str(tmp_path / "ros"))
    work = tmp_path / "round"
    command = ["roslaunch", "-p", str(port), "semantic_map_navigation", "closed_loop_round.launch",
               f"map:={ROOT}/worlds/room73b2.yaml", f"layout:={ROOT}/worlds/room73b2_rearranged.yaml",
               f"work:={work}", "duration:=20", "iterations:=3", "real_time_factor:=0", "calibrate:=true"]
    run = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)
    output = run.stdout + run.stderr
    assert run.returncode == 0, output[-3000:]
    assert "waiting for /moving_around to finish" in output
    assert output.index("moving_around: done") < output.index("fine-tuned on"), "the training waited for the acquisition"
    frames = [name for name in os.listdir(work / "frames") if name.isdigit()]
    assert frames, "frames were acquired"
    state = torch.load(work / "next.pt", weights_only=False)
    assert state["training"]["fine_tune"].endswith("compact_room73b2.pt")
    assert "class offsets fitted on the round's frames" in output
    assert state["calibration"]["frames"] == len(frames), "calibrate:=true fits the offsets on the round's frames"
    assert "label vetting: the current model calls" in output, "the launch vets the map's labels by default"
