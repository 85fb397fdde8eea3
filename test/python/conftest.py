"""Shared fixtures: a real roscore on 127.0.0.1, started and stopped by the tests themselves."""
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ros_environment(master_uri, ros_home):
    """Environment for ROS processes: loopback only, this checkout on ROS_PACKAGE_PATH (so
    `pkg="orchard_plugins"` resolves without a catkin build) and this interpreter's bin first on
    PATH (so the nodes' `#!/usr/bin/env python3` runs the venv's Python)."""
    env = dict(os.environ)
    env["ROS_MASTER_URI"] = master_uri
    env["ROS_IP"] = "127.0.0.1"
    env.pop("ROS_HOSTNAME", None)
    env["ROS_HOME"] = str(ros_home)
    env["ROS_LOG_DIR"] = str(pathlib.Path(ros_home) / "log")
    paths = [str(ROOT)] + [p for p in env.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    env["ROS_PACKAGE_PATH"] = os.pathsep.join(dict.fromkeys(paths))
    env["PATH"] = os.pathsep.join([str(pathlib.Path(sys.executable).parent), env.get("PATH", "")])
    return env


@pytest.fixture(scope="session")
def roscore():
    """Starts `roscore -p <free port>`, points this process's environment at it, yields the
    master URI, and stops the master (and its rosout) afterwards."""
    if shutil.which("roscore") is None:
        pytest.fail("roscore is not installed: run scripts/bootstrap.sh (Debian's ros-core-dev)")
    import rosgraph  # Debian's python3-rosgraph, seen through the venv's system site-packages

    port = _free_port()
    uri = "http://127.0.0.1:%d" % port
    ros_home = pathlib.Path(tempfile.mkdtemp(prefix="orchard_ros_"))
    env = ros_environment(uri, ros_home)
    log = open(ros_home / "roscore.log", "wb")
    proc = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=log,
                            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                            start_new_session=True)
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        deadline = time.monotonic() + 30.0
        master = rosgraph.Master("/orchard_test_probe", master_uri=uri)
        while not master.is_online():
            if proc.poll() is not None or time.monotonic() > deadline:
                log.flush()
                pytest.fail("roscore did not come up on %s:\n%s"
                            % (uri, (ros_home / "roscore.log").read_text()[-2000:]))
            time.sleep(0.1)
        yield uri
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        log.close()
        shutil.rmtree(ros_home, ignore_errors=True)


@pytest.fixture(autouse=True)
def _wall_clock_after_a_ros_test(request):
    """The session's master keeps the parameters a test's launch file set: a `/use_sim_time`
    left behind puts every later test's nodes on a /clock nobody publishes (their time stays 0,
    their timers never fire). Each test that used the master leaves it on wall time."""
    yield
    if "roscore" not in request.fixturenames:
        return
    import rosgraph

    uri = request.getfixturevalue("roscore")
    master = rosgraph.Master("/orchard_test_cleanup", master_uri=uri)
    try:
        if master.hasParam("/use_sim_time"):
            master.deleteParam("/use_sim_time")
    except Exception:   # a master a test stopped on purpose: nothing to clean
        pass


@pytest.fixture(scope="session")
def rospy_node(roscore):
    """This test process as one rospy node (rospy allows a single init_node per process)."""
    import rospy

    rospy.init_node("orchard_test_client", anonymous=True, disable_signals=True)
    yield rospy
    rospy.signal_shutdown("tests done")
