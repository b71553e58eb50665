"""Localisation accuracy against the simulator's true object poses."""
from dataclasses import dataclass, field

import numpy as np

from ..coverage import coverage_waypoints
from ..geometry import Pose, wrap_angle
from ..sim.render import Renderer


from ..camera_geometry import depth_to_points


@dataclass
class Errors:
    centre: dict = field(default_factory=dict)  # class name -> [metres]
    yaw: dict = field(default_factory=dict)  # class name -> [radians]
    missed: dict = field(default_factory=dict)  # class name -> count of visible objects not found
    truncated: dict = field(default_factory=dict)  # class name -> [bool] per entry of centre/yaw

    def add(self, name, centre, yaw, truncated=False):
        self.centre.setdefault(name, []).append(centre)
        self.yaw.setdefault(name, []).append(yaw)
        self.truncated.setdefault(name, []).append(truncated)

    def whole_views(self):
        """The same errors restricted to clusters not cut by the image border."""
        out = Errors(missed=dict(self.missed))
        for name in self.centre:
            for c, y, t in zip(self.centre[name], self.yaw[name], self.truncated[name]):
                if not t:
                    out.add(name, c, y)
        return out


def true_boxes(world):
    """[(class id, object name, box centre (3,), object yaw)] of every classed object."""
    out = []
    for obj in world.objects:
        if obj.class_name is None:
            continue
        pose = world.object_pose(obj.name)
        out.append((world.class_id(obj.class_name), obj.name, world.box_centre(obj.name), pose.yaw))
    return out


def camera_poses(world, profile, count, seed):
    rng = np.random.default_rng(seed)
    waypoints = coverage_waypoints(world, step=0.7, robot_radius=profile.base_radius, seed=seed)
    for i in range(count):
        x, y, yaw = waypoints[rng.integers(len(waypoints))]
        yaw += rng.uniform(-np.pi, np.pi)
        pan = rng.uniform(*np.clip([-0.6, 0.6], *profile.pan.limits))
        tilt = rng.uniform(*np.clip([0.15, 0.6], *profile.tilt.limits))
        yield Pose.from_xyz_yaw(x, y, 0.0, yaw).compose(profile.optical_in_base(pan, tilt))


def evaluate(localiser, world, profile, camera, frames=40, seed=0, distance=(1.0, 4.0), label_source=None):
    """Errors of completed boxes vs true ones, for objects `distance` m from the camera that the
    frame's true labels show with at least 200 pixels.  label_source(frame) gives the labels to use
    (default: the simulator's true labels)."""
    renderer = Renderer(world, camera)
    rng = np.random.default_rng(seed)
    truth = true_boxes(world)
    errors = Errors()
    timings = []
    for camera_pose in camera_poses(world, profile, frames, seed):
        frame = renderer.render(camera_pose, rng)
        labels = frame.labels if label_source is None else label_source(frame)
        result = localiser.process(labels, depth_to_points(frame.depth, camera), camera_pose)
        timings.append(result.timings)
        for label, name, centre, yaw in truth:
            obj_index = [o.name for o in world.objects].index(name)
            visible = int((frame.instances == obj_index).sum())
            range_ = np.linalg.norm(centre - camera_pose.position)
            if visible < 200 or not distance[0] <= range_ <= distance[1]:
                continue
            class_name = world.classes[label]
            candidates = [d for d in result.detections if d.label == label and d.completed is not None]
            if not candidates:
                errors.missed[class_name] = errors.missed.get(class_name, 0) + 1
                continue
            best = min(candidates, key=lambda d: np.linalg.norm(d.completed.box.centre[:2] - centre[:2]))
            centre_error = float(np.linalg.norm(best.completed.box.centre[:2] - centre[:2]))
            if centre_error > 1.0:
                errors.missed[class_name] = errors.missed.get(class_name, 0) + 1
                continue
            yaw_error = abs(wrap_angle(best.completed.box.yaw - yaw))
            if class_name in world.symmetric_classes:
                yaw_error = min(yaw_error, np.pi - yaw_error)
            errors.add(class_name, centre_error, yaw_error, best.truncated)
    return errors, timings


def summary_rows(errors):
    rows = []
    names = sorted(set(errors.centre) | set(errors.missed))
    everything = Errors()
    for name in names:
        for c, y in zip(errors.centre.get(name, []), errors.yaw.get(name, [])):
            everything.add("all", c, y)
    everything.missed["all"] = sum(errors.missed.values())
    for name in names + ["all"]:
        source = everything if name == "all" else errors
        centre = np.array(source.centre.get(name, [np.nan]))
        yaw = np.degrees(np.array(source.yaw.get(name, [np.nan])))
        rows.append((name, len(source.centre.get(name, [])), source.missed.get(name, 0), np.nanmedian(centre),
                     np.nanpercentile(centre, 90), np.nanmedian(yaw), np.nanpercentile(yaw, 90)))
    return rows
