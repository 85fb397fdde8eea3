"""robot.launch's bring-up without hardware (launch/amcl_sim.launch): map_server with the shipped
map, AMCL with config/amcl.yaml on the simulator's scan and wheel odometry, the real move_base
with both plugins. After 20 m along an alley AMCL's pose is within 0.1 m of the simulator's
ground truth. Needs the navigation stack (ORCHARD_MOVEBASE_SETUP, set by scripts/test.sh)."""
import bisect
import math
import subprocess
import threading
import time

import pytest

from orchard_plugins.ros.compare_stock import stop_launch
from orchard_plugins.se2 import quaternion_from_yaw
from test_ros_movebase_sim import SETUP, movebase_env

pytestmark = [pytest.mark.ros, pytest.mark.slow,
              pytest.mark.skipif(not SETUP, reason="no navigation stack: set ORCHARD_NAVIGATION_SRC "
                                                   "(scripts/test.sh builds it and this package over it)")]

RTF = 2.0
TOLERANCE = 0.1  # [m] AMCL against the truth


class Poses:
    """Ground truth (a history, to compare at AMCL's stamps) and AMCL's pose estimates."""

    def __init__(self, rospy):
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from nav_msgs.msg import Odometry
        self.lock = threading.Lock()
        self.truth = []   # (t, x, y)
        self.amcl = []    # (t, x, y)
        self.subs = [rospy.Subscriber("/orchard_sim/ground_truth", Odometry, self._on_truth, queue_size=100),
                     rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, self._on_amcl, queue_size=10)]

    def _on_truth(self, m):
        p = m.pose.pose.position
        with self.lock:
            self.truth.append((m.header.stamp.to_sec(), p.x, p.y))

    def _on_amcl(self, m):
        p = m.pose.pose.position
        with self.lock:
            self.amcl.append((m.header.stamp.to_sec(), p.x, p.y))

    def error_at(self, t, x, y):
        """Distance of (x, y) from the truth nearest in time to t."""
        with self.lock:
            ts = [s[0] for s in self.truth]
            i = min(max(bisect.bisect_left(ts, t), 0), len(ts) - 1)
            if i > 0 and abs(ts[i - 1] - t) < abs(ts[i] - t):
                i -= 1
            _, tx, ty = self.truth[i]
        return math.hypot(x - tx, y - ty)

    def close(self):
        for s in self.subs:
            s.unregister()


def test_amcl_tracks_the_truth_over_20_m(roscore, rospy_node, tmp_path, capsys):
    import actionlib
    from actionlib_msgs.msg import GoalStatus
    from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

    env = movebase_env()
    env["ROS_HOME"] = str(tmp_path)
    log_path = tmp_path / "roslaunch.log"
    log = open(log_path, "wb")
    proc = subprocess.Popen(["roslaunch", "--wait", "orchard_plugins", "amcl_sim.launch",
                             f"real_time_factor:={RTF}"], env=env, stdout=log,
                            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
    poses = Poses(rospy_node)
    try:
        client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        deadline = time.monotonic() + 120.0
        while not client.wait_for_server(rospy_node.Duration(1.0)) or not poses.truth:
            if proc.poll() is not None or time.monotonic() > deadline:
                log.flush()
                pytest.fail("the bring-up did not come up:\n" + log_path.read_text(errors="replace")[-4000:])
        time.sleep(3.0)  # AMCL's first update, the costmaps fill
        g = MoveBaseGoal()
        g.target_pose.header.frame_id = "map"
        g.target_pose.pose.position.x, g.target_pose.pose.position.y = 21.5, 2.0  # 20.5 m
        q = g.target_pose.pose.orientation
        q.x, q.y, q.z, q.w = quaternion_from_yaw(0.0)
        t0 = poses.truth[-1][0]
        wall0 = time.monotonic()
        client.send_goal(g)
        while client.get_state() in (GoalStatus.PENDING, GoalStatus.ACTIVE):
            if poses.truth[-1][0] - t0 > 200.0 or proc.poll() is not None:
                client.cancel_goal()
                break
            time.sleep(0.2)
        time.sleep(1.0)
        state, text = client.get_state(), client.get_goal_status_text()
        _, x, y = poses.truth[-1]
        travelled = math.hypot(x - 1.0, y - 2.0)
        assert poses.amcl, "no /amcl_pose"
        ta, ax, ay = poses.amcl[-1]
        err = poses.error_at(ta, ax, ay)
        worst = max(poses.error_at(*a) for a in poses.amcl if a[0] >= t0)
        with capsys.disabled():
            print(f"\n[amcl] {'goal reached' if state == GoalStatus.SUCCEEDED else text}: {travelled:.1f} m "
                  f"in {poses.truth[-1][0] - t0:.1f} s sim ({time.monotonic() - wall0:.1f} s wall), AMCL "
                  f"{err:.3f} m from the truth at the end (worst {worst:.3f} m over {len(poses.amcl)} updates)",
                  flush=True)
        tail = log_path.read_text(errors="replace")[-3000:]
        assert state == GoalStatus.SUCCEEDED, f"{text}\n{tail}"
        assert travelled > 20.0, travelled
        assert err < TOLERANCE, (err, worst)
    finally:
        poses.close()
        stop_launch(proc)
        log.close()
