"""The uniform weight average of fine-tunes (segmentation/weight_soup): what it averages, and the
members it refuses."""
import pytest
import torch

from semantic_map_navigation.segmentation.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from semantic_map_navigation.segmentation.models import make_model
from semantic_map_navigation.segmentation.weight_soup import save_average

CLASSES = ["background", "refrigerator", "table"]


def checkpoint(path, seed, classes=CLASSES, **extra):
    torch.manual_seed(seed)
    model = make_model("compact", len(classes))
    for module in model.modules():
        if isinstance(module, torch.nn.BatchNorm2d):  # statistics a fine-tune would have moved
            module.running_mean.uniform_(-1, 1)
            module.num_batches_tracked.fill_(seed + 10)
    save_checkpoint(str(path), model, "compact", classes, {"seed": seed}, extra=extra)
    return str(path)


def test_the_average_is_the_mean_of_every_weight_and_statistic_and_loads_as_a_checkpoint(tmp_path):
    members = [checkpoint(tmp_path / f"member_{seed}.pt", seed, iteration=7) for seed in (1, 2, 3)]
    save_average(members, str(tmp_path / "average.pt"))
    _, average = load_checkpoint(str(tmp_path / "average.pt"))
    states = [load_checkpoint(path)[1]["state_dict"] for path in members]
    for name, tensor in average["state_dict"].items():
        if tensor.is_floating_point():
            torch.testing.assert_close(tensor, sum(state[name] for state in states) / 3)
        else:
            assert torch.equal(tensor, states[0][name]), f"{name}: an integer buffer is the first member's"
    assert any("running_mean" in name for name in average["state_dict"])
    assert average["averaged_from"] == members and average["class_names"] == CLASSES
    assert sorted(p.name for p in tmp_path.iterdir()) == \
        ["average.pt", "member_1.pt", "member_2.pt", "member_3.pt"], "written through a temporary file, renamed"


def test_members_of_other_classes_with_class_offsets_or_none_at_all_are_refused(tmp_path):
    first = checkpoint(tmp_path / "first.pt", 1)
    other = checkpoint(tmp_path / "other_classes.pt", 2, classes=["background", "door", "table"])
    with pytest.raises(CheckpointError, match=r"other_classes.pt: its class_names .* differs from .*first.pt"):
        save_average([first, other], str(tmp_path / "average.pt"))
    calibrated = checkpoint(tmp_path / "calibrated.pt", 3, logit_offsets=[0.0, 0.5, -0.5])
    with pytest.raises(CheckpointError, match="calibrated.pt: carries class offsets"):
        save_average([first, calibrated], str(tmp_path / "average.pt"))
    with pytest.raises(CheckpointError, match="no checkpoint to average"):
        save_average([], str(tmp_path / "average.pt"))
    assert not (tmp_path / "average.pt").exists(), "a refused average writes nothing"
