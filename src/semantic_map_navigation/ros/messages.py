"""numpy and core types <-> ROS messages."""
import copy

import numpy as np
import rospy
from actionlib_msgs.msg import GoalStatus
from cv_bridge import CvBridge
from geometry_msgs.msg import Pose as PoseMsg, TransformStamped, Vector3
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo, PointCloud2, PointField
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

from semantic_map_navigation.geometry import Pose
from .recognition_msgs import BoundingBox, BoundingBoxArray

_BRIDGE = CvBridge()
CLOUD_FIELDS = [PointField("x", 0, PointField.FLOAT32, 1), PointField("y", 4, PointField.FLOAT32, 1),
                PointField("z", 8, PointField.FLOAT32, 1), PointField("rgb", 12, PointField.FLOAT32, 1)]
CLOUD_DTYPE = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4")])
_GOAL_STATUS_NAMES = {getattr(GoalStatus, name): name.lower() for name in
                      ("PENDING", "ACTIVE", "PREEMPTED", "SUCCEEDED", "ABORTED", "REJECTED", "PREEMPTING",
                       "RECALLING", "RECALLED", "LOST")}


def goal_status_name(state):
    """actionlib's GoalStatus code as a word ('succeeded', 'aborted', ...)."""
    return _GOAL_STATUS_NAMES.get(state, f"status {state}")


def cancel_and_wait(client, timeout=2.0):
    """Cancel an action client's goal (action_goal.PolledActionClient) and wait until the server has
    ended it, so the next goal is not sent while the old one still runs."""
    client.cancel_goal()
    client.wait_for_result(rospy.Duration(timeout))


def header(frame_id, stamp_seconds):
    return Header(frame_id=frame_id, stamp=rospy.Time.from_sec(stamp_seconds))


def pose_to_msg(pose):
    msg = PoseMsg()
    msg.position.x, msg.position.y, msg.position.z = (float(v) for v in pose.position)
    q = pose.orientation / np.linalg.norm(pose.orientation)
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (float(v) for v in q)
    return msg


def pose_from_msg(msg):
    return Pose([msg.position.x, msg.position.y, msg.position.z],
                [msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w])


def transform_msg(parent, child, pose, stamp_seconds):
    msg = TransformStamped()
    msg.header = header(parent, stamp_seconds)
    msg.child_frame_id = child
    msg.transform.translation.x, msg.transform.translation.y, msg.transform.translation.z = (
        float(v) for v in pose.position)
    r = msg.transform.rotation
    r.x, r.y, r.z, r.w = (float(v) for v in pose.orientation)
    return msg


def image_msg(array, encoding, msg_header):
    msg = _BRIDGE.cv2_to_imgmsg(np.ascontiguousarray(array), encoding=encoding)
    msg.header = msg_header
    return msg


def float_image_msg(array, msg_header):
    """32FC<n> Image of an (H, W) or (H, W, n) array, any n: cv_bridge's passthrough names the
    encoding from the array's type and channels."""
    msg = _BRIDGE.cv2_to_imgmsg(np.ascontiguousarray(array, dtype=np.float32), encoding="passthrough")
    msg.header = msg_header
    return msg


def image_from_msg(msg, encoding="passthrough"):
    return _BRIDGE.imgmsg_to_cv2(msg, desired_encoding=encoding)


def cloud_msg(points, bgr, msg_header):
    """Organized XYZRGB cloud (H x W) from points (H, W, 3) and colours (H, W, 3, BGR)."""
    height, width = points.shape[:2]
    packed = np.empty((height, width), dtype=CLOUD_DTYPE)
    packed["x"], packed["y"], packed["z"] = points[..., 0], points[..., 1], points[..., 2]
    colour = bgr.astype(np.uint32)
    packed["rgb"] = (colour[..., 2] << 16) | (colour[..., 1] << 8) | colour[..., 0]
    msg = PointCloud2(header=msg_header, height=height, width=width, fields=CLOUD_FIELDS, is_bigendian=False,
                      point_step=CLOUD_DTYPE.itemsize, row_step=CLOUD_DTYPE.itemsize * width,
                      is_dense=bool(np.isfinite(points).all()))
    msg.data = packed.tobytes()
    return msg


def cloud_xyz_from_msg(msg):
    """(H, W, 3) float32 points of an organized cloud with float32 x, y, z fields."""
    offsets = {field.name: field.offset for field in msg.fields}
    missing = [name for name in ("x", "y", "z") if name not in offsets]
    if missing:
        raise ValueError(f"cloud on frame '{msg.header.frame_id}' has no field(s) {', '.join(missing)}")
    row_bytes = msg.width * msg.point_step  # a row may be padded past its points (row_step)
    raw = np.frombuffer(msg.data, dtype=np.uint8, count=msg.row_step * msg.height).reshape(
        msg.height, msg.row_step)[:, :row_bytes].reshape(msg.height, msg.width, msg.point_step)
    out = np.empty((msg.height, msg.width, 3), dtype=np.float32)
    for axis, name in enumerate("xyz"):
        out[..., axis] = raw[..., offsets[name]:offsets[name] + 4].copy().view("<f4")[..., 0]
    return out


def camera_info_msg(camera, msg_header):
    msg = CameraInfo(header=msg_header, width=camera.width, height=camera.height, distortion_model="plumb_bob")
    msg.D = [0.0] * 5
    msg.K = camera.matrix().flatten().tolist()
    msg.R = np.eye(3).flatten().tolist()
    msg.P = np.hstack([camera.matrix(), np.zeros((3, 1))]).flatten().tolist()
    return msg


def bounding_box_msg(pose, dimensions, label, value, msg_header):
    return BoundingBox(header=msg_header, pose=pose_to_msg(pose), dimensions=Vector3(*(float(d) for d in dimensions)),
                       label=int(label), value=float(value))


def world_object_boxes(world, msg_header, classed_only=True, padding_factor=1.0):
    """Each object's box (in its own frame, placed in the world) as a BoundingBoxArray."""
    boxes = []
    for obj in world.objects:
        if classed_only and obj.class_name is None:
            continue
        centre = Pose((obj.box_min + obj.box_max) / 2.0)
        pose = world.object_pose(obj.name).compose(centre)
        boxes.append(bounding_box_msg(pose, obj.dimensions * padding_factor, world.class_id(obj.class_name), 1.0,
                                      msg_header))
    return BoundingBoxArray(header=msg_header, boxes=boxes)


def world_markers(world, boxes, msg_header, namespace="world"):
    """One cube marker per rendered part; `boxes` is sim.scene.BoxTable."""
    markers = MarkerArray()
    markers.markers.append(Marker(header=msg_header, ns=namespace, action=Marker.DELETEALL))
    for index, (centre, rotation, extents, color) in enumerate(zip(boxes.centres, boxes.rotations, boxes.extents,
                                                                   boxes.colors)):
        if boxes.names[index].split("/")[0] in ("ceiling",):
            continue
        marker = Marker(header=msg_header, ns=namespace, id=index, type=Marker.CUBE, action=Marker.ADD)
        rotation_matrix = np.eye(4)
        rotation_matrix[:3, :3] = rotation
        rotation_matrix[:3, 3] = centre
        marker.pose = pose_to_msg(Pose.from_matrix(rotation_matrix))
        marker.scale = Vector3(*(float(max(e, 1e-3)) for e in extents))
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = float(color[0]), float(color[1]), float(color[2]), 1.0
        markers.markers.append(marker)
    return markers


def box_markers(boxes, texts, rgba, msg_header):
    """A translucent cube and a text label per box of a BoundingBoxArray, replacing older markers."""
    out = MarkerArray(markers=[Marker(header=msg_header, action=Marker.DELETEALL)])
    for index, (box, text) in enumerate(zip(boxes.boxes, texts)):
        cube = Marker(header=msg_header, ns="boxes", id=index, type=Marker.CUBE, action=Marker.ADD, pose=box.pose,
                      scale=box.dimensions)
        cube.color.r, cube.color.g, cube.color.b, cube.color.a = rgba
        label = Marker(header=msg_header, ns="labels", id=index, type=Marker.TEXT_VIEW_FACING, action=Marker.ADD,
                       pose=copy.deepcopy(box.pose), text=text)
        label.pose.position.z += box.dimensions.z / 2 + 0.15
        label.scale.z = 0.15
        label.color.r = label.color.g = label.color.b = label.color.a = 1.0
        out.markers += [cube, label]
    return out


def occupancy_grid_msg(grid, msg_header):
    msg = OccupancyGridMsg(header=msg_header)
    msg.info.resolution = grid.resolution
    msg.info.height, msg.info.width = grid.shape
    msg.info.origin.position.x, msg.info.origin.position.y = float(grid.origin[0]), float(grid.origin[1])
    msg.info.origin.orientation.w = 1.0
    msg.data = np.where(grid.occupied, 100, 0).astype(np.int8).flatten().tolist()
    return msg


def camera_from_info(msg):
    """CameraModel of a CameraInfo (K only; rectified images have no distortion)."""
    from semantic_map_navigation.robot_profile import CameraModel
    k = msg.K
    if msg.width <= 0 or msg.height <= 0 or k[0] <= 0 or k[4] <= 0:
        raise ValueError(f"camera_info on frame '{msg.header.frame_id}' has no valid size or K")
    return CameraModel(msg.width, msg.height, k[0], k[4], k[2], k[5], 0.0, np.inf)


def label_boxes(boxes):
    """LabelBoxes of BoundingBox messages that validation.usable_boxes kept (quaternions normalised)."""
    from semantic_map_navigation.dataset.boxes import LabelBox
    out = []
    for box in boxes:
        pose = pose_from_msg(box.pose)
        pose.orientation = pose.orientation / np.linalg.norm(pose.orientation)
        out.append(LabelBox(pose, np.array([box.dimensions.x, box.dimensions.y, box.dimensions.z]), int(box.label)))
    return out


def pose_from_transform(transform):
    t, r = transform.transform.translation, transform.transform.rotation
    return Pose([t.x, t.y, t.z], [r.x, r.y, r.z, r.w])


def lookup_pose(buffer, target_frame, source_frame, stamp, timeout=0.0):
    """Pose of source_frame in target_frame at `stamp` (rospy.Time), or None when TF has none."""
    import tf2_ros
    try:
        transform = buffer.lookup_transform(target_frame, source_frame, stamp, rospy.Duration(timeout))
    except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
        return None
    return pose_from_transform(transform)


def lookup_pose_and_before(buffer, target_frame, source_frame, stamp, window, timeout=0.0):
    """(pose at `stamp`, pose `window` s earlier) of source_frame in target_frame, for the camera's
    speed; either is None when TF has none (the earlier one also before `window` s of time)."""
    pose = lookup_pose(buffer, target_frame, source_frame, stamp, timeout)
    if pose is None or stamp.to_sec() <= window:
        return pose, None
    return pose, lookup_pose(buffer, target_frame, source_frame, stamp - rospy.Duration(window), 0.0)


# What cv_bridge converts to bgr8, as jsk_perception's nodes take their images.
COLOUR_ENCODINGS = ("bgr8", "rgb8", "bgra8", "rgba8", "mono8", "mono16", "bgr16", "rgb16", "bgra16", "rgba16")


def image_to_bgr(msg):
    """bgr8 array of an Image in any of COLOUR_ENCODINGS, through cv_bridge; ValueError naming the
    encoding for anything else."""
    if msg.encoding not in COLOUR_ENCODINGS:
        raise ValueError(f"image on frame '{msg.header.frame_id}' has encoding '{msg.encoding}'; one of "
                         f"{', '.join(COLOUR_ENCODINGS)} expected")
    return _BRIDGE.imgmsg_to_cv2(msg, desired_encoding="bgr8")
