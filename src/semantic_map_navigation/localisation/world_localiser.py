"""map -> odom for a robot without map localisation (the humanoid), from its own depth frames.

Walking on odometry alone, the humanoid's belief drifts by up to a metre in a long search.  What
it does near an object is relative to what it sees, but the map's room bounds, its spots' free
space and its look places are not: sightings of an object by a wall fall outside the room, and
goals outside the map.  The room's fixed structure (walls, doors, floor and ceiling: what
rearranging the furniture leaves where it was) is in the annotated world, so each still frame's
cloud, matched to it (world_matching's planar point-to-plane registration), says how far the
belief is off, as a localiser's map -> odom does.  Furniture is left out of the match: it may have
moved, and its points then count as matching nothing, so a view mostly of furniture is refused
and leaves the correction as it was.
"""
from ..geometry import matrix_to_pose2d, pose2d_to_matrix
from .world_matching import PoseCorrection, WorldMatchOptions, WorldMatcher, planar_pose


def localiser_options():
    """World matching for map -> odom.  Frames come only while the robot stands and looks, often
    tens of seconds and metres of walking apart, so a frame's step from the last correction may be
    larger than while labelling a stream; and furniture, not in the match, takes much of most
    views, so fewer of the points agree with the walls.  A good match is still told by how well
    the points on the walls fit them.  What a view does not constrain is held at the camera: the
    belief is off where the robot stands, not where the wall is."""
    return WorldMatchOptions(max_step=0.6, max_step_angle=0.45, min_inlier_share=0.4, max_rms=0.02,
                             turn_about_camera=True)


def fixed_structure(world):
    """A copy of `world` with only what rearranging leaves in place (World.structure_objects)."""
    fixed = world.copy()
    fixed.objects = fixed.structure_objects()
    return fixed


class WorldLocaliser:
    """The running map -> odom of a drifting robot, corrected from each frame given to `update`."""

    def __init__(self, world, map_to_odom, options=None):
        self.start = pose2d_to_matrix(*map_to_odom)  # map -> odom as odometry alone has it
        self.correction = PoseCorrection(WorldMatcher(fixed_structure(world), options or localiser_options()))

    def map_to_odom(self):
        """x, y, yaw of the odom frame in the map, the correction applied."""
        return matrix_to_pose2d(self.correction.correction @ self.start)

    def update(self, points_optical, odom_pose, optical_in_base):
        """Match one frame: its points in the optical frame (organized or (N, 3)), the base's pose in
        the odom frame (x, y, yaw) when it was taken, the optical frame in the base.  Returns the
        map -> odom known after it (unchanged when the match was poor)."""
        uncorrected = planar_pose(self.start @ pose2d_to_matrix(*odom_pose))  # the base in the map
        self.correction.update(points_optical, uncorrected.compose(optical_in_base))
        return self.map_to_odom()

    @property
    def counts(self):
        """Frames corrected, unmatched and refused."""
        return dict(self.correction.counts)
