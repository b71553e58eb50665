"""Reading labelled-frame inputs out of a rosbag without decoding what will be dropped."""
import struct
import warnings
from bisect import bisect_left

import numpy as np
import rospy
import tf2_ros


class BagError(RuntimeError):
    pass


def header_of(raw):
    """(stamp in ns, frame_id) from a serialised message whose first field is a std_msgs/Header."""
    _, secs, nsecs, length = struct.unpack_from("<IIII", raw, 0)
    return secs * 1_000_000_000 + nsecs, raw[16:16 + length].decode("utf-8", "replace")


def check_topics(bag, path, wanted):
    """Raise BagError listing what the bag has when a wanted topic is missing."""
    topics = bag.get_type_and_topic_info().topics
    missing = [t for t in wanted if t not in topics]
    if missing:
        have = "\n  ".join(f"{name} ({info.msg_type}, {info.message_count})" for name, info in sorted(topics.items()))
        raise BagError(f"{path}: no topic {', '.join(missing)}; the bag has:\n  {have}")
    return topics


def tf_buffer_from_bag(bag):
    """A tf2 buffer holding every /tf and /tf_static transform of the bag (no ROS master needed)."""
    start, end = bag.get_start_time(), bag.get_end_time()
    buffer = tf2_ros.Buffer(rospy.Duration(max(10.0, end - start + 10.0)), debug=False)
    with warnings.catch_warnings():
        # rosbag decodes into classes generated from the bag's own definitions, which tf2's type
        # check does not recognise although the fields are the same.
        warnings.filterwarnings("ignore", message="(translation|rotation) should be of type")
        for topic, msg, _ in bag.read_messages(topics=["/tf", "/tf_static"]):
            for transform in msg.transforms:
                if topic == "/tf_static":
                    buffer.set_transform_static(transform, "bag")
                else:
                    buffer.set_transform(transform, "bag")
    return buffer


class StampIndex:
    """Header stamps of one topic, to pair each image with the nearest message of another topic."""

    def __init__(self, stamps):
        self.stamps = sorted(stamps)

    def nearest(self, stamp, slop_ns):
        if not self.stamps:
            return None
        i = bisect_left(self.stamps, stamp)
        best = min((s for s in self.stamps[max(0, i - 1):i + 1]), key=lambda s: abs(s - stamp))
        return best if abs(best - stamp) <= slop_ns else None


def read_headers(bag, topics):
    """{topic: [(stamp ns, frame_id)]} from raw messages: headers only, nothing decoded."""
    out = {topic: [] for topic in topics}
    for topic, raw, _ in bag.read_messages(topics=list(topics), raw=True):
        out[topic].append(header_of(raw[1]))
    return out


def read_around(bag, topics, stamps_ns, slop, latency=1.0):
    """Raw messages of `topics` recorded near the given header stamps, reading only those parts of
    the bag (its index finds them).  A message is recorded after its stamp, by up to `latency` s."""
    windows = []
    for stamp in stamps_ns:
        start, end = stamp / 1e9 - slop - 0.05, stamp / 1e9 + slop + latency
        if windows and start <= windows[-1][1]:
            windows[-1][1] = max(windows[-1][1], end)
        else:
            windows.append([start, end])
    for start, end in windows:
        yield from bag.read_messages(topics=topics, start_time=rospy.Time.from_sec(max(start, 0.0)),
                                     end_time=rospy.Time.from_sec(end), raw=True)


def deserialise(raw):
    message_class = raw[4]
    msg = message_class()
    msg.deserialize(raw[1])
    return msg


def depth_points(depth, camera):
    from semantic_map_navigation.camera_geometry import depth_to_points
    if depth.shape != (camera.height, camera.width):
        raise ValueError(f"depth image is {depth.shape[1]}x{depth.shape[0]}, its camera_info {camera.width}x{camera.height}")
    return depth_to_points(np.asarray(depth, dtype=np.float32), camera)
