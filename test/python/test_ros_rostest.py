"""`rostest` runs test/ros/sim_nav.test (its test node is test/ros/rostest_nav_goal.py) and
test/ros/sim_parked.test (test/ros/rostest_parked.py, two worlds) on the
session's roscore; the package resolves from ROS_PACKAGE_PATH without a catkin build."""
import os
import pathlib
import subprocess

import pytest

from test_ros_nav_sim import launch_env

ROOT = pathlib.Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_rostest_sim_nav(roscore, tmp_path):
    env = launch_env()
    env["ROS_HOME"] = str(tmp_path)
    out = subprocess.run(["rostest", "--reuse-master", "--text", "orchard_plugins", "sim_nav.test"],
                         env=env, capture_output=True, text=True, timeout=240,
                         stdin=subprocess.DEVNULL)
    log = out.stdout[-3000:] + out.stderr[-2000:]
    assert out.returncode == 0, log
    assert "RESULT: SUCCESS" in out.stdout, log
    assert "SUMMARY" in out.stdout and "* TESTS: 2" in out.stdout, log


@pytest.mark.parametrize("world,expect", [("parked_blocking", "reroute"), ("parked_passable", "pass")])
def test_rostest_parked_object(roscore, tmp_path, world, expect):
    """test/ros/sim_parked.test: a parked object the map does not have, across the alley of the
    first plan, is re-routed around through another alley; one that leaves room is passed
    without leaving the alley. Both reach the goal without a collision."""
    env = launch_env()
    env["ROS_HOME"] = str(tmp_path)
    out = subprocess.run(["rostest", "--reuse-master", "--text", "orchard_plugins", "sim_parked.test",
                          f"world:={world}", f"expect:={expect}"],
                         env=env, capture_output=True, text=True, timeout=300,
                         stdin=subprocess.DEVNULL)
    log = out.stdout[-4000:] + out.stderr[-2000:]
    assert out.returncode == 0, log
    assert "RESULT: SUCCESS" in out.stdout, log
    assert "* TESTS: 1" in out.stdout, log
