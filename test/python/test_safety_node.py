"""The safety layer's ROS node: its logic without ROS (stale commands, odometry) and the node
as a real process against a real roscore (conftest), between a fake move_base and the base."""
import math
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from orchard_plugins.ros.safety_node import SafetyNodeLogic
from orchard_plugins.safety_layer import SafetyLayer

ROOT = pathlib.Path(__file__).resolve().parents[2]
BEAMS, INC = 360, 2 * math.pi / 360


def ring(ahead=None):
    r = np.full(BEAMS, np.inf)
    if ahead is not None:
        r[180] = ahead
    return r


# --------------------------------------------------------------------------- without ROS
def test_logic_stale_command_and_no_command_give_zero():
    logic = SafetyNodeLogic(SafetyLayer(), cmd_timeout=0.5)
    assert logic.tick(0.0)[:3] == (0.0, 0.0, "stop") and logic.last[3] == "no command"
    assert logic.on_scan(ring(), -math.pi, INC, 0.15, 12.0, (0.0, 0.0, 0.0), 0.1) == ""
    assert logic.on_cmd(0.4, 0.1, 0.1) == (0.4, 0.1, "clear", "")
    assert logic.tick(0.55)[:3] == (0.4, 0.1, "clear")
    v, w, state, reason = logic.tick(0.65)
    assert (v, w, state) == (0.0, 0.0, "stop") and reason.startswith("command stale: 0.550 s old")
    logic.on_scan(ring(), -math.pi, INC, 0.15, 12.0, (0.0, 0.0, 0.0), 1.0)
    assert logic.on_cmd(0.4, 0.0, 1.0)[2] == "clear"
    assert logic.tick(1.6)[3].startswith("command stale")     # both stale: the command is named
    assert logic.on_scan(ring(), -math.pi, INC, 0.15, 12.0, None, 2.0) == "no laser pose in the base frame"
    assert logic.on_cmd(0.4, 0.0, 2.0) == (0.0, 0.0, "stop", "no laser pose in the base frame")
    with pytest.raises(ValueError, match="~cmd_timeout must be a number > 0"):
        SafetyNodeLogic(SafetyLayer(), cmd_timeout=0.0)


def test_logic_takes_the_twist_from_odometry_else_from_what_it_sent():
    # 0.55 m before the stop line: from standing, 0.5 m/s for the horizon and the stop fit
    # (0.30 m); at 0.5 m/s already they do not (0.625 m)
    logic = SafetyNodeLogic(SafetyLayer(slow_margin=0.05))
    logic.on_scan(ring(0.9), -math.pi, INC, 0.15, 12.0, (0.0, 0.0, 0.0), 0.0)
    standing = logic.on_cmd(0.5, 0.0, 0.0)[0]
    logic.on_odom(0.5, 0.0, 0.0)
    moving = logic.on_cmd(0.5, 0.0, 0.0)[0]
    assert 0.0 < moving < standing == 0.5
    logic2 = SafetyNodeLogic(SafetyLayer(slow_margin=0.05))
    logic2.on_scan(ring(0.9), -math.pi, INC, 0.15, 12.0, (0.0, 0.0, 0.0), 0.0)
    assert logic2.on_cmd(0.5, 0.0, 0.0)[0] == 0.5
    logic2.on_odom(0.0, 0.0, -10.0)                      # stale odometry: not used
    assert logic2.on_cmd(0.5, 0.0, 0.0)[0] == moving     # the 0.5 m/s it sent stands in


# --------------------------------------------------------------------------- the ROS node


class Latest:
    def __init__(self):
        self.msg, self.count, self.lock = None, 0, threading.Lock()

    def __call__(self, msg):
        with self.lock:
            self.msg, self.count = msg, self.count + 1


def wait_for(cond, timeout=10.0, period=0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(period)
    return cond()


def start_node(name, params):
    args = [sys.executable, str(ROOT / "nodes" / "orchard_safety_node"), "__name:=" + name]
    args += ["_%s:=%s" % kv for kv in params.items()]
    return subprocess.Popen(args, env=dict(os.environ), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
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


class Feeder(threading.Thread):
    """Publishes a scan and a command at 10 Hz, each switchable off or changeable on the fly."""

    def __init__(self, rospy, scan_pub, cmd_pub):
        super().__init__(daemon=True)
        self.rospy, self.scan_pub, self.cmd_pub = rospy, scan_pub, cmd_pub
        self.ranges, self.cmd, self.stop = ring(), (0.4, 0.0), threading.Event()

    def run(self):
        from geometry_msgs.msg import Twist
        from sensor_msgs.msg import LaserScan
        while not self.stop.is_set():
            if self.ranges is not None:
                m = LaserScan()
                m.header.stamp = self.rospy.Time.now()
                m.header.frame_id = "laser"
                m.angle_min, m.angle_increment = -math.pi, INC
                m.angle_max = m.angle_min + INC * (BEAMS - 1)
                m.range_min, m.range_max = 0.15, 12.0
                m.ranges = [float(r) for r in self.ranges]
                self.scan_pub.publish(m)
            if self.cmd is not None:
                t = Twist()
                t.linear.x, t.angular.z = self.cmd
                self.cmd_pub.publish(t)
            time.sleep(0.1)


@pytest.mark.ros
def test_node_between_move_base_and_the_base(rospy_node):
    from geometry_msgs.msg import Twist
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import String

    rospy = rospy_node
    out, state = Latest(), Latest()
    subs = [rospy.Subscriber("/cmd_vel", Twist, out), rospy.Subscriber("/safety_test/state", String, state)]
    feeder = Feeder(rospy, rospy.Publisher("/scan", LaserScan, queue_size=2),
                    rospy.Publisher("/cmd_vel_in", Twist, queue_size=2))
    proc = start_node("safety_test", {"laser_pose": "[0.0, 0.0, 0.0]", "stop_margin": 0.05,
                                      "footprint": "[[0.3,0.25],[0.3,-0.25],[-0.3,-0.25],[-0.3,0.25]]"})
    try:
        # before anything comes in: zero
        assert wait_for(lambda: state.count >= 1, timeout=20.0), stop_node(proc)
        assert out.msg.linear.x == 0.0 and state.msg.data.startswith("stop")
        feeder.start()
        # an empty field: the planner's command passes unchanged
        assert wait_for(lambda: state.msg.data == "clear" and out.msg.linear.x == pytest.approx(0.4))
        # a return 0.30 m before the bumper: cut
        feeder.ranges = ring(0.6)
        assert wait_for(lambda: state.msg.data.split(":")[0] in ("slow", "stop") and out.msg.linear.x < 0.35)
        # backing away from it is let through
        feeder.cmd = (-0.2, 0.0)
        assert wait_for(lambda: state.msg.data == "clear" and out.msg.linear.x == pytest.approx(-0.2))
        # the scans stop: zero within the scan timeout (0.5 s) and a tick
        feeder.cmd = (0.4, 0.0)
        feeder.ranges = ring()
        assert wait_for(lambda: state.msg.data == "clear")
        feeder.ranges = None
        t0 = time.monotonic()
        assert wait_for(lambda: state.msg.data.startswith("stop: scan stale"), timeout=3.0)
        assert time.monotonic() - t0 < 1.5 and out.msg.linear.x == 0.0
        # a NaN scan: zero with the reason
        feeder.ranges = np.full(BEAMS, np.nan)
        assert wait_for(lambda: state.msg.data == "stop: scan invalid: 360 of 360 beams NaN")
        assert out.msg.linear.x == 0.0
        # the planner goes quiet: zero, and it keeps coming (the wheels never keep turning)
        feeder.ranges = ring()
        assert wait_for(lambda: state.msg.data == "clear")
        feeder.cmd = None
        assert wait_for(lambda: state.msg.data.startswith("stop: command stale"), timeout=3.0)
        n = out.count
        assert wait_for(lambda: out.count >= n + 5, timeout=3.0) and out.msg.linear.x == 0.0
        assert proc.poll() is None
    finally:
        feeder.stop.set()
        for s in subs:
            s.unregister()
        log = stop_node(proc)
    assert "Traceback" not in log, log


@pytest.mark.ros
def test_node_refuses_a_bad_parameter_in_one_line(rospy_node):
    proc = start_node("safety_bad", {"stop_margin": -1.0})
    log = stop_node(proc) if proc.wait(timeout=20) is None else proc.communicate()[0].decode()
    assert proc.returncode == 1
    assert "bad parameter" in log and "stop_margin must be >= 0" in log and "Traceback" not in log


@pytest.mark.ros
def test_the_launch_files_put_the_node_between_move_base_and_the_base(monkeypatch, tmp_path):
    paths = [str(ROOT)] + [p for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    monkeypatch.setenv("ROS_PACKAGE_PATH", os.pathsep.join(paths + ["/usr/share"]))
    monkeypatch.setenv("ROS_HOME", str(tmp_path))
    import rospkg
    import roslaunch.config
    rospkg.RosPack().list()
    for name, args in (("robot.launch", []), ("move_base_sim.launch", []), ("move_base.launch", ["safety_layer:=false"]),
                       ("sim.launch", ["safety_layer:=true"]), ("sim.launch", ["safety_layer:=false"])):
        cfg = roslaunch.config.load_config_default([(str(ROOT / "launch" / name), args)], None)
        nodes = {n.name: n for n in cfg.nodes}
        on = "safety_layer:=false" not in args and (name != "sim.launch" or "safety_layer:=true" in args)
        assert ("orchard_safety" in nodes) == on, name
        remaps = dict(nodes["move_base"].remap_args) if "move_base" in nodes else {}
        assert (remaps.get("cmd_vel") == "cmd_vel_in") == on, name
        if on:
            src = cfg.params["/orchard_safety/footprint_param"].value
            assert src == "/move_base/local_costmap/footprint" and src in cfg.params


@pytest.mark.ros
def test_node_takes_the_costmaps_footprint_and_the_laser_pose_from_tf(rospy_node):
    import tf2_ros
    from geometry_msgs.msg import TransformStamped, Twist
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import String

    rospy = rospy_node
    # a tool 0.3 m beyond the bumper, as a costmap's footprint parameter
    rospy.set_param("/tf_test_costmap/footprint", [[0.6, 0.25], [0.6, -0.25], [-0.3, -0.25], [-0.3, 0.25]])
    # the laser looks backwards: its beam 180 (angle 0) points along -x of base_link
    tf = TransformStamped()
    tf.header.stamp = rospy.Time.now()
    tf.header.frame_id, tf.child_frame_id = "base_link", "laser"
    tf.transform.rotation.z, tf.transform.rotation.w = 1.0, 0.0
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    broadcaster.sendTransform(tf)
    out, state = Latest(), Latest()
    subs = [rospy.Subscriber("/cmd_vel", Twist, out), rospy.Subscriber("/safety_tf/state", String, state)]
    feeder = Feeder(rospy, rospy.Publisher("/scan", LaserScan, queue_size=2),
                    rospy.Publisher("/cmd_vel_in", Twist, queue_size=2))
    proc = start_node("safety_tf", {"footprint_param": "/tf_test_costmap/footprint"})
    try:
        feeder.ranges = ring(0.65)    # 0.65 m behind base_link: 0.35 m behind the rear
        feeder.cmd = (0.3, 0.0)
        feeder.start()
        assert wait_for(lambda: state.msg is not None and state.msg.data == "clear", timeout=20.0), stop_node(proc)
        assert out.msg.linear.x == pytest.approx(0.3)
        feeder.cmd = (-0.3, 0.0)      # toward it: cut
        assert wait_for(lambda: state.msg.data.split(":")[0] in ("slow", "stop") and out.msg.linear.x > -0.3)
    finally:
        feeder.stop.set()
        for s in subs:
            s.unregister()
        log = stop_node(proc)
    assert "Traceback" not in log, log
    # the same node with the laser at base_link looking forward and the tool's footprint
    out, state = Latest(), Latest()
    subs = [rospy.Subscriber("/cmd_vel", Twist, out), rospy.Subscriber("/safety_fp/state", String, state)]
    feeder = Feeder(rospy, rospy.Publisher("/scan", LaserScan, queue_size=2),
                    rospy.Publisher("/cmd_vel_in", Twist, queue_size=2))
    proc = start_node("safety_fp", {"footprint_param": "/tf_test_costmap/footprint", "laser_pose": "[0.0, 0.0, 0.0]"})
    try:
        feeder.ranges = ring(0.65)    # 0.05 m before the tool
        feeder.cmd = (0.3, 0.0)
        feeder.start()
        assert wait_for(lambda: state.msg is not None and state.msg.data.startswith("stop: stop zone"),
                        timeout=20.0), stop_node(proc)
        assert out.msg.linear.x == 0.0
        feeder.cmd = (-0.2, 0.0)      # backing away from it
        assert wait_for(lambda: state.msg.data == "clear" and out.msg.linear.x == pytest.approx(-0.2))
    finally:
        feeder.stop.set()
        for s in subs:
            s.unregister()
        log = stop_node(proc)
    assert "Traceback" not in log, log


@pytest.mark.ros
@pytest.mark.slow
def test_sim_launch_with_the_layer_reaches_a_goal(roscore, rospy_node, tmp_path):
    """sim.launch safety_layer:=true: the navigation node's commands go through the layer to
    the simulator, and a goal 5 m down the alley is reached without a stop."""
    from std_msgs.msg import String
    from test_ros_nav_sim import Launch, Robot, ahead

    states = []
    sub = rospy_node.Subscriber("/orchard_safety/state", String, lambda m: states.append(m.data))
    launch = Launch(tmp_path, "sensor_timeout:=1.0", "safety_layer:=true")
    try:
        robot = Robot(rospy_node, launch)
        try:
            gx = ahead(robot, 5.0)
            robot.goal(gx, 2.0)
            state, text, GoalStatus = robot.wait(60.0)
            assert state == GoalStatus.SUCCEEDED, "state %d: %s\n%s" % (state, text, launch.tail())
            assert robot.collisions == 0
            assert "clear" in states
            assert not any(s.startswith("stop: stop zone") for s in states), set(states)
        finally:
            robot.close()
    finally:
        sub.unregister()
        launch.stop()
