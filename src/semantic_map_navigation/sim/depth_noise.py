"""Kinect-like depth error.

Axial noise grows with the square of distance (the structured-light model of Nguyen, Izadi and
Lovell, 2012: sigma = 1.2 mm + 1.9 mm * (z - 0.4 m)^2), depth is quantised in disparity so the
step also grows with z^2, and readings drop out past the range limits, at grazing incidence and at
random.
"""
from dataclasses import dataclass

import numpy as np


@dataclass
class DepthNoise:
    enabled: bool = True
    sigma_base: float = 0.0012  # m
    sigma_quadratic: float = 0.0019  # m per (m - 0.4 m)^2
    quantisation_at_1m: float = 0.0025  # m: depth step at 1 m; z^2 times this elsewhere
    grazing_start_deg: float = 70.0  # incidence angle where dropouts begin ...
    grazing_end_deg: float = 85.0  # ... and where every reading drops out
    random_dropout: float = 0.002  # share of readings lost at random


def apply_depth_noise(true_depth, incidence_cos, camera, noise, rng):
    """Noisy depth (float32, NaN = no reading) from true depth (inf = miss) and incidence cosine."""
    depth = np.asarray(true_depth, dtype=np.float32)
    valid = np.isfinite(depth) & (depth >= camera.min_range) & (depth <= camera.max_range)
    if not noise.enabled:
        return np.where(valid, depth, np.nan).astype(np.float32)
    angle = np.degrees(np.arccos(np.clip(incidence_cos, 0.0, 1.0)))
    drop_probability = np.clip((angle - noise.grazing_start_deg) / (noise.grazing_end_deg - noise.grazing_start_deg),
                               0.0, 1.0)
    drop_probability = np.maximum(drop_probability, noise.random_dropout)
    valid &= rng.random(depth.shape, dtype=np.float32) >= drop_probability
    z = np.where(valid, depth, 1.0)
    sigma = noise.sigma_base + noise.sigma_quadratic * (z - 0.4) ** 2
    z = z + rng.standard_normal(z.shape, dtype=np.float32) * sigma
    disparity_unit = 1.0 / noise.quantisation_at_1m
    z = disparity_unit / np.maximum(np.round(disparity_unit / np.maximum(z, 1e-3)), 1.0)
    return np.where(valid, z, np.nan).astype(np.float32)
