"""EusLisp's colour names (`:set-color :ivory1`): the X11 colour table, as gl::find-color reads it.

The table is X11's rgb.txt (Debian package x11-common).  EusLisp looks a keyword's name up with
spaces and case ignored and scales each 8-bit value by 1/256 (255 -> 0.996), which is kept here so
that both scene readers give the same colours.  An unknown name or an empty colour is EusLisp's
default grey, 0.5.
"""
import functools
import os

import numpy as np

RGB_TABLES = ("/usr/share/X11/rgb.txt", "/etc/X11/rgb.txt")
DEFAULT_COLOUR = np.array([0.5, 0.5, 0.5])


class ColourTableMissing(RuntimeError):
    pass


def _key(name):
    return str(name).lstrip(":").replace(" ", "").lower()


@functools.lru_cache(maxsize=1)
def x11_colours():
    """{name: (r, g, b) in EusLisp's units} from the first rgb.txt found."""
    for path in RGB_TABLES:
        if os.path.isfile(path):
            table = {}
            with open(path, encoding="utf-8", errors="replace") as stream:
                for line in stream:
                    fields = line.split()
                    if len(fields) < 4 or line.lstrip().startswith("!") or not all(f.isdigit() for f in fields[:3]):
                        continue
                    table.setdefault(_key(" ".join(fields[3:])), np.array([int(f) for f in fields[:3]]) / 256.0)
            return table
    raise ColourTableMissing(f"no X11 colour table ({' or '.join(RGB_TABLES)}; Debian package x11-common) "
                             "to look EusLisp's colour names up in")


def named_colour(name):
    """The colour of a EusLisp colour name, or None when X11 has no such name."""
    colour = x11_colours().get(_key(name))
    return None if colour is None else colour.copy()
