"""The map's furniture found where the current model sees its class, when the map keeps it far from
where it stands (dataset/map_refinement's labels)."""
import numpy as np
import pytest

from semantic_map_navigation.dataset.map_refinement import refine_map
from semantic_map_navigation.geometry import Pose, wrap_angle
from semantic_map_navigation.localisation.box_registration import shape_boxes

DRAWER = "room73b2-hrp2-parts-drawer"
STEP = 0.02  # m between the sampled surface points


def surface_points(world_object, pose):
    """Points every STEP m on the outer faces of the object's shape boxes, at `pose` in the map."""
    lows, highs = shape_boxes(world_object)
    faces = []
    for low, high in zip(lows, highs):
        axes = [np.arange(low[k], high[k] + 1e-9, STEP) for k in range(3)]
        for k in range(3):
            for value in (low[k], high[k]):
                grids = np.meshgrid(*[axes[j] if j != k else np.array([value]) for j in range(3)], indexing="ij")
                faces.append(np.stack([g.reshape(-1) for g in grids], axis=1))
    return pose.transform_points(np.concatenate(faces))


@pytest.fixture
def drawer_far_off(room):
    """(the true room, a map that keeps the drawer 4.3 m from where it stands)."""
    saved = room.copy()
    saved.object(DRAWER).pose = Pose.from_xyz_yaw(1.5, 0.5, 0.0, 0.3)
    return room, saved


def drawer_id(world):
    return world.class_id(world.object(DRAWER).class_name)


def found_where(refined, truth):
    found, real = refined.object_pose(DRAWER), truth.object_pose(DRAWER)
    # the drawer's shape is symmetric under a half turn: its fit may face either way
    turned = abs(wrap_angle(2.0 * (found.yaw - real.yaw))) / 2.0
    return float(np.linalg.norm(found.position[:2] - real.position[:2])), float(np.degrees(turned))


def report_of(report):
    return {r.name: r for r in report}[DRAWER]


def test_a_drawer_metres_from_the_map_is_found_where_the_model_sees_it(drawer_far_off):
    truth, saved = drawer_far_off
    points = surface_points(truth.object(DRAWER), truth.object_pose(DRAWER))
    refined, report = refine_map(saved, points)
    assert report_of(report).reason, "no search around the map's estimate reaches 4.3 m"
    labels = np.full(len(points), drawer_id(truth))
    refined, report = refine_map(saved, points, labels=labels)
    assert report_of(report).sighted, report_of(report).line()
    moved, turned = found_where(refined, truth)
    assert moved < 0.03 and turned < 3.0, report_of(report).line()


def test_a_drawer_the_model_does_not_see_stays_where_the_map_has_it(drawer_far_off):
    truth, saved = drawer_far_off
    points = surface_points(truth.object(DRAWER), truth.object_pose(DRAWER))
    refined, report = refine_map(saved, points, labels=np.zeros(len(points), int))
    assert not report_of(report).sighted
    assert "the model sees no cluster" in report_of(report).reason
    assert np.allclose(refined.object_pose(DRAWER).position, saved.object_pose(DRAWER).position)


def test_a_fit_near_the_map_that_the_model_calls_something_else_gives_way_to_its_sighting(drawer_far_off):
    truth, saved = drawer_far_off
    estimate = saved.object_pose(DRAWER)
    decoy = surface_points(truth.object(DRAWER), Pose.from_xyz_yaw(estimate.position[0] + 0.3, estimate.position[1],
                                                                   0.0, estimate.yaw))
    real = surface_points(truth.object(DRAWER), truth.object_pose(DRAWER))
    points = np.concatenate([decoy, real])
    refined, _ = refine_map(saved, points)
    assert found_where(refined, truth)[0] > 3.0, "without labels the search fits the decoy beside the estimate"
    labels = np.concatenate([np.zeros(len(decoy), int), np.full(len(real), drawer_id(truth))])
    refined, report = refine_map(saved, points, labels=labels)
    moved, turned = found_where(refined, truth)
    assert report_of(report).sighted and moved < 0.03 and turned < 3.0, report_of(report).line()


def test_a_fit_near_the_map_that_the_model_confirms_stays_though_it_sees_the_class_elsewhere(drawer_far_off):
    truth, saved = drawer_far_off
    estimate = saved.object_pose(DRAWER)
    near = Pose.from_xyz_yaw(estimate.position[0] + 0.3, estimate.position[1], 0.0, estimate.yaw)
    points = np.concatenate([surface_points(truth.object(DRAWER), near),
                             surface_points(truth.object(DRAWER), truth.object_pose(DRAWER))])
    refined, report = refine_map(saved, points, labels=np.full(len(points), drawer_id(truth)))
    assert not report_of(report).sighted, report_of(report).line()
    assert np.linalg.norm(refined.object_pose(DRAWER).position[:2] - near.position[:2]) < 0.03
