"""End to end with a real roscore: the simulator node and the standalone navigation node
(sim.launch), driven through the move_base action as any move_base client would."""
import math
import os
import pathlib
import subprocess
import sys
import threading
import time

import pytest

import orchard_plugins
from orchard_plugins.ros.compare_stock import stop_launch

ROOT = pathlib.Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.ros, pytest.mark.slow]

RTF = 3.0  # sim seconds per wall second


def launch_env():
    """The test process's environment (the roscore fixture set ROS_MASTER_URI, ROS_PACKAGE_PATH
    and PATH) with this process's orchard_plugins importable by the nodes."""
    env = dict(os.environ)
    pkg_parent = str(pathlib.Path(orchard_plugins.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([pkg_parent] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


class Launch:
    """`roslaunch orchard_plugins sim.launch ...` in its own process group."""

    def __init__(self, tmp, *args, rtf=RTF):
        self.log_path = pathlib.Path(tmp) / "roslaunch.log"
        self.log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(
            ["roslaunch", "--wait", "orchard_plugins", "sim.launch", "noise:=false",
             f"real_time_factor:={rtf}", *args],
            env=launch_env(), stdout=self.log, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True)

    def tail(self):
        self.log.flush()
        return self.log_path.read_text(errors="replace")[-4000:]

    def stop(self):
        # roslaunch starts every node in a session of its own, so a roslaunch killed before it
        # has shut its nodes down leaves them running on the session's roscore, where they
        # would feed the next test (a blocked-alley simulator's tractor seen in another
        # world): stop_launch collects the nodes first and kills them after.
        stop_launch(self.proc)
        self.log.close()


class Robot:
    """Client side: action client, ground truth, last cmd_vel, mute switch."""

    def __init__(self, rospy, launch):
        import actionlib
        from geometry_msgs.msg import Twist
        from move_base_msgs.msg import MoveBaseAction
        from nav_msgs.msg import Odometry, Path
        from std_msgs.msg import String, UInt32

        self.rospy = rospy
        self.launch = launch
        self.lock = threading.Lock()
        self.truth = None
        self.cmds = []        # (wall time, v, w)
        self.plans = 0
        self.plan_poses = []  # true (x, y) of the robot when each plan arrived
        self.plan_max_offsets = []  # [m] each plan's largest |y - start_y|
        self.start_y = float("nan")  # set from the first ground truth
        self.collisions = 0
        self.subs = [
            rospy.Subscriber("/orchard_sim/ground_truth", Odometry, self._on_truth),
            rospy.Subscriber("/cmd_vel", Twist, self._on_cmd),
            rospy.Subscriber("/move_base/ImprovedAStarPlanner/plan", Path, self._on_plan),
            rospy.Subscriber("/orchard_sim/collisions", UInt32, self._on_coll),
        ]
        self.mute_pub = rospy.Publisher("/orchard_sim/mute", String, queue_size=1, latch=True)
        self.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        deadline = time.monotonic() + 60
        while not self.client.wait_for_server(rospy.Duration(1.0)):
            if launch.proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail("move_base action server did not come up:\n" + launch.tail())
        while self.truth is None:  # the simulator is running
            if time.monotonic() > deadline:
                pytest.fail("no ground truth from the simulator:\n" + launch.tail())
            time.sleep(0.1)
        time.sleep(2.0)  # the navigation node's scan and odom subscriptions connect

    def close(self):
        for s in self.subs:
            s.unregister()
        self.mute_pub.unregister()

    def _on_truth(self, m):
        with self.lock:
            self.truth = m
            if self.start_y != self.start_y:   # nan: the first one
                self.start_y = m.pose.pose.position.y

    def _on_cmd(self, m):
        with self.lock:
            self.cmds.append((time.monotonic(), m.linear.x, m.angular.z))

    def _on_plan(self, m):
        with self.lock:
            self.plans += 1
            # [m] the plan's largest distance from the start's y (an alley's centre line)
            off = max((abs(q.pose.position.y - self.start_y) for q in m.poses), default=0.0)
            self.plan_max_offsets.append(off)
            if self.truth is not None:
                self.plan_poses.append(self.pose())

    @property
    def first_plan_max_offset(self) -> float:
        return self.plan_max_offsets[0] if self.plan_max_offsets else 0.0

    def _on_coll(self, m):
        self.collisions = m.data

    def pose(self):
        p = self.truth.pose.pose
        return p.position.x, p.position.y

    def speed(self):
        return abs(self.truth.twist.twist.linear.x)

    def goal(self, x, y, yaw=0.0):
        from move_base_msgs.msg import MoveBaseGoal
        g = MoveBaseGoal()
        g.target_pose.header.frame_id = "map"
        g.target_pose.pose.position.x = x
        g.target_pose.pose.position.y = y
        g.target_pose.pose.orientation.z = math.sin(0.5 * yaw)
        g.target_pose.pose.orientation.w = math.cos(0.5 * yaw)
        self.client.send_goal(g)

    def wait(self, wall_timeout):
        from actionlib_msgs.msg import GoalStatus
        # the test client joined the master before /use_sim_time was set: wall-clock durations
        self.client.wait_for_result(self.rospy.Duration(wall_timeout))
        return self.client.get_state(), self.client.get_goal_status_text(), GoalStatus

    def wait_moving(self, timeout=20.0):
        deadline = time.monotonic() + timeout
        while self.speed() < 0.1:
            assert time.monotonic() < deadline, "the robot never started moving"
            time.sleep(0.05)

    def wait_zero_cmd(self, timeout=3.0):
        """The last cmd_vel is (0, 0) (it may arrive just after the action result)."""
        deadline = time.monotonic() + timeout
        while not self.cmds or self.cmds[-1][1:] != (0.0, 0.0):
            assert time.monotonic() < deadline, f"last cmd_vel is {self.cmds[-1:]} , not zero"
            time.sleep(0.05)

    def wait_stopped(self, timeout=10.0):
        deadline = time.monotonic() + timeout
        while self.speed() > 0.01:
            assert time.monotonic() < deadline, f"the robot did not stop (speed {self.speed():.2f} m/s)"
            time.sleep(0.05)


@pytest.fixture(scope="module")
def sim_launch(roscore, rospy_node, tmp_path_factory):
    launch = Launch(tmp_path_factory.mktemp("sim"), "sensor_timeout:=1.0")
    try:
        robot = Robot(rospy_node, launch)
        yield robot
        robot.close()
    finally:
        launch.stop()


@pytest.fixture
def sim(sim_launch):
    """The shared bring-up, reset for each test (so any test runs alone or in any order): no goal
    active, sensors unmuted, the robot standing."""
    from std_msgs.msg import String
    sim_launch.mute_pub.publish(String(""))
    sim_launch.client.cancel_all_goals()
    time.sleep(0.5)  # fresh scan and odom reach the navigation node after an unmute
    sim_launch.wait_stopped()
    yield sim_launch
    sim_launch.mute_pub.publish(String(""))
    sim_launch.client.cancel_all_goals()


def ahead(sim, distance):
    """A goal x `distance` m along alley 0 from the robot, turning back near its end."""
    x = sim.pose()[0]
    return x + distance if x + distance < 36.0 else x - distance


def test_simple_goal_topic_drives_the_robot(sim):
    # The node stamps this goal with sim time, the test's action client (a node on wall time)
    # stamps its goals with wall time: the goal must still supersede the client's last one.
    from geometry_msgs.msg import PoseStamped
    sim.goal(4.0, 3.0)  # an action goal first (rejected: in a trunk), stamped with wall time
    state, text, GoalStatus = sim.wait(10.0)
    assert state == GoalStatus.ABORTED
    pub = sim.rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
    try:
        deadline = time.monotonic() + 10
        while pub.get_num_connections() == 0:
            assert time.monotonic() < deadline, "nobody subscribes to /move_base_simple/goal"
            time.sleep(0.05)
        g = PoseStamped()
        g.header.frame_id = "map"
        g.pose.position.x, g.pose.position.y = ahead(sim, 3.0), 2.0
        g.pose.orientation.w = 1.0
        pub.publish(g)
        sim.wait_moving()
    finally:
        sim.client.cancel_all_goals()
        pub.unregister()
    sim.wait_stopped()


def test_simulator_node_interface(sim):
    """/clock runs, /map is latched (a late subscriber gets it), /scan and /odom in their frames,
    tf map -> odom -> base_link -> laser."""
    import rospy
    import tf2_ros
    from nav_msgs.msg import OccupancyGrid, Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import LaserScan
    c0 = rospy.wait_for_message("/clock", Clock, timeout=5.0).clock
    c1 = rospy.wait_for_message("/clock", Clock, timeout=5.0).clock
    assert c1 > c0
    m = rospy.wait_for_message("/map", OccupancyGrid, timeout=5.0)
    assert m.header.frame_id == "map" and abs(m.info.resolution - 0.05) < 1e-6
    assert (m.info.width, m.info.height) == (800, 400) and len(m.data) == 800 * 400
    assert 100 in m.data and 0 in m.data
    scan = rospy.wait_for_message("/scan", LaserScan, timeout=5.0)
    assert scan.header.frame_id == "laser" and len(scan.ranges) > 100
    odom = rospy.wait_for_message("/odom", Odometry, timeout=5.0)
    assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "base_link")
    buf = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buf)
    try:
        for parent, child in (("map", "odom"), ("odom", "base_link"), ("base_link", "laser"),
                              ("map", "laser")):
            assert buf.can_transform(parent, child, rospy.Time(0), rospy.Duration(5.0)), (parent, child)
        t = buf.lookup_transform("map", "base_link", rospy.Time(0)).transform.translation
        x, y = sim.pose()
        assert math.hypot(t.x - x, t.y - y) < 0.05  # noise off: the estimate is the truth
    finally:
        listener.unregister()


def test_navigation_node_outputs(sim):
    """~current_goal, ~plan and the planners' topics, move_base/feedback, cmd_vel."""
    from geometry_msgs.msg import PoseStamped
    from move_base_msgs.msg import MoveBaseActionFeedback
    from nav_msgs.msg import Path
    got = {}

    def keep(name):
        def cb(m):
            got[name] = m  # the latest (latched topics give the previous goal first)
        return cb
    subs = [sim.rospy.Subscriber("/move_base/" + n, t, keep(n)) for n, t in (
        ("current_goal", PoseStamped), ("plan", Path), ("ImprovedAStarPlanner/plan", Path),
        ("ImprovedDWAPlanner/global_plan", Path), ("ImprovedDWAPlanner/local_plan", Path),
        ("feedback", MoveBaseActionFeedback))]
    try:
        time.sleep(1.0)  # the subscriptions connect
        n_cmds = len(sim.cmds)
        gx = ahead(sim, 2.0)
        sim.goal(gx, 2.0)
        state, text, GoalStatus = sim.wait(30.0)
        assert state == GoalStatus.SUCCEEDED, text
        assert len(sim.cmds) > n_cmds
        assert abs(got["current_goal"].pose.position.x - gx) < 1e-6
        for n in ("plan", "ImprovedAStarPlanner/plan", "ImprovedDWAPlanner/global_plan"):
            p = got[n]
            assert p.header.frame_id == "map" and len(p.poses) > 10, n
            end = p.poses[-1].pose.position
            assert math.hypot(end.x - gx, end.y - 2.0) < 0.1, n
        assert len(got["ImprovedDWAPlanner/local_plan"].poses) > 1
        assert got["feedback"].feedback.base_position.header.frame_id == "map"
    finally:
        for s in subs:
            s.unregister()


def test_goal_inside_a_trunk_is_rejected(sim):
    sim.goal(4.0, 3.0)  # the trunk of row 1, tree 1
    state, text, GoalStatus = sim.wait(10.0)
    assert state == GoalStatus.ABORTED
    assert "inside an obstacle" in text and "(4.00, 3.00)" in text
    assert sim.speed() < 0.01


def test_goal_off_the_map_is_rejected(sim):
    sim.goal(55.0, 2.0)
    state, text, GoalStatus = sim.wait(10.0)
    assert state == GoalStatus.ABORTED and "outside the map" in text


def test_move_base_action_goal_is_reached(sim):
    plans = sim.plans
    gx = ahead(sim, 5.0)
    sim.goal(gx, 2.0)
    state, text, GoalStatus = sim.wait(40.0)
    assert state == GoalStatus.SUCCEEDED, "state %d: %s\n%s" % (state, text, sim.launch.tail())
    x, y = sim.pose()
    assert math.hypot(x - gx, y - 2.0) < 0.25, ((x, y), gx, sim.launch.tail())
    assert sim.collisions == 0
    assert sim.plans > plans  # the plan was published
    sim.wait_zero_cmd()  # stopped at the goal


def test_cancel_stops_the_robot(sim):
    sim.goal(ahead(sim, 10.0), 2.0)
    sim.wait_moving()
    sim.client.cancel_goal()
    state, text, GoalStatus = sim.wait(10.0)
    assert state == GoalStatus.PREEMPTED
    assert "cancelled" in text
    sim.wait_zero_cmd()
    sim.wait_stopped()


@pytest.mark.parametrize("sensor", ["scan", "odom"])
def test_silent_sensor_stops_and_reports(sim, sensor):
    from std_msgs.msg import String
    sim.goal(ahead(sim, 6.0), 2.0)
    sim.wait_moving()
    sim.mute_pub.publish(String(sensor))
    try:
        state, text, GoalStatus = sim.wait(15.0)
        assert state == GoalStatus.ABORTED
        assert f"no /{sensor}" in text and "robot stopped" in text
        sim.wait_zero_cmd()
        sim.wait_stopped()
    finally:
        sim.mute_pub.publish(String(""))
        time.sleep(1.0)
