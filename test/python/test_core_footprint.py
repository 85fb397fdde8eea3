"""The footprint rule and the INSCRIBED (253) rule, checked from Python on the C++ core.

The same cases as test/cpp/test_footprint.cpp and the A* inscribed test: a round robot, a
non-rectangular (non-convex) polygon, a costmap with 253 cells the path must avoid.
"""
import math

import numpy as np
import pytest

from orchard_plugins import _core

RES, ORIGIN = 0.05, (-2.0, -2.0)
U_SHAPE = [(0.4, 0.4), (-0.4, 0.4), (-0.4, -0.4), (0.4, -0.4), (0.4, -0.2), (0.0, -0.2), (0.0, 0.2), (0.4, 0.2)]
NOSE = [(0.3, 0.25), (-0.3, 0.25), (-0.3, -0.25), (0.3, -0.25), (0.3, -0.05), (0.6, -0.05), (0.6, 0.05), (0.3, 0.05)]


def _scene(*cells):
    costs = np.zeros((80, 80), dtype=np.uint8)
    for ix, iy in cells:
        costs[iy, ix] = _core.COST_LETHAL
    path = np.array([[0.05 * i, 0.0, 0.0] for i in range(201)])
    return costs, path


def _strict():
    """A DWA for which any lethal cell under the footprint is a collision (no unwedging: that
    is test_sim_wedged.py and the gtest DWAWedged.*), so these cases test the shape alone."""
    p = _core.DWAParams()
    p.unwedge_depth = 0.0
    return _core.ImprovedDWA(p)


def _in_collision(dwa, costs, path):
    dwa.reset()
    r = dwa.compute(costs, RES, ORIGIN, (0.0, 0.0, 0.0), (0.0, 0.0), path)
    return r.mode == "no_valid_command" and "already in collision" in r.reason


def test_round_robot_is_a_circle_not_the_rectangle():
    costs, path = _scene((45, 44))  # (0.275, 0.225): under the 0.6 x 0.5 rectangle's corner
    dwa = _strict()
    assert _in_collision(dwa, costs, path)
    dwa.set_footprint(radius=0.3)
    assert dwa.footprint.circular and dwa.footprint.circle_radius == pytest.approx(0.3)
    assert not _in_collision(dwa, costs, path)
    # costmap_2d's robot_radius footprint: 16 points on the circle -> the same circle.
    ring = [(0.46 * math.cos(i * math.pi / 8), 0.46 * math.sin(i * math.pi / 8)) for i in range(16)]
    f = _core.Footprint(polygon=ring)
    assert f.circular and f.inscribed_radius == pytest.approx(0.46)


def test_non_convex_polygon_notch_and_nose():
    costs, path = _scene((46, 40))  # (0.325, 0.025): in the U's notch
    u = _strict()
    u.set_footprint(U_SHAPE)
    assert not _in_collision(u, costs, path)
    box = _strict()
    p = box.params
    p.footprint_length = p.footprint_width = 0.8
    box.set_params(p)
    assert _in_collision(box, costs, path)
    costs, path = _scene((49, 40))  # (0.475, 0.025): under the nose only
    nose = _strict()
    assert not _in_collision(nose, costs, path)
    nose.set_footprint(NOSE)
    assert _in_collision(nose, costs, path)
    nose.set_footprint()  # back to the rectangle
    assert not _in_collision(nose, costs, path)


def test_footprint_geometry_and_radii():
    f = _core.Footprint(polygon=U_SHAPE, circle_spacing=0.1)
    assert not f.circular
    assert f.distance_to((0.0, 0.0, 0.0), (0.3, 0.0)) == pytest.approx(0.2)
    assert f.distance_to((0.0, 0.0, math.pi / 2), (0.0, 0.3)) == pytest.approx(0.2)
    c = f.circles
    assert c.shape == (48, 2)
    assert not np.any((c[:, 0] > 0.0) & (np.abs(c[:, 1]) < 0.2))
    assert _core.polygon_radii(NOSE) == pytest.approx((0.25, math.hypot(0.6, 0.05)))
    costs, _ = _scene((46, 40))
    df = _core.DistanceField()
    df.update(costs, RES, ORIGIN)
    assert not f.collides(df, (0.0, 0.0, 0.0))
    assert f.collides(df, (0.0, 0.0, math.pi / 2))
    assert f.clearance(df, (0.0, 0.0, 0.0)) > 0.1


@pytest.mark.parametrize("kwargs, words", [
    (dict(polygon=[(0.1, 0.1), (-0.1, 0.1)]), ">= 3 vertices"),
    (dict(polygon=[(0.1, 0.0), (0.2, 0.0), (0.3, 0.0)]), "zero area"),
    (dict(polygon=[(0.1, 0.1), (-0.1, 0.1), (float("nan"), 0.0)]), "NaN"),
    (dict(radius=-0.2), "radius"),
])
def test_bad_footprints_are_refused(kwargs, words):
    with pytest.raises(ValueError, match=words):
        _core.Footprint(**kwargs)
    dwa = _core.ImprovedDWA()
    with pytest.raises(ValueError, match=words):
        dwa.set_footprint(**kwargs)
    assert dwa.footprint.vertices == [(0.3, 0.25), (-0.3, 0.25), (-0.3, -0.25), (0.3, -0.25)]


def _inscribed_lattice():
    """10 x 6 m, trunks r 0.1 m at x = 2..8, y = 1, 3, 5, inflated for a 0.46 m round robot."""
    ys, xs = np.mgrid[0:120, 0:200]
    wx, wy = (xs + 0.5) * RES, (ys + 0.5) * RES
    raw = np.zeros((120, 200), dtype=np.uint8)
    for tx in (2.0, 4.0, 6.0, 8.0):
        for ty in (1.0, 3.0, 5.0):
            raw[np.hypot(wx - tx, wy - ty) <= 0.1] = _core.COST_LETHAL
    ip = _core.InflationParams()
    ip.inscribed_radius, ip.inflation_radius = 0.46, 0.55
    return _core.inflate_costs(raw, RES, (0.0, 0.0), ip)


def _on_inscribed(costs, poses):
    ix = np.floor(np.asarray(poses)[:, 0] / RES).astype(int)
    iy = np.floor(np.asarray(poses)[:, 1] / RES).astype(int)
    c = costs[iy, ix]
    return int(np.count_nonzero((c >= _core.COST_INSCRIBED) & (c != _core.COST_UNKNOWN)))


def test_astar_keeps_off_inscribed_cells_unless_allowed():
    costs = _inscribed_lattice()
    assert np.count_nonzero(costs == _core.COST_INSCRIBED) > 0
    start, goal = (0.5, 2.0, 0.0), (9.5, 4.0, 0.0)
    r = _core.ImprovedAStar().plan(costs, RES, (0.0, 0.0), start, goal)
    assert r.ok(), r.message
    assert _on_inscribed(costs, r.poses) == 0
    p = _core.AStarParams()
    assert p.allow_inscribed is False
    p.allow_inscribed = True
    rb = _core.ImprovedAStar(p).plan(costs, RES, (0.0, 0.0), start, goal)
    assert rb.ok(), rb.message
    assert _on_inscribed(costs, rb.poses) > 0
