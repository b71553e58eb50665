"""What the fetch actions need from a robot.  The simulator (tasks.sim_robot) and ROS
(scripts/task_executor) each implement it; a lab's robot plugs in the same way.

Every method takes the action's ActionContext and returns promptly once `context.should_stop()`.
"""
from typing import Protocol, Tuple


class Robot(Protocol):
    def now(self) -> float:
        """Seconds of the robot's clock (sim time in the simulator)."""

    def base_pose(self):
        """(x, y, yaw) where the robot believes it is in the map."""

    def move_to(self, x, y, yaw, context) -> Tuple[bool, str]:
        """Drive the base to a map pose (move_base); (reached, why not)."""

    def look_at(self, point, context) -> bool:
        """Point the camera at a map point (x, y, z)."""

    def perceive(self, frames, context) -> int:
        """Feed this many fresh camera frames through segmentation and localisation into the semantic
        map; returns how many were processed."""

    def drive_precisely(self, x, y, yaw, context) -> Tuple[bool, str]:
        """Drive the last stretch (well under a metre, free of obstacles) to a map pose given as the
        robot believes it now, closing the loop on odometry rather than the map: a localiser's
        correction on the way must not move the goal.  Ends within about a centimetre."""

    def observe_points(self, context):
        """(points (N, 3), camera (3,)): one fresh registered depth frame's points and its camera's
        position, in the map (where the robot believes its camera is), or None when none came: for
        registering an object's shape close up (the camera's position tells what it saw through)."""

    def manipulate(self, action, target, furniture, spot, context) -> Tuple[bool, str]:
        """open-door / close-door / grasp-object / place-object; (succeeded, message)."""
