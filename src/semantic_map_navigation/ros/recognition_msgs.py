"""The box and cluster messages nodes publish: jsk_recognition_msgs' own types when that package is
installed (so code that imports them, and jsk_rviz_plugins' displays, take them), else the package's
copies, which have the same definitions and md5 sums under the package's name.

A lab without jsk_recognition_msgs gets the JSK names by building it in its workspace (from
jsk-ros-pkg/jsk_recognition; only the jsk_recognition_msgs package is needed) and sourcing that."""
try:
    from jsk_recognition_msgs.msg import BoundingBox, BoundingBoxArray, ClusterPointIndices
    SOURCE = "jsk_recognition_msgs"
except ImportError:
    from semantic_map_navigation.msg import BoundingBox, BoundingBoxArray, ClusterPointIndices
    SOURCE = "semantic_map_navigation"

__all__ = ["BoundingBox", "BoundingBoxArray", "ClusterPointIndices", "SOURCE"]
