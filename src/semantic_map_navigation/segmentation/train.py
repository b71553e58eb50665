"""Training loop: Adam, gradient clipping by total L2 norm, evaluation and checkpoints every
`interval` iterations, the best checkpoint kept by validation mean IU, resumable, with a CSV log
and a learning-curve plot (the paper's Fig. 5).  Runs on CUDA when present, else the CPU, and
under torchrun with DistributedDataParallel (gloo on CPU, nccl on GPUs)."""
import csv
import os
import time
from dataclasses import asdict, dataclass

import numpy as np
import torch
import torch.distributed as dist
from torch.nn import functional as F
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn
from tqdm import tqdm

from ..atomic_file import atomic_open, replace_atomically
from .checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from .data import IGNORE, MEAN_BGR, STD_BGR, Augmenter, batch
from .inputs import INPUT_KINDS, normalisation
from .metrics import confusion_histogram, label_accuracy_score
from .models import make_model

LOG_FIELDS = ["iteration", "split", "loss", "acc", "acc_cls", "mean_iu", "fwavacc", "seconds"]


@dataclass
class TrainOptions:
    model: str = "compact"
    iterations: int = 5000
    interval: int = 100  # evaluate and checkpoint every this many iterations
    batch_size: int = 1
    lr: float = 1e-5  # the paper's Adam alpha for the VGG16 models
    beta1: float = 0.9
    weight_decay: float = 0.0  # the paper's 5e-4 is an option
    clip_norm: float = 5.0  # total L2 norm of the gradients
    flip: bool = True
    jitter: float = 0.15
    seed: int = 0
    initial_weights: str = ""  # a local VGG16 state dict for the fcn models
    fine_tune: str = ""  # a checkpoint of this package whose weights the run starts from (fresh optimizer)
    input_kind: str = "rgb"  # "rgb" | "rgbd" (segmentation/inputs.py); RGB-D for the compact model only
    scale: tuple = (1.0, 1.0)  # random scale range of the augmentation (crop or pad back to size)
    balance_classes: float = 0.0  # power of the median frequency balancing weights (0: off, 1: SegNet's)
    # Above 0: what is validated and kept as best.pt is the exponential moving average of the
    # weights and batch-norm statistics at this decay per iteration (torch's AveragedModel), not the
    # last step's network.  A short fine-tune at a constant rate ends where its last few batches of
    # eight left it: a closed-loop round refitted with another seed moved by up to 0.1 mean IU.
    average_decay: float = 0.0


def clip_gradients(model, max_norm):
    """Scale all gradients together so their total L2 norm is at most max_norm; returns the norm before."""
    return float(torch.nn.utils.clip_grad_norm_(model.parameters(), max_norm))


def fine_tune_weights(path, model_name, class_names, input_kind="rgb"):
    """The state dict of checkpoint `path`, refused (CheckpointError) unless it holds a `model_name`
    model of `input_kind` trained for `class_names`, so a fine-tune never starts from an unrelated network."""
    _, state = load_checkpoint(path, input_kind=input_kind)
    if state["model_name"] != model_name:
        raise CheckpointError(f"{path}: holds a '{state['model_name']}' model; this run trains '{model_name}'")
    if list(state["class_names"]) != list(class_names):
        raise CheckpointError(f"{path}: trained for classes {state['class_names']}, these frames have {list(class_names)}")
    return state["state_dict"]


def device_for(rank=0):
    return torch.device(f"cuda:{rank % torch.cuda.device_count()}") if torch.cuda.is_available() else torch.device("cpu")


def median_frequency_weights(frames, class_count, power=1.0):
    """Loss weights (median(freq) / freq_c) ** power over the frames' labelled pixels (SegNet's
    median frequency balancing at power 1), so that the background, most of every image, does not
    drown the objects (a door in a wall was otherwise never predicted)."""
    counts = np.zeros(class_count)
    for frame in frames:
        labels = frame[2]
        counts += np.bincount(labels[labels != IGNORE].ravel(), minlength=class_count)[:class_count]
    frequency = counts / max(counts.sum(), 1.0)
    present = frequency > 0
    weights = np.ones(class_count)
    weights[present] = (np.median(frequency[present]) / frequency[present]) ** power
    return torch.tensor(weights, dtype=torch.float32)


def model_kwargs(options):
    if options.input_kind != "rgb" and options.model != "compact":
        raise ValueError(f"input kind '{options.input_kind}' is for the compact model, not '{options.model}'")
    kwargs = {} if options.input_kind == "rgb" else {"in_channels": INPUT_KINDS[options.input_kind]}
    return kwargs


def evaluate(model, frames, class_count, device, batch_size=4, mean=MEAN_BGR, std=STD_BGR):
    """Mean loss and label_accuracy_score over frames."""
    model.eval()
    histogram = np.zeros((class_count, class_count), dtype=np.int64)
    losses = []
    with torch.no_grad():
        for start in range(0, len(frames), batch_size):
            images, labels = batch(frames, range(start, min(start + batch_size, len(frames))), None, mean, std)
            images, labels = images.to(device), labels.to(device)
            logits = model(images)
            losses.append(float(F.cross_entropy(logits, labels, ignore_index=IGNORE)))
            prediction = logits.argmax(1).cpu().numpy()
            truth = labels.cpu().numpy()
            histogram += confusion_histogram(np.where(truth == IGNORE, -1, truth), prediction, class_count)
    model.train()
    return float(np.mean(losses)), label_accuracy_score(histogram)


def plot_log(csv_path, png_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = list(csv.DictReader(open(csv_path)))
    figure, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for split, style in (("train", "-"), ("val", "o-")):
        chosen = [r for r in rows if r["split"] == split]
        if not chosen:
            continue
        x = [int(r["iteration"]) for r in chosen]
        for axis, key in zip(axes, ("loss", "acc", "mean_iu")):
            axis.plot(x, [float(r[key]) for r in chosen], style, label=split, markersize=3)
            axis.set_title(key)
            axis.set_xlabel("iteration")
    axes[0].legend()
    figure.tight_layout()
    replace_atomically(png_path, lambda temporary: figure.savefig(temporary, dpi=80), suffix=".png")
    plt.close(figure)


class Trainer:
    def __init__(self, options, train_frames, val_frames, class_names, output_dir, resume=False, progress=True,
                 sample_weights=None):
        """`sample_weights` (one per training frame) makes some frames likelier in a batch, e.g. a
        closed-loop round's new frames; uniform when None."""
        self.options = options
        self.train_frames, self.val_frames = train_frames, val_frames
        self.class_names = list(class_names)
        self.output_dir = output_dir
        self.distributed = dist.is_available() and dist.is_initialized()
        self.rank = dist.get_rank() if self.distributed else 0
        self.world_size = dist.get_world_size() if self.distributed else 1
        self.device = device_for(self.rank)
        torch.manual_seed(options.seed)
        kwargs = {"initial_weights": options.initial_weights} if options.model.startswith("fcn") and options.initial_weights else {}
        self.model_kwargs = model_kwargs(options)
        self.model = make_model(options.model, len(self.class_names), **kwargs, **self.model_kwargs).to(self.device)
        self.mean, self.std = normalisation(options.input_kind, MEAN_BGR, STD_BGR)
        self.sample_p = None
        if sample_weights is not None:
            weights = np.asarray(sample_weights, float)
            self.sample_p = weights / weights.sum()
        self.optimizer = torch.optim.Adam(self.model.parameters(), lr=options.lr, betas=(options.beta1, 0.999),
                                          weight_decay=options.weight_decay)
        self.iteration, self.best_mean_iu = 0, -1.0
        self.last_path = os.path.join(output_dir, "last.pt")
        self.best_path = os.path.join(output_dir, "best.pt")
        self.log_path = os.path.join(output_dir, "log.csv")
        if options.fine_tune and not (resume and os.path.exists(self.last_path)):
            self.model.load_state_dict(fine_tune_weights(options.fine_tune, options.model, self.class_names,
                                                         options.input_kind))
        self.average = (AveragedModel(self.model, multi_avg_fn=get_ema_multi_avg_fn(options.average_decay), use_buffers=True)
                        if options.average_decay > 0 else None)
        if resume and os.path.exists(self.last_path):
            _, state = load_checkpoint(self.last_path)
            self.model.load_state_dict(state["state_dict"])
            self.optimizer.load_state_dict(state["optimizer"])
            self.iteration, self.best_mean_iu = state["iteration"], state["best_mean_iu"]
            if self.average is not None:
                if "average" not in state:
                    raise CheckpointError(f"{self.last_path}: written without a weight average; resume it without one")
                self.average.load_state_dict(state["average"])
        self.network = self.model
        if self.distributed:
            self.network = torch.nn.parallel.DistributedDataParallel(
                self.model, device_ids=[self.device.index] if self.device.type == "cuda" else None)
        self.augment = Augmenter(options.flip, options.jitter, seed=options.seed + self.rank, scale=options.scale)
        self.class_weights = (median_frequency_weights(train_frames, len(self.class_names),
                                                       options.balance_classes).to(self.device)
                              if options.balance_classes > 0 else None)
        self.progress = progress and self.rank == 0
        self.last_gradient_norm = float("nan")

    def log(self, row):
        if self.rank != 0:
            return
        # The whole (small) log is rewritten, so a full disk never leaves half a row behind.
        old = ""
        if os.path.exists(self.log_path):
            with open(self.log_path, newline="") as stream:
                old = stream.read()
        with atomic_open(self.log_path) as stream:
            stream.write(old)
            writer = csv.DictWriter(stream, fieldnames=LOG_FIELDS, lineterminator="\n")
            if not old:
                writer.writeheader()
            writer.writerow(row)

    def step(self, rng):
        # Each process draws its own random batch; DDP averages their gradients.
        indices = rng.choice(len(self.train_frames), self.options.batch_size, p=self.sample_p)
        images, labels = batch(self.train_frames, indices, self.augment, self.mean, self.std)
        images, labels = images.to(self.device), labels.to(self.device)
        logits = self.network(images)
        loss = F.cross_entropy(logits, labels, weight=self.class_weights, ignore_index=IGNORE)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.last_gradient_norm = clip_gradients(self.model, self.options.clip_norm)
        self.optimizer.step()
        if self.average is not None:
            self.average.update_parameters(self.model)
        prediction = logits.argmax(1).detach().cpu().numpy()
        truth = labels.cpu().numpy()
        histogram = confusion_histogram(np.where(truth == IGNORE, -1, truth), prediction, len(self.class_names))
        return loss.item(), histogram

    @property
    def judged_model(self):
        """The network validation grades and best.pt holds: the weight average when there is one."""
        return self.model if self.average is None else self.average.module

    def save(self, path, with_optimizer=True):
        """last.pt keeps the optimizer (and the weight average) for --resume; best.pt is what
        inference ships, without them."""
        extra = {"iteration": self.iteration, "best_mean_iu": self.best_mean_iu}
        model = self.model
        if with_optimizer:
            extra["optimizer"] = self.optimizer.state_dict()
            if self.average is not None:
                extra["average"] = self.average.state_dict()
        else:
            model = self.judged_model
        save_checkpoint(path, model, self.options.model, self.class_names, asdict(self.options),
                        model_kwargs=self.model_kwargs, extra=extra, input_kind=self.options.input_kind)

    def run(self):
        options = self.options
        rng = np.random.default_rng(options.seed * 1000 + self.rank + self.iteration)
        losses, histogram = [], np.zeros((len(self.class_names),) * 2, dtype=np.int64)
        start = time.perf_counter()
        bar = tqdm(total=options.iterations, initial=self.iteration, desc="training", disable=not self.progress)
        while self.iteration < options.iterations:
            loss, step_histogram = self.step(rng)
            losses.append(loss)
            histogram += step_histogram
            self.iteration += 1
            bar.update()
            if self.iteration % options.interval == 0 or self.iteration == options.iterations:
                seconds = time.perf_counter() - start
                self.log(dict(zip(LOG_FIELDS, [self.iteration, "train", np.mean(losses),
                                               *label_accuracy_score(histogram), round(seconds, 2)])))
                losses, histogram = [], np.zeros_like(histogram)
                if self.rank == 0:
                    val_loss, scores = evaluate(self.judged_model, self.val_frames, len(self.class_names), self.device,
                                                mean=self.mean, std=self.std)
                    self.log(dict(zip(LOG_FIELDS, [self.iteration, "val", val_loss, *scores, round(seconds, 2)])))
                    bar.set_postfix(val_mean_iu=f"{scores[2]:.3f}")
                    if scores[2] > self.best_mean_iu:
                        self.best_mean_iu = scores[2]
                        self.save(self.best_path, with_optimizer=False)
                    self.save(self.last_path)
                    plot_log(self.log_path, os.path.join(self.output_dir, "learning_curve.png"))
                if self.distributed:
                    dist.barrier()
        bar.close()
        return self.best_mean_iu
