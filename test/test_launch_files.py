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


def test_noise_false_turns_every_imperfection_off():
    from roslaunch.config import load_config_default
    launch = os.path.join(LAUNCH_DIR, "sim.launch")
    quiet = load_config_default([(launch, ["noise:=false"])], None).params
    for name in ("depth_noise", "motion_blur", "light_variation", "odometry_drift", "localisation_error"):
        assert quiet[f"/sim/{name}"].value is False, name
    assert quiet["/sim/color_noise"].value == 0.0 and quiet["/sim/stamp_jitter"].value == 0.0
    noisy = load_config_default([(launch, [])], None).params
    assert noisy["/sim/color_noise"].value == 2.0 and noisy["/sim/stamp_jitter"].value == 0.004


def test_the_fetch_can_demo_localises_the_humanoid_from_its_frames_unless_told_otherwise():
    from roslaunch.config import load_config_default
    assert load_config_default([(os.path.join(LAUNCH_DIR, "sim.launch"), [])], None).params[
        "/sim/world_localisation"].value is False
    fetch_can = os.path.join(LAUNCH_DIR, "fetch_can.launch")
    assert load_config_default([(fetch_can, ["robot:=hrp2"])], None).params["/sim/world_localisation"].value is True
    assert load_config_default([(fetch_can, ["robot:=hrp2", "world_localisation:=false"])], None).params[
        "/sim/world_localisation"].value is False


def test_the_localiser_takes_the_segmentation_nodes_labels_unless_told_otherwise():
    from roslaunch.config import load_config_default
    config = load_config_default([(os.path.join(LAUNCH_DIR, "localisation.launch"), [])], None)
    (node,) = [n for n in config.nodes if n.name == "object_localiser"]
    assert ["~input/label", "/fcn_object_segmentation/output"] in [list(r) for r in node.remap_args]


@pytest.mark.parametrize("launch_file", ["fetch_can.launch", "acquisition.launch"])
def test_the_camera_namespace_comes_from_the_robot_profile(tmp_path, launch_file):
    from roslaunch.config import load_config_default
    from semantic_map_navigation.robot_profile import load_profile
    profiles = os.path.join(os.path.dirname(LAUNCH_DIR), "config", "robots")
    custom = tmp_path / "my-robot.yaml"
    custom.write_text(open(os.path.join(profiles, "pr2.yaml")).read().replace("namespace: /kinect_head",
                                                                              "namespace: /my_camera  # ours"))
    for robot in ("pr2", "hrp2", str(custom)):
        namespace = load_profile(robot).camera_namespace
        config = load_config_default([(os.path.join(LAUNCH_DIR, launch_file), [f"robot:={robot}"])], None)
        remaps = [target for node in config.nodes for _, target in node.remap_args]
        assert any(target.startswith(f"{namespace}/") for target in remaps), (robot, remaps)
        assert not any(target.startswith(other) for target in remaps
                       for other in {"/kinect_head/", "/xtion/", "/my_camera/"} - {f"{namespace}/"}), robot


@pytest.mark.skipif(shutil.which("rospack") is None, reason="needs the ROS tools (./setup.sh)")
def test_the_round_launch_vets_labels_holds_out_places_averages_and_fine_tunes_as_closed_loop_round_does():
    # roslaunch needs literal defaults: they must be the ones RoundOptions owns, or the launch and the
    # command run different rounds
    from roslaunch.config import load_config_default
    from semantic_map_navigation.closed_loop import RoundOptions
    config = load_config_default([(os.path.join(LAUNCH_DIR, "closed_loop_round.launch"),
                                   [])], None)
    args = next(node.args for node in config.nodes if node.type == "closed_loop_round").split()
    share = float(args[args.index("--min-label-recall") + 1])
    assert share == RoundOptions.min_label_recall
    assert float(args[args.index("--doubt-probability") + 1]) == RoundOptions.doubt_probability
    assert float(args[args.index("--min-map-agreement") + 1]) == RoundOptions.min_map_agreement
    assert int(args[args.index("--hold-out-every") + 1]) == RoundOptions.hold_out_every
    assert float(args[args.index("--hold-out-tolerance") + 1]) == RoundOptions.hold_out_tolerance
    assert float(args[args.index("--average-decay") + 1]) == RoundOptions.average_decay
    assert int(args[args.index("--fine-tunes") + 1]) == RoundOptions.fine_tunes
