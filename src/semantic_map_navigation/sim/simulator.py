"""The simulated home and robot, advanced in fixed sim-time steps; no ROS in here."""
from dataclasses import dataclass, field

import numpy as np

from ..camera_geometry import depth_to_points
from ..geometry import Pose
from ..localisation.world_localiser import WorldLocaliser
from .base import BaseDrive, GoalTolerance, integrate
from .depth_noise import DepthNoise
from .grid import occupancy_grid
from .head import Head
from .odometry import Odometry
from .render import Lighting, Renderer, motion_blur


@dataclass
class SimConfig:
    width: int = 640
    height: int = 480
    camera_rate: float = 10.0  # Hz of sim time
    step: float = 0.02  # s of sim time per physics step
    seed: int = 0
    depth_noise: bool = True
    color_noise: float = 2.0  # stddev, 0..255 units
    motion_blur: bool = True
    light_variation: bool = True
    light_gain: float = 1.0  # the run's light, on top of its variation in time (appearance.randomised_light)
    light_tint: tuple = (1.0, 1.0, 1.0)
    odometry_drift: bool = True
    localisation_error: bool = True
    stamp_jitter: float = 0.004  # s: depth stamps differ from RGB by up to this
    # A robot without map localisation (the humanoid) corrects map -> odom from its own still
    # frames, matched to the room's fixed structure (localisation/world_localiser).  Off (the
    # default: acquisition corrects its labels' poses itself), its walking drift shows in full.
    world_localisation: bool = False
    tolerance: GoalTolerance = field(default_factory=GoalTolerance)


@dataclass
class CameraFrame:
    stamp: float  # sim time of the RGB image
    depth_stamp: float
    frame: object  # render.Frame
    camera_pose_true: Pose  # optical frame in the map, for evaluation only


class Simulator:
    def __init__(self, world, profile, config=None):
        self.world = world
        self.profile = profile
        self.config = config or SimConfig()
        self.rng = np.random.default_rng(self.config.seed)
        self.time = 0.0
        start = world.robot_start
        self.true_pose = np.array([start.position[0], start.position[1], start.yaw])
        self.grid = occupancy_grid(world)
        self.base = BaseDrive(profile, self.grid, self.config.tolerance)
        self.odometry = Odometry(profile, self.true_pose, self.rng, self.config.odometry_drift,
                                 self.config.localisation_error)
        self.head = Head(profile)
        # The world's fixed structure is the annotated world's: rearranging moves only furniture.
        self.localiser = WorldLocaliser(world, self.odometry.map_to_odom) \
            if self.config.world_localisation and not profile.localised else None
        self.camera = profile.camera.scaled(self.config.width, self.config.height)
        noise = DepthNoise(enabled=self.config.depth_noise)
        self.renderer = Renderer(world, self.camera, noise, self.config.color_noise, seed=self.config.seed)
        self.next_frame_time = 0.0
        self._previous_bgr = None
        self._previous_camera = None

    # ------------------------------------------------------------------ world changes
    def set_world(self, world, rebuild_grid=True):
        """Replace the real world (an object moved or a door opened): re-render, and re-plan on it
        unless `rebuild_grid` is False (manipulation that leaves the floor plan as it was)."""
        self.world = world
        if rebuild_grid:
            self.grid = occupancy_grid(world)
            self.base.grid = self.grid
        self.renderer.set_world(world)

    # ------------------------------------------------------------------ poses
    def believed_pose(self):
        return self.odometry.believed_pose()

    def base_pose_true(self):
        return Pose.from_xyz_yaw(self.true_pose[0], self.true_pose[1], 0.0, self.true_pose[2])

    def camera_pose_true(self):
        return self.base_pose_true().compose(self.profile.optical_in_base(*self.head.position))

    # ------------------------------------------------------------------ stepping
    def step(self, render=True):
        """One physics step; returns a CameraFrame when the camera is due (and `render`), else None."""
        dt = self.config.step
        velocity = self.base.step(self.true_pose, self.believed_pose(), self.time, dt)
        self.true_pose = integrate(self.true_pose, velocity, dt)
        self.odometry.update(self.true_pose, velocity, dt)
        self.head.step(self.time, dt)
        self.time += dt
        if self.time + 1e-9 >= self.next_frame_time:
            self.next_frame_time += 1.0 / self.config.camera_rate
            if not render:
                return None
            frame = self.render_frame()
            self._localise(frame)
            return frame
        return None

    def _still(self, linear=0.02, angular=0.05):
        """The base and head are at rest (by the commands applied): a frame free of motion blur."""
        return bool(np.all(np.abs(self.base.velocity[:2]) < linear) and abs(self.base.velocity[2]) < angular
                    and not self.head.targets)

    def _localise(self, frame):
        if self.localiser is None or not self._still():
            return
        points = depth_to_points(frame.frame.depth, self.camera)
        self.odometry.map_to_odom = self.localiser.update(points, self.odometry.odom_pose,
                                                          self.profile.optical_in_base(*self.head.position))

    def lighting(self):
        run_gain, run_tint = self.config.light_gain, np.asarray(self.config.light_tint, float)
        if not self.config.light_variation:
            return Lighting(gain=run_gain, tint=run_tint)
        t = self.time
        gain = run_gain * (1.0 + 0.12 * np.sin(2 * np.pi * t / 97.0) + 0.05 * np.sin(2 * np.pi * t / 13.0))
        tint = run_tint * (1.0 + 0.03 * np.array([np.sin(t / 41.0), np.sin(t / 53.0 + 1.0), np.sin(t / 37.0 + 2.0)]))
        direction = np.array([0.3 + 0.2 * np.sin(t / 61.0), -0.2 + 0.2 * np.cos(t / 71.0), 1.0])
        return Lighting(direction=direction, gain=gain, tint=tint)

    def forget_last_frame(self):
        """A frame that was due and not rendered: the next frame has no earlier one to smear into."""
        self._previous_bgr = None
        self._previous_camera = None

    def render_frame(self):
        camera_pose = self.camera_pose_true()
        frame = self.renderer.render(camera_pose, self.rng, self.lighting())
        if self.config.motion_blur and self._previous_camera is not None:
            interval = 1.0 / self.config.camera_rate
            linear = np.linalg.norm(camera_pose.position - self._previous_camera.position) / interval
            angular = (camera_pose.rotation.inv() * self._previous_camera.rotation).magnitude() / interval
            frame.bgr = motion_blur(frame.bgr, self._previous_bgr, linear, angular)
        self._previous_bgr = frame.bgr
        self._previous_camera = camera_pose
        jitter = self.rng.uniform(-self.config.stamp_jitter, self.config.stamp_jitter) if self.config.stamp_jitter else 0.0
        return CameraFrame(self.time, max(0.0, self.time + jitter), frame, camera_pose)
