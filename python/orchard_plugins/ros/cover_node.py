"""``orchard_cover_node``: drives a coverage route (``orchard-nav cover ... --out DIR`` writes
DIR/route.json) through the ``move_base`` action, pass by pass.

For every pass of the route, in order: one goal to the pass's entry (the headland transition),
one goal to its exit (the pass itself; the tool is on over the pass's active span). Works with
move_base and with ``orchard_nav_node`` alike (both serve the ``move_base`` action).

Topics: ``~route`` (nav_msgs/Path, latched: the whole route), ``~tool`` (std_msgs/Bool: on
exactly while the robot drives a pass and its position, from the action feedback, projects
into the span of a row the pass weeds), ``/diagnostics`` (diagnostic_msgs/DiagnosticArray at
1 Hz: passes done, skipped, failed, the current pass).

Progress: written to ``~progress_file`` as each pass completes (``cover.progress.JobProgress``,
atomic: a power cut leaves the old record or the new one); a restarted node resumes from it
without re-doing finished passes (the interrupted pass is driven again). A record it cannot
vouch for (damaged, wrong types, another route or tool) is kept aside as
``NAME.damaged-<time>``, logged (logwarn) and reported in the diagnostics (``damaged``,
``set_aside``, level WARN), and the job starts afresh. A route.json that is not a drivable
route (not JSON, empty poses, passes without segments, rows it does not have) and a
``~progress_file`` that is a directory are refused at start (logfatal, exit 2). A pass whose goal aborts (move_base gave up after its recovery) is skipped and
retried once at the end; if it aborts again it is reported as failed.

Patch passes (``~patch_missed``): the node records what the tool weeded, from the robot's pose
in the action feedback (the tool's reach less 0.05 m for the pose's error), into the progress
file as each pass completes. When the route's passes are done it drives a patch pass over every
span at least ``~patch_min_length`` long that was missed (an object that left the tool's side
too narrow, a person the robot kept its distance from): along the lane on the row's other side,
entered and left at a block end, one goal per headland gate, then the patch's entry and exit
(``cover.patch``). It does this once; a restart after that does not patch again. The job's
summary (log and diagnostics) says what was patched and what is still missed.

Parameters (defaults, units):

| name | default | meaning |
|---|---|---|
| `~route_file` | required | route.json written by `orchard-nav cover` |
| `~progress_file` | `~/.ros/orchard_cover_progress.json` | persisted progress |
| `~action` | `move_base` | action server name |
| `~frame_id` | `map` | frame of the goals and the route |
| `~server_timeout` | 30.0 s | wait for the action server |
| `~goal_timeout` | 0.0 s | cancel a goal after this long (0: never) |
| `~patch_missed` | true | patch the spans missed, from the rows' other sides, at the end |
| `~patch_min_length` | 0.2 m | shorter missed spans are not patched |
"""
from __future__ import annotations

import os
import sys
from typing import List, Tuple

import numpy as np

from ..cover.progress import JobProgress, check_route, read_route_json, route_digest
from ..se2 import quaternion_from_yaw, yaw_from_quaternion_any_norm

__all__ = ["pass_goals", "patch_goals", "tool_on", "CoverNode", "main"]


def pass_goals(route: dict) -> List[dict]:
    """For each pass of a route dict (route.json): its entry and exit poses (x, y, yaw), its
    points (N, 2) and tool-active flags (N,). A route whose passes and pass segments do not
    pair one to one, or that names rows it does not have, raises RouteError
    (``progress.check_route``): dropping a pass would report the job done without it."""
    check_route(route)
    segs = [s for s in route["segments"] if s["kind"] == "pass"]
    out = []
    for p, s in zip(route["passes"], segs):
        pts = np.asarray(s["poses"], dtype=float)
        out.append({"order": p["order"], "rows": p["rows"], "entry": tuple(pts[0]), "exit": tuple(pts[-1]),
                    "points": pts[:, :2], "active": np.asarray(s["tool_on"], dtype=bool)})
    return out


def patch_goals(plan) -> List[dict]:
    """For each patch pass of a ``cover.patch.PatchPlan``: the goals before it (its headland
    gates, heading to the next point), its entry and exit poses, its points (N, 2) and
    tool-active flags (N,), as ``pass_goals``."""
    out, w0 = [], 0
    W, tags = plan.waypoints, plan.tags
    for k, (it, e) in enumerate(zip(plan.route.items, plan.exits)):
        entry = next(i for i in range(w0, e + 1) if tags[i] == k) - 1   # the waypoint before its first along it
        gates = []
        for i in range(w0, entry):
            nxt = W[i + 1, :2]
            gates.append((float(W[i, 0]), float(W[i, 1]), float(np.arctan2(nxt[1] - W[i, 1], nxt[0] - W[i, 0]))))
        out.append({"order": k, "rows": list(it.covers), "gates": gates,
                    "entry": tuple(float(v) for v in it.points[0]), "exit": tuple(float(v) for v in it.points[-1]),
                    "points": it.points[:, :2], "active": np.asarray(it.active, dtype=bool)})
        w0 = e + 1
    return out


def _densify(poses: np.ndarray, step: float = 0.05, max_gap: float = 1.0) -> np.ndarray:
    """``poses`` (N, 3) with points every ``step`` metres between consecutive ones up to
    ``max_gap`` apart: feedback at a few hertz still sweeps the tool over the strip between two
    poses (a larger gap is a jump, not driven, and is left open)."""
    if len(poses) < 2:
        return poses
    out = [poses[:1]]
    for a, b in zip(poses[:-1], poses[1:]):
        d = float(np.hypot(*(b[:2] - a[:2])))
        if step < d <= max_gap:
            f = np.linspace(0.0, 1.0, int(np.ceil(d / step)) + 1)[1:, None]
            q = a + f * (b - a)
            q[:, 2] = a[2] + f[:, 0] * np.arctan2(np.sin(b[2] - a[2]), np.cos(b[2] - a[2]))
            out.append(q)
        else:
            out.append(b[None, :])
    return np.vstack(out)


def tool_on(goal: dict, x: float, y: float) -> bool:
    """Tool command at (x, y) while driving ``goal``'s pass: the flag of the nearest pass point."""
    d = np.hypot(goal["points"][:, 0] - x, goal["points"][:, 1] - y)
    return bool(goal["active"][int(np.argmin(d))])


class CoverNode:
    def __init__(self):
        import actionlib
        import rospy
        from move_base_msgs.msg import MoveBaseAction
        from nav_msgs.msg import Path
        from std_msgs.msg import Bool
        self.rospy = rospy
        self._load_job()
        self.goal_timeout = float(rospy.get_param("~goal_timeout", 0.0))
        self.patch_missed = bool(rospy.get_param("~patch_missed", True))
        self.patch_min_length = float(rospy.get_param("~patch_min_length", 0.2))
        self.route_obj = None
        if self.patch_missed:
            from ..cover.route import route_from_dict
            self.route_obj = route_from_dict(self.route)     # RouteError (a ValueError): a clear exit
        self.trace: List[Tuple[float, float, float]] = []   # feedback poses of the pass being driven
        self.last_pose = None
        self.tool_pub = rospy.Publisher("~tool", Bool, queue_size=1, latch=True)
        self.route_pub = rospy.Publisher("~route", Path, queue_size=1, latch=True)
        self.current = None
        self.tool_state = None
        self._diag_pub = None
        try:
            from diagnostic_msgs.msg import DiagnosticArray
            self._diag_pub = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=1)
        except ImportError:
            rospy.logwarn("orchard_cover_node: diagnostic_msgs is not installed: no diagnostics")
        self.client = actionlib.SimpleActionClient(rospy.get_param("~action", "move_base"), MoveBaseAction)
        if not self.client.wait_for_server(rospy.Duration(float(rospy.get_param("~server_timeout", 30.0)))):
            raise RuntimeError("orchard_cover_node: no move_base action server")
        self._publish_route()
        self._set_tool(False)
        rospy.Timer(rospy.Duration(1.0), lambda _e: self._diagnostics())
        if self.progress.resumed:
            rospy.loginfo("orchard_cover_node: resuming, passes done %s", sorted(self.progress.done))

    def _load_job(self):
        """The route (checked: ``progress.check_route``) and the progress file (a damaged
        record set aside with a warning): every reason to refuse the job is found here, before
        the node waits for the action server or drives anything (ValueError naming it)."""
        rospy = self.rospy
        self.route = read_route_json(rospy.get_param("~route_file"))
        self.goals = pass_goals(self.route)
        self.frame = rospy.get_param("~frame_id", "map")
        path = os.path.expanduser(rospy.get_param("~progress_file", "~/.ros/orchard_cover_progress.json"))
        self.progress = JobProgress(path, len(self.goals), route_digest(self.route),
                                    log=lambda m: rospy.logwarn("orchard_cover_node: %s", m))

    def _pose_stamped(self, pose: Tuple[float, float, float]):
        from geometry_msgs.msg import PoseStamped
        ps = PoseStamped()
        ps.header.frame_id = self.frame
        ps.header.stamp = self.rospy.Time.now()
        ps.pose.position.x, ps.pose.position.y = float(pose[0]), float(pose[1])
        q = ps.pose.orientation
        q.x, q.y, q.z, q.w = quaternion_from_yaw(pose[2])
        return ps

    def _publish_route(self):
        from nav_msgs.msg import Path
        msg = Path()
        msg.header.frame_id = self.frame
        msg.header.stamp = self.rospy.Time.now()
        for s in self.route["segments"]:
            for p in s["poses"]:
                msg.poses.append(self._pose_stamped(p))
        self.route_pub.publish(msg)

    def _set_tool(self, on: bool):
        from std_msgs.msg import Bool
        if on != self.tool_state:
            self.tool_state = on
            self.tool_pub.publish(Bool(data=on))

    def _diagnostics(self):
        if self._diag_pub is None:
            return
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
        s = self.progress.summary()
        st = DiagnosticStatus(name="orchard_cover_node: job", hardware_id="cover")
        st.level = DiagnosticStatus.WARN if s["failed"] or s.get("damaged") else DiagnosticStatus.OK
        st.message = f"{len(s['done'])}/{s['passes']} passes done"
        st.values = [KeyValue(key=k, value=str(v)) for k, v in s.items()]
        st.values.append(KeyValue(key="current_pass", value=str(self.current)))
        arr = DiagnosticArray()
        arr.header.stamp = self.rospy.Time.now()
        arr.status = [st]
        self._diag_pub.publish(arr)

    def _drive(self, pose, goal=None) -> bool:
        """One move_base goal; True when it succeeded. ``goal``: the pass (tool from feedback)."""
        from actionlib_msgs.msg import GoalStatus
        from move_base_msgs.msg import MoveBaseGoal

        def feedback(fb):
            p = fb.base_position.pose.position
            q = fb.base_position.pose.orientation
            self.last_pose = (p.x, p.y, yaw_from_quaternion_any_norm(q.x, q.y, q.z, q.w))
            if goal is not None:
                self.trace.append(self.last_pose)
                self._set_tool(tool_on(goal, p.x, p.y))
        self.client.send_goal(MoveBaseGoal(target_pose=self._pose_stamped(pose)), feedback_cb=feedback)
        timeout = self.rospy.Duration(self.goal_timeout) if self.goal_timeout > 0 else self.rospy.Duration(0)
        finished = self.client.wait_for_result(timeout)
        self._set_tool(False)
        if not finished:
            self.client.cancel_goal()
            self.rospy.logwarn("orchard_cover_node: goal (%.2f, %.2f) timed out after %.0f s: cancelled",
                               pose[0], pose[1], self.goal_timeout)
            return False
        if self.client.get_state() == GoalStatus.SUCCEEDED:
            return True
        # the server's reason (off the map, inside an obstacle, no valid command ...) is what the
        # operator needs to decide whether a retry can help
        self.rospy.logwarn("orchard_cover_node: goal (%.2f, %.2f) not reached: %s", pose[0], pose[1],
                           self.client.get_goal_status_text() or "no reason given")
        return False

    def run(self) -> int:
        rospy = self.rospy
        while not rospy.is_shutdown():
            k = self.progress.next_pass()
            if k is None:
                break
            self.current = k
            g = self.goals[k]
            rospy.loginfo("orchard_cover_node: pass %d/%d (rows %s)%s", k + 1, len(self.goals), g["rows"],
                          " (retry)" if self.progress.is_retry(k) else "")
            self.trace = []
            ok = self._drive(g["entry"]) and self._drive(g["exit"], g)
            if rospy.is_shutdown():
                break
            if ok:
                self.progress.mark_done(k, self._weeded(k))
            else:
                rospy.logwarn("orchard_cover_node: pass %d blocked", k + 1)
                self.progress.mark_blocked(k)
        if self.patch_missed and not self.progress.patched and not rospy.is_shutdown():
            self._patch()
        self.current = None
        self._diagnostics()
        s = self.progress.summary()
        if s["failed"]:
            rospy.logerr("orchard_cover_node: passes %s failed twice", [k + 1 for k in s["failed"]])
        rospy.loginfo("orchard_cover_node: job finished: %s", s)
        return 0 if not s["failed"] else 1


    def _weeded(self, k: int) -> dict:
        """The intervals the tool weeded along the feedback poses of the pass (route order ``k``;
        a patch: ``len(route items) + j`` of the patched route) just driven."""
        if self.route_obj is None or not self.trace:
            return {}
        from ..cover.patch import weeded_intervals, weeded_masks
        route = self._patched_route if k >= len(self.route_obj.items) else self.route_obj
        poses = _densify(np.asarray(self.trace, dtype=float))
        return weeded_intervals(route, weeded_masks(route, poses, np.full(len(poses), k)))

    def _patch(self):
        """The patch passes over the spans missed (``cover.patch``), once; the job's patch report."""
        from ..cover.patch import masks_from_intervals, patch_route, spans_from_masks
        from ..cover.route import with_patches
        rospy, route = self.rospy, self.route_obj
        spans = spans_from_masks(route, masks_from_intervals(route, self.progress.weeded), self.patch_min_length)
        report = {"missed": [sp.to_dict() for sp in spans], "planned": 0, "done": 0, "failed": 0}
        start = self.last_pose
        if start is None and self.goals:          # resumed with every pass done: where the last one ended
            start = tuple(self.goals[-1]["exit"])
        plan = None
        if spans and start is not None:
            try:
                plan = patch_route(route, spans, start)
            except ValueError as err:     # RouteError: no lane geometry for a patch
                report["error"] = str(err)
                rospy.logerr("orchard_cover_node: no patch passes: %s", err)
        if plan is not None:
            self._patched_route = with_patches(route, plan.route)
            goals = patch_goals(plan)
            report["planned"] = len(goals)
            for j, g in enumerate(goals):
                if rospy.is_shutdown():
                    return                       # not marked: a restart patches what is left
                self.current = f"patch {j + 1}/{len(goals)}"
                rospy.loginfo("orchard_cover_node: patch %d/%d (row %s, %.1f m)", j + 1, len(goals), g["rows"],
                              float(np.hypot(*np.diff(g["points"], axis=0).T).sum()))
                self.trace = []
                ok = all(self._drive(p) for p in g["gates"]) and self._drive(g["entry"]) and self._drive(g["exit"], g)
                if rospy.is_shutdown():
                    return
                if ok:
                    report["done"] += 1
                    self.progress.add_weeded(self._weeded(len(route.items) + j))
                else:
                    report["failed"] += 1
                    rospy.logwarn("orchard_cover_node: patch %d failed", j + 1)
        left = spans_from_masks(route, masks_from_intervals(route, self.progress.weeded), self.patch_min_length)
        report["still_missed"] = [sp.to_dict() for sp in left]
        self.progress.mark_patched(report)
        if left:
            rospy.logwarn("orchard_cover_node: still missed after the patches: %s",
                          ", ".join(f"row {sp.row} {sp.s0:.1f}-{sp.s1:.1f} m" for sp in left))


def main(argv=None):
    import rospy
    rospy.init_node("orchard_cover_node", argv=argv)
    try:
        node = CoverNode()
    except (KeyError, OSError, ValueError, RuntimeError) as err:
        rospy.logfatal(f"orchard_cover_node: {err}")
        return 2
    return node.run()


if __name__ == "__main__":
    sys.exit(main())
