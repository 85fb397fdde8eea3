"""Differential-drive robot: eq. 2 kinematics, latency, speed / acceleration limits, braking,
slip and odometry drift, localisation noise statistics."""
import math

import numpy as np
import pytest

from orchard_plugins.sim import Robot, RobotSpec


def _ideal(**kw):
    base = dict(latency=0.0, slip_sigma=0.0, loc_sigma_xy=0.0, loc_sigma_yaw=0.0, acc_v=100.0,
                acc_w=100.0, brake_decel=100.0)
    base.update(kw)
    return RobotSpec(**base)


def _drive(robot, v, w, seconds, dt=0.02, t0=0.0):
    robot.command(t0, v, w)
    n = int(round(seconds / dt))
    for i in range(n):
        robot.step(t0 + i * dt, dt)
    return t0 + n * dt


def test_arc_matches_eq2_closed_form():
    r = Robot(_ideal(), (1.0, 2.0, 0.3))
    v, w, T = 0.3, 0.5, 4.0
    _drive(r, v, w, T)
    # eq. 2 on a constant arc: x = x0 + v/w (sin(th0 + w T) - sin th0), y = y0 - v/w (cos(...) - cos th0)
    th = 0.3 + w * T
    assert r.pose[0] == pytest.approx(1.0 + v / w * (math.sin(th) - math.sin(0.3)), abs=1e-9)
    assert r.pose[1] == pytest.approx(2.0 - v / w * (math.cos(th) - math.cos(0.3)), abs=1e-9)
    assert r.pose[2] == pytest.approx(math.atan2(math.sin(th), math.cos(th)), abs=1e-9)
    # without slip, odometry (from the start pose) equals the true displacement
    assert np.hypot(*r.odom[:2]) == pytest.approx(np.hypot(r.pose[0] - 1.0, r.pose[1] - 2.0), abs=1e-9)


def test_straight_line_and_speed_limits():
    r = Robot(_ideal(), (0.0, 0.0, 0.0))
    _drive(r, 2.0, 0.0, 2.0)          # clipped to v_max 0.5
    assert r.pose[0] == pytest.approx(1.0, abs=1e-9) and r.pose[1] == pytest.approx(0.0)
    r = Robot(_ideal(), (0.0, 0.0, 0.0))
    _drive(r, 0.0, 5.0, 1.0)          # clipped to w_max 1.0, turning in place
    assert r.pose[2] == pytest.approx(1.0, abs=1e-9) and abs(r.pose[0]) < 1e-12


def test_wheel_speed_limit_keeps_curvature():
    r = Robot(_ideal(max_wheel_speed=0.4), (0.0, 0.0, 0.0))
    r.command(0.0, 0.4, 1.0)
    r.step(0.0, 0.02)
    # eq. 1: vr = 0.4 + 0.21 = 0.61 > 0.4 -> scaled by 0.4 / 0.61, curvature w / v unchanged
    assert r.w / r.v == pytest.approx(2.5) or r.enc_w / r.enc_v == pytest.approx(2.5)
    assert r.enc_v + r.enc_w * 0.21 == pytest.approx(0.4)


def test_latency_and_acceleration_limits():
    r = Robot(RobotSpec(slip_sigma=0.0, loc_sigma_xy=0.0, loc_sigma_yaw=0.0), (0.0, 0.0, 0.0))
    r.command(0.0, 0.5, 0.0)
    for i in range(5):                 # 0.1 s latency: nothing moves for 5 steps of 0.02 s
        r.step(i * 0.02, 0.02)
        assert r.v == 0.0
    r.step(0.1, 0.02)
    assert r.v == pytest.approx(0.5 * 0.02)   # 0.5 m/s^2
    for i in range(6, 100):
        r.step(i * 0.02, 0.02)
    assert r.v == pytest.approx(0.5)
    # a stop command brakes at 1.0 m/s^2, a slow-down command at 0.5 m/s^2
    r.command(2.0, 0.0, 0.0, brake=True)
    t = 2.0
    for i in range(5):
        r.step(t, 0.02)
        t += 0.02
    r.step(t, 0.02)
    assert r.v == pytest.approx(0.5 - 1.0 * 0.02)
    r2 = Robot(RobotSpec(slip_sigma=0.0, latency=0.0), (0.0, 0.0, 0.0))
    r2.v = 0.5
    r2.command(0.0, 0.2, 0.0)
    r2.step(0.0, 0.02)
    assert r2.v == pytest.approx(0.5 - 0.5 * 0.02)


def test_nan_command_is_a_stop():
    r = Robot(_ideal(), (0.0, 0.0, 0.0))
    r.v = 0.3
    r.command(0.0, float("nan"), 0.0)
    r.step(0.0, 0.02)
    assert r.v == 0.0 and np.isfinite(r.pose).all()


def test_slip_makes_odometry_drift():
    r = Robot(RobotSpec(latency=0.0, loc_sigma_xy=0.0, loc_sigma_yaw=0.0), (0.0, 0.0, 0.0),
              np.random.default_rng(4))
    _drive(r, 0.3, 0.0, 30.0)
    drift = math.hypot(r.pose[0] - r.odom[0], r.pose[1] - r.odom[1])
    assert 1e-3 < drift < 1.0


def test_localisation_noise_statistics():
    r = Robot(RobotSpec(loc_tau=0.0), (0.0, 0.0, 0.0), np.random.default_rng(1))
    e = np.array([r.localize(0.1) - r.pose for _ in range(4000)])
    assert e[:, 0].std() == pytest.approx(0.02, rel=0.06)
    assert e[:, 2].std() == pytest.approx(math.radians(1.0), rel=0.06)
    r = Robot(RobotSpec(loc_tau=1.0), (0.0, 0.0, 0.0), np.random.default_rng(1))
    e = np.array([r.localize(0.1) - r.pose for _ in range(20000)])
    assert e[:, 1].std() == pytest.approx(0.02, rel=0.1)
    lag1 = np.corrcoef(e[:-1, 0], e[1:, 0])[0, 1]
    assert lag1 == pytest.approx(math.exp(-0.1), abs=0.02)


def test_bad_spec():
    with pytest.raises(ValueError, match="track_width"):
        Robot(RobotSpec(track_width=0.0), (0, 0, 0))
    with pytest.raises(ValueError, match="v_min"):
        RobotSpec(v_min=0.1).validate()
