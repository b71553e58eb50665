import numpy as np

from semantic_map_navigation.sim.appearance import AppearanceOptions, randomised_world


def colours(world):
    return {(obj.name, part.name): np.asarray(part.color, float) for obj in world.objects for part in obj.parts}


def test_the_structure_moves_by_one_shift_so_a_door_keeps_its_difference_from_the_wall(room):
    before = colours(room)
    structure = {obj.name for obj in room.structure_objects()}
    assert {"walls", "room73b2-door-left", "floor"} <= structure
    for seed in range(10):
        after = colours(randomised_world(room, np.random.default_rng(seed)))
        unclipped = [after[key] - before[key] for key in before
                     if key[0] in structure and np.all((after[key] > 0.0) & (after[key] < 1.0))]
        assert len(unclipped) >= 5
        np.testing.assert_allclose(unclipped, np.broadcast_to(unclipped[0], np.shape(unclipped)), atol=1e-9)
        assert np.all(np.abs(unclipped[0]) <= AppearanceOptions().jitter)


def test_furniture_in_no_class_is_painted_and_class_objects_are_only_jittered(room):
    before = colours(room)
    classed = {obj.name for obj in room.objects if obj.class_name is not None}
    structure = {obj.name for obj in room.structure_objects()}
    painted = 0
    for seed in range(10):
        after = colours(randomised_world(room, np.random.default_rng(seed)))
        for key in before:
            change = np.abs(after[key] - before[key]).max()
            if key[0] in classed:
                assert change <= AppearanceOptions().jitter + 1e-9, key
            elif key[0] not in structure and change > 2 * AppearanceOptions().jitter:
                painted += 1
    assert painted > 0


def test_paint_structure_draws_the_walls_too(room):
    before = colours(room)
    walls = [key for key in before if key[0] == "walls"]
    painted = 0
    for seed in range(10):
        after = colours(randomised_world(room, np.random.default_rng(seed), AppearanceOptions(paint_structure=True)))
        painted += sum(np.abs(after[key] - before[key]).max() > 2 * AppearanceOptions().jitter for key in walls)
    assert painted > 0
