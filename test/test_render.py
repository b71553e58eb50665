import numpy as np
import pytest

from semantic_map_navigation.geometry import Pose
from semantic_map_navigation.robot_profile import CameraModel, OPTICAL_IN_CAMERA, load_profile
from semantic_map_navigation.sim.depth_noise import DepthNoise, apply_depth_noise
from semantic_map_navigation.sim.render import Renderer, motion_blur
from semantic_map_navigation.camera_geometry import depth_to_points
from semantic_map_navigation.world import world_from_dict

CAMERA = CameraModel(160, 120, 100.0, 100.0, 79.5, 59.5, 0.3, 10.0)


def one_box_world(position, size=(0.4, 0.4, 0.4), yaw=0.0):
    half = np.array(size) / 2
    return world_from_dict({
        "format_version": 1, "name": "box", "frame_id": "map", "classes": ["background", "thing"],
        "bounds": {"min": [-5, -5], "max": [5, 5]},
        "objects": [{"name": "cube", "class": "thing", "pose": {"position": list(position), "yaw": yaw},
                     "box": {"min": list(-half), "max": list(half)},
                     "parts": [{"name": "body", "box": {"min": list(-half), "max": list(half)},
                                "appearance": {"color": [0.8, 0.2, 0.1]}}]}],
    })


def looking_along_x():
    """Optical frame at the origin, looking along world +x (camera link = world axes)."""
    return Pose().compose(OPTICAL_IN_CAMERA)


def test_box_lands_on_expected_pixels_and_depth():
    # A 0.4 m cube 2 m ahead: its front face at x = 1.8 spans 0.4 m, i.e. 100 * 0.4 / 1.8 = 22 pixels.
    renderer = Renderer(one_box_world([2.0, 0.0, 0.0]), CAMERA)
    frame = renderer.render(looking_along_x(), np.random.default_rng(0), noisy=False)
    rows, cols = np.nonzero(frame.labels == 1)
    assert abs(rows.mean() - 59.5) < 0.6 and abs(cols.mean() - 79.5) < 0.6
    width = cols.max() - cols.min() + 1
    assert abs(width - 100 * 0.4 / 1.8) <= 1.5
    np.testing.assert_allclose(frame.depth[frame.labels == 1], 1.8, atol=1e-4)
    assert np.all(np.isnan(frame.depth[frame.labels == 0]))  # nothing behind it


def test_box_to_the_left_appears_on_the_left():
    renderer = Renderer(one_box_world([2.0, 0.5, 0.0]), CAMERA)
    frame = renderer.render(looking_along_x(), np.random.default_rng(0), noisy=False)
    cols = np.nonzero(frame.labels == 1)[1]
    # World +y is the camera's left, i.e. smaller columns.  The far-left edge is the front face's
    # corner (y 0.7, x 1.8); the right-most pixels are the visible side face's back corner (y 0.3, x 2.2).
    assert abs(cols.min() - (79.5 - 100 * 0.7 / 1.8)) <= 1.0
    assert abs(cols.max() - (79.5 - 100 * 0.3 / 2.2)) <= 1.0


def test_ground_truth_labels_agree_with_depth(room):
    profile = load_profile("pr2")
    camera = profile.camera.scaled(160, 120)
    renderer = Renderer(room, camera)
    camera_pose = Pose.from_xyz_yaw(3.2, 0.9, 0.0, 0.35).compose(profile.optical_in_base(0.0, 0.3))
    frame = renderer.render(camera_pose, np.random.default_rng(1), noisy=False)
    points = depth_to_points(frame.depth, camera)
    world_points = camera_pose.transform_points(points.reshape(-1, 3)).reshape(points.shape)
    for obj in room.objects:
        if obj.class_name is None:
            continue
        mask = (frame.instances == room.objects.index(obj)) & np.isfinite(frame.depth)
        if not mask.any():
            continue
        local = room.object_pose(obj.name).inverse().transform_points(world_points[mask])
        inside = np.all((local >= obj.box_min - 1e-3) & (local <= obj.box_max + 1e-3), axis=1)
        assert inside.all(), obj.name
        assert np.all(frame.labels[mask] == room.class_id(obj.class_name))
    assert {1, 3} <= set(np.unique(frame.labels))  # this view sees the fridge and the drawer


def test_depth_noise_grows_with_distance_and_drops_out():
    rng = np.random.default_rng(0)
    camera = CameraModel(200, 200, 100.0, 100.0, 99.5, 99.5, 0.5, 4.5)
    noise = DepthNoise(random_dropout=0.0)
    facing = np.ones((200, 200))
    near = apply_depth_noise(np.full((200, 200), 1.0), facing, camera, noise, rng)
    far = apply_depth_noise(np.full((200, 200), 4.0), facing, camera, noise, rng)
    assert np.nanstd(far) > 3 * np.nanstd(near)
    assert abs(np.nanmean(far) - 4.0) < 0.02
    # Depth is quantised: at 4 m the step is 16 times the 1 m step.
    assert len(np.unique(far)) < len(np.unique(near)) * 4
    beyond = apply_depth_noise(np.full((10, 10), 5.0), np.ones((10, 10)), camera, noise, rng)
    assert np.all(np.isnan(beyond))
    grazing = apply_depth_noise(np.full((10, 10), 2.0), np.full((10, 10), np.cos(np.radians(88))), camera, noise, rng)
    assert np.all(np.isnan(grazing))


def test_motion_blur_only_when_moving():
    current = np.zeros((4, 4, 3), dtype=np.uint8)
    previous = np.full((4, 4, 3), 200, dtype=np.uint8)
    assert np.array_equal(motion_blur(current, previous, 0.0, 0.0), current)
    blurred = motion_blur(current, previous, 0.5, 0.0)
    assert blurred.mean() > 50


def test_rgb_is_noisy_but_close_to_clean():
    renderer = Renderer(one_box_world([2.0, 0.0, 0.0]), CAMERA)
    clean = renderer.render(looking_along_x(), np.random.default_rng(0), noisy=False).bgr.astype(float)
    noisy = renderer.render(looking_along_x(), np.random.default_rng(0), noisy=True).bgr.astype(float)
    difference = noisy - clean
    assert 0.5 < difference.std() < 5.0


@pytest.mark.parametrize("size", [(80, 60), (320, 240)])
def test_output_shapes_follow_resolution(room, size):
    profile = load_profile("pr2")
    camera = profile.camera.scaled(*size)
    frame = Renderer(room, camera).render(Pose.from_xyz_yaw(1.5, 0.5).compose(profile.optical_in_base(0, 0.3)),
                                          np.random.default_rng(0))
    assert frame.bgr.shape == (size[1], size[0], 3) and frame.bgr.dtype == np.uint8
    assert frame.depth.shape == frame.labels.shape == (size[1], size[0])
    assert frame.depth.dtype == np.float32
