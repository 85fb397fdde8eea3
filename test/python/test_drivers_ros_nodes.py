"""The two driver nodes as real ROS processes against the pty emulators (roscore from conftest)."""
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import pytest

from orchard_plugins.drivers.emulators import ChassisEmulator, LidarEmulator

ROOT = pathlib.Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.ros


def wait_for(cond, timeout=10.0, period=0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(period)
    return cond()


def start_node(exe, name, params):
    # The node imports orchard_plugins the way this test process does (the installed package,
    # or PYTHONPATH in a development tree); prepending the source tree would hide the installed
    # _core module behind a source folder that has none.
    env = dict(os.environ)
    args = [sys.executable, str(ROOT / "nodes" / exe), "__name:=" + name]
    args += ["_%s:=%s" % kv for kv in params.items()]
    return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)


def stop_node(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
    try:
        out, _ = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
    return out.decode(errors="replace")


class Latest:
    def __init__(self):
        self.msg, self.count, self.lock = None, 0, threading.Lock()

    def __call__(self, msg):
        with self.lock:
            self.msg, self.count = msg, self.count + 1


def test_rplidar_node_publishes_scans_and_survives_replug(rospy_node):
    from sensor_msgs.msg import LaserScan

    rospy = rospy_node
    emu = LidarEmulator(sample_rate=4000.0, scan_hz=8.0).start()
    scans = Latest()
    sub = rospy.Subscriber("/scan", LaserScan, scans)
    proc = start_node("rplidar_a1_node", "rplidar_test", {"serial_port": emu.path, "frame_id": "laser"})
    try:
        assert wait_for(lambda: scans.count >= 3, timeout=20.0)
        m = scans.msg
        assert m.header.frame_id == "laser"
        assert len(m.ranges) == 360 and m.range_min == pytest.approx(0.15) and m.range_max == pytest.approx(12.0)
        assert m.angle_max == pytest.approx(3.14159265, abs=1e-6)
        assert m.angle_increment == pytest.approx(0.0174533, rel=1e-4)
        assert 0.08 < m.scan_time < 0.2
        assert m.time_increment == pytest.approx(m.scan_time / 359, rel=1e-6)
        finite = [r for r in m.ranges if r != float("inf")]
        assert len(finite) > 300 and max(finite) < 4.5  # farthest room corner: 4.19 m
        emu.vanish()
        time.sleep(1.0)
        emu.reappear()
        n = scans.count
        assert wait_for(lambda: scans.count >= n + 3, timeout=20.0)
    finally:
        sub.unregister()
        out = stop_node(proc)
        emu.close()
    assert "Traceback" not in out, out


def test_stm32_base_node_cmd_vel_odom_tf_estop(rospy_node):
    import tf2_ros
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import BatteryState
    from std_msgs.msg import Bool

    rospy = rospy_node
    emu = ChassisEmulator().start()
    odom, battery = Latest(), Latest()
    subs = [rospy.Subscriber("/odom", Odometry, odom), rospy.Subscriber("/battery", BatteryState, battery)]
    cmd_pub = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
    estop_pub = rospy.Publisher("/e_stop", Bool, queue_size=1, latch=True)
    tf_buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(tf_buffer)
    proc = start_node("stm32_base_node", "base_test", {"port": emu.path, "cmd_timeout": 0.5, "rate": 20})
    try:
        assert wait_for(lambda: odom.count >= 5 and battery.count >= 1, timeout=20.0)
        assert battery.msg.voltage == pytest.approx(24.1)
        assert wait_for(lambda: cmd_pub.get_num_connections() > 0)
        twist = Twist()
        twist.linear.x, twist.angular.z = 0.3, 0.5
        end = time.monotonic() + 1.5
        while time.monotonic() < end:
            cmd_pub.publish(twist)
            time.sleep(0.05)
        assert emu.last_command == (195, 405)  # inverse eq. 1 with B = 0.42 m
        m = odom.msg
        assert m.header.frame_id == "odom" and m.child_frame_id == "base_link"
        assert m.twist.twist.linear.x == pytest.approx(0.3, abs=0.02)
        assert m.pose.covariance[0] == pytest.approx(0.001) and m.pose.covariance[35] == pytest.approx(0.03)
        ex, ey, _ = emu.pose
        assert m.pose.pose.position.x == pytest.approx(ex, abs=0.05)
        tr = tf_buffer.lookup_transform("odom", "base_link", rospy.Time(0), rospy.Duration(2.0))
        assert tr.transform.translation.x == pytest.approx(m.pose.pose.position.x, abs=0.05)
        # cmd_vel stops: the watchdog commands zero within cmd_timeout + one cycle.
        assert wait_for(lambda: emu.last_command == (0, 0), timeout=1.0)
        # e-stop: fresh commands are ignored while engaged.
        estop_pub.publish(Bool(data=True))
        assert wait_for(lambda: emu.host_estop, timeout=5.0)
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            cmd_pub.publish(twist)
            time.sleep(0.05)
        assert emu.last_command == (0, 0)
    finally:
        for s in subs:
            s.unregister()
        cmd_pub.unregister()
        estop_pub.unregister()
        listener.unregister() if hasattr(listener, "unregister") else None
        out = stop_node(proc)
        emu.close()
    assert "Traceback" not in out, out


def test_stm32_base_node_diagnostics_report_a_lost_link(rospy_node):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    rospy = rospy_node
    emu = ChassisEmulator().start()
    diags = Latest()
    sub = rospy.Subscriber("/diagnostics", DiagnosticArray, diags)
    proc = start_node("stm32_base_node", "base_diag_test", {"port": emu.path, "link_timeout": 0.3})
    try:
        assert wait_for(lambda: diags.msg is not None and diags.msg.status[0].level == DiagnosticStatus.OK,
                        timeout=20.0)
        emu.set_silent(True)
        assert wait_for(lambda: diags.msg.status[0].level == DiagnosticStatus.ERROR, timeout=5.0)
        values = {kv.key: kv.value for kv in diags.msg.status[0].values}
        assert values["link_ok"] == "False" and values["zero_reason"] == "link down"
    finally:
        sub.unregister()
        out = stop_node(proc)
        emu.close()
    assert "Traceback" not in out, out
