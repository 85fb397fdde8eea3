"""Standalone navigation node (``orchard_nav_node``) with move_base's interface, for machines
without the navigation stack and for end-to-end tests: the same core planners as the move_base
plugins, hosted through the Python API (``nav_core.NavCore``).

Interface (as move_base): the ``move_base`` action (move_base_msgs/MoveBaseAction),
``/move_base_simple/goal`` (geometry_msgs/PoseStamped), ``cmd_vel`` (geometry_msgs/Twist),
``~current_goal``, ``~plan`` and ``~ImprovedAStarPlanner/plan`` (nav_msgs/Path),
``~ImprovedDWAPlanner/local_plan`` and ``~ImprovedDWAPlanner/global_plan``. Inputs: ``map``
(latched nav_msgs/OccupancyGrid), ``scan`` (sensor_msgs/LaserScan), ``odom``
(nav_msgs/Odometry), tf (global_frame -> robot_base_frame, and the laser's frame).

Parameters: the planners' own under ``~ImprovedAStarPlanner/`` and ``~ImprovedDWAPlanner/``
(config/improved_astar.yaml, improved_dwa.yaml, the move_base plugins' files), costmaps under
``~global_costmap/`` and ``~local_costmap/`` (config/costmap.yaml, local_costmap.yaml),
and the node's: ``NavParams`` fields (move_base's controller_frequency, planner_frequency,
planner_patience, max_planning_retries, controller_patience, plus sensor_timeout,
blocked_check_distance, max_replans) and ``~global_frame`` (map), ``~robot_base_frame``
(base_link). A goal is aborted with a status text saying why: it is off the map or in an
obstacle, no plan within planner_patience / max_planning_retries, no valid command within
controller_patience, too many re-plans, or a silent ``scan`` / ``odom`` (older than
sensor_timeout: the robot is stopped first). Cancelling stops the robot. When it plans and
re-plans (a new goal; the DWA's ``replan``; no valid command; the next blocked_check_distance
metres of the plan blocked; periodically at planner_frequency) is ``planning_gate.PlanningGate``'s
decision with move_base's rules, the simulator's gate with other parameters (docs/ros.md).
"""
from __future__ import annotations

import math
import sys
import threading
from typing import Optional

import numpy as np

from ..global_planner import PlanningError
from ..local_planner import beam_poses
from ..se2 import compose, quaternion_from_yaw, yaw_from_quaternion_any_norm
from ..planning_gate import REPLAN_CAUSES, PlanningGate, local_planner_cause
from .nav_core import NavCore, NavParams, costmap_spec_from_params, footprint_half_sizes

__all__ = ["NavNode", "laser_poses", "main"]

DEFAULT_FOOTPRINT = [[0.30, 0.25], [0.30, -0.25], [-0.30, -0.25], [-0.30, 0.25]]


def _yaw(q) -> float:
    """Yaw of a geometry_msgs/Quaternion."""
    return yaw_from_quaternion_any_norm(q.x, q.y, q.z, q.w)


def _name(value) -> str:
    """An enum's name or a string as it is (the bindings give either)."""
    return str(getattr(value, "name", value))


def _planar(transform):
    t = transform.transform
    return (t.translation.x, t.translation.y, _yaw(t.rotation))


def laser_poses(msg, lookup):
    """The laser's pose for a sensor_msgs/LaserScan ``msg`` from ``lookup(frame, stamp)`` (a
    planar pose in the global frame, or None): the (N, 3) poses of its N beams, interpolated from
    the pose at the stamp (the first beam) to the pose at the last beam's time (stamp + (N - 1)
    time_increment), as costmap_2d's high-fidelity projection does; the stamp's one pose when
    time_increment is 0 or not finite or the last beam's pose is not known; None without a pose
    at the stamp. Why: a robot turning during the revolution otherwise marks and tracks its far
    trunks beside them. A negative time_increment (a laser sweeping the other way) ends before
    the stamp, not before 0 (which rospy.Time refuses)."""
    import rospy
    pose = lookup(msg.header.frame_id, msg.header.stamp)
    if pose is None:
        return None
    n = len(msg.ranges)
    end_s = msg.header.stamp.to_sec() + (n - 1) * msg.time_increment
    if n > 1 and math.isfinite(end_s) and msg.time_increment != 0.0 and end_s > 0.0:
        end = lookup(msg.header.frame_id, rospy.Time.from_sec(end_s))
        if end is not None:
            return beam_poses(pose, end, n)
    return pose


class NavNode:
    def __init__(self):
        import actionlib
        import rospy
        import tf2_ros
        from geometry_msgs.msg import PoseStamped, Twist
        from move_base_msgs.msg import MoveBaseAction, MoveBaseActionGoal
        from nav_msgs.msg import OccupancyGrid, Odometry, Path
        from sensor_msgs.msg import LaserScan

        self.rospy = rospy
        self.params = NavParams(**{k: rospy.get_param("~" + k, getattr(NavParams(), k))
                                   for k in NavParams.__dataclass_fields__})
        self.params.validate()
        self.global_frame = rospy.get_param("~global_frame", "map")
        self.base_frame = rospy.get_param("~robot_base_frame", "base_link")
        self.common = dict(rospy.get_param("~global_costmap", {}) or {})
        self.local = dict(rospy.get_param("~local_costmap", {}) or {})
        self.costmap_spec = costmap_spec_from_params(self.common, self.local)
        self.footprint_half = footprint_half_sizes(self.common.get("footprint", DEFAULT_FOOTPRINT))
        self.astar_params = dict(rospy.get_param("~ImprovedAStarPlanner", {}) or {})
        self.dwa_params = dict(rospy.get_param("~ImprovedDWAPlanner", {}) or {})

        self.lock = threading.RLock()   # NavCore is used from the scan callback and the action
        self.core: Optional[NavCore] = None
        self.have_map = threading.Event()
        self.last_scan = None           # rospy.Time of the last scan / odom received
        self.last_odom = None
        self.velocity = (0.0, 0.0)

        self.tf = tf2_ros.Buffer(cache_time=rospy.Duration(10.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf)
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.goal_pub = rospy.Publisher("~current_goal", PoseStamped, queue_size=1, latch=True)
        self.plan_pubs = [rospy.Publisher("~plan", Path, queue_size=1, latch=True),
                          rospy.Publisher("~ImprovedAStarPlanner/plan", Path, queue_size=1, latch=True)]
        self.local_plan_pub = rospy.Publisher("~ImprovedDWAPlanner/local_plan", Path, queue_size=1)
        self.dwa_global_pub = rospy.Publisher("~ImprovedDWAPlanner/global_plan", Path, queue_size=1,
                                              latch=True)
        rospy.Subscriber("map", OccupancyGrid, self._on_map, queue_size=1)
        rospy.Subscriber("scan", LaserScan, self._on_scan, queue_size=2)
        rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=5)
        self.server = actionlib.SimpleActionServer("move_base", MoveBaseAction,
                                                   execute_cb=self._execute, auto_start=False)
        self.action_goal_pub = rospy.Publisher("move_base/goal", MoveBaseActionGoal, queue_size=1)
        self._simple_goals = 0
        rospy.Subscriber("move_base_simple/goal", PoseStamped, self._on_simple_goal, queue_size=1)
        self.server.start()

    # ------------------------------------------------------------------ inputs
    def _on_map(self, msg):
        info = msg.info
        if abs(_yaw(info.origin.orientation)) > 1e-6:
            self.rospy.logerr("orchard_nav: rotated maps are not supported; map ignored")
            return
        data = np.asarray(msg.data, dtype=np.int16).reshape(info.height, info.width)
        # map_server's trinary thresholds: >= 65 occupied, -1 unknown (free for planning:
        # track_unknown_space false), else free.
        static = np.where(data >= 65, 254, 0).astype(np.uint8)
        try:
            core = NavCore(static, info.resolution, (info.origin.position.x, info.origin.position.y),
                           self.costmap_spec, self.footprint_half, self.astar_params, self.dwa_params)
        except (ValueError, TypeError) as e:
            self.rospy.logerr("orchard_nav: cannot set up the planners: %s", e)
            return
        with self.lock:
            self.core = core
        self.have_map.set()
        self.rospy.loginfo("orchard_nav: map %dx%d cells at %.3f m", info.width, info.height,
                           info.resolution)

    def _on_scan(self, msg):
        import rospy
        self.last_scan = rospy.get_rostime()
        if self.core is None:
            return
        pose = laser_poses(msg, self._lookup)
        if pose is None:
            return
        with self.lock:
            res = self.core.add_scan(np.asarray(msg.ranges, dtype=np.float32), msg.angle_min,
                                     msg.angle_increment, pose, msg.header.stamp.to_sec(),
                                     msg.range_min)
        if res is not None and _name(res.status) != "ok":
            rospy.logwarn_throttle(2.0, "orchard_nav: tracker: %s", res.reason)

    def _on_odom(self, msg):
        self.last_odom = self.rospy.get_rostime()
        self.velocity = (msg.twist.twist.linear.x, msg.twist.twist.angular.z)

    def _on_simple_goal(self, msg):
        # As move_base: wrap the pose into an action goal on the server's own goal topic. A
        # simple action server drops a goal stamped before its current or pending goal; action
        # clients may stamp with another clock (a client on wall time, this node on /clock), so
        # the goal id is stamped no earlier than the newest goal the server holds: a goal on
        # move_base_simple/goal always supersedes the current one, as move_base intends.
        from move_base_msgs.msg import MoveBaseActionGoal
        self._simple_goals += 1
        g = MoveBaseActionGoal()
        g.header.stamp = self.rospy.get_rostime()
        g.goal_id.stamp = max(g.header.stamp, self._newest_goal_stamp())
        g.goal_id.id = "move_base_simple/goal-%d-%.3f" % (self._simple_goals, g.header.stamp.to_sec())
        g.goal.target_pose = msg
        self.rospy.loginfo("orchard_nav: goal on move_base_simple/goal")
        self.action_goal_pub.publish(g)

    def _newest_goal_stamp(self):
        newest = self.rospy.Time()
        with self.server.action_server.lock, self.server.lock:  # actionlib's lock order
            for handle in (self.server.current_goal, self.server.next_goal):
                if handle.get_goal() is not None:
                    newest = max(newest, handle.get_goal_id().stamp)
        return newest

    def _lookup(self, frame, stamp=None):
        """Planar pose of `frame` in the global frame (at `stamp`, else the latest)."""
        import rospy
        import tf2_ros
        frame = frame.lstrip("/")
        errors = (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException)
        try:
            if stamp is not None:
                try:
                    return _planar(self.tf.lookup_transform(self.global_frame, frame, stamp,
                                                            rospy.Duration(0.05)))
                except errors:
                    pass
            return _planar(self.tf.lookup_transform(self.global_frame, frame, rospy.Time(0),
                                                    rospy.Duration(0.1)))
        except errors as e:
            rospy.logwarn_throttle(2.0, "orchard_nav: no transform %s <- %s: %s", self.global_frame, frame, e)
            return None

    # ------------------------------------------------------------------ outputs
    def _stop(self):
        from geometry_msgs.msg import Twist
        self.cmd_pub.publish(Twist())

    def _path_msg(self, poses, frame=None):
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Path
        path = Path()
        path.header.frame_id = frame or self.global_frame
        path.header.stamp = self.rospy.get_rostime()
        for x, y, yaw in np.asarray(poses, dtype=float).reshape(-1, 3):
            ps = PoseStamped()
            ps.header = path.header
            ps.pose.position.x, ps.pose.position.y = float(x), float(y)
            q = ps.pose.orientation
            q.x, q.y, q.z, q.w = quaternion_from_yaw(yaw)
            path.poses.append(ps)
        return path

    # ------------------------------------------------------------------ the action
    def _stale_sensor(self):
        now = self.rospy.get_rostime()
        for name, last in (("scan", self.last_scan), ("odom", self.last_odom)):
            ref = last if last is not None else self._goal_start
            age = (now - ref).to_sec()
            if age > self.params.sensor_timeout:
                never = " (none received)" if last is None else ""
                return (f"no /{name} for {age:.1f} s{never} (sensor_timeout "
                        f"{self.params.sensor_timeout:.1f} s): robot stopped")
        return None

    def _goal_in_global_frame(self, target):
        frame = target.header.frame_id.lstrip("/") or self.global_frame
        p = target.pose
        goal = (p.position.x, p.position.y, _yaw(p.orientation))
        if frame == self.global_frame:
            return goal, None
        t = self._lookup(frame)
        if t is None:
            return None, f"cannot transform the goal from {frame} to {self.global_frame}"
        goal = compose(np.asarray(t, dtype=float), np.asarray(goal, dtype=float))
        return tuple(float(v) for v in goal), None

    def _execute(self, goal_msg):
        from move_base_msgs.msg import MoveBaseFeedback, MoveBaseResult
        rospy = self.rospy
        result = MoveBaseResult()
        self._goal_start = rospy.get_rostime()
        if not self.have_map.wait(timeout=5.0):
            self.server.set_aborted(result, "no map received on /map")
            return
        goal, err = self._goal_in_global_frame(goal_msg.target_pose)
        if goal is None:
            self.server.set_aborted(result, err)
            return
        with self.lock:
            check = self.core.check_goal(goal)
        if not check.ok:
            rospy.logwarn("orchard_nav: %s", check.reason)
            self.server.set_aborted(result, check.reason)
            return
        gmsg = goal_msg.target_pose
        gmsg.header.frame_id = self.global_frame
        self.goal_pub.publish(gmsg)
        rospy.loginfo("orchard_nav: new goal (%.2f, %.2f, %.2f)", *goal)

        rate = rospy.Rate(self.params.controller_frequency)
        gate = PlanningGate(self.params.planning_rules())
        cause_reason = ""
        plan_core = None          # the NavCore the plan was made on
        last_valid = rospy.get_rostime()
        while True:
            if rospy.is_shutdown():
                self._stop()
                self.server.set_aborted(result, "node shutting down")
                return
            if self.server.is_preempt_requested():
                self._stop()
                text = "preempted by a new goal" if self.server.is_new_goal_available() else "cancelled: robot stopped"
                self.server.set_preempted(result, text)
                rospy.loginfo("orchard_nav: %s", text)
                return
            stale = self._stale_sensor()
            if stale:
                self._stop()
                rospy.logerr("orchard_nav: %s", stale)
                self.server.set_aborted(result, stale)
                return
            pose = self._lookup(self.base_frame)
            now = rospy.get_rostime()
            if pose is None:
                self._stop()
                if (now - last_valid).to_sec() > self.params.controller_patience:
                    self.server.set_aborted(result, f"no robot pose ({self.global_frame} -> {self.base_frame})")
                    return
                rate.sleep()
                continue
            t = now.to_sec()
            with self.lock:
                core = self.core
                if core is not plan_core:  # a new /map rebuilt the costmaps: the plan is gone
                    if plan_core is not None:
                        gate.new_map()
                    plan_core = core
                if gate.blocked_test_due(t) and core.path_blocked(pose, self.params.blocked_check_distance):
                    gate.request("blocked")
                    cause_reason = ""
                cause = gate.due(t)
                if cause is not None:
                    too_many = gate.too_many_replans()
                    if too_many:
                        self._stop()
                        rospy.logwarn("orchard_nav: %s", too_many)
                        self.server.set_aborted(result, too_many)
                        return
                    if cause in REPLAN_CAUSES or cause == "new map":
                        rospy.loginfo("orchard_nav: re-planning (%s) at (%.2f, %.2f, %.2f)%s", cause,
                                      pose[0], pose[1], pose[2], (": " + cause_reason) if cause_reason else "")
                    try:
                        res = core.plan(pose, goal)
                    except PlanningError as e:
                        self._stop()
                        rospy.logwarn_throttle(1.0, "orchard_nav: no plan: %s", e)
                        abort = gate.failed(t, f"{e.status}: {e.message}")
                        if abort:
                            self.server.set_aborted(result, abort)
                            return
                        rate.sleep()
                        continue
                    gate.planned(t, lambda: core.path_blocked(pose, self.params.blocked_check_distance))
                    path = self._path_msg(res.poses)
                    for pub in self.plan_pubs:
                        pub.publish(path)
                    self.dwa_global_pub.publish(path)  # the plan the local planner follows
                if not gate.following:  # no plan to follow: wait for the next attempt, stopped
                    self._stop()
                    rate.sleep()
                    continue
                cmd = core.control(pose, self.velocity)
            mode = _name(cmd.mode)
            if mode == "goal_reached":
                self._stop()
                n = sum(gate.replans.values())
                text = f"goal reached; {n} re-plan(s) " + gate.summary()
                rospy.loginfo("orchard_nav: %s", text)
                self.server.set_succeeded(result, text)
                return
            if mode == "replan":
                # the DWA's trigger: lateral error above replan_lateral_error, or no progress
                # after an escape (its "blocked")
                self._stop()
                if (now - last_valid).to_sec() > self.params.controller_patience:
                    self.server.set_aborted(result, f"no valid command for {self.params.controller_patience:.1f} s "
                                                    f"(the local planner asks for a re-plan): {cmd.reason}")
                    return
                gate.request(local_planner_cause(mode, cmd.lateral_error, core.dwa.params.replan_lateral_error))
                cause_reason = cmd.reason
            elif mode == "no_valid_command":
                self._stop()
                if (now - last_valid).to_sec() > self.params.controller_patience:
                    self.server.set_aborted(result, f"no valid command for {self.params.controller_patience:.1f} s: {cmd.reason}")
                    return
                gate.request("no valid command")
                cause_reason = cmd.reason
                rospy.logwarn_throttle(1.0, "orchard_nav: no valid command at (%.2f, %.2f, %.2f): %s",
                                       pose[0], pose[1], pose[2], cmd.reason)
            else:
                from geometry_msgs.msg import Twist
                tw = Twist()
                tw.linear.x, tw.angular.z = float(cmd.v), float(cmd.w)
                self.cmd_pub.publish(tw)
                last_valid = now
                gate.drove()
            if self.local_plan_pub.get_num_connections() > 0 and len(cmd.trajectory):
                self.local_plan_pub.publish(self._path_msg(np.asarray(cmd.trajectory)[:, :3]))
            fb = MoveBaseFeedback()
            fb.base_position.header.frame_id = self.global_frame
            fb.base_position.header.stamp = now
            fb.base_position.pose.position.x, fb.base_position.pose.position.y = pose[0], pose[1]
            q = fb.base_position.pose.orientation
            q.x, q.y, q.z, q.w = quaternion_from_yaw(pose[2])
            self.server.publish_feedback(fb)
            rate.sleep()


def main(argv=None):
    import rospy
    argv = sys.argv if argv is None else argv
    rospy.init_node("move_base", argv=argv)
    try:
        NavNode()
    except (ValueError, TypeError) as e:
        rospy.logfatal("orchard_nav: bad parameters: %s", e)
        return 2
    rospy.loginfo("orchard_nav: ready (move_base action, /move_base_simple/goal)")
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
