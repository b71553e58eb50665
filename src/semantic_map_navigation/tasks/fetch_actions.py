"""The fetch-can task's actions, robot-independent: they read the semantic map and call a Robot.

In `semantic` mode objects are looked for and the map follows what is seen; in `geometric` mode
(the baseline: the annotated world taken as true) find-object trusts the map without looking and
nothing updates it.
"""
import logging
from dataclasses import dataclass

import numpy as np

from ..geometry import wrap_angle

LOG = logging.getLogger(__name__)
MODES = ("semantic", "geometric")


@dataclass
class FetchOptions:
    find_frames: int = 3  # frames to look for an object where the map expects it
    look_around_step: float = np.radians(30.0)  # JSK turned the base 30 deg
    look_around_frames: int = 2
    look_around_places: int = 4  # places (from coverage waypoints) to turn around at
    look_height: float = 0.7  # m: where the head looks at the furniture
    refine_views: int = 5  # frames taken from the spot to check the object's pose
    refine_threshold: float = 0.03  # m: the spot moved this much after the check: approach again
    refine_yaw_threshold: float = np.radians(3.0)
    max_refinements: int = 3
    max_turn_arounds: int = 2  # times a door that would not open turns its object's estimate


class FetchActions:
    def __init__(self, robot, semantic_map, mode="semantic", options=None, look_places=()):
        if mode not in MODES:
            raise ValueError(f"unknown mode '{mode}' (known: {', '.join(MODES)})")
        self.robot, self.map, self.mode = robot, semantic_map, mode
        self.options = options or FetchOptions()
        self.look_places = list(look_places)  # (x, y, yaw) to look around from when turning in place fails
        self.turned = {}

    def table(self):
        """PDDL action name -> implementation."""
        return {"find-object": self.find_object, "look-around": self.look_around, "approach-to": self.approach_to,
                "open-door": self.open_door, "grasp-object": self.grasp_object, "close-door": self.close_door,
                "place-object": self.place_object}

    def _object_centre(self, name):
        obj = self.map.world.object(name)
        centre = self.map.object_pose(name).transform_points(((obj.box_min + obj.box_max) / 2.0)[None])[0]
        centre[2] = min(self.options.look_height, obj.box_max[2])
        return centre

    def _seen_since(self, name, since):
        return self.map.track(name).last_seen >= since

    # ------------------------------------------------------------------ perception actions
    def find_object(self, name, context):
        if self.mode == "geometric":
            return True, "geometric mode: the annotated world is taken as true"
        since = self.robot.now()
        self.robot.look_at(self._object_centre(name), context)
        self.robot.perceive(self.options.find_frames, context)
        if self._seen_since(name, since):
            return True, "seen where the map expects it"
        return False, f"not seen; belief {self.map.track(name).belief:.2f}"

    def look_around(self, name, context):
        if self.mode == "geometric":
            return False, "geometric mode does not look"
        since = self.robot.now()
        options = self.options
        places = [None] + self.look_places[:options.look_around_places]
        for place in places:
            if place is not None:
                ok, why = self.robot.move_to(*place, context)
                if not ok:
                    LOG.info("look-around: cannot reach %s: %s", np.round(place, 2), why)
                    continue
            x, y, yaw = self.robot.base_pose()
            for turn in range(int(round(2 * np.pi / options.look_around_step))):
                if context.should_stop():
                    return False, "stopped"
                heading = yaw + turn * options.look_around_step
                if turn:
                    self.robot.move_to(x, y, wrap_angle(heading), context)
                ahead = np.array([x + 2.0 * np.cos(heading), y + 2.0 * np.sin(heading), options.look_height])
                self.robot.look_at(ahead, context)
                self.robot.perceive(options.look_around_frames, context)
                if self._seen_since(name, since):
                    return True, f"found after turning {np.degrees(turn * options.look_around_step):.0f} deg"
        return False, f"not found from {len(places)} places"

    # ------------------------------------------------------------------ motion
    def approach_to(self, name, spot, context):
        turned_once = False
        for attempt in range(self.options.max_refinements + 1):
            pose = self.map.spot_pose(spot)
            ok, why = self.robot.move_to(pose.position[0], pose.position[1], pose.yaw, context)
            if not ok and self.mode == "semantic" and not turned_once:
                # The spot may be on the other side: a symmetric object looks the same turned 180 deg,
                # and one seen from behind is estimated facing the wrong way.  Try that side once.
                turned_once = True
                self.map.turn_around(name)
                pose = self.map.spot_pose(spot)
                ok, turned_why = self.robot.move_to(pose.position[0], pose.position[1], pose.yaw, context)
                if not ok:
                    self.map.turn_around(name)
                    why = f"{why}; the other side: {turned_why}"
            if not ok:
                return False, f"move_base: {why}"
            if self.mode == "geometric" or attempt == self.options.max_refinements:
                return True, "at the spot"
            # A close look corrects the far view the map was updated from; approach again if it moved.
            since = self.robot.now()
            self.map.soften(name)
            self.robot.look_at(self._object_centre(name), context)
            self.robot.perceive(self.options.refine_views, context)
            if not self._seen_since(name, since):
                return False, "not seen from its spot"
            after = self.map.spot_pose(spot)
            moved = float(np.linalg.norm(after.position[:2] - pose.position[:2]))
            turned = abs(wrap_angle(after.yaw - pose.yaw))
            if moved < self.options.refine_threshold and turned < self.options.refine_yaw_threshold:
                return True, "at the spot"
            LOG.info("approach-to %s: spot moved %.3f m / %.1f deg after a close look", spot, moved,
                     np.degrees(turned))
        return True, "at the spot"

    # ------------------------------------------------------------------ manipulation
    def open_door(self, furniture, spot, context):
        ok, message = self.robot.manipulate("open-door", None, furniture, spot, context)
        if not ok and self.mode == "semantic" and self.turned.get(furniture, 0) < self.options.max_turn_arounds:
            # No door where the map puts the front: the object was likely seen from behind.
            self.turned[furniture] = self.turned.get(furniture, 0) + 1
            self.map.turn_around(furniture)
            message += "; its estimate is turned around to try the other side"
        return ok, message

    def close_door(self, furniture, spot, context):
        return self.robot.manipulate("close-door", None, furniture, spot, context)

    def grasp_object(self, item, furniture, spot, context):
        return self.robot.manipulate("grasp-object", item, furniture, spot, context)

    def place_object(self, item, furniture, spot, context):
        return self.robot.manipulate("place-object", item, furniture, spot, context)
