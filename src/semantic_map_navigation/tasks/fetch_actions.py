"""The fetch-can task's actions, robot-independent: they read the semantic map and call a Robot.

In `semantic` mode objects are looked for and the map follows what is seen; in `geometric` mode
(the baseline: the annotated world taken as true) find-object trusts the map without looking and
nothing updates it.
"""
import logging
from dataclasses import dataclass

import numpy as np

from ..geometry import wrap_angle
from ..localisation.box_registration import facing_evidence, register_box, top_at_class_height

LOG = logging.getLogger(__name__)
# why an approach fails when the close look from the stand-off did not label the object
NOT_SEEN_ON_APPROACH = "not seen on the approach"
# why an approach fails when, from the spot that no look confirmed, the depth contradicts the shape
SHAPE_NOT_AT_SPOT = "its shape is not at its spot"
MODES = ("semantic", "geometric")


@dataclass
class FetchOptions:
    find_frames: int = 5  # frames to look for an object where the map expects it
    find_distance: float = 3.0  # m: farther than this, find-object first drives closer
    find_standoffs: tuple = (1.2, 0.6)  # m short of the object's spot it tries to look from
    find_nearest: float = 1.3  # m: nearer than this, find-object first steps back
    view_circles: int = 3  # circles between find_nearest and find_distance to look from, where no look place serves
    view_angles: int = 12
    relocated_views: int = 3  # views an estimate of unknown facing is looked at from before look-around turns
    look_around_step: float = np.radians(30.0)  # JSK turned the base 30 deg
    look_around_frames: int = 2
    look_around_places: int = 4  # places (from coverage waypoints) to turn around at
    look_around_spacing: float = 1.0  # m: a place this near one already looked from adds little
    moved_estimate: float = 0.5  # m: the estimate moved this far from where find-object looked: look there first
    look_height: float = 0.7  # m: where the head looks at the furniture
    standoff: float = 0.6  # m short of the spot where the robot stops to look at the object whole
    refine_views: int = 5  # frames taken there to correct the object's pose
    refine_threshold: float = 0.03  # m: the spot moved this much after the check: approach again
    refine_yaw_threshold: float = np.radians(3.0)
    max_refinements: int = 3
    # The last metre: from the stand-off, the object's own shape is registered to the depth points
    # (independently of the labels); a registration that moved it more than this is looked at again
    # from the new stand-off, at most `max_registrations` times.
    register_shape: bool = True
    registration_recheck: float = 0.05  # m
    registration_recheck_yaw: float = np.radians(3.0)
    max_registrations: int = 2
    top_view_below: float = 0.2  # m: a registration the labels did not confirm looks this far below the top
    # An approach that fails searches the object's shape on every axis and tries once more; from
    # where it was found, then from up to `search_views` look places this far (m) from it.
    search_shape: bool = True
    search_views: int = 2
    search_distance: tuple = (1.3, 2.5)
    spot_recheck: float = 0.015  # m: the look from the spot moved it more than this: correct the stance
    precise_reach: float = 0.3  # m: a stance correction longer than this is no straight drive on odometry
    # move_base may end a goal short of a spot it cannot stand on (navfn moves a blocked goal to free
    # space nearby): ending farther than this from the spot counts as not reaching it.
    arrival_xy: float = 0.08  # m
    arrival_yaw: float = np.radians(8.0)


def short_of(pose, standoff):
    """The base pose (x, y, yaw) `standoff` metres behind a spot pose, facing as the spot does."""
    return (pose.position[0] - standoff * np.cos(pose.yaw), pose.position[1] - standoff * np.sin(pose.yaw), pose.yaw)


class FetchActions:
    def __init__(self, robot, semantic_map, mode="semantic", options=None, look_places=()):
        if mode not in MODES:
            raise ValueError(f"unknown mode '{mode}' (known: {', '.join(MODES)})")
        self.robot, self.map, self.mode = robot, semantic_map, mode
        self.options = options or FetchOptions()
        self.look_places = list(look_places)  # (x, y, yaw) to look around from when turning in place fails
        self.door_failures = {}
        self.seen_from = {}  # object name -> base pose (x, y, yaw) it was last found from
        self.looked_at = {}  # object name -> the map point find-object last looked at for it

    def table(self):
        """PDDL action name -> implementation."""
        return {"find-object": self.find_object, "look-around": self.look_around, "approach-to": self.approach_to,
                "open-door": self.open_door, "grasp-object": self.grasp_object, "close-door": self.close_door,
                "place-object": self.place_object}

    def _object_centre(self, name):
        obj = self.map.world.object(name)
        # the pose from the map (the ROS client's world holds only the annotated poses)
        centre = self.map.object_pose(name).transform_points(((obj.box_min + obj.box_max) / 2.0)[None])[0]
        centre[2] = min(self.options.look_height, obj.box_max[2])
        return centre

    def _seen_since(self, name, since):
        return self.map.track(name).last_seen >= since

    # ------------------------------------------------------------------ perception actions
    def find_object(self, name, context):
        if self.mode == "geometric":
            return True, "geometric mode: the annotated world is taken as true"
        if self._look_where_the_map_has_it(name, context):
            return True, "seen where the map expects it"
        belief = self.map.track(name).belief
        self.map.mark_missing(name)
        return False, f"not seen where the map expects it (belief was {belief:.2f})"

    def _look_where_the_map_has_it(self, name, context, any_side=False):
        """Look at the object's estimate, from partway along its spot when it is too far or too near
        to be seen well from here; True when the map saw it.  Where it looked is kept, so that
        look-around can tell an estimate that moved since.  `any_side`: the estimate's facing is
        not known (a sighting's completion may have it turned), so when no view along its spot can
        be reached, the other side's and then views at a good distance around it are tried; and
        from up to `relocated_views` of them, as furniture may stand between a view and the object."""
        x, y, _ = self.robot.base_pose()
        centre = self._object_centre(name)
        spots = [spot.name for spot in self.map.world.spots if spot.object_name == name]
        distance = np.hypot(centre[0] - x, centre[1] - y)
        if spots and not self.options.find_nearest < distance <= self.options.find_distance:
            # Too far for the segmentation to be sure, or so near that the object overflows the
            # view: look from partway along its spot instead, as far back as there is room
            # (furniture may stand between the spot and the robot).
            looked_from = []
            for view in self._find_views(spots[0], centre, any_side):
                if any(np.hypot(view[0] - px, view[1] - py) < self.options.look_around_spacing for px, py in looked_from):
                    continue  # the same line of sight as a view that did not see it
                ok, why = self.robot.move_to(*view, context)
                if context.should_stop():
                    break
                if not ok:
                    LOG.info("%s: no view from (%.2f, %.2f) (%s)", name, view[0], view[1], why)
                    continue
                looked_from.append(view[:2])
                if self._look_at_estimate(name, centre, context):
                    return True
                if not any_side or len(looked_from) >= self.options.relocated_views:
                    return False
                LOG.info("%s: not seen from (%.2f, %.2f); another view", name, view[0], view[1])
            if looked_from:
                return False
        return self._look_at_estimate(name, centre, context)

    def _look_at_estimate(self, name, centre, context):
        since = self.robot.now()
        self.looked_at[name] = centre
        self.robot.look_at(centre, context)
        self.robot.perceive(self.options.find_frames, context)
        if self._seen_since(name, since):
            self.seen_from[name] = self.robot.base_pose()
            return True
        return False

    def _find_views(self, spot, centre, any_side):
        """Base poses `find_standoffs` short of the spot; with `any_side`, then those of the spot with
        its object turned around, then look places between `find_nearest` and `find_distance` from
        the object, then points on circles around it in that range (moved furniture stands on
        the look places, which were laid out for the annotated world), nearest the robot first,
        facing it."""
        sides = (self.map.spot_pose(spot), self.map.spot_pose_turned(spot)) if any_side else (self.map.spot_pose(spot),)
        for pose in sides:
            for standoff in self.options.find_standoffs:
                yield short_of(pose, standoff)
        if not any_side:
            return
        here = np.array(self.robot.base_pose()[:2])
        places = [p[:2] for p in self.look_places
                  if self.options.find_nearest < np.hypot(p[0] - centre[0], p[1] - centre[1]) <= self.options.find_distance]
        for px, py in sorted(places, key=lambda p: np.hypot(p[0] - here[0], p[1] - here[1])) + \
                self._views_around(centre, here):
            yield px, py, float(np.arctan2(centre[1] - py, centre[0] - px))

    def _views_around(self, centre, here):
        """(x, y) on circles around `centre` between `find_nearest` and `find_distance`, inside
        the map's bounds, nearest `here` first."""
        options = self.options
        radii = np.linspace(options.find_nearest, options.find_distance, options.view_circles + 2)[1:-1]
        angles = np.arange(options.view_angles) * 2.0 * np.pi / options.view_angles
        points = (centre[:2] + radii[:, None, None] * np.stack([np.cos(angles), np.sin(angles)], -1)).reshape(-1, 2)
        world = self.map.world
        points = points[np.all((points >= world.bounds_min) & (points <= world.bounds_max), axis=1)]
        return [tuple(p) for p in points[np.argsort(np.linalg.norm(points - here, axis=1), kind="stable")]]

    def look_around(self, name, context):
        if self.mode == "geometric":
            return False, "geometric mode does not look"
        since = self.robot.now()
        options = self.options
        looked = self.looked_at.get(name)
        if looked is not None and np.hypot(*(self._object_centre(name)[:2] - looked[:2])) > options.moved_estimate:
            # Marking it missing let a sighting elsewhere (seen more than once already) relocate
            # it: look there before turning around.
            LOG.info("look-around %s: the map relocated it since find-object looked; looking there", name)
            if self._look_where_the_map_has_it(name, context, any_side=True):
                self.map.reopen_facing(name)
                return True, "seen where the map relocated it"
            self.map.mark_missing(name)
        looked_from = []
        while len(looked_from) <= options.look_around_places:
            if looked_from:
                ok, why = self._go_look_elsewhere(looked_from, context)
                if not ok:
                    break
            x, y, yaw = self.robot.base_pose()
            looked_from.append((x, y))
            LOG.info("look-around %s: turning around at (%.2f, %.2f)", name, x, y)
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
                    # Found again after it went missing: the estimate may be a new one, whose
                    # facing no door has tested yet.
                    self.map.reopen_facing(name)
                    self.seen_from[name] = self.robot.base_pose()
                    return True, f"found after turning {np.degrees(turn * options.look_around_step):.0f} deg"
        if self.map.forget_refuted(name):
            # Nowhere else either: the close look that refuted an estimate may have been wrong.
            LOG.info("look-around %s: not found elsewhere; taking detections where it was refuted again", name)
            return self.look_around(name, context)
        return False, f"not found from {len(looked_from)} places"

    def _go_look_elsewhere(self, looked_from, context):
        """Drive to the nearest look place away from those already looked from.  Furniture that moved
        may stand on a place: then try partway back towards the robot."""
        def looked_near(point):
            return any(np.hypot(point[0] - px, point[1] - py) <= self.options.look_around_spacing for px, py in looked_from)

        x, y, _ = self.robot.base_pose()
        far = [place for place in self.look_places if not looked_near(place)]
        for place in sorted(far, key=lambda p: np.hypot(p[0] - x, p[1] - y)):
            for fraction in (1.0, 0.6):
                goal = (x + fraction * (place[0] - x), y + fraction * (place[1] - y), place[2])
                if looked_near(goal):
                    break
                ok, why = self.robot.move_to(*goal, context)
                if ok:
                    return True, why
                LOG.info("look-around: cannot reach %s: %s", np.round(goal, 2), why)
                if context.should_stop():
                    return False, "stopped"
        return False, "no look place left"

    # ------------------------------------------------------------------ motion
    def approach_to(self, name, spot, context):
        """Semantic mode: stop `standoff` short of the spot (as JSK's approach stopped 800 mm short),
        look at the object whole from there and let the map correct it, then go to the corrected
        spot.  From the spot itself the furniture fills more than the view, and a cut view is a
        worse estimate than the one it would replace.

        An approach that fails (most often: neither side's spot can be reached, as when the
        estimate is turned by about 90 degrees and puts the spot in a wall) searches the object's
        shape on every axis (`_search_shape`) and tries once more from the pose found."""
        if self.mode == "geometric":
            pose = self.map.spot_pose(spot)
            ok, why = self.robot.move_to(pose.position[0], pose.position[1], pose.yaw, context)
            return (True, "at the spot") if ok else (False, f"move_base: {why}")
        ok, why = self._approach(name, spot, context)
        if ok or not self.options.search_shape or context.should_stop():
            return ok, why
        # The approach failed, so the labels that put the estimate here are in doubt: the search
        # takes only a fit whose top is at the class's height (a bookshelf the labels took for the
        # fridge fits the fridge's face as well: tuning layout 3781).
        found, contradicted = self._search_shape(name, context)
        if found is None:
            if why == NOT_SEEN_ON_APPROACH or SHAPE_NOT_AT_SPOT in why or contradicted:
                # Its shape nowhere near, and what is there is something else: far views labelled
                # it as the object.  Look for it elsewhere, not there again (look_around takes the
                # place again if it is nowhere else).  Views that only told nothing (several poses
                # fit alike, none reached) refute nothing: the object may well be there.
                LOG.info("approach %s: %s, and its shape is not there: the estimate is refuted", spot, why)
                self.map.refute(name)
            return False, why
        LOG.info("approach %s failed (%s); its shape searched: moved %.2f m and %.0f deg", spot, why,
                 found.correction, np.degrees(found.turned))
        again, again_why = self._approach(name, spot, context)
        return (True, again_why) if again else (False, f"{why}; after searching its shape: {again_why}")

    def _search_shape(self, name, context):
        """Search the object's shape on every axis (RegistrationOptions.search_*), first from where
        it was last found (a failed approach may have left the robot anywhere), then from look
        places at a distance that shows it whole, until a view tells its pose; the map takes that
        fit, and the front features decide its facing afresh.  It follows a failed approach, so the
        labels are not trusted: a fit whose top is not at the class's height is refused (a
        bookshelf's side fits a fridge's face as well).  (The Registration or None, whether a view
        contradicted the shape there: Registration.contradicted.)"""
        contradicted = False
        for view in self._search_views(name):
            if view is not None:
                ok, why = self.robot.move_to(*view, context)
                if not ok:
                    LOG.info("%s: no view from %s (%s)", name, np.round(view, 2), why)
                    continue
            if context.should_stop():
                return None, contradicted
            registered = self._look_and_register(name, context, unlabelled=True, search=True)
            if registered is None:
                return None, contradicted
            result, points = registered
            if result.pose is None:
                LOG.info("%s: its shape was not found from here (%s)", name, result.reason)
                contradicted = contradicted or result.contradicted
                continue
            self.map.place_measured(name, result.pose)
            # The approach failed: what was decided of its facing may be what misled it.  The front
            # features decide again where they are in view.
            self.map.reopen_facing(name)
            self._decide_facing_from_front(name, points, result.pose)
            return result, contradicted
        return None, contradicted

    def _search_views(self, name):
        """Base poses to search from: where it was last found (None: here, when the robot is
        there), then up to `search_views` look places about `search_distance` from the estimate,
        facing it."""
        here = self.robot.base_pose()
        seen = self.seen_from.get(name)
        views = [None if seen is None or np.hypot(here[0] - seen[0], here[1] - seen[1]) <= self.options.arrival_xy
                 else seen]
        centre = self._object_centre(name)[:2]
        low, high = self.options.search_distance
        places = [p for p in self.look_places if low <= np.hypot(p[0] - centre[0], p[1] - centre[1]) <= high]
        places.sort(key=lambda p: abs(np.hypot(p[0] - centre[0], p[1] - centre[1]) - np.mean(self.options.search_distance)))
        for x, y, _ in places[:self.options.search_views]:
            views.append((x, y, float(np.arctan2(centre[1] - y, centre[0] - x))))
        return views

    def _decide_facing_from_front(self, name, points, pose):
        """Decide the object's facing from its front features (the fridge's handle) in `points`,
        turning the estimate around when they are on its back; True when it was turned."""
        evidence = facing_evidence(points, self.map.world.object(name), pose)
        if evidence < 0:
            LOG.info("%s: its front features are not where the estimate has its front: turned around", name)
            self.map.turn_around(name)
        if evidence:
            self.map.decide_facing(name)
        return evidence < 0

    def _approach(self, name, spot, context):
        ok, why = self._move_to_spot(name, spot, self.options.standoff, context)
        registered = False
        if ok:
            unseen = False
            for _ in range(self.options.max_refinements):
                before = self.map.spot_pose(spot)
                since = self.robot.now()
                self.map.soften(name)
                self.robot.look_at(self._object_centre(name), context)
                self.robot.perceive(self.options.refine_views, context)
                if not self._seen_since(name, since):
                    # The labels missed it; its shape, registered independently of them, may not.
                    unseen = True
                    break
                after = self.map.spot_pose(spot)
                moved = float(np.linalg.norm(after.position[:2] - before.position[:2]))
                if moved < self.options.refine_threshold and \
                        abs(wrap_angle(after.yaw - before.yaw)) < self.options.refine_yaw_threshold:
                    break
                LOG.info("approach-to %s: spot moved %.3f m after a look; looking again", spot, moved)
                ok, why = self._move_to_spot(name, spot, self.options.standoff, context)
                if not ok:
                    break
            registered = self.options.register_shape and self._register_shape(name, spot, context, unseen)
            if unseen and not registered:
                return False, NOT_SEEN_ON_APPROACH
            if registered:
                ok, why = self._drive_to_spot_precisely(name, spot, context)
                if ok:
                    return True, why
                LOG.info("approach %s: the precise last stretch failed (%s); move_base instead", spot, why)
        # The stand-off pose may be blocked where the spot is not: then go straight to the spot.
        ok, why = self._move_to_spot(name, spot, 0.0, context)
        if ok and self.options.register_shape:
            ok, why = self._correct_from_spot(name, spot, context, confirmed=registered)
            return (True, why) if ok else (False, f"the stance at the spot: {why}")
        return (True, "at the spot") if ok else (False, f"move_base: {why}")

    def _drive_to_spot_precisely(self, name, spot, context):
        """The last stretch on odometry to the spot of the object as just registered."""
        pose = self.map.spot_pose(spot)
        ok, why = self.robot.drive_precisely(pose.position[0], pose.position[1], pose.yaw, context)
        return self._correct_from_spot(name, spot, context) if ok else (False, why)

    def _correct_from_spot(self, name, spot, context, confirmed=True):
        """One more look from the spot (the object's face is still whole in view there) corrects
        what odometry drift or move_base's goal tolerance left.  `confirmed`: a look from the
        stand-off registered the object on this approach.  When none did and nothing of the
        object's size is in view around the estimate from its own spot, the estimate is wrong (fresh
        layout 3630: turned 90 deg, its stand-off blocked), and acting from there fails the
        approach instead, so that its shape is searched."""
        before = self.map.spot_pose(spot)
        result, turned_around = self._register_once(name, context)
        if result is not None and result.nothing_near and not confirmed:
            return False, f"nothing of its shape in view from its spot ({result.reason})"
        if result is not None and result.contradicted and not confirmed:
            # No look confirmed it, and what stands there is not its shape (tuning layouts 3795,
            # 3803, 3807: a bookshelf or drawer labelled as the fridge, whose door was then tried).
            return False, f"{SHAPE_NOT_AT_SPOT} ({result.reason})"
        if result is None or result.pose is None:
            # Said, because manipulating from a stance no look confirmed is where a wrong estimate
            # shows (fresh layout 3630: nothing in view near an estimate 90 deg off).
            LOG.info("%s: its shape was not registered from the spot (%s); the stance is taken as it is", name,
                     "no depth frame" if result is None else result.reason)
            return True, "at the spot"
        if turned_around:  # this is its back: its spot is on the other side
            return False, "its back is here: the estimate is turned around to approach its front"
        after = self.map.spot_pose(spot)
        base = np.array(self.robot.base_pose())
        off = float(np.linalg.norm(after.position[:2] - base[:2]))
        if off > self.options.precise_reach:  # no straight drive there: move_base's, next time
            return False, f"the spot is {off:.2f} m from here after a look: approaching again"
        if off > self.options.spot_recheck or abs(wrap_angle(after.yaw - base[2])) > self.options.registration_recheck_yaw:
            ok, why = self.robot.drive_precisely(after.position[0], after.position[1], after.yaw, context)
            if not ok:
                return False, why
        moved = float(np.linalg.norm(after.position[:2] - before.position[:2]))
        return True, f"at the spot (its shape registered; it moved {moved * 100:.0f} cm)"

    def _register_once(self, name, context, unlabelled=False):
        """Look at the object and register its shape in the next depth frame; the map takes a good
        fit.  Its front features (the fridge's handle) then tell the facing: where they should stand
        out and the face is flat, the robot is looking at its back, and the estimate is turned
        around.  `unlabelled`: the labels did not see it here, so nothing but the shape says this is
        the object; a fit whose top is not at the class's height is refused.  Returns
        (Registration or None without a frame, whether it was turned around)."""
        registered = self._look_and_register(name, context, unlabelled)
        if registered is None:
            return None, False
        result, points = registered
        if result.pose is None:
            return result, False
        self.map.place_measured(name, result.pose)
        return result, self._decide_facing_from_front(name, points, result.pose)

    def _look_and_register(self, name, context, unlabelled, search=False):
        """Look at the object (at its top when `unlabelled`, for the check) and register its shape in
        the next depth frame (register_box, `search` on every axis); a fit whose top is not at the
        class's height is refused when the labels did not see it.  (Registration, points), or None
        without a frame."""
        obj = self.map.world.object(name)
        target = self._object_centre(name)
        if unlabelled:
            target[2] = obj.box_max[2] - self.options.top_view_below
        self.robot.look_at(target, context)
        observed = self.robot.observe_points(context) if not context.should_stop() else None
        if observed is None:
            return None
        points, camera = observed
        result = register_box(points, obj, self.map.object_pose(name), viewpoint=camera, search=search)
        if result.pose is not None and unlabelled and not top_at_class_height(points, obj, result.pose):
            # the shape fits, and the top (in view: the head looks at it) tells it is something else
            result.pose, result.reason, result.contradicted = None, "unlabelled, and its top is not at the class's height", True
        return result, points

    def _register_shape(self, name, spot, context, unlabelled=False):
        """Register the object's shape to the depth points seen from the stand-off and put the map's
        estimate there, in the frame the robot has now, so that the short drive that follows ends at
        the spot as the object really stands (odometry drift and map error since then cancel).
        True when the last look registered it.  `unlabelled`: see _register_once."""
        for _ in range(self.options.max_registrations):
            result, turned_around = self._register_once(name, context, unlabelled)
            if result is None or result.pose is None:
                LOG.info("approach %s: shape not registered (%s); keeping the estimate", name,
                         "no depth frame" if result is None else result.reason)
                return False
            LOG.info("approach %s: shape registered, moved %.3f m and %.1f deg (RMS %.1f cm, %d points)", name,
                     result.correction, np.degrees(result.turned), result.residual * 100, result.points)
            if not turned_around and result.correction < self.options.registration_recheck and \
                    abs(result.turned) < self.options.registration_recheck_yaw:
                return True
            ok, _ = self._move_to_spot(name, spot, self.options.standoff, context)
            if not ok:
                return False
        return True

    def _move_to_spot(self, name, spot, standoff, context):
        """Drive to the spot (or `standoff` behind it).  When the spot itself cannot be reached, try
        the object turned around once: a symmetric object looks the same turned 180 deg, and one
        seen from behind is estimated facing the wrong way, which puts its spot on the other side
        (unless acting on it already decided which way it faces).  Trying the other side asks the
        map where the spot would be; the estimate turns only when that side is the one reached."""
        def go(pose):
            goal = short_of(pose, standoff)
            ok, why = self.robot.move_to(*goal, context)
            return ok, why, self._distance_from(*goal) if ok else np.inf

        ok, why, off = go(self.map.spot_pose(spot))
        arrived = ok and off <= self.options.arrival_xy
        if ok and not arrived:
            LOG.info("%s: move_base ended %.2f m from the goal", spot, off)
        if arrived or standoff > 0.0 or self.map.facing_decided(name) or context.should_stop():
            return ok, why
        if ok:
            why = f"stopped {off * 100:.0f} cm from the spot (it is blocked)"
        turned_ok, turned_why, turned_off = go(self.map.spot_pose_turned(spot))
        if turned_ok and turned_off <= off:
            self.map.turn_around(name)  # the side reached; which way it faces is still for acting to tell
            return True, "reached the other side" if turned_off <= self.options.arrival_xy else turned_why
        if ok:  # the first side was nearer: back there
            back_ok, back_why, _ = go(self.map.spot_pose(spot))
            return back_ok, back_why
        return False, f"{why}; the other side: {turned_why}"

    def _distance_from(self, x, y, yaw):
        """How far (m) the base ended from a goal; infinite when it faces the wrong way."""
        bx, by, byaw = self.robot.base_pose()
        distance = float(np.hypot(bx - x, by - y))
        return distance if abs(wrap_angle(byaw - yaw)) <= self.options.arrival_yaw else np.inf

    # ------------------------------------------------------------------ manipulation
    def open_door(self, furniture, spot, context):
        ok, message = self.robot.manipulate("open-door", None, furniture, spot, context)
        if ok and self.mode == "semantic":
            self.map.decide_facing(furniture)  # its door opened where the map has its front
            self.map.door_opened(furniture)
        if not ok and self.mode == "semantic":
            # A door that does not open where the map puts the front: first look again (the estimate
            # may just be a little off); the second time, the object was likely seen from behind:
            # turn its estimate around and keep it so (a look from the front cannot tell either);
            # the fourth time, turn it back.
            failures = self.door_failures[furniture] = self.door_failures.get(furniture, 0) + 1
            if failures in (2, 4):
                self.map.turn_around(furniture)
                self.map.decide_facing(furniture)
                message += "; its estimate is turned around to try the other side"
        return ok, message

    def close_door(self, furniture, spot, context):
        ok, message = self.robot.manipulate("close-door", None, furniture, spot, context)
        if ok and self.mode == "semantic":
            self.map.door_closed(furniture)
        return ok, message

    def grasp_object(self, item, furniture, spot, context):
        return self.robot.manipulate("grasp-object", item, furniture, spot, context)

    def place_object(self, item, furniture, spot, context):
        return self.robot.manipulate("place-object", item, furniture, spot, context)
