"""The transformable semantic map (paper section IV-B): the annotated world, kept up to date.

Objects start where the annotated world puts them.  A detection (a completed object pose with a
confidence) is associated with the nearest object of its class within `gate`; its pose is then
filtered with weights by confidence.  A confident detection far from every object of its class
starts a provisional instance.  Once that instance has been seen in `min_support` frames and a
movable object of its class has been found missing where the map had it (its belief fell under
`relocate_below`), the object is relocated there: it moved.  Objects the annotated world does not
mark movable (the room's doors) are never relocated, and their class starts no instances.  Spots
are stored relative to their objects, so they move and turn with them.
"""
import logging
from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np

from ..camera_geometry import project_to_pixels
from ..geometry import Pose, turned_about, wrap_angle
from ..world import WorldObject

LOG = logging.getLogger(__name__)


@dataclass
class Observation:
    class_name: str
    pose: Pose  # the object's own pose (origin as in the annotated world), map frame
    confidence: float  # 0..1
    stamp: float


@dataclass
class Track:
    """What the map believes of one object beyond its pose (which lives in the world)."""

    weight: float = 1.0  # sum of confidences behind the estimate (capped)
    belief: float = 1.0  # that the object is where the map says
    last_seen: float = -np.inf
    sightings: int = 0  # frames that saw it (one object split into two detections in a frame is one sighting)
    relocations: int = 0
    provisional: bool = False  # a new instance not yet tied to a known object
    facing_decided: bool = False  # turned around after acting on it: views no longer flip its front
    door_open: bool = False  # the robot opened its door and has not closed it: its views show another shape
    # (x, y) of estimates a close look refuted: the object's shape was not there (refute)
    refuted: List[tuple] = field(default_factory=list)

    def saw(self, stamp):
        """A detection from the frame taken at `stamp`: a new sighting unless that frame already gave one."""
        self.sightings += int(stamp != self.last_seen)
        self.last_seen = stamp


@dataclass
class MapOptions:
    gate: float = 0.8  # m: a detection this near an object of its class is that object
    yaw_gate: float = np.radians(45.0)
    relocate_below: float = 0.35  # belief under which an object is taken to have moved
    miss_factor: float = 0.7  # belief kept after each frame that should have shown the object but did not
    min_support: int = 2  # sightings (frames) of a provisional instance before it can relocate a missing object
    # m an observed footprint may stick out of the world's bounds, its centre staying inside: a
    # robot on odometry alone (the humanoid) sees a fridge by a wall half a metre off after a few
    # minutes, while a wall labelled fridge is completed behind the wall, centre and all.
    bounds_margin: float = 0.4
    max_weight: float = 6.0  # cap, so a moved object's estimate still follows new evidence
    min_confidence: float = 0.1  # weaker detections (far, cut by the image border) are dropped
    relocate_confidence: float = 0.25  # a detection must be this sure to move an object or start one
    established_weight: float = 1.5  # from this weight on, a yaw far off the estimate counts little
    # m around a refuted estimate where detections of the object's class are not taken: what the
    # labels call a fridge there from afar (a bookshelf) was seen from close not to be one
    refute_radius: float = 0.5
    # m from the box centre of an object whose door the robot holds open where detections of its
    # class are not taken: the door swung out turns its completed box around, 0.6 m off
    open_door_radius: float = 1.5


@dataclass
class UpdateReport:
    associated: Dict[str, str] = field(default_factory=dict)  # observation index -> object name
    relocated: List[str] = field(default_factory=list)
    rejected: List[str] = field(default_factory=list)  # observation indices placed where the object cannot stand
    refuted: List[str] = field(default_factory=list)  # observation indices where a close look refuted their class
    by_open_door: List[str] = field(default_factory=list)  # observation indices of an object whose door is open
    created: List[str] = field(default_factory=list)
    missed: List[str] = field(default_factory=list)
    # detections the localiser dropped because their size cannot be their class's, by reason
    misfits: Dict[str, int] = field(default_factory=dict)


def fold_frame(semantic_map, observations, stamp, expected=(), misfits=()):
    """One frame into the map, the same for the map node and the in-process benchmark: its
    detections (Observations), negative evidence for the objects it should have shown (`expected`,
    from expected_visible) and did not, and the count of detections dropped for not fitting their
    class (reason keys).  Returns the frame's UpdateReport."""
    report = semantic_map.observe(observations, stamp)
    report.missed = semantic_map.negative_evidence(expected, set(report.associated.values()), stamp)
    for reason in misfits:
        report.misfits[reason] = report.misfits.get(reason, 0) + 1
    return report


class SemanticMap:
    def __init__(self, world, options=None):
        self.world = world.copy()
        self.options = options or MapOptions()
        self.tracks = {obj.name: Track() for obj in self.world.objects if obj.class_name is not None}

    # ------------------------------------------------------------------ queries
    def object_pose(self, name):
        return self.world.object_pose(name)

    def spot_pose(self, name):
        return self.world.spot_pose(name)

    def track(self, name):
        return self.tracks[name]

    def objects(self):
        """[(name, class, pose, belief, last seen)] of every object in a class."""
        return [(name, self.world.object(name).class_name, self.world.object_pose(name), track.belief,
                 track.last_seen) for name, track in self.tracks.items()]

    def _candidates(self, class_name):
        return [obj for obj in self.world.objects_of_class(class_name) if obj.parent is None]

    # ------------------------------------------------------------------ updates
    def observe(self, observations, stamp):
        """Fold one frame's detections in; returns what happened to each."""
        report = UpdateReport()
        for index, observation in enumerate(observations):
            if observation.confidence < self.options.min_confidence or observation.class_name not in self.world.classes:
                continue
            if not (np.all(np.isfinite(observation.pose.position)) and np.all(np.isfinite(observation.pose.orientation))):
                continue
            if not self._fits(observation):
                report.rejected.append(str(index))
                continue
            if self._refuted_there(observation):
                report.refuted.append(str(index))
                continue
            if self._by_an_open_door(observation):
                report.by_open_door.append(str(index))
                continue
            name = self._associate(observation, report)
            if name is not None:
                report.associated[str(index)] = name
        self._merge_provisional(report)
        return report

    def _associate(self, observation, report):
        options = self.options
        candidates = self._candidates(observation.class_name)
        best, best_distance = None, np.inf
        for obj in candidates:
            distance = float(np.linalg.norm(obj.pose.position[:2] - observation.pose.position[:2]))
            if distance < best_distance:
                best, best_distance = obj, distance
        if best is not None and best_distance <= options.gate:
            self._filter(best.name, observation)
            return best.name
        if observation.confidence < options.relocate_confidence:
            return None
        if candidates and not any(obj.movable for obj in candidates):
            return None  # a door seen far from every door is a false detection: doors do not move
        # Somewhere new: a provisional instance, which moves a missing object there only once it has
        # been seen again (a single false detection must not carry the fridge across the room).
        name = self._new_instance(observation)
        report.created.append(name)
        return name

    def _fits(self, observation):
        """Could an object of this class stand there: its footprint's centre inside the room, the
        rest no more than `bounds_margin` out?  (Walls and doors look like a white fridge to the
        camera; a fridge cannot stand in a wall.)"""
        template = self._candidates(observation.class_name)
        if not template:
            return True
        obj = template[0]
        corners = np.array([[x, y, 0.0] for x in (obj.box_min[0], obj.box_max[0]) for y in (obj.box_min[1], obj.box_max[1])])
        footprint = observation.pose.transform_points(corners)[:, :2]
        centre = footprint.mean(axis=0)
        margin = self.options.bounds_margin
        return bool(np.all(centre >= self.world.bounds_min) and np.all(centre <= self.world.bounds_max) and
                    np.all(footprint >= self.world.bounds_min - margin) and np.all(footprint <= self.world.bounds_max + margin))

    def _refuted_there(self, observation):
        """Whether the observation lies where a close look refuted an object of its class."""
        position = observation.pose.position[:2]
        return any(np.hypot(position[0] - x, position[1] - y) <= self.options.refute_radius
                   for obj in self._candidates(observation.class_name)
                   for x, y in self.tracks[obj.name].refuted)

    def _box_centre(self, obj, pose):
        return pose.transform_points(((obj.box_min + obj.box_max) / 2.0)[None])[0, :2]

    def _by_an_open_door(self, observation):
        """Whether the observation is of an object of its class whose door the robot holds open."""
        return any(np.linalg.norm(self._box_centre(obj, observation.pose) - self._box_centre(obj, obj.pose))
                   <= self.options.open_door_radius
                   for obj in self._candidates(observation.class_name) if self.tracks[obj.name].door_open)

    def _filter(self, name, observation):
        obj, track = self.world.object(name), self.tracks[name]
        weight, confidence = track.weight, observation.confidence
        position = (obj.pose.position * weight + observation.pose.position * confidence) / (weight + confidence)
        yaw_error = wrap_angle(observation.pose.yaw - obj.pose.yaw)
        if (obj.class_name in self.world.symmetric_classes or track.facing_decided) and abs(yaw_error) > np.pi / 2:
            yaw_error = wrap_angle(yaw_error + np.pi)
        if abs(yaw_error) > self.options.yaw_gate and weight >= self.options.established_weight:
            confidence *= 0.25  # a completion that flipped its yaw: let it move the estimate little
        yaw = obj.pose.yaw + yaw_error * confidence / (weight + confidence)
        obj.pose = Pose.from_xyz_yaw(position[0], position[1], obj.pose.position[2], yaw)
        track.weight = min(weight + confidence, self.options.max_weight)
        track.belief = track.belief + (1.0 - track.belief) * observation.confidence
        track.saw(observation.stamp)

    def _relocate(self, name, observation):
        obj, track = self.world.object(name), self.tracks[name]
        obj.pose = Pose.from_xyz_yaw(observation.pose.position[0], observation.pose.position[1],
                                     obj.pose.position[2], observation.pose.yaw)
        track.weight, track.belief = observation.confidence, max(observation.confidence, 0.5)
        track.saw(observation.stamp)
        track.relocations += 1
        track.facing_decided = False

    def _new_instance(self, observation):
        template = self._candidates(observation.class_name)
        base = f"{observation.class_name}-seen"
        index = 1
        while any(o.name == f"{base}-{index}" for o in self.world.objects):
            index += 1
        name = f"{base}-{index}"
        if template:
            source = template[0]
            obj = WorldObject(name, observation.class_name, Pose.from_xyz_yaw(
                observation.pose.position[0], observation.pose.position[1], source.pose.position[2],
                observation.pose.yaw), source.box_min.copy(), source.box_max.copy(),
                [part for part in source.parts], movable=True)
        else:
            half = np.array([0.25, 0.25, 0.5])
            obj = WorldObject(name, observation.class_name, observation.pose, -half, half, movable=True)
        self.world.objects.append(obj)
        self.tracks[name] = Track(weight=observation.confidence, belief=observation.confidence,
                                  last_seen=observation.stamp, sightings=1, provisional=True)
        return name

    def place_measured(self, name, pose):
        """A close-range registration of the object's own shape measured where it stands (in the
        robot's frame of the moment): the estimate takes that pose, and it weighs as much as an
        estimate can, so the next far, label-based views move it little.  Its facing stays as it was
        decided (registration cannot tell a front from a back)."""
        obj, track = self.world.object(name), self.tracks[name]
        obj.pose = Pose.from_xyz_yaw(pose.position[0], pose.position[1], obj.pose.position[2], pose.yaw)
        track.weight = self.options.max_weight
        track.belief = 1.0

    def soften(self, name, weight=0.2):
        """Let the next observations of an object dominate its estimate (a close look is about to
        correct what far views gave; on a robot without map localisation it also puts the object
        where the robot's own drifting frame now sees it)."""
        self.tracks[name].weight = min(self.tracks[name].weight, weight)

    def mark_missing(self, name):
        """The robot looked where the map has the object and did not find it (find-object failed):
        the next confident detection of its class anywhere may relocate it, and a sighting elsewhere
        already seen `min_support` times relocates it at once."""
        track = self.tracks[name]
        track.belief = min(track.belief, 0.5 * self.options.relocate_below)
        self._merge_provisional()

    def refute(self, name):
        """A close look where the map has the object did not find its shape there: the estimate
        was a false detection (a bookshelf labelled fridge from afar).  It is marked missing, and
        detections of its class near that place are no longer taken, so the far views that made it
        cannot make it again while the robot looks for the real one."""
        place = self.world.object_pose(name).position[:2]
        self.tracks[name].refuted.append((float(place[0]), float(place[1])))
        self.mark_missing(name)

    def forget_refuted(self, name):
        """Take detections near the refuted places again (the object was looked for everywhere
        else and not found: the close look may have been the one that was wrong).  True when there
        were any."""
        refuted = self.tracks[name].refuted
        had = bool(refuted)
        refuted.clear()
        return had

    def turn_symmetric(self, name):
        """Turn a symmetric object's estimate by 180 deg (the same object to the camera), which moves
        its spots to the other side; False for objects whose class has a front."""
        if self.world.object(name).class_name not in self.world.symmetric_classes:
            return False
        return self.turn_around(name)

    def turn_around(self, name):
        """Turn an object's estimate by 180 deg.  Completion takes the face a camera sees for the
        front; seen from behind, an object is estimated facing the wrong way, and only acting on it
        (a door that is not there to open) tells."""
        return self.turn(name, np.pi)

    def turn(self, name, angle):
        """Turn an object's estimate by `angle` about its box centre (what the camera measured; the
        origin may lie off it, as the fridge's does).  Turning decides nothing: decide_facing does."""
        obj = self.world.object(name)
        obj.pose = self._turned_pose(name, angle)
        return True

    def _turned_pose(self, name, angle):
        obj = self.world.object(name)
        return turned_about(obj.pose, (obj.box_min + obj.box_max) / 2.0, angle)

    def spot_pose_turned(self, spot_name, angle=np.pi):
        """Where the spot would be if its object's estimate were turned by `angle` (a pure query: the
        map is not changed), to try the other side of an object before deciding anything."""
        spot = self.world.spot(spot_name)
        return self._turned_pose(spot.object_name, angle).compose(spot.pose)

    # The object's facing has one owner, its track here: whether acting on it has told which way
    # its front is.  Once decided, a view that flips it (completion seeing its back as its front)
    # moves the estimate's yaw only within a half turn of it.
    def facing_decided(self, name):
        return self.tracks[name].facing_decided

    def decide_facing(self, name):
        """Acting on the object (a door that opened, or one that did not on the other side) told
        which way its estimate faces: keep it so."""
        self.tracks[name].facing_decided = True

    def reopen_facing(self, name):
        """The estimate is a new one (found again elsewhere): what was decided for the old one no longer holds."""
        self.tracks[name].facing_decided = False

    # While the robot holds an object's door open (between open-door and close-door), the camera
    # sees another shape where the map has it: the ROS map node takes every still frame, those of
    # the grasp too, and such views took the fridge's belief under relocate_below and carried it
    # 0.6 m off, turned around.  So they neither move it nor count against it.
    def door_opened(self, name):
        self.tracks[name].door_open = True

    def door_closed(self, name):
        self.tracks[name].door_open = False

    def negative_evidence(self, expected_visible, seen, stamp):
        """Lower the belief of objects the frame should have shown (`expected_visible`) but did not
        (`seen`); then merge provisional instances into known objects now found missing."""
        missed = []
        for name in expected_visible:
            if name in seen or name not in self.tracks or self.tracks[name].provisional or self.tracks[name].door_open:
                continue
            self.tracks[name].belief *= self.options.miss_factor
            missed.append(name)
        self._merge_provisional()
        return missed

    def _merge_provisional(self, report=None):
        for name, track in list(self.tracks.items()):
            if not track.provisional or track.sightings < self.options.min_support:
                continue
            class_name = self.world.object(name).class_name
            missing = [obj for obj in self._candidates(class_name) if obj.movable
                       and not self.tracks[obj.name].provisional
                       and self.tracks[obj.name].belief < self.options.relocate_below]
            if not missing:
                continue
            moved = min(missing, key=lambda obj: self.tracks[obj.name].belief)
            seen = self.world.object(name)
            LOG.info("%s relocated to (%.2f, %.2f), %.0f deg: missing (belief %.2f) and seen there %d times",
                     moved.name, seen.pose.position[0], seen.pose.position[1], np.degrees(seen.pose.yaw),
                     self.tracks[moved.name].belief, track.sightings)
            self._relocate(moved.name, Observation(class_name, seen.pose, track.belief, track.last_seen))
            self.world.objects.remove(seen)
            del self.tracks[name]
            if report is not None:
                report.relocated.append(moved.name)
                report.associated = {k: (moved.name if v == name else v) for k, v in report.associated.items()}

    def save(self, path):
        """The updated map as an annotated world, loadable as the next run's annotated world."""
        out = self.world.copy()
        out.objects = [obj for obj in out.objects if not (obj.name in self.tracks and self.tracks[obj.name].provisional)]
        out.save(path)


def expected_visible(semantic_map, camera_pose, camera, depth, min_pixels=200, depth_margin=0.2, max_distance=3.5):
    """Names of tracked objects the camera should see in this frame: their box centre projects into
    the image, within range, and the depth there does not show something nearer in front of it.
    `camera` is a robot_profile.CameraModel; depth (H, W) in metres (NaN where unknown)."""
    height, width = depth.shape
    names = []
    inverse = camera_pose.inverse()
    for name, track in semantic_map.tracks.items():
        if track.provisional:
            continue
        obj = semantic_map.world.object(name)
        local = inverse.transform_points(semantic_map.world.box_centre(name)[None])
        if not camera.min_range + 0.2 < local[0, 2] < min(camera.max_range - 0.3, max_distance):
            continue
        inside, pixel, _ = project_to_pixels(local, camera)
        if len(inside) == 0:
            continue
        v, u = divmod(int(pixel[0]), camera.width)
        half = int(0.5 * min_pixels ** 0.5)
        if not (half <= u < width - half and half <= v < height - half):
            continue
        window = depth[v - half:v + half + 1, u - half:u + half + 1]
        valid = window[np.isfinite(window)]
        if valid.size < 0.3 * window.size:
            continue
        # Seen through to the object's place (nothing much nearer in front): it should show.
        if np.median(valid) >= local[0, 2] - depth_margin - 0.5 * float(np.max(obj.dimensions[:2])):
            names.append(name)
    return names
