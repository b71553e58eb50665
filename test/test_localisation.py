import numpy as np
import pytest

from semantic_map_navigation.geometry import Pose, wrap_angle
from semantic_map_navigation.localisation.box_fit import fit_box
from semantic_map_navigation.localisation.clustering import dbscan_clusters, euclidean_clusters, voxel_clusters
from semantic_map_navigation.localisation.completion import ClassShape, class_shapes, complete
from semantic_map_navigation.localisation.indices import label_indices
from semantic_map_navigation.localisation.pipeline import Localiser, LocaliserOptions
from semantic_map_navigation.robot_profile import OPTICAL_IN_CAMERA, CameraModel
from semantic_map_navigation.sim.render import Renderer
from semantic_map_navigation.camera_geometry import depth_to_points
from semantic_map_navigation.world import world_from_dict

CAMERA = CameraModel(320, 240, 262.5, 262.5, 159.5, 119.5, 0.3, 8.0)
SIZE = (0.6, 0.5, 1.4)  # fridge-like: x is its depth (front at +x), y its width


def world_with(objects):
    entries = []
    for i, (x, y, yaw) in enumerate(objects):
        entries.append({"name": f"fridge{i}", "class": "fridge", "pose": {"position": [x, y, 0.0], "yaw": yaw},
                        "box": {"min": [-SIZE[0] / 2, -SIZE[1] / 2, 0.0], "max": [SIZE[0] / 2, SIZE[1] / 2, SIZE[2]]}})
    entries.append({"name": "floor", "class": None, "pose": {"position": [0, 0, 0]},
                    "box": {"min": [-10, -10, -0.02], "max": [10, 10, 0.0]}})
    return world_from_dict({"format_version": 1, "name": "t", "frame_id": "map", "classes": ["background", "fridge"],
                            "bounds": {"min": [-10, -10], "max": [10, 10]}, "objects": entries})


def camera_at(x, y, z, yaw, pitch=0.35):
    return Pose.from_xyz_rpy([x, y, z], [0.0, pitch, yaw]).compose(OPTICAL_IN_CAMERA)


def run(world, camera_pose, options=None, noisy=True):
    frame = Renderer(world, CAMERA).render(camera_pose, np.random.default_rng(0), noisy=noisy)
    localiser = Localiser(class_shapes(world), options or LocaliserOptions(), len(world.classes))
    return localiser.process(frame.labels, depth_to_points(frame.depth, CAMERA), camera_pose)


def test_fit_box_of_a_rotated_box_volume():
    rng = np.random.default_rng(0)
    local = rng.uniform(-0.5, 0.5, (5000, 3)) * [1.2, 0.6, 0.8]
    yaw = np.radians(35)
    points = Pose.from_xyz_yaw(2.0, 1.0, 0.4, yaw).transform_points(local)
    box = fit_box(points)
    np.testing.assert_allclose(box.centre, [2.0, 1.0, 0.4], atol=0.02)
    # A box turned by 90 deg with its x and y sizes swapped is the same box.
    np.testing.assert_allclose(sorted(box.dimensions[:2]), [0.6, 1.2], atol=0.03)
    assert box.dimensions[2] == pytest.approx(0.8, abs=0.03)
    quarter_turns = (box.yaw - yaw) / (np.pi / 2)
    assert abs(quarter_turns - np.round(quarter_turns)) * 90 < 1.0


def test_completion_from_a_rendered_partial_view_recovers_the_object():
    # The camera 2.5 m in front of a fridge turned 30 deg, seeing its front and one side.
    world = world_with([(3.0, 0.5, np.pi + np.radians(30))])
    result = run(world, camera_at(0.6, -0.3, 1.35, np.arctan2(0.8, 2.4)))
    assert len(result.detections) == 1
    detection = result.detections[0]
    assert detection.box.dimensions[0] < SIZE[0] - 0.05 or detection.box.dimensions[1] < SIZE[0] - 0.05  # partial
    completed = detection.completed
    np.testing.assert_allclose(completed.box.centre[:2], [3.0, 0.5], atol=0.04)
    assert abs(wrap_angle(completed.box.yaw - (np.pi + np.radians(30)))) < np.radians(3.0)
    np.testing.assert_allclose(completed.pose.position, [3.0, 0.5, 0.0], atol=0.04)
    assert 0.0 < completed.confidence <= 1.0


def test_front_face_only_puts_the_centre_half_a_depth_behind_it():
    shape = ClassShape(np.array(SIZE), np.array([0.0, 0.0, SIZE[2] / 2]), has_front=True)
    # Seen face-on from -x: a thin slab at x = 1.7 (the front face of an object centred at x = 2).
    rng = np.random.default_rng(1)
    face = np.column_stack([np.full(800, 1.7) + rng.normal(0, 0.003, 800), rng.uniform(-0.25, 0.25, 800),
                            rng.uniform(0.0, 1.4, 800)])
    observed = fit_box(face)
    completed = complete(observed, np.array([0.0, 0.0, 1.3]), shape, len(face))
    np.testing.assert_allclose(completed.box.centre[:2], [2.0, 0.0], atol=0.02)
    assert abs(wrap_angle(completed.box.yaw - np.pi)) < np.radians(2.0)  # its front faces the camera


def test_two_objects_of_one_class_are_separated():
    world = world_with([(3.0, -0.6, np.pi), (3.0, 0.8, np.pi)])
    result = run(world, camera_at(0.5, 0.1, 1.35, 0.0), LocaliserOptions(keep="all"))
    centres = sorted(d.completed.box.centre[1] for d in result.detections)
    assert len(centres) == 2
    np.testing.assert_allclose(centres, [-0.6, 0.8], atol=0.05)


def test_touching_objects_are_split_by_known_size():
    world = world_with([(3.0, -0.25, np.pi), (3.0, 0.25, np.pi)])  # side by side: one cluster
    result = run(world, camera_at(0.5, 0.0, 1.35, 0.0), LocaliserOptions(keep="all"))
    centres = sorted(d.completed.box.centre[1] for d in result.detections)
    np.testing.assert_allclose(centres, [-0.25, 0.25], atol=0.06)


def test_nan_points_give_no_nan_boxes_and_empty_classes_no_box():
    world = world_with([(3.0, 0.0, np.pi)])
    frame = Renderer(world, CAMERA).render(camera_at(0.5, 0.0, 1.35, 0.0), np.random.default_rng(0))
    points = depth_to_points(frame.depth, CAMERA)
    points[::3] = np.nan
    localiser = Localiser(class_shapes(world), LocaliserOptions(), 2)
    result = localiser.process(frame.labels, points, camera_at(0.5, 0.0, 1.35, 0.0))
    for detection in result.detections:
        for box in (detection.box, detection.completed.box):
            assert box.is_valid()
            assert np.isclose(np.linalg.norm(Pose.from_xyz_yaw(0, 0, 0, box.yaw).orientation), 1.0)
    empty = localiser.process(np.zeros_like(frame.labels), points, camera_at(0.5, 0.0, 1.35, 0.0))
    assert empty.detections == []
    all_nan = localiser.process(frame.labels, np.full_like(points, np.nan), camera_at(0.5, 0.0, 1.35, 0.0))
    assert all_nan.detections == []


def test_bad_labels_and_sizes_are_clear_errors():
    localiser = Localiser({}, LocaliserOptions(), 3)
    with pytest.raises(ValueError, match="outside the 3 classes"):
        localiser.process(np.full((4, 4), 7), np.zeros((4, 4, 3)), Pose())
    with pytest.raises(ValueError, match="differ in size"):
        localiser.process(np.zeros((4, 4)), np.zeros((5, 4, 3)), Pose())


def test_label_indices_semantics():
    labels = np.array([[0, 1, 1], [2, 255, 0]])
    indices = label_indices(labels, bg_label=0, ignore_labels=(255,))
    assert set(indices) == {1, 2}
    np.testing.assert_array_equal(indices[1], [1, 2])
    np.testing.assert_array_equal(indices[2], [3])


def test_clustering_backends_agree():
    rng = np.random.default_rng(2)
    points = np.vstack([rng.uniform(0, 0.3, (400, 3)), rng.uniform(0, 0.3, (300, 3)) + [2.0, 0, 0]])
    for clusters in (euclidean_clusters(points, 0.1), dbscan_clusters(points, 0.1), voxel_clusters(points, 0.1)):
        assert [len(c) for c in clusters] == [400, 300]
        assert clusters[0].max() < 400 <= clusters[1].min()


def table_world(x, y, yaw):
    """A table (an open frame: its top on four legs) in a world whose only class it is."""
    half_x, half_y, height = 0.4, 0.625, 0.7
    legs = [{"name": f"leg-{i}", "box": {"min": [sx * half_x - 0.05 * (sx > 0), sy * half_y - 0.05 * (sy > 0), 0.0],
                                         "max": [sx * half_x + 0.05 * (sx < 0), sy * half_y + 0.05 * (sy < 0), 0.67]}}
            for i, (sx, sy) in enumerate([(-1, -1), (1, -1), (-1, 1), (1, 1)])]
    table = {"name": "table", "class": "table", "pose": {"position": [x, y, 0.0], "yaw": yaw},
             "box": {"min": [-half_x, -half_y, 0.0], "max": [half_x, half_y, height]},
             "parts": [{"name": "top", "box": {"min": [-half_x, -half_y, 0.67], "max": [half_x, half_y, height]}}] + legs}
    floor = {"name": "floor", "class": None, "pose": {"position": [0, 0, 0]},
             "box": {"min": [-10, -10, -0.02], "max": [10, 10, 0.0]}}
    return world_from_dict({"format_version": 1, "name": "t", "frame_id": "map", "classes": ["background", "table"],
                            "symmetric_classes": ["table"], "bounds": {"min": [-10, -10], "max": [10, 10]},
                            "objects": [table, floor]})


def test_a_table_cut_by_the_bottom_border_grows_towards_the_camera():
    # A humanoid's camera 1.44 m up, looking 2 m ahead, 1 m from a table's centre: the view shows
    # the far part of the top; the near part lies under the image.  Grown away from the camera, the
    # completed table would stand about 0.4 m too far.
    world = table_world(1.0, 0.0, 0.0)
    result = run(world, camera_at(0.0, 0.0, 1.44, 0.0, pitch=np.arctan2(0.74, 2.0)))
    assert len(result.detections) == 1
    detection = result.detections[0]
    assert detection.truncated and min(detection.box.dimensions[:2]) < 0.8 - 0.1  # its near part is cut off
    np.testing.assert_allclose(detection.completed.pose.position[:2], [1.0, 0.0], atol=0.06)


def test_a_fridge_cut_by_the_bottom_border_still_grows_away_from_the_camera():
    # A closed cabinet shows its front face, cut below: its hidden part is behind that face.
    world = world_with([(1.3, 0.0, np.pi)])
    result = run(world, camera_at(0.0, 0.0, 1.44, 0.0, pitch=np.radians(15.0)))
    assert len(result.detections) == 1
    assert result.detections[0].truncated
    np.testing.assert_allclose(result.detections[0].completed.pose.position[:2], [1.3, 0.0], atol=0.05)
