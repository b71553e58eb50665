"""A lab's torchfcn models load through ~model_file: state dicts laid out as torchfcn's (built here
from the package's own module definitions of that layout), bare or inside torchfcn's trainer
checkpoint, given ~target_names."""
import numpy as np
import pytest
import torch

from semantic_map_navigation.segmentation.checkpoint import CheckpointError, load_checkpoint
from semantic_map_navigation.segmentation.inference import Segmenter
from semantic_map_navigation.segmentation.models.torchfcn_layout import (TORCHFCN_MEAN_BGR, TorchfcnFCN8s,
                                                                         TorchfcnFCN16s, TorchfcnFCN32s)

NAMES = ["background", "refrigerator", "table", "drawer", "door"]


@pytest.mark.parametrize("model_class, name", [(TorchfcnFCN32s, "torchfcn_fcn32s"), (TorchfcnFCN16s, "torchfcn_fcn16s"),
                                               (TorchfcnFCN8s, "torchfcn_fcn8s")])
def test_a_torchfcn_state_dict_loads_and_segments_as_its_own_model(tmp_path, model_class, name):
    torch.manual_seed(0)
    source = model_class(len(NAMES), width_divisor=16).eval()  # narrow, for speed: the same layout
    for key, value in source.state_dict().items():  # torchfcn's layer names, its upscore layers
        assert key.split(".")[0] in {"score_fr", "score_pool4", "score_pool3", "upscore", "upscore2", "upscore8",
                                     "upscore16", "upscore_pool4", "fc6", "fc7"} or key.startswith("conv")
    path = tmp_path / "model.pth"
    torch.save(source.state_dict(), path)
    model, state = load_checkpoint(str(path), target_names=NAMES)
    assert state["model_name"] == name and state["class_names"] == NAMES
    image = np.random.default_rng(1).integers(0, 255, (67, 90, 3)).astype(np.uint8)
    tensor = torch.from_numpy((image.astype(np.float32) - np.array(TORCHFCN_MEAN_BGR, np.float32)).transpose(2, 0, 1))
    with torch.no_grad():
        expected = torch.softmax(source(tensor[None]), dim=1)[0].permute(1, 2, 0).numpy()
    proba = Segmenter.from_checkpoint(str(path), target_names=NAMES).probabilities(image)
    assert proba.shape == (67, 90, 5)  # torchfcn's padding and crops give the input's size back
    np.testing.assert_allclose(proba, expected, atol=1e-5)


def test_torchfcns_trainer_checkpoint_and_jsks_model_names(tmp_path):
    path = tmp_path / "checkpoint.pth.tar"
    torch.save({"epoch": 3, "iteration": 1000, "arch": "FCN8s", "model_state_dict": TorchfcnFCN8s(5, width_divisor=16).state_dict(),
                "best_mean_iu": 0.7}, path)
    _, state = load_checkpoint(str(path), target_names=NAMES, model_name="fcn8s_at_once")
    assert state["model_name"] == "torchfcn_fcn8s_at_once"
    assert Segmenter.from_checkpoint(str(path), target_names=NAMES, model_name="fcn8s").state["model_name"] == \
        "torchfcn_fcn8s"


def test_a_torchfcn_state_dict_needs_its_class_names(tmp_path):
    path = tmp_path / "model.pth"
    torch.save(TorchfcnFCN32s(3, width_divisor=16).state_dict(), path)
    with pytest.raises(CheckpointError, match="a torchfcn fcn32s state dict of 3 classes; give their names"):
        load_checkpoint(str(path))
    with pytest.raises(CheckpointError, match="of 3 classes, but ~target_names has 5"):
        load_checkpoint(str(path), target_names=NAMES)


def test_the_full_size_layout_is_torchfcns():
    shapes = {k: tuple(v.shape) for k, v in TorchfcnFCN8s(21).state_dict().items()}
    assert shapes["conv1_1.weight"] == (64, 3, 3, 3) and shapes["conv5_3.weight"] == (512, 512, 3, 3)
    assert shapes["fc6.weight"] == (4096, 512, 7, 7) and shapes["fc7.weight"] == (4096, 4096, 1, 1)
    assert shapes["score_fr.weight"] == (21, 4096, 1, 1) and shapes["score_pool3.weight"] == (21, 256, 1, 1)
    assert shapes["upscore2.weight"] == (21, 21, 4, 4) and shapes["upscore8.weight"] == (21, 21, 16, 16)
    assert "upscore2.bias" not in shapes and len(shapes) == 2 * 13 + 2 * 2 + 2 + 2 * 2 + 3
    assert TorchfcnFCN8s(21).conv1_1.padding == (100, 100)
