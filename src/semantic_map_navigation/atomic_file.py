"""Every file the package writes goes through here: it is written to a temporary file in the
same directory, flushed to the disk and renamed over the old one.  A full disk, a kill or a
crash half-way leaves the old file as it was (and no temporary file behind), never a truncated one.

    with atomic_open("map.yaml") as stream:          # text or binary, like open()
        stream.write(text)
    replace_atomically("best.pt", lambda tmp: torch.save(state, tmp))   # for writers that take a path
"""
import os
import tempfile
from contextlib import contextmanager

TEMPORARY_PREFIX = ".tmp-"


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fsync_path(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _commit(temporary, path):
    # mkstemp makes the file 0600: give it the mode a plain open() would have.
    os.chmod(temporary, 0o666 & ~_umask())
    _fsync_path(temporary)
    os.replace(temporary, path)
    _fsync_path(os.path.dirname(os.path.abspath(path)))  # the rename itself reaches the disk


def _temporary_beside(path, suffix):
    directory = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=f"{TEMPORARY_PREFIX}{os.path.basename(path)}.", suffix=suffix,
                                         dir=directory)
    return handle, temporary


def replace_atomically(path, write, suffix=""):
    """Call write(temporary_path), then put the result at `path`.  `suffix` keeps an extension for
    writers that choose the format from it (cv2.imwrite, savefig)."""
    handle, temporary = _temporary_beside(path, suffix)
    os.close(handle)
    try:
        write(temporary)
        _commit(temporary, path)
    except BaseException:
        _remove_quietly(temporary)
        raise


@contextmanager
def atomic_open(path, mode="w", encoding="utf-8"):
    """A stream like open(path, mode) for writing ('w' or 'wb'); the file appears only when the
    block ends without an exception."""
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open writes whole files: mode 'w' or 'wb', not '{mode}'")
    handle, temporary = _temporary_beside(path, "")
    try:
        with os.fdopen(handle, mode, encoding=None if "b" in mode else encoding) as stream:
            yield stream
            stream.flush()
        _commit(temporary, path)
    except BaseException:
        _remove_quietly(temporary)
        raise


def _remove_quietly(path):
    # Only the cleanup of our own temporary file: the error that brought us here is re-raised.
    try:
        os.remove(path)
    except FileNotFoundError:
        return
