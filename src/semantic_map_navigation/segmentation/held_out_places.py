"""Whether a closed-loop round's fine-tune helps the model where the robot did not train.

A round's frames come from a handful of places in the new layout, and a fine-tune on them can get
better at those views while it gets worse at others of the same layout: in layout 3925 the PR2's
round learned its own views (mean IU 0.89 -> 0.93 on them, labelled from the truth) and lost on
the evaluation's (0.79 -> 0.75), calling grey walls at a fridge's height the fridge
(models/README.md, "held-out places").  The self-labelled validation split cannot see that, since
its frames stand beside training frames of the same places.  So some places' frames are held out:
a fine-tune on the rest is judged on them, by the map's labels, against the model before."""
import os
from dataclasses import dataclass

import numpy as np

from ..dataset.writer import frame_pose
from .metrics import confusion_histogram, shown_mean_iu


@dataclass
class PlaceCheck:
    places: int  # places the round's frames were taken at
    held_out: int  # frames of the held-out places
    mean_iu_before: float  # on the held-out frames' labels, the model the round started from
    mean_iu_after: float  # the same, the model fine-tuned without them
    # How much the fine-tune may lose there and still be kept (0: it must gain).  Held-out places
    # the model already segments well leave it nothing to gain: in layout 3944 the humanoid's
    # fine-tune went 0.890 -> 0.882 on 16 such frames and was refused, though it gained +0.098 by
    # the truth (models/README.md, "Several fine-tunes averaged").
    tolerance: float = 0.0

    @property
    def passed(self):
        """Whether the fine-tune is kept: it gains on the held-out frames, or loses no more than the
        tolerance (never when either figure is NaN: held-out frames with nothing labelled judge nothing)."""
        return self.mean_iu_after > self.mean_iu_before - self.tolerance

    def line(self):
        verdict = "kept" if self.passed else "not kept: the round keeps the model it started from"
        allowed = f" (a loss of up to {self.tolerance:.3f} allowed)" if self.tolerance > 0 else ""
        return (f"{self.held_out} frames of {self.places} places held out: mean IU on their labels "
                f"{self.mean_iu_before:.3f} before, {self.mean_iu_after:.3f} after a fine-tune without them; "
                f"the fine-tune is {verdict}{allowed}")


def camera_positions(directory, names):
    """(N, 2) map-frame x, y of each frame's camera (its info.yaml's camera_pose)."""
    return np.array([frame_pose(os.path.join(directory, name), "holding out places").position[:2] for name in names],
                    dtype=float).reshape(-1, 2)


def frame_places(positions, radius):
    """Place index of each frame, in the frames' order: a frame joins the nearest place whose first
    frame is within `radius` m, or starts a new place (a waypoint's head sweep and base turns stay
    within a few centimetres; waypoints are a lattice step apart)."""
    starts, places = [], []
    for position in np.asarray(positions, dtype=float):
        distances = [np.linalg.norm(position - start) for start in starts]
        if distances and min(distances) < radius:
            places.append(int(np.argmin(distances)))
        else:
            starts.append(position)
            places.append(len(starts) - 1)
    return np.array(places, dtype=int)


def held_out_mask(places, every):
    """True for the frames of every `every`-th place from the second on (places 1, 1 + every, ...);
    all False when there are fewer than two places, which leaves nothing to train on or to judge."""
    places = np.asarray(places, dtype=int)
    count = int(places.max()) + 1 if places.size else 0
    if every <= 0 or count < 2:
        return np.zeros(places.shape, dtype=bool)
    return np.isin(places, np.arange(1, count, every))


def held_out_mean_iu(segmenter, frames, class_count):
    """Mean IU of `segmenter`'s predictions on (name, image, labels) frames, against their labels,
    over the classes those labels show (NaN when they show none).  A class with no labelled pixel
    there, because vetting ignored its labels or it is out of view, has nothing to be judged
    against: counting its IU as 0 as soon as a model predicts a pixel of it (fcn's
    label_accuracy_score) judged the fine-tune by those few pixels.  In layout 3932 the humanoid's
    fine-tune gained on all four classes shown (0.882 -> 0.927) and was refused at 0.741 for 2830
    pixels of the drawer, whose labels vetting had ignored.  Those pixels still count against the
    class their labels give."""
    histogram = np.zeros((class_count, class_count), dtype=np.int64)
    for _, image, labels in frames:
        histogram += confusion_histogram(labels, segmenter.predict_network_image(image), class_count)
    return shown_mean_iu(histogram)
