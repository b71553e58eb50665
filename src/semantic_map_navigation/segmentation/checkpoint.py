"""Checkpoints that carry everything inference needs: model name and arguments, class names,
input normalisation and the training parameters."""
import os

import numpy as np
import torch

from ..atomic_file import replace_atomically
from .data import MEAN_BGR, STD_BGR
from .inputs import DEPTH_HEIGHT_MEAN, DEPTH_HEIGHT_STD, INPUT_KINDS
from .models import make_model
from .models.torchfcn_layout import TORCHFCN_MEAN_BGR, class_count_of, torchfcn_model_name, torchfcn_state_dict

FORMAT = "semantic_map_navigation.segmentation/1"


class CheckpointError(RuntimeError):
    pass


def save_checkpoint(path, model, model_name, class_names, training, model_kwargs=None, extra=None, input_kind="rgb"):
    normalisation = {"mean_bgr": list(MEAN_BGR), "std_bgr": list(STD_BGR)}
    if input_kind == "rgbd":
        normalisation.update(mean_depth_height=list(DEPTH_HEIGHT_MEAN), std_depth_height=list(DEPTH_HEIGHT_STD))
    state = {"format": FORMAT, "model_name": model_name, "model_kwargs": model_kwargs or {}, "input_kind": input_kind,
             "class_names": list(class_names), "normalisation": normalisation,
             "training": dict(training), "state_dict": {k: v.detach().cpu() for k, v in model.state_dict().items()}}
    state.update(extra or {})
    replace_atomically(path, lambda temporary: torch.save(state, temporary))


def load_checkpoint(path, device="cpu", target_names=None, model_name=None, input_kind=None):
    """(model in eval mode, checkpoint dict); CheckpointError names the file for anything wrong,
    and when `input_kind` is given and the model takes another input ("rgb", "rgbd").

    Besides this package's checkpoints, a torchfcn FCN32s/16s/8s state dict (or torchfcn's trainer
    checkpoint holding one) loads, given its class names (`target_names`, ~target_names)."""
    if not os.path.exists(path):
        raise CheckpointError(f"{path}: no such checkpoint")
    try:
        state = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # torch raises many types for a corrupt file
        raise CheckpointError(f"{path}: not a readable checkpoint ({type(error).__name__}: {error})") from error
    torchfcn = torchfcn_model_name(torchfcn_state_dict(state), model_name) if isinstance(state, dict) else None
    if torchfcn is not None:
        state = _torchfcn_checkpoint(path, torchfcn_state_dict(state), torchfcn, target_names)
    if not isinstance(state, dict) or state.get("format") not in (FORMAT, "torchfcn"):
        raise CheckpointError(f"{path}: not a {FORMAT} checkpoint (nor a torchfcn state dict)")
    state.setdefault("input_kind", "rgb")  # checkpoints from before RGB-D models were colour-only
    check_stored_input_kind(path, state, input_kind)
    check_logit_offsets(path, state)
    try:
        model = make_model(state["model_name"], len(state["class_names"]), **state["model_kwargs"])
    except (KeyError, TypeError, ValueError) as error:
        raise CheckpointError(f"{path}: cannot build its model ({type(error).__name__}: {error})") from error
    mismatch = weights_mismatch(model, state.get("state_dict"))
    if mismatch:
        raise CheckpointError(f"{path}: its weights do not fit a '{state['model_name']}' model ({mismatch})")
    model.load_state_dict(state["state_dict"])
    return model.to(device).eval(), state


def check_logit_offsets(path, state):
    """A calibrated checkpoint's logit_offsets (calibration.py) are one finite number per class."""
    offsets = state.get("logit_offsets")
    if offsets is None:
        return
    try:
        values = np.asarray(offsets, dtype=float)
    except (TypeError, ValueError):
        values = None
    if values is None or values.shape != (len(state["class_names"]),) or not np.isfinite(values).all():
        raise CheckpointError(f"{path}: logit_offsets must be {len(state['class_names'])} finite numbers, one per "
                              f"class, not {offsets!r}")
    state["logit_offsets"] = [float(v) for v in values]


def save_calibrated(path, state, offsets, provenance):
    """Writes `state` (a checkpoint load_checkpoint read) with its class offsets and where they came from."""
    if state.get("format") != FORMAT:
        raise CheckpointError(f"{path}: only {FORMAT} checkpoints carry class offsets, not a {state.get('format')} one")
    calibrated = dict(state, logit_offsets=[float(v) for v in offsets], calibration=dict(provenance))
    replace_atomically(path, lambda temporary: torch.save(calibrated, temporary))


def check_stored_input_kind(path, state, expected=None):
    """The checkpoint's input kind is known, agrees with its network's input channels, and is the
    one the caller needs."""
    kind = state["input_kind"]
    if kind not in INPUT_KINDS:
        raise CheckpointError(f"{path}: unknown input kind '{kind}' (known: {', '.join(INPUT_KINDS)})")
    channels = state.get("model_kwargs", {}).get("in_channels", 3)
    if channels != INPUT_KINDS[kind]:
        raise CheckpointError(f"{path}: its input kind is '{kind}' ({INPUT_KINDS[kind]} channels) but its network "
                              f"takes {channels}")
    if expected is not None and kind != expected:
        raise CheckpointError(f"{path}: the model takes '{kind}' input, not '{expected}'")


def _torchfcn_checkpoint(path, state_dict, model_name, target_names):
    """What load_checkpoint needs of a torchfcn state dict: its model, classes and normalisation."""
    classes = class_count_of(state_dict)
    if target_names is None:
        raise CheckpointError(f"{path}: a torchfcn {model_name[len('torchfcn_'):]} state dict of {classes} classes; "
                              "give their names (~target_names)")
    if len(target_names) != classes:
        raise CheckpointError(f"{path}: a torchfcn state dict of {classes} classes, but ~target_names has "
                              f"{len(target_names)}: {list(target_names)}")
    first_width = int(torch.as_tensor(state_dict["conv1_1.weight"]).shape[0])  # 64 in torchfcn's models
    kwargs = {} if first_width == 64 else {"width_divisor": max(1, 64 // first_width)}
    return {"format": "torchfcn", "model_name": model_name, "model_kwargs": kwargs, "class_names": list(target_names),
            "normalisation": {"mean_bgr": list(TORCHFCN_MEAN_BGR), "std_bgr": [1.0, 1.0, 1.0]},
            "training": {}, "state_dict": state_dict}


def weights_mismatch(model, state_dict, shown=3):
    """A one-line summary of how `state_dict` fails to fit `model` (missing, unexpected and
    wrongly shaped tensors, a few named), or '' when it fits."""
    if not isinstance(state_dict, dict):
        return "no state_dict"
    expected = model.state_dict()
    missing = [k for k in expected if k not in state_dict]
    unexpected = [k for k in state_dict if k not in expected]
    reshaped = [k for k in expected if k in state_dict and tuple(getattr(state_dict[k], "shape", ())) !=
                tuple(expected[k].shape)]
    parts = []
    for what, keys in (("missing", missing), ("unexpected", unexpected), ("of another shape", reshaped)):
        if keys:
            more = f" and {len(keys) - shown} more" if len(keys) > shown else ""
            parts.append(f"{len(keys)} tensor(s) {what}: {', '.join(keys[:shown])}{more}")
    return "; ".join(parts)
