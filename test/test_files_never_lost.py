"""Nothing lost on disk: every writer replaces its file atomically (a full disk leaves the old
file intact and no temporary file behind), runs refuse to mix with others, failed runs leave no
debris.  ENOSPC is simulated where the disk says so: at the write or at the flush (fsync)."""
import errno
import os

import numpy as np
import pytest

from semantic_map_navigation import atomic_file
from semantic_map_navigation.atomic_file import atomic_open, replace_atomically
from semantic_map_navigation.dataset.frame_filter import FilterOptions
from semantic_map_navigation.dataset.voc import export_voc
from semantic_map_navigation.dataset.writer import DatasetError, DatasetWriter
from semantic_map_navigation.semantic_map.semantic_map import SemanticMap
from semantic_map_navigation.world import load_world


def disk_full_at_fsync(monkeypatch):
    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(atomic_file.os, "fsync", full)


def leftovers(directory):
    return [name for name in os.listdir(directory) if name.startswith(atomic_file.TEMPORARY_PREFIX)]


def test_atomic_open_keeps_the_old_file_when_the_disk_is_full(tmp_path, monkeypatch):
    path = tmp_path / "map.yaml"
    path.write_text("the good map\n")
    disk_full_at_fsync(monkeypatch)
    with pytest.raises(OSError) as caught:
        with atomic_open(path) as stream:
            stream.write("half a new map")
    assert caught.value.errno == errno.ENOSPC
    assert path.read_text() == "the good map\n"
    assert leftovers(tmp_path) == []


def test_a_writer_failing_half_way_leaves_the_old_file(tmp_path):
    path = tmp_path / "best.pt"
    path.write_bytes(b"old weights")

    def write_half(temporary):
        with open(temporary, "wb") as stream:
            stream.write(b"new wei")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OSError):
        replace_atomically(path, write_half)
    assert path.read_bytes() == b"old weights"
    assert leftovers(tmp_path) == []


def test_new_files_get_the_usual_permissions(tmp_path):
    with atomic_open(tmp_path / "a.txt") as stream:
        stream.write("x")
    mask = os.umask(0)
    os.umask(mask)
    assert os.stat(tmp_path / "a.txt").st_mode & 0o777 == 0o666 & ~mask


def test_semantic_map_save_on_a_full_disk_keeps_the_saved_map(tmp_path, monkeypatch, root):
    world = load_world(os.path.join(root, "worlds", "room73b2.yaml"))
    path = str(tmp_path / "map.yaml")
    SemanticMap(world).save(path)
    before = open(path).read()
    moved = SemanticMap(world)
    moved.mark_missing(next(iter(moved.tracks)))
    disk_full_at_fsync(monkeypatch)
    with pytest.raises(OSError):
        moved.save(path)
    assert open(path).read() == before
    assert load_world(path).name == world.name
    assert leftovers(tmp_path) == []


def test_checkpoint_graph_and_world_writers_all_go_through_the_atomic_path(tmp_path, monkeypatch, root):
    import torch

    from semantic_map_navigation.segmentation.checkpoint import save_checkpoint
    from semantic_map_navigation.segmentation.models import make_model
    from semantic_map_navigation.tasks.graph import Node, TransitionGraph

    world = load_world(os.path.join(root, "worlds", "room73b2.yaml"))
    graph = TransitionGraph([Node(0, frozenset())], 0)
    targets = {"world.yaml": lambda p: world.save(p), "graph.json": lambda p: graph.save(p),
               "graph.dot": lambda p: graph.write_dot(p),
               "model.pt": lambda p: save_checkpoint(p, make_model("compact", 3), "compact", ["a", "b", "c"], {})}
    for name in targets:
        (tmp_path / name).write_text("previous contents")
    torch.manual_seed(0)
    disk_full_at_fsync(monkeypatch)
    for name, write in targets.items():
        with pytest.raises(OSError):
            write(str(tmp_path / name))
        assert (tmp_path / name).read_text() == "previous contents", name
    assert leftovers(tmp_path) == []


def frame(value=1):
    bgr = np.full((8, 10, 3), 40 * value, np.uint8)
    labels = np.full((8, 10), value, np.uint8)
    return bgr, labels, np.ones((8, 10), np.float32)


def test_resuming_a_dataset_with_other_settings_is_refused_naming_the_setting(tmp_path):
    directory = str(tmp_path / "ds")
    writer = DatasetWriter(directory, ["background", "box"], FilterOptions(), labeller="points", world_digest="aa")
    writer.write(1, *frame(), {})
    with pytest.raises(DatasetError, match=r"labeller 'points' \(--method"):
        DatasetWriter(directory, ["background", "box"], FilterOptions(), labeller="boxes", world_digest="aa")
    with pytest.raises(DatasetError, match=r"filter enabled True \(--no-filter"):
        DatasetWriter(directory, ["background", "box"], FilterOptions(enabled=False), labeller="points",
                      world_digest="aa")
    with pytest.raises(DatasetError, match=r"filter rule 'or' \(--rule"):
        DatasetWriter(directory, ["background", "box"], FilterOptions(rule="and"), labeller="points",
                      world_digest="aa")
    with pytest.raises(DatasetError, match="another annotated world"):
        DatasetWriter(directory, ["background", "box"], FilterOptions(), labeller="points", world_digest="bb")
    resumed = DatasetWriter(directory, ["background", "box"], FilterOptions(), labeller="points", world_digest="aa")
    assert resumed.has(1)


def test_a_malformed_dataset_yaml_is_one_clear_error(tmp_path):
    directory = tmp_path / "ds"
    directory.mkdir()
    (directory / "dataset.yaml").write_text("class_names: [a, b\n")
    with pytest.raises(DatasetError, match=r"dataset.yaml: not valid YAML"):
        DatasetWriter(str(directory), ["a", "b"])


def test_a_writer_that_wrote_nothing_removes_the_directory_it_made(tmp_path):
    fresh = DatasetWriter(str(tmp_path / "new"), ["background", "box"])
    assert (tmp_path / "new" / "dataset.yaml").exists()
    assert fresh.discard_if_empty() and not (tmp_path / "new").exists()
    kept = DatasetWriter(str(tmp_path / "kept"), ["background", "box"])
    kept.write(1, *frame(), {})
    assert not kept.discard_if_empty() and (tmp_path / "kept" / "1").is_dir()
    (tmp_path / "existing").mkdir()
    assert not DatasetWriter(str(tmp_path / "existing"), ["background", "box"]).discard_if_empty()


def test_a_failed_voc_export_leaves_no_tree_and_an_empty_dataset_is_refused(tmp_path, monkeypatch):
    directory = str(tmp_path / "ds")
    writer = DatasetWriter(directory, ["background", "box"])
    with pytest.raises(DatasetError, match="holds no frames"):
        export_voc(directory, str(tmp_path / "voc"))
    writer.write(1, *frame(), {})
    writer.write(2, *frame(), {})
    assert export_voc(directory, str(tmp_path / "voc"))["trainval"] == 2
    earlier = sorted(os.listdir(tmp_path / "voc" / "JPEGImages"))

    import cv2
    monkeypatch.setattr(cv2, "imwrite", lambda *args, **kwargs: False)  # the disk fills during the export
    with pytest.raises(OSError):
        export_voc(directory, str(tmp_path / "voc"))
    assert sorted(os.listdir(tmp_path / "voc" / "JPEGImages")) == earlier  # the earlier export is intact
    assert leftovers(tmp_path) == []


def test_training_log_rows_are_never_half_written(tmp_path, monkeypatch):
    from semantic_map_navigation.segmentation.train import LOG_FIELDS, Trainer
    trainer = Trainer.__new__(Trainer)
    trainer.rank, trainer.log_path = 0, str(tmp_path / "log.csv")
    trainer.log(dict.fromkeys(LOG_FIELDS, 1))
    before = (tmp_path / "log.csv").read_text()
    disk_full_at_fsync(monkeypatch)
    with pytest.raises(OSError):
        trainer.log(dict.fromkeys(LOG_FIELDS, 2))
    assert (tmp_path / "log.csv").read_text() == before
