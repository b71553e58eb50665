"""Every CLI refuses bad input with one clear line naming the argument or file, exits non-zero
when it produced nothing, and never shows a traceback."""
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from semantic_map_navigation.dataset.writer import DatasetWriter

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORLD = os.path.join(ROOT, "worlds", "room73b2.yaml")


def run(script, *args, cwd=None):
    return subprocess.run([sys.executable, os.path.join(ROOT, "scripts", script), *map(str, args)],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def assert_refused(result, code, *words):
    assert result.returncode == code, (result.returncode, result.stdout[-500:], result.stderr[-1500:])
    assert "Traceback" not in result.stderr, result.stderr[-1500:]
    for word in words:
        assert word in result.stderr, (word, result.stderr[-1500:])


def tiny_dataset(directory, frames):
    writer = DatasetWriter(str(directory), ["background", "box"])
    rng = np.random.default_rng(0)
    for i in range(frames):
        labels = np.zeros((24, 32), np.uint8)
        labels[4:12, 5 + i:15 + i] = 1
        writer.write(i + 1, rng.integers(0, 255, (24, 32, 3), dtype=np.uint8), labels,
                     np.ones((24, 32), np.float32), {})
    return str(directory)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    return tiny_dataset(tmp_path_factory.mktemp("cli") / "ds", 6)


@pytest.mark.parametrize("flag,value,expected", [
    ("--iterations", "0", "expected a positive integer"), ("--interval", "0", "expected a positive integer"),
    ("--lr", "0", "expected a positive number"), ("--lr", "nan", "expected a finite number"),
    ("--lr", "-1e-3", "expected a positive number"), ("--batch-size", "0", "expected a positive integer"),
    ("--max-size", "0", "expected a positive integer"), ("--threads", "-2", "expected a positive integer"),
    ("--validation-share", "1", "between 0 and 1"), ("--validation-share", "0", "between 0 and 1"),
    ("--seed", "-4", "expected an integer >= 0"), ("--jitter", "nan", "expected a finite number")])
def test_train_fcn_validates_every_argument(tmp_path, dataset, flag, value, expected):
    result = run("train_fcn", dataset, "-o", tmp_path / "out", f"{flag}={value}")
    assert_refused(result, 2, f"argument {flag}", expected)
    assert not (tmp_path / "out").exists()


def test_train_fcn_needs_frames_for_validation_and_writes_no_best(tmp_path):
    one = tiny_dataset(tmp_path / "one", 1)
    result = run("train_fcn", one, "-o", tmp_path / "out", "--iterations", "2", "--interval", "1")
    assert_refused(result, 1, "0 for validation")
    assert not (tmp_path / "out" / "best.pt").exists()


def test_train_fcn_refuses_to_mix_runs_unless_told(tmp_path, dataset):
    out = tmp_path / "out"
    out.mkdir()
    (out / "best.pt").write_bytes(b"an earlier run's model")
    (out / "log.csv").write_text("iteration\n")
    assert_refused(run("train_fcn", dataset, "-o", out, "--iterations", "2"), 1, "holds an earlier run",
                   "--resume", "--overwrite")
    assert (out / "best.pt").read_bytes() == b"an earlier run's model"
    assert_refused(run("train_fcn", dataset, "-o", out, "--resume"), 1, "no last.pt to resume from")
    fresh = run("train_fcn", dataset, "-o", out, "--iterations", "2", "--interval", "2", "--batch-size", "2",
                "--overwrite")
    assert fresh.returncode == 0, fresh.stderr[-1500:]
    assert (out / "log.csv").read_text().count("iteration") == 1  # the old log went with --overwrite


def test_rearrange_world_argument_errors(tmp_path):
    assert_refused(run("rearrange_world", WORLD, "-o", tmp_path / "w.yaml", "--count", "0"), 2, "argument --count")
    assert_refused(run("rearrange_world", WORLD, "-o", tmp_path / "w.yaml", "--jitter", "nan", "nan"), 2,
                   "argument --jitter", "finite")
    assert_refused(run("rearrange_world", WORLD, "-o", tmp_path / "missing" / "w.yaml"), 2, "argument -o/--output",
                   "does not exist")
    binary = tmp_path / "latin1.yaml"
    binary.write_bytes("name: caf\xe9\n".encode("latin-1"))
    assert_refused(run("rearrange_world", binary, "-o", tmp_path / "w.yaml"), 1, "latin1.yaml", "not a UTF-8")


def test_export_voc_on_an_empty_dataset_fails_and_leaves_nothing(tmp_path):
    DatasetWriter(str(tmp_path / "ds"), ["background", "box"])
    assert_refused(run("export_voc", tmp_path / "ds", tmp_path / "voc"), 1, "holds no frames")
    assert not (tmp_path / "voc").exists()


def test_evaluate_fcn_frames_zero_and_a_wrong_architecture_checkpoint(tmp_path):
    import torch

    from semantic_map_navigation.segmentation.checkpoint import save_checkpoint
    from semantic_map_navigation.segmentation.models import make_model
    checkpoint = str(tmp_path / "model.pt")
    assert_refused(run("evaluate_fcn", checkpoint, "--frames", "0"), 2, "argument --frames")
    torch.manual_seed(0)
    save_checkpoint(checkpoint, make_model("compact", 3, width=16), "compact", ["a", "b", "c"], {},
                    model_kwargs={"width": 32})
    result = run("evaluate_fcn", checkpoint, "--sim-world", WORLD, "--frames", "1")
    assert_refused(result, 1, "model.pt", "do not fit a 'compact' model", "more")
    assert len(result.stderr.strip().splitlines()) == 1 and len(result.stderr) < 600


def write(path, text):
    path.write_text(text)
    return str(path)


DOMAIN = """(define (domain blocks) (:requirements :strips :typing :negative-preconditions)
 (:types block) (:predicates (on ?x - block ?y - block) (clear ?x - block))
 (:action stack :parameters (?x - block ?y - block) :precondition (and (clear ?x) (clear ?y))
  :effect (and (on ?x ?y) (not (clear ?y)))))"""


def test_task_graph_unsolvable_false_goal_and_misplaced_blame(tmp_path):
    domain = write(tmp_path / "d.pddl", DOMAIN)
    unsolvable = write(tmp_path / "p1.pddl", "(define (problem p) (:domain blocks) (:objects a b - block) "
                                            "(:init (clear a)) (:goal (on a b)))")
    false_goal = write(tmp_path / "p2.pddl", "(define (problem p) (:domain blocks) (:objects a b - block) "
                                            "(:init (clear a) (clear b)) (:goal (and (on a b) (not (on a b)))))")
    solvable = write(tmp_path / "p3.pddl", "(define (problem p) (:domain blocks) (:objects a b - block) "
                                          "(:init (clear a) (clear b)) (:goal (on a b)))")
    bad_domain = write(tmp_path / "bad.pddl", DOMAIN.replace("(clear ?x) (clear ?y))", "(clear ?x) (clear ?z))"))
    assert_refused(run("task_graph", domain, unsolvable), 1, "unsolvable")
    assert_refused(run("task_graph", domain, false_goal), 1, "unsolvable", "simplifies to false")
    result = run("task_graph", bad_domain, solvable)
    assert_refused(result, 1, "bad.pddl", "'?z' is not a parameter")
    assert "p3.pddl" not in result.stderr
    assert_refused(run("task_graph", domain), 2, "needs its partner")
    assert_refused(run("task_graph", domain, solvable, "--json", tmp_path / "no" / "g.json"), 2, "argument --json")
    assert run("task_graph", domain, solvable, "--json", tmp_path / "g.json").returncode == 0


def test_a_truncated_graph_cache_is_a_clear_error(tmp_path):
    from semantic_map_navigation.tasks.graph import GraphFileError, TransitionGraph
    good = tmp_path / "graph.json"
    shutil.copy(os.path.join(ROOT, "config", "tasks", "fetch_can_graph.json"), good)
    TransitionGraph.load(str(good))
    (tmp_path / "cut.json").write_text(good.read_text()[:500])
    with pytest.raises(GraphFileError, match=r"cut.json: not a readable transition graph"):
        TransitionGraph.load(str(tmp_path / "cut.json"))


def write_bag(path, with_tf=False, keep_open=False):
    import rosbag
    import rospy
    from sensor_msgs.msg import CameraInfo, Image
    from tf2_msgs.msg import TFMessage

    from semantic_map_navigation.geometry import Pose
    from semantic_map_navigation.ros import messages
    bag = rosbag.Bag(str(path), "w")
    for i in range(3):
        stamp = 1.0 + i
        header = messages.header("camera", stamp)
        bag.write("/kinect_head/rgb/image_rect_color", Image(header=header, width=4, height=2, encoding="bgr8",
                                                             step=12, data=bytes(24)), rospy.Time.from_sec(stamp))
        bag.write("/kinect_head/rgb/camera_info", CameraInfo(header=header, width=4, height=2),
                  rospy.Time.from_sec(stamp))
        bag.write("/kinect_head/depth_registered/image_rect",
                  Image(header=header, width=4, height=2, encoding="32FC1", step=16, data=bytes(32)),
                  rospy.Time.from_sec(stamp))
        transform = messages.transform_msg("odom", "camera", Pose([0, 0, 1]), stamp)
        bag.write("/tf", TFMessage([transform]), rospy.Time.from_sec(stamp))
    if keep_open:
        bag.flush()
        return bag
    bag.close()
    return None


def test_bag_to_dataset_keeping_no_frame_fails_with_the_tally_and_leaves_no_dataset(tmp_path):
    write_bag(tmp_path / "no_map.bag")
    result = run("bag_to_dataset", tmp_path / "no_map.bag", tmp_path / "ds", "--world", WORLD)
    assert_refused(result, 1, "no frame kept", "no_tf 3", "--map-frame")
    assert not (tmp_path / "ds").exists()


def test_bag_to_dataset_refuses_a_drifting_tf_without_the_pose_correction(tmp_path):
    write_bag(tmp_path / "small.bag")
    result = run("bag_to_dataset", tmp_path / "small.bag", tmp_path / "ds", "--world", WORLD, "--tf-drifts")
    assert_refused(result, 2, "--tf-drifts", "--correct-pose")
    assert not (tmp_path / "ds").exists()


def test_sim_acquisition_refuses_to_carry_a_correction_it_does_not_make(tmp_path):
    result = run("sim_acquisition", "--world", WORLD, "-o", tmp_path / "ds", "--no-pose-correction", "--carry-correction")
    assert_refused(result, 2, "--carry-correction", "--no-pose-correction")
    assert not (tmp_path / "ds").exists()


def test_an_unindexed_bag_suggests_rosbag_reindex(tmp_path):
    bag = write_bag(tmp_path / "recording.bag", keep_open=True)
    shutil.copy(tmp_path / "recording.bag", tmp_path / "cut.bag")  # as a recording killed before its index
    bag.close()
    result = run("bag_to_dataset", tmp_path / "cut.bag", tmp_path / "ds", "--world", WORLD)
    assert_refused(result, 1, "rosbag reindex")
    assert not (tmp_path / "ds").exists()


def test_bench_fetch_can_refuses_through_ros_outside_the_ros_environment():
    # Before any in-process run: the ROS runs would otherwise fail only after all of those.
    env = {key: value for key, value in os.environ.items() if not key.startswith("ROS")}
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + "/usr/bin" + os.pathsep + "/bin"
    result = subprocess.run([sys.executable, os.path.join(ROOT, "bench", "bench_fetch_can.py"), "--through-ros", "1",
                             "--rearrangements", "0"], capture_output=True, text=True, timeout=120, env=env)
    assert_refused(result, 2, "--through-ros", "ROS_PACKAGE_PATH", "with_env.sh")


def test_bench_round_refit_refuses_a_recorded_round_without_its_frames_before_fine_tuning(tmp_path):
    # A refit that found a round's frames missing only after the rounds before it would have cost
    # their fine-tunes: every recorded round is checked first.
    model = tmp_path / "m0.pt"
    model.write_bytes(b"not read before the check")
    dataset = tiny_dataset(tmp_path / "old", 2)
    round_dir = tmp_path / "run" / "pr2" / "round_1"
    (round_dir / "frames").mkdir(parents=True)
    (round_dir / "next.pt").write_bytes(b"")
    (tmp_path / "run" / "pr2" / "rounds.json").write_text('[{"round": 1, "seed": 3934}]')
    result = subprocess.run([sys.executable, os.path.join(ROOT, "bench", "bench_round_refit.py"), "-o",
                             str(tmp_path / "run"), "--robots", "pr2", "--model", str(model), "--first-training", dataset],
                            capture_output=True, text=True, timeout=120)
    assert_refused(result, 1, "rounds.json records round 1", "frames_from_true_layout")
    assert not (tmp_path / "run" / "pr2" / "refit_true-layout_seed+0").exists()


def test_bench_round_refit_refuses_a_share_of_new_frames_beyond_one(tmp_path):
    # The share is a probability of a batch's frame coming from the round; above 1 the old frames'
    # share would be negative and the fine-tune's sampling would fail far into the refit.
    result = subprocess.run([sys.executable, os.path.join(ROOT, "bench", "bench_round_refit.py"), "-o",
                             str(tmp_path / "run"), "--model", str(tmp_path / "m0.pt"), "--first-training",
                             str(tmp_path), "--new-share", "1.5"], capture_output=True, text=True, timeout=120)
    assert_refused(result, 2, "--new-share", "from 0 to 1")
