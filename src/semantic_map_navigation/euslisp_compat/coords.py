"""EusLisp's coordinates, cascaded coordinates and bodies, in millimetres as EusLisp keeps them.

Semantics measured on irteusgl (jskeus 1.2.4): `:transform`, `:move-to`, `:locate`, `:translate` and
`:rotate` take a frame argument (`:local` by default, `:parent` or `:world`); `:assoc` keeps the
child where it is in the world; `:locate p :local` moves by p in the object's own axes; `:rotate ...
:world` turns about a world axis through the object's own origin.
"""
import numpy as np
from scipy.spatial.transform import Rotation

AXES = {":x": np.array([1.0, 0.0, 0.0]), ":y": np.array([0.0, 1.0, 0.0]), ":z": np.array([0.0, 0.0, 1.0])}
FRAMES = (":local", ":parent", ":world")


def rpy_matrix(yaw, pitch, roll):
    """EusLisp's :rpy (yaw pitch roll): Rz(yaw) Ry(pitch) Rx(roll)."""
    return Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()


def axis_rotation(angle, axis):
    if isinstance(axis, str):
        if axis not in AXES:
            raise ValueError(f"unknown axis {axis} (known: :x :y :z or a float-vector)")
        axis = AXES[axis]
    axis = np.asarray(axis, dtype=float)
    norm = np.linalg.norm(axis)
    if axis.shape != (3,) or norm == 0.0:
        raise ValueError("a rotation axis must be a non-zero 3-vector")
    return Rotation.from_rotvec(axis / norm * float(angle)).as_matrix()


def make_matrix(position=None, rotation=None):
    out = np.eye(4)
    if rotation is not None:
        rotation = np.asarray(rotation, dtype=float)
        if rotation.shape != (3, 3):
            raise ValueError(f"a rotation must be a 3x3 matrix, got shape {rotation.shape}")
        out[:3, :3] = rotation
    if position is not None:
        position = np.asarray(position, dtype=float)
        if position.shape != (3,):
            raise ValueError(f"a position must be a 3-vector, got shape {position.shape}")
        out[:3, 3] = position
    return out


def _check_frame(wrt):
    if wrt not in FRAMES:
        raise ValueError(f"unknown frame {wrt} (known: {' '.join(FRAMES)})")


class Coords:
    """A frame; `local` is relative to `parent` (or to the world when there is none)."""

    lisp_class_name = "cascaded-coords"

    def __init__(self, matrix=None, name=None):
        self.local = np.eye(4) if matrix is None else np.array(matrix, dtype=float)
        self.parent = None
        self.children = []
        self.name = name
        self.properties = {}

    def world(self):
        return self.local if self.parent is None else self.parent.world() @ self.local

    def set_world(self, matrix):
        self.local = matrix if self.parent is None else np.linalg.inv(self.parent.world()) @ matrix

    def newcoords(self, matrix):
        self.local = np.array(matrix, dtype=float)

    def transform(self, matrix, wrt=":local"):
        _check_frame(wrt)
        if wrt == ":local":
            self.local = self.local @ matrix
        elif wrt == ":parent":
            self.local = matrix @ self.local
        else:
            self.set_world(matrix @ self.world())

    def move_to(self, matrix, wrt=":local"):
        _check_frame(wrt)
        if wrt == ":local":
            self.set_world(self.world() @ matrix)
        elif wrt == ":parent":
            self.local = np.array(matrix, dtype=float)
        else:
            self.set_world(np.array(matrix, dtype=float))

    def locate(self, position, wrt=":local"):
        _check_frame(wrt)
        position = np.asarray(position, dtype=float)
        if wrt == ":local":
            self.local[:3, 3] += self.local[:3, :3] @ position
        elif wrt == ":parent":
            self.local[:3, 3] = position
        else:
            world = self.world().copy()
            world[:3, 3] = position
            self.set_world(world)

    def translate(self, offset, wrt=":local"):
        _check_frame(wrt)
        offset = np.asarray(offset, dtype=float)
        if wrt == ":world":
            world = self.world().copy()
            world[:3, 3] += offset
            self.set_world(world)
        elif wrt == ":parent":
            self.local[:3, 3] += offset
        else:
            self.locate(offset, ":local")

    def rotate(self, angle, axis, wrt=":local"):
        _check_frame(wrt)
        turn = axis_rotation(angle, axis)
        if wrt == ":local":
            self.local[:3, :3] = self.local[:3, :3] @ turn
        elif wrt == ":parent":
            self.local[:3, :3] = turn @ self.local[:3, :3]
        else:
            world = self.world().copy()
            world[:3, :3] = turn @ world[:3, :3]
            self.set_world(world)

    def assoc(self, child):
        world = child.world()
        if child.parent is not None:
            child.parent.children.remove(child)
        child.parent = self
        self.children.append(child)
        child.set_world(world)

    def bodies(self):
        return []


class PlainCoords(Coords):
    """`make-coords`: a frame nobody is attached to."""

    lisp_class_name = "coordinates"


class Body(Coords):
    """A solid; `vertices` (N, 3) are in its own frame."""

    lisp_class_name = "body"

    def __init__(self, vertices, name=None):
        super().__init__(name=name)
        self.vertices = np.asarray(vertices, dtype=float).reshape(-1, 3)
        self.color = None

    def world_vertices(self):
        world = self.world()
        return self.vertices @ world[:3, :3].T + world[:3, 3]

    def bodies(self):
        return [self]


def cube_vertices(size_x, size_y, size_z):
    half = np.array([size_x, size_y, size_z], dtype=float) / 2.0
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    return corners * half


def cylinder_vertices(radius, height, segments=12):
    angles = 2.0 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
    bottom = np.column_stack([ring, np.zeros(segments)])
    top = np.column_stack([ring, np.full(segments, float(height))])
    return np.vstack([bottom, top])


class BodysetLink(Coords):
    lisp_class_name = "bodyset-link"

    def __init__(self, matrix=None, bodies=(), name=None):
        super().__init__(matrix, name)
        self.set_bodies(bodies)

    def set_bodies(self, bodies):
        self.link_bodies = list(bodies)
        if self.link_bodies:  # irteusgl attaches only the first body; the others hang from it
            self.assoc(self.link_bodies[0])

    def bodies(self):
        return list(self.link_bodies)


class CascadedLink(Coords):
    lisp_class_name = "cascaded-link"

    def __init__(self, matrix=None, name=None):
        super().__init__(matrix, name)
        self.slots = {"links": [], "joint-list": []}

    def bodies(self):
        links = self.slots.get("links") or []
        return [body for link in links if isinstance(link, Coords) for body in link.bodies()]


class Joint:
    """A joint of a cascaded-link; kept for completeness, poses are read at the joints' zero."""

    lisp_class_name = "joint"

    def __init__(self, options):
        self.options = options


class SceneModel(Coords):
    lisp_class_name = "scene-model"

    def __init__(self, name, objects):
        super().__init__(name=name)
        self.objects = list(objects)
        for obj in self.objects:
            if not isinstance(obj, Coords):
                raise ValueError(f"scene '{name}': :objects holds {type(obj).__name__}, not coordinates")
            self.assoc(obj)

    def spots(self):
        return [obj for obj in self.objects if type(obj) is Coords]

    def things(self):
        return [obj for obj in self.objects if type(obj) is not Coords]
