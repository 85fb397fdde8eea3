"""Ray casts and footprint collision distances against hand-worked geometry."""
import math

import numpy as np
import pytest

from orchard_plugins.sim.geometry import ray_boxes, ray_discs, rect_box_clearance, rect_disc_clearance


def test_ray_disc_hits_front_surface_and_misses():
    # ray from origin along +x, disc centre (5, 0) r 1 -> 4; disc (5, 2) r 1 -> miss; behind -> miss
    r = ray_discs(np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
                  np.array([[5.0, 5.0, -5.0]]), np.array([[0.0, 2.0, 0.0]]), np.array([[1.0, 1.0, 1.0]]))
    assert r[0] == pytest.approx(4.0)
    # oblique: disc (3, 4) r 1 along 53.13 deg -> 5 - 1 = 4
    a = math.atan2(4, 3)
    r = ray_discs(0.0, 0.0, math.cos(a), math.sin(a), np.array([3.0]), np.array([4.0]), np.array([1.0]))
    assert r.shape == (1,) and r[0] == pytest.approx(4.0)
    # tangent-ish miss: perpendicular distance 1.01 > r
    r = ray_discs(0.0, 0.0, 1.0, 0.0, np.array([5.0]), np.array([1.01]), np.array([1.0]))
    assert np.isinf(r)
    # inside a disc -> 0
    r = ray_discs(0.0, 0.0, 1.0, 0.0, np.array([0.2]), np.array([0.0]), np.array([1.0]))
    assert r[0] == 0.0


def test_ray_box_slab_method():
    box = np.array([[5.0, 0.0, 1.0, 0.5, 0.0]])          # x in [4, 6], y in [-0.5, 0.5]
    assert ray_boxes(0.0, 0.0, 1.0, 0.0, box)[0] == pytest.approx(4.0)
    assert np.isinf(ray_boxes(0.0, 1.0, 1.0, 0.0, box)[0])
    rot = np.array([[5.0, 0.0, 1.0, 0.5, math.pi / 2]])   # rotated: x in [4.5, 5.5]
    assert ray_boxes(0.0, 0.0, 1.0, 0.0, rot)[0] == pytest.approx(4.5)
    # ray straight up into the box from below
    assert ray_boxes(5.0, -3.0, 0.0, 1.0, box)[0] == pytest.approx(2.5)
    # per-ray geometry (B, M, 5)
    per = np.stack([box, box + [[1.0, 0, 0, 0, 0]]], axis=0)
    r = ray_boxes(np.zeros(2), np.zeros(2), np.ones(2), np.zeros(2), per)
    assert np.allclose(r, [4.0, 5.0])


def test_rect_disc_clearance_known_cases():
    hl, hw = 0.30, 0.25
    # disc straight ahead: 1.0 - 0.3 - 0.1 = 0.6; to the side: 1.0 - 0.25 - 0.1 = 0.65
    c = rect_disc_clearance(0.0, 0.0, 0.0, hl, hw, np.array([1.0, 0.0]), np.array([0.0, 1.0]), np.array([0.1, 0.1]))
    assert np.allclose(c, [0.6, 0.65])
    # diagonal: corner (0.3, 0.25) to (1.3, 1.25): hypot(1, 1) - 0.1
    c = rect_disc_clearance(0.0, 0.0, 0.0, hl, hw, np.array([1.3]), np.array([1.25]), np.array([0.1]))
    assert c[0] == pytest.approx(math.sqrt(2) - 0.1)
    # rotated robot 90 deg: the disc ahead in x now sees the 0.25 half width
    c = rect_disc_clearance(0.0, 0.0, math.pi / 2, hl, hw, np.array([1.0]), np.array([0.0]), np.array([0.1]))
    assert c[0] == pytest.approx(0.65)
    # touching and overlapping
    c = rect_disc_clearance(0.0, 0.0, 0.0, hl, hw, np.array([0.4, 0.0]), np.array([0.0, 0.0]), np.array([0.1, 0.1]))
    assert c[0] == pytest.approx(0.0, abs=1e-12) and c[1] < 0


def test_rect_box_clearance_known_cases():
    hl, hw = 0.30, 0.25
    box = np.array([[2.0, 0.0, 0.5, 0.5, 0.0], [0.0, 0.0, 0.1, 0.1, 0.3], [0.9, 0.0, 0.5, 0.5, math.pi / 4]])
    c = rect_box_clearance(0.0, 0.0, 0.0, hl, hw, box)
    assert c[0] == pytest.approx(2.0 - 0.5 - 0.3)
    assert c[1] == 0.0                                  # inside the robot
    # diamond: its left corner at 0.9 - 0.5 * sqrt(2) = 0.193 < 0.3 -> overlap
    assert c[2] == 0.0
    c = rect_box_clearance(0.0, 0.0, 0.0, hl, hw, np.array([[1.2, 0.0, 0.5, 0.5, math.pi / 4]]))
    assert c[0] == pytest.approx(1.2 - 0.5 * math.sqrt(2) - 0.3)


def test_world_clearances_names_the_nearest_object():
    from orchard_plugins.sim import MovingObstacle, OrchardSpec, OrchardWorld, StaticObject, world_clearances
    w = OrchardWorld(OrchardSpec(rows=2, trees_per_row=2, headland_x=1.0, headland_y=1.0,
                                 extra_objects=[StaticObject(x=1.0, y=2.0, radius=0.1, name="rock")]))
    walker = MovingObstacle("bob", [(0.0, 2.0, 2.0), (1.0, 1.0, 2.0)], radius=0.2, start_time=0.0)
    poses = np.array([[1.0, 1.5, 0.0], [1.0, 1.5, 0.0]])
    ct, co, ids = world_clearances(w, [walker], poses, np.array([0.0, 1.0]), 0.3, 0.25)
    # trunk (1, 1) r 0.075: 0.5 - 0.25 - 0.075; rock (1, 2) r 0.1: 0.5 - 0.25 - 0.1
    assert np.allclose(ct, 0.175) and co[0] == pytest.approx(0.15) and ids[0] == "rock"
    # at t = 1 the walker stands on the rock's spot: inside the footprint's reach
    assert ids[1] == "bob" and co[1] == pytest.approx(0.5 - 0.25 - 0.2)


def test_rect_box_pair_clearance_is_the_per_pose_clearance():
    # the batched form the collision check uses gives exactly the one-robot form's values
    from orchard_plugins.sim.geometry import rect_box_clearance, rect_box_pair_clearance
    rng = np.random.default_rng(4)
    rects = np.column_stack([rng.uniform(-2, 2, 200), rng.uniform(-2, 2, 200), np.full(200, 0.3),
                             np.full(200, 0.25), rng.uniform(-3, 3, 200)])
    boxes = np.column_stack([rng.uniform(-1, 1, 200), rng.uniform(-1, 1, 200),
                             rng.uniform(0.1, 1, 200), rng.uniform(0.1, 1, 200),
                             rng.uniform(-3, 3, 200)])
    one = np.array([rect_box_clearance(r[0], r[1], r[4], r[2], r[3], b[None, :])[0]
                    for r, b in zip(rects, boxes)])
    both = rect_box_pair_clearance(rects, boxes)
    assert np.array_equal(one, both) and (both == 0).any() and (both > 0).any()
