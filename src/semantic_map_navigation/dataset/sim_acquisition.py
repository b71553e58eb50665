"""Self-labelled acquisition in the simulator without ROS: the moving around of moving_around, the
frame filter and the labeller of dataset_collector, on the simulator stepped in sim time.

What acquisition.launch does, minus the transport: a frame is decided from the camera's believed
poses (what TF gives the collector) before it is rendered, and only kept frames are rendered and
labelled, which makes it run many times faster than real time.  The annotated world (labels and
waypoints) and the world the simulator renders may differ: that is the closed loop, where a saved
semantic map labels frames of the layout the robot is really in.
"""
import time
from collections import deque
from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np

from ..camera_geometry import depth_to_points
from ..coverage import MovingAroundOptions, head_move_time, moving_around_waypoints, waypoint_views
from ..geometry import Pose
from ..localisation.world_matching import PoseCorrection, WorldMatcher, carries_over
from ..sim.appearance import AppearanceOptions, randomised_light, randomised_world
from ..sim.planner import PlanningError
from ..sim.simulator import SimConfig, Simulator
from .boxes import world_label_boxes
from .collector import Collector, DecodedFrame
from .frame_filter import KEEP, FrameFilter


@dataclass
class AcquisitionOptions:
    duration: float = 300.0  # s of sim time
    padding_factor: float = 1.2  # the label boxes' (world_boxes' ~padding_factor)
    velocity_window: float = 0.1  # s between the two camera poses the speed is measured from
    record_ground_truth: bool = True
    seed: int = 0  # the coverage waypoints' (moving_around's ~seed)
    moving: MovingAroundOptions = field(default_factory=MovingAroundOptions)
    appearance: Optional[AppearanceOptions] = None  # randomised colours and light (seeded by `seed`), or none
    # Correct the believed camera pose from each kept frame against the annotated world before
    # labelling (localisation/world_matching, dataset_collector's ~correct_pose).
    correct_pose: bool = True
    # Carry the correction from frame to frame (True) or match each frame from its own believed pose
    # (False); None: as the robot profile says, carried only where it has no map localisation.
    carry_correction: Optional[bool] = None


@dataclass
class AcquisitionReport:
    counts: dict  # the collector's: read, kept, moving, duplicate, ...
    sim_seconds: float
    wall_seconds: float
    waypoints: int
    unreached: int  # base goals not reached

    @property
    def kept(self):
        return self.counts.get(KEEP, 0)

    def line(self):
        return (f"{self.kept} frames kept of {self.counts.get('read', 0)} in {self.sim_seconds:.0f} s of sim time, "
                f"{self.wall_seconds:.1f} s wall ({self.sim_seconds / max(self.wall_seconds, 1e-9):.1f}x real time, "
                f"{self.kept / max(self.wall_seconds, 1e-9):.1f} kept frames per wall second)")


class _Acquisition:
    def __init__(self, sim, collector, boxes, options):
        self.sim, self.collector, self.boxes, self.options = sim, collector, boxes, options
        self.poses = deque()  # (sim time, believed base (x, y, yaw), head (pan, tilt)) of recent steps
        self.unreached = 0
        profile = sim.profile
        self.head = np.array([profile.pan.initial, profile.tilt.initial])  # as last commanded

    def out_of_time(self):
        return self.sim.time >= self.options.duration

    def _camera_pose(self, base, head):
        return Pose.from_xyz_yaw(base[0], base[1], 0.0, base[2]).compose(self.sim.profile.optical_in_base(*head))

    def _pose_at(self, stamp):
        """The believed camera pose at the last step not after `stamp` (TF's lookup at that stamp)."""
        for when, base, head in reversed(self.poses):
            if when <= stamp + 1e-9:
                return self._camera_pose(base, head)
        return None

    def _step(self):
        sim = self.sim
        due_before = sim.next_frame_time
        sim.step(render=False)
        self.poses.append((sim.time, np.array(sim.believed_pose()), sim.head.position.copy()))
        while self.poses and self.poses[0][0] < sim.time - 2 * self.options.velocity_window - sim.config.step:
            self.poses.popleft()
        if sim.next_frame_time != due_before:  # the camera was due at this step
            self._frame()

    def _frame(self):
        sim, window = self.sim, self.options.velocity_window
        stamp = sim.time
        pose = self._pose_at(stamp) if stamp > window else None
        previous = self._pose_at(stamp - window) if pose is not None else None

        def decode():
            shot = sim.render_frame()
            truth = shot.frame.labels if self.options.record_ground_truth else None
            return DecodedFrame(shot.frame.bgr, depth_to_points(shot.frame.depth, sim.camera), sim.camera, truth)

        frames = sim.profile.frames
        info = {"stamp": stamp, "image_frame": frames["optical"], "cloud_frame": frames["optical"],
                "map_frame": frames["map"]}
        if self.collector.process(int(round(stamp * 1e9)), pose, previous, window, self.boxes, decode, info) != KEEP:
            sim.forget_last_frame()  # a frame not rendered: the next one's motion blur has nothing to smear

    def run_for(self, seconds, until=None):
        end = self.sim.time + seconds
        while self.sim.time < end and not self.out_of_time():
            self._step()
            if until is not None and until():
                return

    def drive(self, x, y, yaw):
        sim = self.sim
        try:
            goal = sim.base.set_goal(sim.believed_pose(), np.array([x, y, yaw]), sim.time, sim.true_pose)
        except PlanningError:
            return False
        self.run_for(self.options.moving.goal_timeout, until=lambda: goal.status != "active")
        if goal.status == "active":
            sim.base.cancel_goal()
            return False
        return goal.status == "succeeded"

    def look(self, pan, tilt):
        sim, profile = self.sim, self.sim.profile
        pan, tilt = profile.pan.clamp(pan), profile.tilt.clamp(tilt)
        move_time = head_move_time(profile, self.head, pan, tilt)
        sim.head.command(sim.head.joint_names, [(move_time, [pan, tilt])], sim.time)
        self.head = np.array([pan, tilt])
        self.run_for(move_time + self.options.moving.pause)

    def move_around(self, waypoints):
        lap = 0
        while not self.out_of_time():
            for x, y, yaw in waypoints:
                for heading, looks in waypoint_views(yaw, lap, self.options.moving):
                    if self.out_of_time():
                        break
                    if not self.drive(x, y, heading):
                        self.unreached += 1
                        break
                    for pan, tilt in looks:
                        if self.out_of_time():
                            break
                        self.look(pan, tilt)
            lap += 1


def acquire_in_sim(real_world, annotated_world, profile, writer, options=None, sim_config=None, frame_filter=None,
                   labeller_options=None, method="points"):
    """Move around `real_world` as the simulator renders it, labelling the kept frames from
    `annotated_world`'s boxes into `writer` (a DatasetWriter).  Returns an AcquisitionReport."""
    options = options or AcquisitionOptions()
    sim_config = sim_config or SimConfig(width=320, height=240, seed=options.seed)
    if options.appearance is not None:
        rng = np.random.default_rng([options.seed, 1])
        real_world = randomised_world(real_world, rng, options.appearance)
        gain, tint = randomised_light(rng, options.appearance)
        sim_config = replace(sim_config, light_gain=gain, light_tint=tint)
    sim = Simulator(real_world, profile, sim_config)
    # A localised robot's belief is right in each frame: its correction does not carry over (world_matching).
    correction = None
    if options.correct_pose:
        correction = PoseCorrection(WorldMatcher(annotated_world),
                                    carry_over=carries_over(profile, options.carry_correction))
    collector = Collector(writer, frame_filter or FrameFilter(), labeller_options, method, correction)
    boxes = world_label_boxes(annotated_world, options.padding_factor)
    waypoints = moving_around_waypoints(annotated_world, options.moving.grid_step, profile.base_radius, options.seed)
    acquisition = _Acquisition(sim, collector, boxes, options)
    start = time.perf_counter()
    acquisition.move_around(waypoints)
    return AcquisitionReport(collector.summary(), sim.time, time.perf_counter() - start, len(waypoints),
                             acquisition.unreached)
