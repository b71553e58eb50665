"""Kinect-like frames of a world: shaded, textured BGR, noisy registered depth, true labels."""
from dataclasses import dataclass, field

import numpy as np

from ..camera_geometry import pixel_rays
from ..world import TEXTURE_KINDS
from .depth_noise import DepthNoise, apply_depth_noise
from .scene import RaycastScene, ShadingTable

_TEXTURE = {name: index for index, name in enumerate(TEXTURE_KINDS)}
MISS_COLOR = np.array([0.05, 0.05, 0.06])


@dataclass
class Lighting:
    """A sky light from the ceiling plus ambient; `gain` and `tint` vary the room's light."""

    direction: np.ndarray = field(default_factory=lambda: np.array([0.3, -0.2, 1.0]))
    ambient: float = 0.45
    diffuse: float = 0.55
    gain: float = 1.0
    tint: np.ndarray = field(default_factory=lambda: np.ones(3))


@dataclass
class Frame:
    bgr: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres along the optical axis, NaN where the sensor gives none
    labels: np.ndarray  # (H, W) uint8 true class per pixel (0 for background and misses)
    instances: np.ndarray  # (H, W) int32 index of the object in world.objects, -1 on a miss
    true_depth: np.ndarray  # (H, W) float32 noise-free depth, inf on a miss


def _texture_pattern(kind, local, scale):
    """Pattern in 0..1 per hit, from the hit's coordinates in its box's frame."""
    cell = np.floor(local / scale[:, None])
    pattern = np.zeros(len(local), dtype=np.float32)
    noise = kind == _TEXTURE["noise"]
    if noise.any():
        hashed = np.sin(cell[noise] @ np.array([12.9898, 78.233, 37.719])) * 43758.5453
        pattern[noise] = hashed - np.floor(hashed)
    wood = kind == _TEXTURE["wood"]
    if wood.any():
        x, y = local[wood, 0], local[wood, 1]
        s = scale[wood]
        pattern[wood] = 0.5 + 0.5 * np.sin(2 * np.pi * (y + 0.3 * s * np.sin(2 * np.pi * x / (7 * s))) / s)
    checker = kind == _TEXTURE["checker"]
    if checker.any():
        pattern[checker] = np.mod(cell[checker].sum(axis=1), 2.0)
    stripes = kind == _TEXTURE["stripes"]
    if stripes.any():
        pattern[stripes] = 0.5 + 0.5 * np.sin(2 * np.pi * local[stripes, 2] / scale[stripes])
    return pattern


class Renderer:
    def __init__(self, world, camera, depth_noise=None, color_noise=2.0, seed=0):
        self.world = world
        self.camera = camera
        self.depth_noise = depth_noise or DepthNoise()
        rays = pixel_rays(camera).reshape(-1, 3)
        self.rays_optical = rays.astype(np.float32)
        # A rotation keeps a ray's length, so the unit rays used for incidence need this once.
        self.inverse_ray_length = (1.0 / np.linalg.norm(rays, axis=1)).astype(np.float32)
        # Sensor noise drawn once and shifted at random per frame: fresh Gaussians cost more than the cast.
        bank_rng = np.random.default_rng(seed)
        self.color_noise_bank = np.round(bank_rng.normal(0.0, color_noise, (2 * len(rays), 3))).astype(np.float32)
        self.set_world(world)

    def set_world(self, world):
        """The real world changed (an object moved, a door opened): rebuild the scene."""
        self.world = world
        self.scene = RaycastScene(world)
        self.table = ShadingTable.from_boxes(self.scene.boxes, MISS_COLOR)

    def render(self, camera_pose, rng, lighting=None, noisy=True):
        """Render from `camera_pose`, the optical frame's pose in the world frame."""
        lighting = lighting or Lighting()
        cam = self.camera
        pixels = cam.width * cam.height
        shape = (cam.height, cam.width)
        rotation = camera_pose.rotation.as_matrix().astype(np.float32)
        position = camera_pose.position.astype(np.float32)
        directions = self.rays_optical @ rotation.T
        t_hit, box, normals = self.scene.cast(np.broadcast_to(position, directions.shape), directions)
        hit = box >= 0
        row = np.where(hit, box, len(self.table.colors) - 1)
        table = self.table
        distance = np.where(hit, t_hit, 0.0).astype(np.float32)

        points = position + directions * distance[:, None]
        local = np.einsum("nji,nj->ni", table.rotations[row], points - table.centres[row])
        pattern = _texture_pattern(table.texture_kind[row], local, table.texture_scale[row])
        darken = 1.0 - table.texture_amplitude[row] * pattern
        # Faces are lit from either side, as a room is lit from several lamps; misses stay unlit.
        light = (lighting.direction / np.linalg.norm(lighting.direction)).astype(np.float32)
        shade = np.where(hit, lighting.ambient + lighting.diffuse * np.abs(normals @ light), 1.0).astype(np.float32)
        gain = (255.0 * lighting.gain * np.asarray(lighting.tint)).astype(np.float32)
        colors = table.colors[row] * (darken * shade)[:, None] * gain
        if noisy:
            offset = int(rng.integers(0, pixels))
            colors += self.color_noise_bank[offset:offset + pixels]
        bgr = np.clip(colors, 0, 255).astype(np.uint8).reshape(cam.height, cam.width, 3)[..., ::-1]

        true_depth = np.where(hit, t_hit, np.inf).astype(np.float32).reshape(shape)
        if noisy:
            incidence = np.abs(np.einsum("ni,ni->n", directions, normals)) * self.inverse_ray_length
            depth = apply_depth_noise(true_depth, incidence.reshape(shape), cam, self.depth_noise, rng)
        else:
            depth = np.where(np.isfinite(true_depth), true_depth, np.nan).astype(np.float32)
        return Frame(np.ascontiguousarray(bgr), depth, table.class_ids[row].reshape(shape),
                     table.object_index[row].reshape(shape), true_depth)


def motion_blur(current, previous, linear_speed, angular_speed, strength=0.6, speed_scale=(0.5, 1.0)):
    """Smear a frame towards the previous one in proportion to how fast the camera moves."""
    if previous is None or previous.shape != current.shape:
        return current
    weight = strength * min(1.0, linear_speed / speed_scale[0] + angular_speed / speed_scale[1])
    if weight <= 0.0:
        return current
    mixed = (1.0 - weight) * current.astype(np.float32) + weight * previous.astype(np.float32)
    return mixed.astype(np.uint8)
