"""The 'jsk' frame-filter preset against a re-implementation of camera_coords_change_trigger written
from the facts in the reference notes (a 100 Hz timer on the camera pose; all four conditions;
the raw quaternion 4-vector; the first tick saved), on synthetic camera trajectories."""
import math

import numpy as np
import pytest

from semantic_map_navigation.dataset.frame_filter import KEEP, FrameFilter, preset_options
from semantic_map_navigation.geometry import Pose

TICK = 0.01  # s: the trigger's 100 Hz timer


class ReferenceTrigger:
    """camera_coords_change_trigger's decision, tick by tick."""

    def __init__(self, threshold=0.03, speed_limit=0.01):
        self.threshold, self.speed_limit = threshold, speed_limit
        self.saved = None  # (position, quaternion) of the last triggered tick
        self.previous = None  # (time, position, quaternion) of the previous tick

    def tick(self, time, position, quaternion):
        if self.previous is None:
            speed = rotation_speed = 0.0
        else:
            then, p0, q0 = self.previous
            speed = math.dist(position, p0) / (time - then)
            rotation_speed = math.dist(quaternion, q0) / (time - then)
        self.previous = (time, position, quaternion)
        if self.saved is None:
            distance = rotation = math.inf
        else:
            distance = math.dist(position, self.saved[0])
            rotation = math.dist(quaternion, self.saved[1])
        triggered = (distance > self.threshold and rotation > self.threshold
                     and speed < self.speed_limit and rotation_speed < self.speed_limit)
        if triggered:
            self.saved = (position, quaternion)
        return triggered


def wrapped(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi


def camera_quaternion(yaw, pitch):
    """x, y, z, w of yaw (wrapped into [-pi, pi), as TF reports it) then pitch: written out, so that
    a yaw crossing +-pi flips the quaternion's sign as it does on a robot."""
    yaw = wrapped(yaw)
    cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    return (-sy * sp, cy * sp, sy * cp, cy * cp)


def trajectory(seed, seconds=240.0):
    """Ticks (time, position, quaternion) of a base that stops, drives (some of it at a crawl under
    the speed limit), turns in place, sweeps its head and turns across yaw = +-pi."""
    rng = np.random.default_rng(seed)
    x, y, yaw, pan, pitch, time = 0.0, 0.0, float(rng.uniform(2.8, 3.1)), 0.0, 0.3, 0.0
    ticks = []
    while time < seconds:
        kind = rng.choice(["stop", "drive", "crawl", "turn", "sweep", "wrap"])
        duration = float(rng.uniform(0.5, 6.0))
        speed = yaw_rate = pan_rate = 0.0
        if kind == "drive":
            speed, yaw_rate = rng.uniform(0.05, 0.5), rng.uniform(-0.2, 0.2)
        elif kind == "crawl":  # under the speed limit, turning at up to 0.03 rad/s (0.015 in quaternion units)
            speed, yaw_rate = rng.uniform(0.002, 0.012), rng.uniform(-0.03, 0.03)
        elif kind == "turn":
            yaw_rate = rng.choice([-1, 1]) * rng.uniform(0.005, 0.8)
        elif kind == "sweep":
            pan_rate = rng.choice([-1, 1]) * rng.uniform(0.005, 0.6)
        elif kind == "wrap":  # a slow crawl whose camera yaw crosses +-pi
            direction = rng.choice([-1, 1])
            yaw = math.pi - pan - 0.01 * direction
            speed, yaw_rate, duration = rng.uniform(0.002, 0.008), direction * rng.uniform(0.005, 0.015), 8.0
        for _ in range(int(duration / TICK)):
            time += TICK
            x += speed * math.cos(yaw) * TICK
            y += speed * math.sin(yaw) * TICK
            yaw += yaw_rate * TICK
            pan += pan_rate * TICK
            ticks.append((time, (x, y, 1.2), camera_quaternion(yaw + pan, pitch)))
    return ticks


@pytest.mark.parametrize("seed", range(6))
def test_jsk_preset_agrees_with_camera_coords_change_trigger(seed):
    ticks = trajectory(seed)
    reference = ReferenceTrigger()
    package = FrameFilter(preset_options("jsk"))
    previous, expected, got = None, [], []
    for time, position, quaternion in ticks:
        pose = Pose(np.array(position), np.array(quaternion))
        expected.append(reference.tick(time, position, quaternion))
        got.append(package.decide(pose, previous or pose, TICK) == KEEP)
        previous = pose
    disagreements = [i for i, (a, b) in enumerate(zip(expected, got)) if a != b]
    assert not disagreements, f"{len(disagreements)} of {len(ticks)} ticks differ, first at {ticks[disagreements[0]][0]:.2f} s"
    assert 5 <= sum(expected) < len(ticks) / 10, "the trajectory must make the trigger fire, but not on every tick"


def test_the_jsk_preset_counts_a_yaw_wrap_as_a_turn_and_the_package_does_not():
    before, after = camera_quaternion(math.pi - 0.001, 0.0), camera_quaternion(math.pi + 0.001, 0.0)
    assert np.allclose(before, -np.array(after), atol=0.01)  # one rotation, opposite signs
    for preset, kept in (("jsk", KEEP), ("package", "duplicate")):
        options = preset_options(preset, rule="and", min_translation=0.03)
        frame_filter = FrameFilter(options)
        start = Pose(np.zeros(3), np.array(before))
        assert frame_filter.decide(start, start, TICK) == KEEP
        moved = Pose(np.array([0.1, 0.0, 0.0]), np.array(after))
        assert frame_filter.decide(moved, moved, TICK) == kept, preset


def test_presets_and_overrides():
    assert preset_options("package").rule == "or"
    jsk = preset_options("jsk", min_translation=0.05)
    assert (jsk.rule, jsk.rotation_metric, jsk.keep_first, jsk.min_translation) == \
        ("and", "quaternion_l2_signed", True, 0.05)
    with pytest.raises(ValueError, match="preset must be one of package, jsk"):
        preset_options("ros")
