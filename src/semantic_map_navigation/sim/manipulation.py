"""Manipulation in the simulated home: open or close a door, grasp an object, place it.

There is no arm model.  An action succeeds only when the robot's true base pose is within the
tolerance of the *real* object's spot (so acting on a map that is wrong fails, as it would on a
robot) and the world's state allows it; success changes the real world: the door swings open and is
rendered open, a grasped object leaves its container with the gripper, a placed one stands on the
target.  The world's hinged parts do not block the base: a real robot backs out past its door too.
"""
from dataclasses import dataclass

import numpy as np

from ..geometry import Pose, wrap_angle

ACTIONS = ("open-door", "close-door", "grasp-object", "place-object")


@dataclass
class ManipulationTolerance:
    xy: float = 0.10  # m
    yaw: float = np.radians(10.0)


class ManipulationError(ValueError):
    """A request that names something the world does not have."""


@dataclass
class SpotError:
    """Where the robot truly stood, against the real spot, when it tried a manipulation."""
    action: str
    spot: str
    distance: float  # m
    yaw: float  # rad, absolute
    succeeded: bool = False


class Manipulator:
    def __init__(self, tolerance=None, open_angle=1.9, duration=4.0):
        self.tolerance = tolerance or ManipulationTolerance()
        self.open_angle = open_angle
        # Sim seconds an attempt takes, succeeded or not, with the base standing still: the arm's
        # motion, which this model does not have, still takes the robot's time.
        self.duration = duration
        self.holding = None  # name of the object in the gripper
        self.holding_object = None
        self.spot_errors = []  # a SpotError per attempt, for the benchmark's last-metre figures

    def _check_pose(self, sim, spot_name, symmetric=False):
        try:
            spot = sim.world.spot_pose(spot_name)
        except KeyError as error:
            raise ManipulationError(f"the real world has no spot '{spot_name}'") from error
        base = sim.base_pose_true()
        if symmetric:  # the same spot on the other side of an object that is the same turned 180 deg
            owner = sim.world.spot(spot_name).object_name
            twin = sim.world.object_pose(owner).compose(Pose.from_xyz_yaw(0, 0, 0, np.pi)).compose(sim.world.spot(spot_name).pose)
            if np.linalg.norm(base.position[:2] - twin.position[:2]) < np.linalg.norm(base.position[:2] - spot.position[:2]):
                spot = twin
        distance = float(np.linalg.norm(base.position[:2] - spot.position[:2]))
        yaw_error = abs(wrap_angle(base.yaw - spot.yaw))
        self.spot_errors.append(SpotError("", spot_name, distance, float(yaw_error)))
        if distance > self.tolerance.xy or yaw_error > self.tolerance.yaw:
            return (f"robot is {distance * 100:.0f} cm and {np.degrees(yaw_error):.0f} deg from the real "
                    f"'{spot_name}' (tolerance {self.tolerance.xy * 100:.0f} cm, {np.degrees(self.tolerance.yaw):.0f} deg)")
        return ""

    @staticmethod
    def _door(world, furniture):
        try:
            obj = world.object(furniture)
        except KeyError as error:
            raise ManipulationError(f"the real world has no object '{furniture}'") from error
        hinged = [part for part in obj.parts if part.hinge is not None]
        return obj, (hinged[0] if hinged else None)

    def attempt(self, sim, action, target, furniture, spot):
        """(succeeded, message).  `target` is the object to grasp or place (ignored for doors)."""
        checked = len(self.spot_errors)
        ok, message = self._attempt(sim, action, target, furniture, spot)
        if len(self.spot_errors) > checked:
            self.spot_errors[-1].action, self.spot_errors[-1].succeeded = action, ok
        return ok, message

    def _attempt(self, sim, action, target, furniture, spot):
        if action not in ACTIONS:
            raise ManipulationError(f"unknown manipulation '{action}' (known: {', '.join(ACTIONS)})")
        try:
            furniture_class = sim.world.object(furniture).class_name
        except KeyError as error:
            raise ManipulationError(f"the real world has no object '{furniture}'") from error
        problem = self._check_pose(sim, spot, action == "place-object" and furniture_class in sim.world.symmetric_classes)
        if problem:
            return False, problem
        world = sim.world.copy()
        obj, door = self._door(world, furniture)
        if action in ("open-door", "close-door"):
            if door is None:
                return False, f"'{furniture}' has no hinged door"
            opening = action == "open-door"
            if opening == (door.hinge.angle > 0.1):
                return False, f"the door of '{furniture}' is already {'open' if opening else 'closed'}"
            door.hinge.angle = min(self.open_angle, door.hinge.limits[1]) if opening else 0.0
            sim.set_world(world, rebuild_grid=False)
            return True, f"door of '{furniture}' {'opened' if opening else 'closed'}"
        if action == "grasp-object":
            if self.holding is not None:
                return False, f"already holding '{self.holding}'"
            if door is not None and door.hinge.angle < 0.5:
                return False, f"the door of '{furniture}' is closed"
            try:
                item = world.object(target)
            except KeyError:
                return False, f"no '{target}' in the real world"
            if item.parent != furniture:
                return False, f"'{target}' is not in '{furniture}'"
            world.objects.remove(item)
            self.holding_object = item
            self.holding = target
            sim.set_world(world, rebuild_grid=False)
            return True, f"grasped '{target}'"
        # place-object
        if self.holding != target:
            return False, f"not holding '{target}'"
        item = self.holding_object
        item.parent = furniture
        top = obj.box_max[2]
        # on the near half of the top, towards the robot, where an arm reaches
        robot_in_object = world.object_pose(furniture).inverse().transform_points(sim.base_pose_true().position[None])[0]
        direction = robot_in_object[:2] / max(np.linalg.norm(robot_in_object[:2]), 1e-6)
        reach = 0.5 * min(obj.box_max[0] - obj.box_min[0], obj.box_max[1] - obj.box_min[1]) * 0.6
        item.pose = Pose.from_xyz_yaw(direction[0] * reach, direction[1] * reach, top, 0.0)
        world.objects.append(item)
        self.holding, self.holding_object = None, None
        sim.set_world(world, rebuild_grid=False)
        return True, f"placed '{target}' on '{furniture}'"
