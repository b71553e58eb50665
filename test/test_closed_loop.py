"""The closed loop's round: labels come from the saved map (never the truth), the next model is
written atomically, and the next round starts from it."""
import errno
import shutil

import numpy as np
import pytest
import torch

from semantic_map_navigation.closed_loop import RoundError, RoundOptions, acquire_from_map, run_round
from semantic_map_navigation.dataset.quality import confusion, scores
from semantic_map_navigation.dataset.sim_acquisition import AcquisitionOptions
from semantic_map_navigation.geometry import Pose, wrap_angle
from semantic_map_navigation.segmentation.data import load_frames

FRIDGE = "room73b2-hitachi-fiesta-refrigerator"


def few_frames(duration=40.0, **training):
    training.setdefault("hold_out_every", 0)  # the held-out places' check has tests of its own below
    return RoundOptions(acquisition=AcquisitionOptions(duration=duration), max_size=96, interval=1, batch_size=2,
                        **training)


def fridge_scores(directory, class_id):
    """(IoU, recall) of the frames' fridge labels against the simulator's truth."""
    frames, _ = load_frames([directory], ground_truth=True)
    histogram = sum(confusion(labels, gt, 5) for _, _, labels, gt in frames)
    iou, _, recall = scores(histogram)
    return iou[class_id], recall[class_id]


def test_the_labels_follow_the_saved_map_and_not_the_truth(tmp_path, room, root):
    layout = f"{root}/worlds/room73b2.yaml"  # where the fridge really stands
    moved = room.copy()
    fridge = moved.object(FRIDGE)
    fridge.pose = Pose.from_xyz_yaw(fridge.pose.position[0], fridge.pose.position[1] - 1.6, 0.0, fridge.pose.yaw)
    wrong_map = str(tmp_path / "map_fridge_moved.yaml")
    moved.save(wrong_map)
    fridge_id = room.class_id("refrigerator")
    acquire_from_map(layout, layout, "pr2", str(tmp_path / "right"), few_frames())
    acquire_from_map(wrong_map, layout, "pr2", str(tmp_path / "wrong"), few_frames())
    right_iou, right_recall = fridge_scores(str(tmp_path / "right"), fridge_id)
    wrong_iou, wrong_recall = fridge_scores(str(tmp_path / "wrong"), fridge_id)
    assert right_iou > 0.7, "a map that is right labels the fridge where it stands"
    assert wrong_recall < 0.2 and wrong_iou < 0.2, "the fridge moved in the map only is not labelled where it stands"


def test_a_round_writes_the_next_model_and_the_next_round_starts_from_it(tmp_path, root):
    world = f"{root}/worlds/room73b2.yaml"
    first_model = f"{root}/models/compact_room73b2.pt"
    first = run_round(world, world, "pr2", first_model, [], str(tmp_path / "round1"), str(tmp_path / "model1.pt"),
                      few_frames(30.0, iterations=3, lr=1e-2))
    assert first.acquisition.kept > 0 and first.train_frames > 0
    # A learning rate of ~0 keeps the weights where the round started, so they show which model that was.
    second = run_round(world, world, "pr2", first.next_model, [first.frames_dir], str(tmp_path / "round2"),
                       str(tmp_path / "model2.pt"), few_frames(30.0, iterations=1, lr=1e-12, seed=1))
    weights = [torch.load(path, weights_only=False)["state_dict"] for path in (first_model, first.next_model, second.next_model)]
    learned = [k for k in weights[0] if "running_" not in k and "num_batches" not in k]  # batch norm's statistics move anyway
    changed_by_first = max(float((weights[1][k] - weights[0][k]).abs().max()) for k in learned)
    moved_by_second = max(float((weights[2][k] - weights[1][k]).abs().max()) for k in learned)
    assert changed_by_first > 1e-4, "the first round trained"
    assert moved_by_second < 1e-6, "the second round started from the first round's model"


def test_a_round_with_two_fine_tunes_hands_on_the_average_of_their_weights(tmp_path, root):
    world = f"{root}/worlds/room73b2.yaml"
    report = run_round(world, world, "pr2", f"{root}/models/compact_room73b2.pt", [], str(tmp_path / "round"),
                       str(tmp_path / "next.pt"), few_frames(30.0, iterations=2, lr=1e-2, fine_tunes=2))
    training = tmp_path / "round" / "training"
    members = [torch.load(training / f"fine_tune_{i}" / "best.pt", weights_only=False) for i in (0, 1)]
    assert [member["training"]["seed"] for member in members] == [0, 1], "the members run with successive seeds"
    handed_on = torch.load(tmp_path / "next.pt", weights_only=False)["state_dict"]
    name = "stem.0.0.weight"
    assert float((members[0]["state_dict"][name] - members[1]["state_dict"][name]).abs().max()) > 1e-5, \
        "two seeds train two networks"
    torch.testing.assert_close(handed_on[name], (members[0]["state_dict"][name] + members[1]["state_dict"][name]) / 2)
    assert 0.0 <= report.best_val_mean_iu <= 1.0, "the average is validated"


def test_a_round_fits_the_next_models_class_offsets_on_its_own_frames_only_when_asked(tmp_path, root):
    world = f"{root}/worlds/room73b2.yaml"
    model = f"{root}/models/compact_room73b2.pt"
    plain = run_round(world, world, "pr2", model, [], str(tmp_path / "plain"), str(tmp_path / "plain.pt"),
                      few_frames(20.0, iterations=1))
    assert plain.calibration is None
    assert "logit_offsets" not in torch.load(plain.next_model, weights_only=False), "fine-tuning writes no offsets"
    calibrated = run_round(world, world, "pr2", model, [plain.frames_dir], str(tmp_path / "calibrated"),
                           str(tmp_path / "calibrated.pt"), few_frames(20.0, iterations=1, calibrate=True))
    state = torch.load(calibrated.next_model, weights_only=False)
    assert len(state["logit_offsets"]) == len(state["class_names"]) and state["logit_offsets"][0] == 0.0
    # fitted on this round's frames alone, not on the old ones the fine-tune also saw
    assert state["calibration"]["datasets"] == ["frames"]
    assert state["calibration"]["frames"] == calibrated.acquisition.kept
    assert calibrated.calibration.mean_iu_after >= calibrated.calibration.mean_iu_before


def test_a_round_ignores_the_labels_of_an_object_the_map_has_where_the_model_sees_none(tmp_path, room, root):
    layout = f"{root}/worlds/room73b2.yaml"
    model = f"{root}/models/compact_rgbd_room73b2.pt"
    moved = room.copy()  # the map's fridge 1.6 m from where it stands, as a task that never looked leaves it
    fridge = moved.object(FRIDGE)
    fridge.pose = Pose.from_xyz_yaw(fridge.pose.position[0], fridge.pose.position[1] - 1.6, 0.0, fridge.pose.yaw)
    wrong_map = str(tmp_path / "map_fridge_moved.yaml")
    moved.save(wrong_map)
    fridge_id = room.class_id("refrigerator")
    for name, saved_map in (("right", layout), ("wrong", wrong_map)):
        acquire_from_map(saved_map, layout, "pr2", str(tmp_path / name), few_frames())

    def round_on(name, min_label_recall, min_map_agreement=0.0):
        # frames at their own size: the model sees little in small copies
        options = RoundOptions(iterations=1, interval=1, batch_size=2, min_label_recall=min_label_recall,
                               min_map_agreement=min_map_agreement, hold_out_every=0)
        work = tmp_path / f"round_{name}_{min_label_recall}_{min_map_agreement}"
        return run_round(layout, layout, "pr2", model, [], str(work), str(tmp_path / f"{name}.pt"), options,
                         frames_dir=str(tmp_path / name))
    right, wrong = round_on("right", 0.1).vetting, round_on("wrong", 0.1).vetting
    assert right.recall[fridge_id] > 0.3 and "refrigerator" not in right.ignored
    assert wrong.recall[fridge_id] < 0.1, "the model sees no fridge where the wrong map labels one"
    assert "refrigerator" in wrong.ignored
    assert round_on("wrong", 0.0).vetting is None, "without a share the round trains on the labels as made"
    # the agreement alone vets nothing, and it is lower where the fridge's labels are wrong
    right_as_made, wrong_as_made = (round_on(name, 0.0, 0.01).vetting for name in ("right", "wrong"))
    assert right_as_made.ignored == [] and wrong_as_made.ignored == []
    assert wrong_as_made.agreement < right_as_made.agreement - 0.05
    # and vetting takes the fridge's wrong labels out of what the agreement judges
    assert wrong.agreement > wrong_as_made.agreement


def test_a_fine_tune_that_loses_on_the_held_out_places_leaves_the_round_with_the_model_it_started_from(tmp_path, root):
    world = f"{root}/worlds/room73b2.yaml"
    model = f"{root}/models/compact_rgbd_room73b2.pt"
    # a learning rate that wrecks the network: what a round must never hand on
    options = RoundOptions(acquisition=AcquisitionOptions(duration=60.0), iterations=2, interval=1, batch_size=2,
                           lr=1.0, hold_out_every=2)
    report = run_round(world, world, "pr2", model, [], str(tmp_path / "round"), str(tmp_path / "next.pt"), options)
    assert report.check.places >= 2 and 0 < report.check.held_out < report.acquisition.kept
    assert report.check.mean_iu_after < report.check.mean_iu_before
    assert report.kept_model and not report.check.passed
    assert (tmp_path / "next.pt").read_bytes() == open(model, "rb").read(), "the next model is the current one"
    assert not (tmp_path / "round" / "training" / "best.pt").exists(), "no fine-tune on every frame followed"


def test_a_fine_tune_that_gains_on_the_held_out_places_is_followed_by_one_on_every_frame(tmp_path, root, monkeypatch):
    import semantic_map_navigation.closed_loop as closed_loop
    world = f"{root}/worlds/room73b2.yaml"
    trained_on, graded = [], iter([0.5, 0.6])  # before, then after: a gain
    real_train = closed_loop._train

    def spy(model, state, frames, new, training_dir, options):
        trained_on.append({frame[0] for frame in frames})
        return real_train(model, state, frames, new, training_dir, options)
    monkeypatch.setattr(closed_loop, "_train", spy)
    monkeypatch.setattr(closed_loop, "held_out_mean_iu", lambda segmenter, frames, count: next(graded))
    report = run_round(world, world, "pr2", f"{root}/models/compact_room73b2.pt", [], str(tmp_path / "round"),
                       str(tmp_path / "next.pt"), few_frames(60.0, iterations=1, hold_out_every=2))
    assert report.check.passed and not report.kept_model
    without_held, every_frame = trained_on
    assert len(every_frame) == report.acquisition.kept
    assert len(every_frame - without_held) == report.check.held_out > 0, "the check trained without the held-out frames"
    assert report.train_frames + report.val_frames == report.acquisition.kept


def test_a_round_keeps_the_model_it_started_from_when_the_map_is_wrong_as_a_whole(tmp_path, root, monkeypatch):
    import semantic_map_navigation.closed_loop as closed_loop
    world = f"{root}/worlds/room73b2.yaml"
    model = f"{root}/models/compact_room73b2.pt"
    judged = []

    def agreeing_by(share):
        def agreement(pairs, class_count):
            judged.append(len(list(pairs)))
            return share
        return agreement
    monkeypatch.setattr(closed_loop, "map_agreement", agreeing_by(0.3))
    options = few_frames(30.0, iterations=1, min_map_agreement=0.5, hold_out_every=2)
    report = run_round(world, world, "pr2", model, [], str(tmp_path / "round"), str(tmp_path / "next.pt"), options)
    assert judged == [report.acquisition.kept], "the agreement is judged on the round's frames"
    assert report.vetting.agreement == 0.3 and not report.vetting.trusted and report.kept_model
    assert "wrong as a whole" in report.vetting.line()
    assert report.check is None and report.train_frames == 0, "neither the check nor a fine-tune ran"
    assert (tmp_path / "next.pt").read_bytes() == open(model, "rb").read(), "the next model is the current one"
    monkeypatch.setattr(closed_loop, "map_agreement", agreeing_by(0.6))
    report = run_round(world, world, "pr2", model, [], str(tmp_path / "round2"), str(tmp_path / "next2.pt"),
                       few_frames(30.0, iterations=1, min_map_agreement=0.5))
    assert report.vetting.trusted and not report.kept_model and report.train_frames > 0


def test_a_failed_write_keeps_the_earlier_next_model(tmp_path, root, monkeypatch):
    world = f"{root}/worlds/room73b2.yaml"
    target = tmp_path / "next.pt"
    target.write_bytes(b"the earlier model")

    def disk_full(source, destination):
        with open(destination, "wb") as stream:
            stream.write(b"half")
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(shutil, "copyfile", disk_full)
    with pytest.raises(OSError):
        run_round(world, world, "pr2", f"{root}/models/compact_room73b2.pt", [], str(tmp_path / "round"), str(target),
                  few_frames(20.0, iterations=1))
    assert target.read_bytes() == b"the earlier model"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["next.pt", "round"], "no temporary file is left behind"


def test_a_round_without_a_fine_tune_is_refused_when_its_options_are_made():
    with pytest.raises(RoundError, match="fine_tunes: 0: a round needs at least one fine-tune"):
        RoundOptions(fine_tunes=0)


def test_a_round_never_mixes_its_frames_into_an_earlier_acquisition(tmp_path, root):
    world = f"{root}/worlds/room73b2.yaml"
    (tmp_path / "round" / "frames").mkdir(parents=True)
    with pytest.raises(RoundError, match="frames: exists already"):
        run_round(world, world, "pr2", f"{root}/models/compact_room73b2.pt", [], str(tmp_path / "round"),
                  str(tmp_path / "next.pt"), few_frames(20.0, iterations=1))


def test_moving_around_alternates_the_pan_sweep():
    from semantic_map_navigation.coverage import MovingAroundOptions, waypoint_views
    views = waypoint_views(0.0, 0, MovingAroundOptions(headings=2, pan_angles=(-0.5, 0.5), tilt_angles=(0.3,)))
    assert [heading for heading, _ in views] == pytest.approx([0.0, np.pi])
    assert [looks for _, looks in views] == [[(-0.5, 0.3), (0.5, 0.3)], [(0.5, 0.3), (-0.5, 0.3)]]


def test_a_map_that_blocks_the_start_still_gives_waypoints_to_move_around(room):
    from semantic_map_navigation.coverage import NoWaypoint, coverage_waypoints, moving_around_waypoints
    blocked = room.copy()
    table = blocked.object("room73b2-karimoku-table")
    start = blocked.robot_start.position
    table.pose = Pose.from_xyz_yaw(start[0], start[1], 0.0, 0.0)  # a saved map that puts the table on the robot
    with pytest.raises(NoWaypoint):
        coverage_waypoints(blocked, 1.0, 0.35)
    waypoints = moving_around_waypoints(blocked, 1.0, 0.35)
    assert len(waypoints) >= 5
    assert all(np.hypot(x - start[0], y - start[1]) > 0.5 for x, y, _ in waypoints), "none under the table"


def test_the_round_puts_the_maps_furniture_where_its_frames_show_it(tmp_path, room, root):
    """A saved map with the fridge 0.35 m and 15 deg off (as a drifted belief saves it): the round's
    first acquisition moves it back to where it stands, and its labels follow."""
    from semantic_map_navigation.closed_loop import refined_map
    from semantic_map_navigation.world import load_world
    layout = f"{root}/worlds/room73b2.yaml"
    off = room.copy()
    fridge = off.object(FRIDGE)
    fridge.pose = Pose.from_xyz_yaw(fridge.pose.position[0] + 0.25, fridge.pose.position[1] - 0.25, 0.0,
                                    fridge.pose.yaw + np.radians(15.0))
    off_map = str(tmp_path / "map_fridge_off.yaml")
    off.save(off_map)
    work = tmp_path / "round"
    work.mkdir()
    labelled_from, report = refined_map(off_map, layout, "pr2", str(work), few_frames())
    truth = room.object_pose(FRIDGE)
    found = load_world(labelled_from).object_pose(FRIDGE)
    assert np.linalg.norm(found.position[:2] - truth.position[:2]) < 0.05, [r.line() for r in report]
    assert abs(np.degrees(wrap_angle(found.yaw - truth.yaw))) < 3.0
    acquire_from_map(labelled_from, layout, "pr2", str(tmp_path / "refined"), few_frames())
    acquire_from_map(off_map, layout, "pr2", str(tmp_path / "as_saved"), few_frames())
    fridge_id = room.class_id("refrigerator")
    assert fridge_scores(str(tmp_path / "refined"), fridge_id)[0] > fridge_scores(str(tmp_path / "as_saved"), fridge_id)[0] + 0.1


def test_furniture_that_its_points_do_not_show_stays_where_the_map_has_it(room):
    from semantic_map_navigation.dataset.map_refinement import refine_map
    floor_and_walls = np.array([[x, y, z] for x in np.linspace(0.5, 5.5, 30) for y in (-2.5, 2.5)
                                for z in np.linspace(0.0, 2.0, 10)])
    refined, report = refine_map(room, floor_and_walls)
    assert {r.name for r in report} == {"room73b2-hitachi-fiesta-refrigerator", "room73b2-karimoku-table",
                                        "room73b2-hrp2-parts-drawer"}
    assert all(r.reason and "points near the estimate" in r.reason for r in report), [r.line() for r in report]
    for r in report:
        assert np.allclose(refined.object_pose(r.name).position, room.object_pose(r.name).position)


def test_the_round_finds_furniture_the_map_keeps_metres_off_where_the_model_sees_it(tmp_path, room, root):
    """A saved map that keeps the drawer 4.3 m from where it stands (the task never looks for it):
    beyond the search around the map's estimate, the shipped model's drawer pixels find it."""
    from semantic_map_navigation.closed_loop import refined_map
    from semantic_map_navigation.world import load_world
    drawer = "room73b2-hrp2-parts-drawer"
    layout = f"{root}/worlds/room73b2.yaml"
    off = room.copy()
    off.object(drawer).pose = Pose.from_xyz_yaw(1.5, 0.5, 0.0, 0.3)
    off_map = str(tmp_path / "map_drawer_off.yaml")
    off.save(off_map)
    truth = room.object_pose(drawer)
    model = f"{root}/models/compact_rgbd_room73b2.pt"
    found = {}
    for sighted in (False, True):
        work = tmp_path / f"round_{sighted}"
        work.mkdir()
        labelled_from, report = refined_map(off_map, layout, "pr2", str(work), few_frames(sighted_refinement=sighted), model)
        found[sighted] = (load_world(labelled_from).object_pose(drawer), [r.line() for r in report])
    assert np.linalg.norm(found[False][0].position[:2] - truth.position[:2]) > 1.0, found[False][1]
    assert np.linalg.norm(found[True][0].position[:2] - truth.position[:2]) < 0.1, found[True][1]
