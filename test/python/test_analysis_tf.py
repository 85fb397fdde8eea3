"""The planar tf buffer: chains through the tree in either direction, interpolates in time,
holds within its tolerance, and says when frames are not connected."""
import numpy as np
import pytest

from orchard_plugins.analysis.tf2d import TransformBuffer2D
from orchard_plugins.se2 import (apply, compose, invert, quaternion_from_yaw, yaw_from_quaternion,
                                 yaw_from_quaternion_any_norm)


def test_compose_invert_apply():
    a = np.array([1.0, 2.0, np.pi / 2])
    b = np.array([0.5, 0.0, 0.1])
    np.testing.assert_allclose(compose(a, b), [1.0, 2.5, np.pi / 2 + 0.1], atol=1e-12)
    np.testing.assert_allclose(compose(a, invert(a)), [0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(apply(a, np.array([1.0, 0.0])), [1.0, 3.0], atol=1e-12)


@pytest.mark.parametrize("yaw", [0.0, 0.3, -2.0, np.pi])
def test_yaw_of_unit_and_scaled_quaternions(yaw):
    q = quaternion_from_yaw(yaw)
    assert yaw_from_quaternion(*q) == pytest.approx(np.arctan2(np.sin(yaw), np.cos(yaw)), abs=1e-12)
    assert yaw_from_quaternion_any_norm(*q) == pytest.approx(yaw_from_quaternion(*q), abs=1e-12)
    assert yaw_from_quaternion_any_norm(*(3.0 * np.asarray(q))) == pytest.approx(
        yaw_from_quaternion_any_norm(*q), abs=1e-12)
    # a hand-typed goal, z = w = 1 (not normalised): 90 deg
    assert yaw_from_quaternion_any_norm(0.0, 0.0, 1.0, 1.0) == pytest.approx(np.pi / 2)


def test_chain_both_directions_and_interpolation():
    buf = TransformBuffer2D(tolerance=0.5)
    for t in (0.0, 1.0, 2.0):
        buf.add("map", "odom", t, 1.0 * t, 0.0, 0.0)       # map->odom drifts along x
        buf.add("odom", "base_link", t, 0.0, 2.0, np.pi / 2)
    buf.add("base_link", "laser", 0.0, 0.1, 0.0, 0.0, static=True)
    tr, ok = buf.lookup("map", "laser", [0.5, 1.5])
    assert ok.all()
    # map <- odom (0.5, 0, 0) <- base_link (0, 2, 90 deg) <- laser (0.1, 0, 0)
    np.testing.assert_allclose(tr[0], [0.5, 2.1, np.pi / 2], atol=1e-12)
    np.testing.assert_allclose(tr[1], [1.5, 2.1, np.pi / 2], atol=1e-12)
    back, ok = buf.lookup("laser", "map", [0.5])
    np.testing.assert_allclose(compose(tr[:1], back), [[0, 0, 0]], atol=1e-12)
    assert buf.chain("laser", "map") == [("base_link", "laser", False), ("odom", "base_link", False),
                                         ("map", "odom", False)]
    _, ok = buf.lookup("map", "odom", [-0.4, -0.6, 2.4, 2.6])
    assert ok.tolist() == [True, False, True, False]
    _, ok = buf.lookup("base_link", "laser", [-100.0, 100.0])    # static: always
    assert ok.all()


def test_yaw_interpolates_across_pi():
    buf = TransformBuffer2D()
    buf.add("map", "odom", 0.0, 0.0, 0.0, np.pi - 0.1)
    buf.add("map", "odom", 1.0, 0.0, 0.0, -np.pi + 0.1)
    tr, _ = buf.lookup("map", "odom", [0.5])
    assert np.cos(tr[0, 2]) == pytest.approx(-1.0)


def test_not_connected_and_same_frame():
    buf = TransformBuffer2D()
    buf.add("map", "odom", 0.0, 1.0, 0.0, 0.0)
    tr, ok = buf.lookup("map", "world", [0.0, 1.0])
    assert tr is None and not ok.any()
    tr, ok = buf.lookup("odom", "odom", [0.0])
    assert ok.all() and np.allclose(tr, 0)
    assert buf.edges() == [("map", "odom")] and buf.frames == {"map", "odom"}


def test_non_finite_and_duplicate_stamps():
    buf = TransformBuffer2D()
    buf.add("/map", "/odom", 0.0, 0.0, 0.0, 0.0)
    buf.add("map", "odom", 1.0, np.nan, 0.0, 0.0)          # dropped
    buf.add("map", "odom", 2.0, 2.0, 0.0, 0.0)
    buf.add("map", "odom", 2.0, 4.0, 0.0, 0.0)             # same stamp: the last one wins
    tr, ok = buf.lookup("map", "odom", [1.0, 2.0])
    np.testing.assert_allclose(tr[:, 0], [2.0, 4.0])
