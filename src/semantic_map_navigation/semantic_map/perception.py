"""One frame into the semantic map: labels (FCN or ground truth) -> 3-D localisation -> completed
object poses -> association and negative evidence."""
from ..camera_geometry import depth_to_points
from ..segmentation.inputs import heights_above_floor
from .semantic_map import Observation, expected_visible, fold_frame


class Perception:
    def __init__(self, semantic_map, localiser, camera, segmenter=None, scale=1.0, proba_threshold=0.0):
        self.map, self.localiser, self.camera = semantic_map, localiser, camera
        self.segmenter, self.scale, self.proba_threshold = segmenter, scale, proba_threshold
        self.frames = 0
        self.misfits = {}  # detections dropped for not fitting their class, by reason, over all frames

    def labels(self, bgr, true_labels=None, depth=None, camera_pose=None):
        if self.segmenter is None:
            if true_labels is None:
                raise ValueError("no segmentation model and no ground-truth labels for this frame")
            return true_labels
        heights = heights_above_floor(depth, self.camera, camera_pose) if self.segmenter.needs_depth else None
        return self.segmenter.predict(bgr, self.scale, proba_threshold=self.proba_threshold, depth=depth, heights=heights)

    def process(self, bgr, depth, camera_pose, stamp, true_labels=None):
        """camera_pose: where the robot believes its optical frame is in the map."""
        labels = self.labels(bgr, true_labels, depth, camera_pose)
        result = self.localiser.process(labels, depth_to_points(depth, self.camera), camera_pose)
        observations = [Observation(self.map.world.classes[d.label], d.completed.pose, d.completed.confidence, stamp)
                        for d in result.detections if d.completed is not None]
        expected = expected_visible(self.map, camera_pose, self.camera, depth)
        report = fold_frame(self.map, observations, stamp, expected, [d.rejected for d in result.rejected])
        self.frames += 1
        for reason, count in report.misfits.items():
            self.misfits[reason] = self.misfits.get(reason, 0) + count
        return report
