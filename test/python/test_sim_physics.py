"""The physics step both the closed loop and the ROS simulator node advance (sim/physics.py):
contact at the right step, scans due at the lidar period, the pose history's window, and the
node's collision figures being step_clearances'."""
import math
import pathlib

import numpy as np
import pytest
import yaml

from orchard_plugins.ros.sim_node import SimCore
from orchard_plugins.sim import (Lidar, LidarSpec, OrchardSpec, OrchardWorld, Physics, PoseHistory, Robot,
                                 RobotSpec, world_clearances)

ROOT = pathlib.Path(__file__).resolve().parents[2]
WORLD = yaml.safe_load((ROOT / "config" / "sim_orchard_40x20.yaml").read_text())
QUIET = RobotSpec(slip_sigma=0.0, loc_sigma_xy=0.0, loc_sigma_yaw=0.0)


def _physics(start, dt=0.02, t0=0.0, rate_hz=8.0, cast_scans=True):
    world = OrchardWorld(OrchardSpec(rows=2, trees_per_row=4))
    robot = Robot(QUIET, start, np.random.default_rng(1))
    lidar = Lidar(LidarSpec(rate_hz=rate_hz), np.random.default_rng(2))
    return Physics(world, robot, [], lidar, dt, t0=t0, cast_scans=cast_scans)


def test_a_robot_driven_into_a_trunk_reports_contact_at_the_step_its_nose_reaches_it():
    world = OrchardWorld(OrchardSpec(rows=2, trees_per_row=4))
    tx, ty, tr = world.trunks[1]                       # on row 0, the second tree
    start = (tx - 1.0, ty, 0.0)                        # on the row line, between two trunks
    ph = _physics(start)
    twin = Robot(QUIET, start, np.random.default_rng(1))   # the same robot, stepped alone
    ph.robot.command(0.0, 0.3, 0.0)
    twin.command(0.0, 0.3, 0.0)
    hl = QUIET.half_length
    expected = None
    for k in range(100):                               # 10 s of control cycles, 5 steps each
        for j in range(5):
            twin.step(0.1 * k + 0.02 * j, 0.02)
            if expected is None and (tx - tr) - (twin.pose[0] + hl) <= 0.0:
                expected = (k, j)
        s = ph.step(0.1 * k, 5)
        assert np.array_equal(s.poses[-1], twin.pose)
        # straight along the row line: the trunk clearance is nose to trunk
        ahead = (tx - tr) - (s.poses[:, 0] + hl)
        np.testing.assert_allclose(s.trunk_clearance, ahead, atol=1e-9)
        np.testing.assert_allclose(s.times, 0.1 * k + 0.02 * np.arange(1, 6))
        if s.first_contact() is not None:
            break
    assert expected is not None and (k, s.first_contact()) == expected
    assert s.trunk_clearance[s.first_contact()] <= 0.0
    assert k > 20                                      # it drove there: no contact at the start


def test_scans_fall_due_at_the_lidar_period():
    t0, dt, period = 0.5, 0.02, 0.125
    ph = _physics((1.0, 2.0, 0.0), dt=dt, t0=t0)
    got = []
    for k in range(100):
        for sc in ph.step(t0 + k * dt).scans:
            got.append((k, sc.stamp))
    stamps = [s for _, s in got]
    np.testing.assert_allclose(stamps, t0 + period * np.arange(len(got)), atol=1e-12)
    assert len(got) == int((100 * dt) / period)        # 16 revolutions in 2 s
    for k, stamp in got:                               # handed over by the step that completes it
        assert t0 + (k + 1) * dt >= stamp + period - 1e-9 > t0 + k * dt
    # batched steps hand over the same revolutions; cast_scans off keeps only the schedule
    batched = _physics((1.0, 2.0, 0.0), dt=dt, t0=t0)
    silent = _physics((1.0, 2.0, 0.0), dt=dt, t0=t0, cast_scans=False)
    b = [sc.stamp for k in range(20) for sc in batched.step(t0 + 5 * k * dt, 5).scans]
    assert b == stamps
    assert all(not silent.step(t0 + k * dt).scans for k in range(100))
    assert silent.next_scan == pytest.approx(t0 + period * len(got))


def test_a_bounded_pose_history_interpolates_as_the_full_one():
    full, window = PoseHistory(4), PoseHistory(4, window=10)
    for i in range(100):
        pose = np.array([0.1 * i, 0.0, math.atan2(math.sin(0.2 * i), math.cos(0.2 * i))])  # wraps
        full.add(0.02 * i, pose)
        window.add(0.02 * i, pose)
    assert 10 <= window.n <= 20 and window.t.size == 20
    times = 0.02 * 90 + np.linspace(0.0, 0.18, 37)
    assert np.array_equal(window.at(times), full.at(times))
    assert np.all(np.diff(full.at(times)[:, 2]) > 0)   # yaw unwrapped across +-pi


def test_sim_core_collisions_and_min_clearances_are_step_clearances():
    # 14 s along the row line y = 3 from x = 3, through the trunks at x = 4, 6, 8 and into the
    # one at 10 (each a contact of its own), a box beside the way as the nearest object.
    world = {**WORLD["world"], "extra_objects": [
        {"name": "box", "x": 6.0, "y": 3.9, "length": 0.4, "width": 0.4, "known": False}]}
    sim = SimCore({**WORLD, "world": world, "noise": False, "start": [3.0, 3.0, 0.0]})
    sim.command(0.5, 0.0)
    poses, times = [], []
    for _ in range(700):
        sim.step()
        poses.append(sim.robot.pose.copy())
        times.append(sim.t)
    hl, hw = sim.robot_spec.half_length, sim.robot_spec.half_width
    ct, co = np.empty(len(poses)), np.empty(len(poses))
    for i, (p, t) in enumerate(zip(poses, times)):    # one step at a time, as the node checks
        c = world_clearances(sim.world, sim.obstacles, p, [t], hl, hw)
        ct[i], co[i] = c[0][0], c[1][0]
    contact = (ct <= 0.0) | (co <= 0.0)
    onsets = int(np.sum(contact[1:] & ~contact[:-1]) + contact[0])
    assert 9.6 < poses[-1][0] < 9.8 and onsets == 4
    assert sim.collisions == onsets
    assert sim.min_trunk_clearance == ct.min() and sim.min_object_clearance == co.min()
    assert sim.min_clearance == min(ct.min(), co.min())
    assert sim.min_object_clearance == pytest.approx(3.9 - 0.2 - (3.0 + hw), abs=1e-9)


def test_sim_core_obstacles_yield_to_the_robot_as_in_an_episode():
    # A walker coming down alley 0 (y = 2) toward the standing robot, waiting 1 m from it.
    walker = {"kind": "walker", "alley": 0, "x": 5.0, "lateral": 0.0, "speed": 0.5, "radius": 0.2,
              "start_time": 0.0, "meet_time": None, "stop_distance": 1.0}
    sim = SimCore({**WORLD, "noise": False, "obstacles": [walker]})
    for _ in range(500):
        sim.step()
    o = sim.obstacles[0]
    assert o.paused > 0.0 and o.yielding and sim.collisions == 0
    assert 0.9 < sim.min_object_clearance < 1.0
