"""RPLIDAR A1 model: ranges against geometry, per-beam timing while moving, noise and dropouts."""
import numpy as np
import pytest

from orchard_plugins.sim import Lidar, LidarSpec, MovingObstacle


def _ideal(**kw):
    return Lidar(LidarSpec(noise_fraction=0.0, noise_min=0.0, dropout=0.0, **kw), np.random.default_rng(0))


def test_static_ranges_match_geometry():
    lid = _ideal()
    discs = np.array([[3.0, 0.0, 0.5], [0.0, -2.0, 0.25]])
    sc = lid.scan(0.0, lambda t: np.zeros((t.size, 3)), discs)
    ang = sc.angle_min + np.arange(360) * sc.angle_increment
    i0 = int(np.argmin(np.abs(ang - 0.0)))
    i90 = int(np.argmin(np.abs(ang + np.pi / 2)))
    assert sc.ranges[i0] == pytest.approx(2.5, abs=1e-5)
    assert sc.ranges[i90] == pytest.approx(1.75, abs=1e-5)
    # a beam 30 deg off hits nothing
    assert np.isinf(sc.ranges[int(np.argmin(np.abs(ang - np.pi / 6)))])
    assert sc.ranges.dtype == np.float32 and sc.ranges.size == 360
    assert sc.time_increment == pytest.approx(1 / 8 / 360)


def test_range_limits_and_mount():
    lid = _ideal(mount_x=0.2)
    discs = np.array([[0.3, 0.0, 0.05], [-13.0, 0.0, 0.5]])  # 0.05 m from the laser; 13.2 m behind
    sc = lid.scan(0.0, lambda t: np.zeros((t.size, 3)), discs)
    ang = sc.angle_min + np.arange(360) * sc.angle_increment
    assert np.isinf(sc.ranges[int(np.argmin(np.abs(ang)))])          # below range_min
    assert np.isinf(sc.ranges[0])                                     # beyond range_max


def test_each_beam_uses_its_own_pose():
    lid = _ideal()
    # robot drives along +x at 1 m/s toward a box whose face is at x = 5
    box = np.array([[6.0, 0.0, 1.0, 5.0, 0.0]])
    sc = lid.scan(0.0, lambda t: np.column_stack([t * 1.0, np.zeros_like(t), np.zeros_like(t)]),
                  np.zeros((0, 3)), box)
    ang = sc.angle_min + np.arange(360) * sc.angle_increment
    i0 = int(np.argmin(np.abs(ang)))                                  # beam at 0 rad
    t0 = i0 * sc.time_increment
    assert sc.ranges[i0] == pytest.approx(5.0 - t0, abs=1e-5)


def test_moving_obstacle_seen_at_beam_time():
    lid = _ideal()
    ob = MovingObstacle("p", [(0.0, 2.0, -1.0), (10.0, 2.0, 9.0)], radius=0.2, start_time=0.0)
    sc = lid.scan(0.0, lambda t: np.zeros((t.size, 3)), np.zeros((0, 3)), None, [ob])
    ang = sc.angle_min + np.arange(360) * sc.angle_increment
    hits = np.where(np.isfinite(sc.ranges))[0]
    assert hits.size > 0
    for i in hits:  # each hit agrees with the obstacle where it was at that beam's time
        p = ob.position(i * sc.time_increment)
        d = np.hypot(*p)
        assert abs(np.arctan2(p[1], p[0]) - ang[i]) < np.arcsin(min(1.0, 0.2 / d)) + 1e-6


def test_noise_and_dropout_statistics():
    lid = Lidar(LidarSpec(), np.random.default_rng(3))
    ring = np.array([[np.cos(a) * 5, np.sin(a) * 5, 0.3] for a in np.linspace(-np.pi, np.pi, 120, endpoint=False)])
    true = lid.true_ranges(np.zeros((360, 3)), ring)
    errs, drops, n = [], 0, 0
    for k in range(40):
        sc = lid.scan(k * 0.125, lambda t: np.zeros((t.size, 3)), ring)
        ok = np.isfinite(true)
        n += ok.sum()
        drops += (~np.isfinite(sc.ranges[ok])).sum()
        good = ok & np.isfinite(sc.ranges)
        errs.append((sc.ranges[good] - true[good]) / np.maximum(0.01 * true[good], 0.005))
    z = np.concatenate(errs)
    assert abs(z.mean()) < 0.05 and z.std() == pytest.approx(1.0, rel=0.05)
    assert drops / n == pytest.approx(0.02, abs=0.006)


def test_bad_spec():
    with pytest.raises(ValueError, match="dropout"):
        Lidar(LidarSpec(dropout=2.0))
    with pytest.raises(ValueError, match="unknown"):
        LidarSpec.from_dict({"beamz": 3})
