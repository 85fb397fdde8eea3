"""The navigation node's laser poses for one LaserScan (nav_node.laser_poses): every beam from
where the laser was (interpolated between TF's poses at the first and the last beam), the one
pose where that is not possible, no pose without TF at the stamp. No roscore needed."""
import math
from types import SimpleNamespace

import numpy as np
import pytest
import rospy  # Debian's ROS 1 (scripts/bootstrap.sh installs it)

from orchard_plugins.ros.nav_node import laser_poses


def scan(stamp, n=5, time_increment=0.01):
    return SimpleNamespace(header=SimpleNamespace(frame_id="laser", stamp=rospy.Time.from_sec(stamp)),
                           ranges=[1.0] * n, time_increment=time_increment)


def turning(start, w=1.0, known_until=math.inf):
    """TF of a laser turning at w rad/s from t = start; no transform after known_until."""
    calls = []

    def lookup(frame, stamp):
        t = stamp.to_sec()
        calls.append(t)
        return None if t > known_until else (0.0, 0.0, w * (t - start))
    return lookup, calls


def test_each_beam_from_its_own_pose():
    lookup, calls = turning(10.0)
    p = laser_poses(scan(10.0, n=5, time_increment=0.025), lookup)
    assert isinstance(p, np.ndarray) and p.shape == (5, 3)
    assert calls == pytest.approx([10.0, 10.1])
    assert p[:, 2] == pytest.approx([0.0, 0.025, 0.05, 0.075, 0.1])


@pytest.mark.parametrize("kw", [dict(time_increment=0.0), dict(time_increment=float("nan")), dict(n=1),
                                dict(time_increment=-0.01)])
def test_one_pose_when_the_beams_times_are_unknown_or_before_zero(kw):
    # time_increment 0 or NaN, a one-beam scan, or a clockwise sweep ending before t = 0
    lookup, calls = turning(0.0)
    p = laser_poses(scan(0.02, **kw), lookup)
    assert p == (0.0, 0.0, pytest.approx(0.02))
    assert len(calls) == 1


def test_one_pose_without_tf_at_the_last_beam_and_none_without_it_at_the_stamp():
    lookup, _ = turning(10.0, known_until=10.05)
    assert laser_poses(scan(10.0, time_increment=0.025), lookup) == (0.0, 0.0, 0.0)
    lookup, _ = turning(10.0, known_until=9.0)
    assert laser_poses(scan(10.0), lookup) is None


def test_a_clockwise_sweep_ends_before_its_stamp():
    lookup, calls = turning(10.0)
    p = laser_poses(scan(10.0, n=3, time_increment=-0.05), lookup)
    assert calls == pytest.approx([10.0, 9.9])
    assert p[:, 2] == pytest.approx([0.0, -0.05, -0.1])
