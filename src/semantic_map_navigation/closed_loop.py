"""One round of the paper's closed loop (its Fig. 1): the semantic map saved at the end of a task in
a new layout is the annotated world that labels the robot's next frames there; the current model
is fine-tuned on the old frames plus these; the next model is saved (atomically), and the next
round starts from it.  The labels come from the map only, never from the simulator's truth, so a
map that failed to relocate an object teaches the model its mistake, as it would on the robot.
Before the frames are kept, a first acquisition's depth puts the map's furniture where it stands
(dataset/map_refinement): the robot's own points, never the truth."""
import os
import shutil
import tempfile
from dataclasses import dataclass, field

import numpy as np

from .atomic_file import replace_atomically
from .dataset.frame_filter import FrameFilter
from .dataset.map_refinement import pooled_frames, refine_map
from .dataset.sim_acquisition import AcquisitionOptions, acquire_in_sim
from .dataset.writer import DatasetError, DatasetWriter, read_dataset, world_digest
from .robot_profile import load_profile
from .segmentation.calibration import calibrate_checkpoint
from .segmentation.checkpoint import load_checkpoint
from .segmentation.data import MEAN_BGR, STD_BGR, load_frames, split
from .segmentation.inference import Segmenter
from .segmentation.held_out_places import PlaceCheck, camera_positions, frame_places, held_out_mask, held_out_mean_iu
from .segmentation.label_vetting import doubted_classes, label_recall, map_agreement, without_classes
from .segmentation.inputs import normalisation
from .segmentation.train import Trainer, TrainOptions, device_for, evaluate
from .segmentation.weight_soup import save_average
from .sim.simulator import SimConfig
from .world import load_world


class RoundError(RuntimeError):
    """A round that cannot produce a next model (no frames, classes that disagree)."""


@dataclass
class RoundOptions:
    iterations: int = 1000  # fine-tuning iterations
    interval: int = 100  # validation (and best-checkpoint) interval
    lr: float = 5e-4
    batch_size: int = 8
    seed: int = 0
    max_size: int = 500  # frames scaled to at most this, as train_fcn --max-size
    validation_share: float = 0.2
    # Share of each batch drawn from this round's frames: the new layout is what the round is for,
    # while the old frames keep the model from forgetting the others (no share: uniform over all).
    new_share: float = 0.5
    width: int = 320
    height: int = 240
    acquisition: AcquisitionOptions = field(default_factory=AcquisitionOptions)
    # Acquisitions whose frames first put the map's furniture where they show it (refined_map),
    # before the one whose frames are kept; 0 labels from the saved map as it is.
    refine_passes: int = 1
    # An object the refinement does not find around the map's estimate is looked for where the
    # current model sees its class in those frames (map_refinement.refine_map's labels): the task
    # never looks for the drawer, which the map then keeps metres from where it stands.  On three
    # recorded rounds with such a drawer the labels went 0.718 -> 0.971, 0.761 -> 0.973 and 0.758
    # -> 0.958; on nine with a right one they did not change (models/README.md, "Furniture looked
    # for where the model sees it").
    sighted_refinement: bool = True
    # Fit the next model's class offsets on the round's own frames (calibration.calibrate_checkpoint,
    # what calibrate_fcn does): fine-tuning writes a network without offsets.
    calibrate: bool = False
    # Above 0: a class of whose map-labelled pixels in the round's frames the current model calls
    # fewer than this share by their class is doubted (segmentation/label_vetting), and its labels
    # and the pixels the model gives it are ignored for the round.  0 trains on the labels as made.
    # 0.1 was set on three rounds; on five later rounds of each robot every round it acted on gained
    # by it (models/README.md, "label vetting").  0.45 lost to it on five more: it also ignored a
    # door whose labels were two-thirds right, and the rest of the door then taught background.
    min_label_recall: float = 0.1
    # A doubted class is ignored where the current model calls it and where it gives the class at
    # least this probability (label_vetting.doubted_pixels; above 1: only where it calls it).  0.05
    # was read off five rounds that ignored the drawer: where the model called it, 68-100 % of the
    # real drawer was ignored and the rest taught background; at 0.05, 98-100 %, at the cost of
    # 0.4-1.7 % of the background (models/README.md, "label vetting").
    doubt_probability: float = 0.05
    # Above 0: the round keeps the current model when it agrees with the map's labels of the round's
    # frames, those vetting left, by a mean IU under this (label_vetting.map_agreement): the map is
    # then wrong as a whole, not in one class.  0.5 was set on the 30 rounds recorded in layouts
    # 3934-3951: 0.42 where the humanoid's map was worst (3948, label IoU 0.452, its fine-tune -0.06
    # by the truth), 0.67-0.94 in the others (models/README.md, "a map wrong as a whole").
    min_map_agreement: float = 0.5
    # Above 0: the frames of every this-many-th place of the round (held_out_places) are held out, a
    # fine-tune without them is judged on them against the current model, and the round keeps the
    # current model unless that fine-tune gains there; otherwise the fine-tune on every frame runs.
    # Frames belong to one place when their cameras are within place_radius m of its first frame.
    hold_out_every: int = 3
    place_radius: float = 0.6
    # The held-out mean IU a fine-tune may lose and still be kept (PlaceCheck.tolerance; 0: it must gain).
    # 0.03 was read off four refusals (layouts 3929-3944): it keeps the two of the worst maps.  On the
    # four refusals of fresh rounds since (3946-3950), all within 0.03, the refused fine-tunes gained
    # +0.013 on average by the truth in the round's layout (+0.079, +0.054; -0.021, -0.062 where the
    # map was worst) and +0.036 in the next (models/README.md, "the check's refusals").
    hold_out_tolerance: float = 0.03
    # Above 0: each fine-tune keeps the moving average of its weights at this decay per iteration
    # (TrainOptions.average_decay) rather than its last step's network.
    average_decay: float = 0.0
    # Above 1: each fine-tune (the held-out check's too) runs this many times, with seeds seed,
    # seed + 1, ..., on the same split, and the next model is the uniform average of their weights
    # (segmentation/weight_soup), so that a round's figure depends less on one seed's last batches.
    fine_tunes: int = 1

    def __post_init__(self):
        if self.fine_tunes < 1:
            raise RoundError(f"fine_tunes: {self.fine_tunes}: a round needs at least one fine-tune")


@dataclass
class RoundReport:
    frames_dir: str
    acquisition: object  # sim_acquisition.AcquisitionReport, or None when the frames were acquired elsewhere
    train_frames: int
    val_frames: int
    best_val_mean_iu: float  # on the self-labelled validation split
    next_model: str
    labelled_from: str = ""  # the map the frames were labelled from (the saved one, or refined from it)
    refinement: list = field(default_factory=list)  # map_refinement.ObjectRefinement per object, last pass
    calibration: object = None  # calibration.Calibration on the round's frames, when options.calibrate
    vetting: object = None  # LabelVetting of the round's frames, when options.min_label_recall or min_map_agreement > 0
    check: object = None  # held_out_places.PlaceCheck, when options.hold_out_every > 0 and two places or more
    kept_model: bool = False  # the next model is the one the round started from (FineTune.kept_model)


@dataclass
class FineTune:
    train_frames: int  # 0 when the model was kept (an untrusted map, or the held-out places)
    val_frames: int
    best_val_mean_iu: float  # NaN when the model was kept
    vetting: object  # LabelVetting, or None
    check: object  # PlaceCheck, or None

    @property
    def kept_model(self):
        """Whether the next model is the current one: the map's labels were not trusted, or the
        fine-tune did not pass the held-out places' check."""
        untrusted = self.vetting is not None and not self.vetting.trusted
        return untrusted or (self.check is not None and not self.check.passed)


@dataclass
class LabelVetting:
    recall: list  # per class, the share of its map-labelled pixels the current model calls by it
    ignored: list  # the names of the doubted classes, whose labels the round ignored
    agreement: float = float("nan")  # label_vetting.map_agreement of the current model with the labels left
    min_agreement: float = 0.0  # RoundOptions.min_map_agreement

    @property
    def trusted(self):
        """Whether the round learns from the map's labels: the current model agrees with them by at
        least min_agreement (a NaN agreement, nothing labelled, is left to the fine-tune)."""
        return not self.agreement < self.min_agreement

    def line(self):
        recall = ", ".join(f"{share:.2f}" for share in self.recall)
        verdict = "" if self.trusted else (f"; under {self.min_agreement:.2f}: the map is wrong as a whole, "
                                           "the round keeps the model it started from")
        return (f"the current model calls {recall} of each class's map labels by it; ignored: "
                f"{', '.join(self.ignored) or 'none'}; it agrees with the labels left by a mean IU of "
                f"{self.agreement:.3f}{verdict}")


def acquire_from_map(saved_map, layout, robot, frames_dir, options=None):
    """Move around `layout` (the world the simulator renders) labelling frames from the saved map
    `saved_map` into `frames_dir`.  Returns the AcquisitionReport; RoundError when nothing was kept."""
    options = options or RoundOptions()
    annotated, real = load_world(saved_map), load_world(layout)
    frame_filter = FrameFilter()
    writer = DatasetWriter(frames_dir, annotated.classes, frame_filter.options,
                           source=f"sim_acquisition: {os.path.basename(layout)}, labelled from {os.path.basename(saved_map)}",
                           labeller="points", world_digest=world_digest(saved_map))
    config = SimConfig(width=options.width, height=options.height, seed=options.acquisition.seed)
    report = acquire_in_sim(real, annotated, load_profile(robot), writer, options.acquisition, config, frame_filter)
    if report.kept == 0:
        writer.discard_if_empty()
        raise RoundError(f"{layout}: the acquisition kept no frame ({report.line()})")
    return report


def refined_map(saved_map, layout, robot, work_dir, options=None, model=None):
    """(the map file to label from, [ObjectRefinement] of the last pass): `options.refine_passes`
    times, frames acquired in `layout` from the current map (then discarded) register its furniture
    (dataset/map_refinement), where checkpoint `model` (when given, and options.sighted_refinement)
    sees its class too; the result is written to work_dir/map_refined.yaml."""
    options = options or RoundOptions()
    segmenter = Segmenter.from_checkpoint(model) if model is not None and options.sighted_refinement else None
    current, report = saved_map, []
    for _ in range(options.refine_passes):
        with tempfile.TemporaryDirectory(prefix="refine_pass_") as scratch:
            frames = os.path.join(scratch, "frames")
            acquire_from_map(current, layout, robot, frames, options)
            pooled = pooled_frames(frames, segmenter=segmenter)
            world, report = refine_map(load_world(current), pooled.points, labels=pooled.labels)
        current = os.path.join(work_dir, "map_refined.yaml")
        world.save(current)
    return current, report


def vet_labels(model, frames, new, class_names, min_recall, min_probability, min_agreement=0.0):
    """(frames, LabelVetting): the frames named in `new` (this round's) with the labels of doubted
    classes ignored (segmentation/label_vetting), judged by checkpoint `model`'s probabilities, and
    how far the model agrees with the labels left."""
    segmenter = Segmenter.from_checkpoint(model)
    probabilities = {name: segmenter.network_probabilities(image) for name, image, _ in frames if name in new}
    predicted = {name: Segmenter.labels_of(shares) for name, shares in probabilities.items()}
    recall = label_recall(((labels, predicted[name]) for name, _, labels in frames if name in new), len(class_names))
    doubted = doubted_classes(recall, min_recall)
    if doubted:
        frames = [(name, image, without_classes(labels, probabilities[name], doubted, min_probability)
                   if name in new else labels) for name, image, labels in frames]
    agreement = map_agreement(((labels, predicted[name]) for name, _, labels in frames if name in new), len(class_names))
    return frames, LabelVetting([float(share) for share in recall], [class_names[c] for c in doubted], agreement,
                                min_agreement)


def fine_tune(model, datasets, training_dir, next_model, options=None):
    """Fine-tune checkpoint `model` on `datasets` (the last one this round's) in `training_dir`; the
    best checkpoint by validation mean IU is copied to `next_model` atomically.  With
    options.hold_out_every, a first fine-tune without some places' frames is judged on them
    (segmentation/held_out_places); when it does not gain there, `model` itself is copied to
    `next_model` and no second fine-tune runs.  Returns a FineTune."""
    options = options or RoundOptions()
    _, state = load_checkpoint(model)
    kind = state["input_kind"]
    frames, class_names = load_frames(datasets, max_size=options.max_size, input_kind=kind)
    _, new_names = read_dataset(datasets[-1])
    new_frames = [frame[0] for frame in frames[len(frames) - len(new_names):]]
    new = set(new_frames)
    if list(class_names) != list(state["class_names"]):
        raise RoundError(f"{model}: trained for classes {state['class_names']}, the frames have {list(class_names)}")
    vetting = None
    if options.min_label_recall > 0 or options.min_map_agreement > 0:
        frames, vetting = vet_labels(model, frames, new, class_names, options.min_label_recall,
                                     options.doubt_probability, options.min_map_agreement)
        if not vetting.trusted:
            replace_atomically(next_model, lambda temporary: shutil.copyfile(model, temporary), suffix=".pt")
            return FineTune(0, 0, float("nan"), vetting, None)
    check = None
    if options.hold_out_every > 0:
        places = frame_places(camera_positions(datasets[-1], new_names), options.place_radius)
        held = held_out_mask(places, options.hold_out_every)
        if held.any():
            check = check_on_held_out_places(model, state, frames, new, set(np.array(new_frames)[held]),
                                             int(places.max()) + 1, class_names,
                                             os.path.join(training_dir, "held_out_check"), options)
            if not check.passed:
                replace_atomically(next_model, lambda temporary: shutil.copyfile(model, temporary), suffix=".pt")
                return FineTune(0, 0, float("nan"), vetting, check)
    train, val, best = _train(model, state, frames, new, training_dir, options)
    replace_atomically(next_model, lambda temporary: shutil.copyfile(os.path.join(training_dir, "best.pt"), temporary),
                       suffix=".pt")
    return FineTune(train, val, best, vetting, check)


def check_on_held_out_places(model, state, frames, new, held, places, class_names, training_dir, options):
    """PlaceCheck: `model` fine-tuned on `frames` without the `held` ones (names), and both models'
    mean IU on the held frames' labels; `places` is how many places the round's frames came from."""
    _train(model, state, [frame for frame in frames if frame[0] not in held], new - held, training_dir, options)
    held_frames = [frame for frame in frames if frame[0] in held]
    before, after = (held_out_mean_iu(Segmenter.from_checkpoint(path), held_frames, len(class_names))
                     for path in (model, os.path.join(training_dir, "best.pt")))
    return PlaceCheck(places, len(held_frames), before, after, options.hold_out_tolerance)


def _train(model, state, frames, new, training_dir, options):
    """(train frames, validation frames, best validation mean IU) of a fine-tune of `model` on
    `frames`, the names in `new` (this round's) drawn options.new_share of each batch; its best.pt
    is in `training_dir`.  With options.fine_tunes above 1, the members' runs are in
    `training_dir`/fine_tune_<i> and best.pt is the average of their best.pt, validated alike."""
    train_frames, val_frames = split(frames, options.validation_share, options.seed)
    if not train_frames or not val_frames:
        raise RoundError(f"{len(frames)} frame(s) are too few to fine-tune on (training and validation need one each)")
    os.makedirs(training_dir, exist_ok=True)
    weights = None
    is_new = np.array([frame[0] in new for frame in train_frames])
    if options.new_share is not None and 0 < is_new.sum() < len(train_frames):
        weights = np.where(is_new, options.new_share / is_new.sum(), (1.0 - options.new_share) / (~is_new).sum())
    if options.fine_tunes == 1:
        best = _run_trainer(model, state, train_frames, val_frames, weights, training_dir, options.seed, options)
        return len(train_frames), len(val_frames), best
    members = [os.path.join(training_dir, f"fine_tune_{i}") for i in range(options.fine_tunes)]
    for i, member in enumerate(members):
        _run_trainer(model, state, train_frames, val_frames, weights, member, options.seed + i, options)
    best = validated_average([os.path.join(member, "best.pt") for member in members], val_frames, state,
                             os.path.join(training_dir, "best.pt"))
    return len(train_frames), len(val_frames), best


def _run_trainer(model, state, train_frames, val_frames, weights, training_dir, seed, options):
    """Best validation mean IU of one fine-tune of `model`, seeded `seed`, whose best.pt is in `training_dir`."""
    os.makedirs(training_dir, exist_ok=True)
    training = TrainOptions(model=state["model_name"], iterations=options.iterations, interval=options.interval,
                            batch_size=options.batch_size, lr=options.lr, seed=seed, fine_tune=model,
                            input_kind=state["input_kind"], average_decay=options.average_decay,
                            scale=tuple(state.get("training", {}).get("scale", (1.0, 1.0))))
    best = Trainer(training, train_frames, val_frames, state["class_names"], training_dir, progress=False,
                   sample_weights=weights).run()
    if not os.path.exists(os.path.join(training_dir, "best.pt")):
        raise RoundError(f"{training_dir}: the fine-tune wrote no best.pt")
    return best


def validated_average(member_paths, val_frames, state, output):
    """Validation mean IU of the average of checkpoints `member_paths`, written to `output`."""
    save_average(member_paths, output)
    device = device_for()
    network, _ = load_checkpoint(output, device=device)
    mean, std = normalisation(state["input_kind"], MEAN_BGR, STD_BGR)
    _, scores = evaluate(network, val_frames, len(state["class_names"]), device, mean=mean, std=std)
    return float(scores[2])


def run_round(saved_map, layout, robot, model, old_datasets, work_dir, next_model, options=None, frames_dir=None):
    """One round.  With `frames_dir` given (frames acquired on the robot, labelled from the saved
    map by acquisition.launch), the acquisition is skipped and those frames are used."""
    options = options or RoundOptions()
    acquisition, labelled_from, refinement = None, saved_map, []
    if frames_dir is None:
        frames_dir = os.path.join(work_dir, "frames")
        if os.path.exists(frames_dir):
            raise RoundError(f"{frames_dir}: exists already; a round acquires into a new directory")
        os.makedirs(work_dir, exist_ok=True)
        labelled_from, refinement = refined_map(saved_map, layout, robot, work_dir, options, model)
        acquisition = acquire_from_map(labelled_from, layout, robot, frames_dir, options)
    elif not os.path.isdir(frames_dir):
        raise DatasetError(f"{frames_dir}: no such dataset directory")
    tuned = fine_tune(model, list(old_datasets) + [frames_dir], os.path.join(work_dir, "training"), next_model, options)
    calibration = None
    if options.calibrate and not tuned.kept_model:  # offsets fitted anew would change the model kept
        calibration, _, _ = calibrate_checkpoint(next_model, [frames_dir], next_model)
    return RoundReport(frames_dir, acquisition, tuned.train_frames, tuned.val_frames, tuned.best_val_mean_iu, next_model,
                       labelled_from, refinement, calibration, tuned.vetting, tuned.check, tuned.kept_model)
