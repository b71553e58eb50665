"""Pan/tilt head that follows joint trajectories within its joint and velocity limits."""
import numpy as np


class Head:
    def __init__(self, profile):
        self.joints = (profile.pan, profile.tilt)
        self.position = np.array([profile.pan.initial, profile.tilt.initial])
        self.velocity = np.zeros(2)
        self.targets = []  # (absolute time, target positions)

    @property
    def joint_names(self):
        return [joint.joint for joint in self.joints]

    def command(self, joint_names, points, now):
        """points: (time_from_start, positions in joint_names order).  Replaces any running trajectory.

        Returns the names it does not know (ignored), so the caller can warn."""
        index = {name: i for i, name in enumerate(joint_names)}
        unknown = [name for name in joint_names if name not in self.joint_names]
        self.targets = []
        for time_from_start, positions in points:
            target = self.position.copy() if not self.targets else self.targets[-1][1].copy()
            for i, joint in enumerate(self.joints):
                if joint.joint in index:
                    target[i] = joint.clamp(positions[index[joint.joint]])
            self.targets.append((now + max(float(time_from_start), 0.0), target))
        return unknown

    def step(self, now, dt):
        limits = np.array([joint.max_velocity for joint in self.joints])
        if not self.targets:
            self.velocity = np.zeros(2)
            return
        due, target = self.targets[0]
        error = target - self.position
        velocity = np.clip(error / max(due - now, dt), -limits, limits)
        self.position = self.position + velocity * dt
        self.velocity = velocity
        if np.all(np.abs(target - self.position) < 1e-4) and now >= due - 1e-9:
            self.position = target.copy()
            self.targets.pop(0)
