"""Checks on incoming messages before any of their data is decoded.

A node must survive any message: these checks name what is wrong with one (the reason is a short
key that is counted on /diagnostics, the detail a sentence for the log).  They read message fields
only and import no rospy, so they are unit-tested without a master."""
import math
from contextlib import contextmanager

import numpy as np

# Bytes per pixel of the encodings the nodes decode (sensor_msgs/image_encodings).
_BYTES_PER_PIXEL = {"mono8": 1, "8UC1": 1, "bgr8": 3, "rgb8": 3, "8UC3": 3, "bgra8": 4, "rgba8": 4, "8UC4": 4,
                    "mono16": 2, "16UC1": 2, "16SC1": 2, "32SC1": 4, "32FC1": 4, "64FC1": 8,
                    "bgr16": 6, "rgb16": 6, "bgra16": 8, "rgba16": 8}
_FLOAT32 = 7  # sensor_msgs/PointField.FLOAT32


class InputRejected(ValueError):
    """A message that is dropped: `reason` is the counted key, `detail` the one-line explanation."""

    def __init__(self, reason, detail, topic=None):
        super().__init__(detail)
        self.reason = reason
        self.detail = detail
        self.topic = topic


@contextmanager
def on_topic(topic):
    """Names `topic` in any InputRejected raised inside that does not name one yet."""
    try:
        yield
    except InputRejected as rejected:
        if rejected.topic is None:
            rejected.topic = topic
        raise


def check_image(msg, encodings=None):
    """Raises InputRejected unless `msg` (sensor_msgs/Image) holds as many bytes as its size says."""
    if encodings is not None and msg.encoding not in encodings:
        raise InputRejected("bad_encoding", f"encoding '{msg.encoding}' is not one of {', '.join(encodings)}")
    if msg.width <= 0 or msg.height <= 0:
        raise InputRejected("bad_size", f"image is {msg.width}x{msg.height}")
    per_pixel = _BYTES_PER_PIXEL.get(msg.encoding)
    _check_rows(msg.data, msg.height, "step", msg.step, msg.width * per_pixel if per_pixel else 0,
                f"{msg.width} {msg.encoding} pixels")


def _check_rows(data, height, step_name, step, row_bytes, row_content):
    """A row's step must hold its content, and the data every row."""
    if step < row_bytes:
        raise InputRejected("bad_size", f"{step_name} {step} is shorter than {row_content} ({row_bytes} bytes)")
    if len(data) < step * height:
        raise InputRejected("short_data", f"data holds {len(data)} bytes, {height} rows of {step_name} {step} "
                                          f"need {step * height}")


def check_cloud(msg):
    """Raises InputRejected unless `msg` (sensor_msgs/PointCloud2) is an organized cloud with float32 x, y, z
    inside each point and as many bytes as its size says."""
    if msg.width <= 0 or msg.height <= 0 or msg.point_step <= 0:
        raise InputRejected("bad_size", f"cloud is {msg.width}x{msg.height} with point_step {msg.point_step}")
    fields = {field.name: field for field in msg.fields}
    for name in "xyz":
        field = fields.get(name)
        if field is None:
            raise InputRejected("bad_fields", f"cloud has no field '{name}'")
        if field.datatype != _FLOAT32 or field.offset + 4 > msg.point_step:
            raise InputRejected("bad_fields", f"cloud field '{name}' is not a float32 inside a point of "
                                              f"{msg.point_step} bytes")
    _check_rows(msg.data, msg.height, "row_step", msg.row_step, msg.width * msg.point_step,
                f"{msg.width} points of {msg.point_step} bytes")


def check_camera_info(msg):
    """Raises InputRejected unless `msg` (sensor_msgs/CameraInfo) has a size and a usable K."""
    k = np.asarray(msg.K, dtype=float)
    if msg.width <= 0 or msg.height <= 0:
        raise InputRejected("bad_camera_info", f"camera_info size is {msg.width}x{msg.height}")
    if k.size != 9 or not np.all(np.isfinite(k)) or k[0] <= 0 or k[4] <= 0:
        raise InputRejected("bad_camera_info", f"camera_info K has no positive finite focal lengths: {k.tolist()}")


def check_same_size(first, second, first_name, second_name):
    if (first.width, first.height) != (second.width, second.height):
        raise InputRejected("size_mismatch", f"{first_name} is {first.width}x{first.height} but {second_name} is "
                                             f"{second.width}x{second.height}")


def box_problem(box):
    """Why a BoundingBox (jsk_recognition_msgs layout) is unusable, or None when it is a real box:
    finite position and value, a finite non-zero quaternion and positive finite dimensions."""
    p, q, d = box.pose.position, box.pose.orientation, box.dimensions
    if not all(math.isfinite(v) for v in (p.x, p.y, p.z)):
        return "position is not finite"
    quaternion = (q.x, q.y, q.z, q.w)
    if not all(math.isfinite(v) for v in quaternion) or math.sqrt(sum(v * v for v in quaternion)) < 1e-6:
        return "orientation is not a finite non-zero quaternion"
    if not all(math.isfinite(v) and v > 0.0 for v in (d.x, d.y, d.z)):
        return "dimensions are not positive and finite"
    if not math.isfinite(box.value):
        return "value is not finite"
    return None


def usable_boxes(boxes):
    """(boxes that are real, one problem sentence per box that is not) of a list of BoundingBox."""
    kept, problems = [], []
    for index, box in enumerate(boxes):
        problem = box_problem(box)
        if problem is None:
            kept.append(box)
        else:
            problems.append(f"box {index}: {problem}")
    return kept, problems
