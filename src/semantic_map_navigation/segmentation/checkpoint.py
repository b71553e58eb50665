"""Checkpoints that carry everything inference needs: model name and arguments, class names,
input normalisation and the training parameters."""
import os

import torch

from .data import MEAN_BGR, STD_BGR
from .models import make_model

FORMAT = "semantic_map_navigation.segmentation/1"


class CheckpointError(RuntimeError):
    pass


def save_checkpoint(path, model, model_name, class_names, training, model_kwargs=None, extra=None):
    state = {"format": FORMAT, "model_name": model_name, "model_kwargs": model_kwargs or {},
             "class_names": list(class_names), "normalisation": {"mean_bgr": list(MEAN_BGR), "std_bgr": list(STD_BGR)},
             "training": dict(training), "state_dict": {k: v.detach().cpu() for k, v in model.state_dict().items()}}
    state.update(extra or {})
    temporary = f"{path}.tmp"
    torch.save(state, temporary)
    os.replace(temporary, path)


def load_checkpoint(path, device="cpu"):
    """(model in eval mode, checkpoint dict); CheckpointError names the file for anything wrong."""
    if not os.path.exists(path):
        raise CheckpointError(f"{path}: no such checkpoint")
    try:
        state = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # torch raises many types for a corrupt file
        raise CheckpointError(f"{path}: not a readable checkpoint ({type(error).__name__}: {error})") from error
    if not isinstance(state, dict) or state.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not a {FORMAT} checkpoint")
    try:
        model = make_model(state["model_name"], len(state["class_names"]), **state["model_kwargs"])
        model.load_state_dict(state["state_dict"])
    except (KeyError, RuntimeError, ValueError) as error:
        raise CheckpointError(f"{path}: model does not match its weights: {error}") from error
    return model.to(device).eval(), state
