"""Labels for images from a checkpoint, as the segmentation node and the evaluation CLI use them."""
import cv2
import numpy as np
import torch

from .checkpoint import CheckpointError, load_checkpoint
from .data import normalise, resize_image
from .inputs import network_image


class Segmenter:
    def __init__(self, model, state, device="cpu"):
        self.model, self.state, self.device = model, state, torch.device(device)
        self.class_names = state["class_names"]
        self.input_kind = state.get("input_kind", "rgb")
        stored = state["normalisation"]
        self.mean = tuple(stored["mean_bgr"]) + tuple(stored.get("mean_depth_height", ()))
        self.std = tuple(stored["std_bgr"]) + tuple(stored.get("std_depth_height", ()))
        # Per-class offsets added to the logits (calibration.py), or None for the network as trained.
        self.logit_offsets = state.get("logit_offsets")
        self._offsets = (None if self.logit_offsets is None else
                         torch.tensor(self.logit_offsets, dtype=torch.float32, device=self.device).view(1, -1, 1, 1))

    @property
    def needs_depth(self):
        """An RGB-D model: predict() needs the registered depth and the heights above the floor."""
        return self.input_kind == "rgbd"

    @classmethod
    def from_checkpoint(cls, path, device="cpu", target_names=None, model_name=None, input_kind=None):
        """Raises CheckpointError when target_names, model_name or input_kind disagree with the checkpoint."""
        model, state = load_checkpoint(path, device, target_names, model_name, input_kind)
        if target_names is not None and list(target_names) != state["class_names"]:
            raise CheckpointError(f"{path}: trained for classes {state['class_names']}, "
                                  f"not {list(target_names)} (~target_names)")
        if model_name and state["model_name"] not in (model_name, f"torchfcn_{model_name}"):
            raise CheckpointError(f"{path}: holds a '{state['model_name']}' model, not '{model_name}' (~model_name)")
        return cls(model, state, device)

    def probabilities(self, bgr, scale=1.0, depth=None, heights=None):
        """(H, W, classes) float32 softmax at the image's own size; `scale` < 1 runs the network on
        a smaller copy for speed.  An RGB-D model also takes `depth` and `heights` (inputs.py)."""
        return self.network_probabilities(network_image(bgr, self.input_kind, depth, heights), scale)

    def network_probabilities(self, image, scale=1.0, with_offsets=True):
        """probabilities() of a network image already made (inputs.network_image, load_frames);
        `with_offsets` False leaves out the checkpoint's class offsets (the network as trained)."""
        height, width = image.shape[:2]
        if scale != 1.0:
            small = (max(1, int(width * scale)), max(1, int(height * scale)))
            image = resize_image(image, small, cv2.INTER_AREA)
        tensor = torch.from_numpy(normalise(image, self.mean, self.std))[None].to(self.device)
        with torch.no_grad():
            logits = self.model(tensor)
            if with_offsets and self._offsets is not None:
                logits = logits + self._offsets
            if scale != 1.0:
                logits = torch.nn.functional.interpolate(logits, size=(height, width), mode="bilinear",
                                                         align_corners=False)
            proba = torch.softmax(logits, dim=1)[0].permute(1, 2, 0)
        return proba.cpu().numpy().astype(np.float32)

    def predict(self, bgr, scale=1.0, bg_label=0, proba_threshold=0.0, depth=None, heights=None):
        """(H, W) int32 labels; pixels whose best probability is under proba_threshold get bg_label."""
        return self.labels_of(self.probabilities(bgr, scale, depth, heights), bg_label, proba_threshold)

    def predict_network_image(self, image, scale=1.0, bg_label=0, proba_threshold=0.0):
        return self.labels_of(self.network_probabilities(image, scale), bg_label, proba_threshold)

    @staticmethod
    def labels_of(proba, bg_label=0, proba_threshold=0.0):
        labels = proba.argmax(axis=-1).astype(np.int32)
        if proba_threshold > 0.0:
            labels[proba.max(axis=-1) < proba_threshold] = bg_label
        return labels
