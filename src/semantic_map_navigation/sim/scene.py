"""The real world as oriented boxes in one Open3D raycasting scene, with per-box appearance."""
from dataclasses import dataclass

import numpy as np
import open3d as o3d

from ..world import TEXTURE_KINDS

# Unit-cube triangles, outward winding; Open3D reports hit normals from these.
_CUBE_VERTICES = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
_CUBE_TRIANGLES = np.array([
    [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
    [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
], dtype=np.uint32)


@dataclass
class BoxTable:
    """One row per rendered box (a part of an object), as arrays the renderer can gather from."""

    centres: np.ndarray  # (B, 3) in the world frame
    rotations: np.ndarray  # (B, 3, 3) box axes in the world frame
    extents: np.ndarray  # (B, 3) full edge lengths
    colors: np.ndarray  # (B, 3) RGB 0..1
    texture_kind: np.ndarray  # (B,) index into TEXTURE_KINDS
    texture_scale: np.ndarray  # (B,)
    texture_amplitude: np.ndarray  # (B,)
    class_ids: np.ndarray  # (B,) label of the box's object (0 for no class)
    object_index: np.ndarray  # (B,) index into world.objects
    names: list  # "object/part"


def world_boxes(world):
    """Every part of every object as a world-frame oriented box."""
    rows = []
    for index, obj in enumerate(world.objects):
        object_pose = world.object_pose(obj.name)
        object_rotation = object_pose.rotation.as_matrix()
        for part in obj.parts:
            centre, rotation, extents = obj.part_box_in_object(part)
            rows.append((object_pose.transform_points(centre[None])[0], object_rotation @ rotation, extents,
                         part.color, TEXTURE_KINDS.index(part.texture.kind), part.texture.scale,
                         part.texture.amplitude, world.class_id(obj.class_name), index, f"{obj.name}/{part.name}"))
    columns = list(zip(*rows))
    return BoxTable(*(np.array(column) for column in columns[:-1]), names=list(columns[-1]))


class RaycastScene:
    """Open3D's CPU raycaster over the boxes of a world; geometry id == row of `boxes`."""

    def __init__(self, world):
        self.boxes = world_boxes(world)
        self.scene = o3d.t.geometry.RaycastingScene()
        for centre, rotation, extents in zip(self.boxes.centres, self.boxes.rotations, self.boxes.extents):
            vertices = (_CUBE_VERTICES * extents) @ rotation.T + centre
            mesh = o3d.t.geometry.TriangleMesh()
            mesh.vertex.positions = o3d.core.Tensor(vertices.astype(np.float32))
            mesh.triangle.indices = o3d.core.Tensor(_CUBE_TRIANGLES)
            self.scene.add_triangles(mesh)

    def cast(self, origins, directions):
        """Rays (N, 3) each; returns t (N,) with inf on a miss, box row (N,) with -1, normals (N, 3)."""
        rays = np.concatenate([origins, directions], axis=1).astype(np.float32)
        hits = self.scene.cast_rays(o3d.core.Tensor(rays))
        t_hit = hits["t_hit"].numpy()
        geometry = hits["geometry_ids"].numpy().astype(np.int64)
        geometry[~np.isfinite(t_hit)] = -1
        return t_hit, geometry, hits["primitive_normals"].numpy()


@dataclass
class ShadingTable:
    """The box table in float32 with one extra row, the last, standing for rays that hit nothing,
    so shading needs no masks."""

    rotations: np.ndarray
    centres: np.ndarray
    colors: np.ndarray
    texture_kind: np.ndarray
    texture_scale: np.ndarray
    texture_amplitude: np.ndarray
    class_ids: np.ndarray
    object_index: np.ndarray

    @classmethod
    def from_boxes(cls, boxes, miss_color):
        def extended(values, miss_value, dtype):
            return np.concatenate([values, np.asarray(miss_value)[None]]).astype(dtype)
        return cls(extended(boxes.rotations, np.eye(3), np.float32), extended(boxes.centres, np.zeros(3), np.float32),
                   extended(boxes.colors, miss_color, np.float32), extended(boxes.texture_kind, 0, np.int64),
                   extended(boxes.texture_scale, 1.0, np.float32), extended(boxes.texture_amplitude, 0.0, np.float32),
                   extended(boxes.class_ids, 0, np.uint8), extended(boxes.object_index, -1, np.int32))
