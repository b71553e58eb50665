"""Randomised looks for training acquisitions: distractor colours and the room's light.

The look-alike whites (walls, doors, a white cabinet and the fridge share a colour by design) are
what a segmenter trained in one look confuses.  Drawing the colours of the objects in no class
(the distractors) at random, jittering every other colour a little and changing the light from run
to run makes colour alone a poor cue, so the network learns shape and context.  Labels never
depend on colour, so the self-labelling is unchanged.

The room's fixed structure (walls, floor, ceiling and doors: what rearranging leaves in place) is
shifted by one jitter for all of it, so its colours keep their differences: a door's leaf differs
from its wall by only a few hundredths, and painting the walls, or jittering each part on its own,
takes that cue away (`paint_structure` does, as the first acquisitions did)."""
from dataclasses import dataclass

import numpy as np


@dataclass
class AppearanceOptions:
    distractor_share: float = 0.5  # chance that a part of an object in no class gets a random colour
    jitter: float = 0.06  # +- per colour component of every other part (0..1 units)
    light_gain: tuple = (0.75, 1.25)  # the run's light gain is drawn from this range
    light_tint: float = 0.08  # +- per channel of the run's light tint
    # The structure is drawn like the furniture in no class, and every part jittered on its own
    # (as the shipped RGB-D model's acquisitions were, models/README steps 1 and 4).
    paint_structure: bool = False


def randomised_world(world, rng, options=None):
    """A copy of `world` with its parts' colours randomised as `options` says."""
    options = options or AppearanceOptions()
    out = world.copy()
    structure = set() if options.paint_structure else {obj.name for obj in out.structure_objects()}
    # drawn only when used, so that paint_structure draws what the shipped model's acquisitions drew
    structure_shift = rng.uniform(-options.jitter, options.jitter, 3) if structure else None
    for obj in out.objects:
        for part in obj.parts:
            if obj.name in structure:
                part.color = np.clip(part.color + structure_shift, 0.0, 1.0)
            elif obj.class_name is None and rng.random() < options.distractor_share:
                part.color = rng.uniform(0.1, 0.95, 3)
            else:
                part.color = np.clip(part.color + rng.uniform(-options.jitter, options.jitter, 3), 0.0, 1.0)
    return out


def randomised_light(rng, options=None):
    """(gain, tint) for SimConfig.light_gain and light_tint."""
    options = options or AppearanceOptions()
    return float(rng.uniform(*options.light_gain)), tuple(1.0 + rng.uniform(-options.light_tint, options.light_tint, 3))
