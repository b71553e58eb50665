"""The uniform average of the weights of several fine-tunes of one network (a "model soup").

A closed-loop round fine-tunes for 1000 iterations on about a hundred new frames, and where its
last batches leave the network depends on the seed: refitted with another seed, a round's mean IU
in its own layout moved by up to 0.08 and in the next layout by up to 0.1 (models/README.md, "What
moves a round's figure").  Fine-tunes that start from the same weights stay in one basin, so their
average is a network too; on four rounds it kept the members' mean gain in the round's layout and
lost less in the next one."""
import torch

from ..atomic_file import replace_atomically
from .checkpoint import CheckpointError, load_checkpoint

# What every member must share for their weights to be averaged as one network.
SHARED = ("model_name", "model_kwargs", "input_kind", "class_names", "normalisation")


def averaged_state(paths):
    """The checkpoint dict of the first of `paths` with the mean of every member's floating-point
    weights and buffers (integer buffers, batch-norm's step counts, are the first's).  CheckpointError
    names the member that does not fit the first, or that carries class offsets (fitted to one
    network, they do not carry over to an average: calibrate the average instead)."""
    if not paths:
        raise CheckpointError("no checkpoint to average")
    states = [load_checkpoint(path)[1] for path in paths]
    first = states[0]
    for path, state in zip(paths, states):
        if state.get("logit_offsets") is not None:
            raise CheckpointError(f"{path}: carries class offsets; average networks without them")
        for key in SHARED:
            if state.get(key) != first.get(key):
                raise CheckpointError(f"{path}: its {key} ({state.get(key)!r}) differs from {paths[0]}'s "
                                      f"({first.get(key)!r}); only fine-tunes of one network average")
        if state["state_dict"].keys() != first["state_dict"].keys():
            raise CheckpointError(f"{path}: its weights are not named as {paths[0]}'s")
    averaged = {}
    for name, tensor in first["state_dict"].items():
        if tensor.is_floating_point():
            total = sum(state["state_dict"][name].double() for state in states)
            averaged[name] = (total / len(states)).to(tensor.dtype)
        else:
            averaged[name] = tensor
    soup = {key: value for key, value in first.items() if key not in ("optimizer", "average", "best_mean_iu")}
    soup.update(state_dict=averaged, averaged_from=[str(path) for path in paths])
    return soup


def save_average(paths, output):
    """Writes the average of checkpoints `paths` (averaged_state) to `output` atomically; returns it."""
    soup = averaged_state(paths)
    replace_atomically(output, lambda temporary: torch.save(soup, temporary))
    return soup
