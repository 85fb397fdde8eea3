"""The project's move_base plugins against the stock ones on equal terms, in the ROS simulator.

Run by hand where the navigation stack is built (docs/ros.md, "How to verify"), not in CI::

    source <workspace B>/devel/setup.bash
    python -m orchard_plugins.ros.compare_stock --out /tmp/compare

Each run is one ``roslaunch orchard_plugins move_base_sim.launch`` (simulator node + a real
move_base) on a roscore this script starts on 127.0.0.1 and stops at the end. Both stacks get the
same launch arguments for the robot and its limits (the costmaps' footprint, ``max_vel_x``,
``max_vel_theta``, ``acc_lim_x``, ``acc_lim_theta``, ``planner_frequency``); only the two planner
plugins differ. The routes:

- ``lattice``: the 40 x 20 m lattice of config/sim_orchard_40x20.yaml, (1, 2) -> (39, 18);
- ``crosser``: alley 0 of that lattice, (1, 2) -> (20, 2), a person (r 0.2 m, 0.4 m/s) crossing
  through the inter-tree gap at x = 9 when the robot is 3 s from it;
- ``parked``: the same alley with a parked 1.5 x 1.2 m tractor at (9, 2) that is not in the map.

The documented failing stock configuration (``stock-r046``: no footprint, robot_radius 0.46 m,
planner_frequency 1 Hz) is run on the lattice as well; ``--stacks ours-v05`` runs ours at
``target_vel_x`` 0.5 m/s, the stock DWA's speed (not in the default set). Reported per run, from the simulator's
ground truth (``/orchard_sim/ground_truth``, ``~collisions``, ``~min_clearance``): the
move_base result, time to goal [s sim], distance [m], total rotation [rad], the true minimum
clearance of the footprint rectangle to a trunk and to any other object [m], collisions.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

import yaml

from ..se2 import quaternion_from_yaw, wrap_angle

__all__ = ["ROUTES", "STACKS", "children", "stop_launch", "run_all", "main"]

#: The lattice world of move_base_sim.launch (config/sim_orchard_40x20.yaml).
LATTICE_WORLD = {"rows": 10, "trees_per_row": 19, "row_spacing": 2.0, "plant_spacing": 2.0,
                 "trunk_diameter": 0.15, "headland_x": 2.0, "headland_y": 1.0, "resolution": 0.05}

#: route name -> (simulator parameters beyond the world, goal x, y, yaw, sim-time limit [s]).
ROUTES = {
    "lattice": ({}, (39.0, 18.0, 0.0), 400.0),
    "crosser": ({"obstacles": [{"kind": "crosser", "name": "person", "alley": 0, "x": 9.0,
                                "side": 1, "radius": 0.2, "speed": 0.4, "meet_time": 3.0}]},
                (20.0, 2.0, 0.0), 200.0),
    "parked": ({"world": {"extra_objects": [{"name": "tractor", "x": 9.0, "y": 2.0, "length": 1.5,
                                             "width": 1.2, "known": False}]}},
               (20.0, 2.0, 0.0), 250.0),
}

#: The same robot and limits for both stacks (ours: config/improved_dwa.yaml's limits; the stock
#: DWA's own max_vel_x default would be 0.55 m/s); planner_frequency as config/move_base.yaml.
EQUAL_TERMS = ["max_vel_x:=0.5", "max_vel_theta:=1.0", "acc_lim_x:=0.5", "acc_lim_theta:=1.5",
               "planner_frequency:=0.0"]
_STOCK = ["global_planner:=global_planner/GlobalPlanner",
          "local_planner:=dwa_local_planner/DWAPlannerROS"]

#: stack name -> (launch arguments, routes it runs, what it is).
STACKS = {
    "ours": (EQUAL_TERMS, ("lattice", "crosser", "parked"),
             "orchard_plugins/ImprovedAStarPlanner + ImprovedDWAPlanner"),
    "stock": (_STOCK + EQUAL_TERMS, ("lattice", "crosser", "parked"),
              "global_planner/GlobalPlanner + dwa_local_planner/DWAPlannerROS"),
    # Ours at the stock DWA's speed: target_vel_x (ours only; 0.3 m/s in improved_dwa.yaml) at
    # the shared max_vel_x.
    "ours-v05": (EQUAL_TERMS + ["target_vel_x:=0.5"], ("lattice", "crosser", "parked"),
                 "orchard_plugins at target_vel_x 0.5 m/s"),
    # The configuration docs/ros.md reported spinning / "Robot is oscillating" with.
    "stock-r046": (_STOCK + ['footprint:=[]', "robot_radius:=0.46", "planner_frequency:=1.0"],
                   ("lattice",), "stock, no footprint, robot_radius 0.46 m, planner_frequency 1 Hz, "
                                 "the stock DWA's own limits"),
}


_STATES = {2: "PREEMPTED", 3: "SUCCEEDED", 4: "ABORTED", 5: "REJECTED", 8: "RECALLED"}


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def children(pid):
    """PIDs of the processes whose parent is `pid` (from /proc)."""
    out = []
    for stat in pathlib.Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def stop_launch(proc, grace=20.0):
    """SIGINT to the process group, then SIGKILL; the nodes roslaunch put in sessions of their
    own are collected first and killed after."""
    nodes = children(proc.pid)
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    for pid in nodes:
        try:
            os.kill(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


class Roscore:
    """`roscore -p <free port>` on 127.0.0.1 for the script's lifetime."""

    def __init__(self, home: pathlib.Path):
        port = _free_port()
        self.uri = "http://127.0.0.1:%d" % port
        os.environ.update(ROS_MASTER_URI=self.uri, ROS_IP="127.0.0.1", ROS_HOSTNAME="127.0.0.1",
                          ROS_HOME=str(home), ROS_LOG_DIR=str(home / "log"))
        self.log = open(home / "roscore.log", "wb")
        self.proc = subprocess.Popen(["roscore", "-p", str(port)], stdout=self.log,
                                     stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                     start_new_session=True)
        import rosgraph
        master = rosgraph.Master("/compare_stock_probe", master_uri=self.uri)
        deadline = time.monotonic() + 30.0
        while not master.is_online():
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("roscore did not come up on %s (see %s)" % (self.uri, home / "roscore.log"))
            time.sleep(0.1)

    def stop(self):
        stop_launch(self.proc, grace=15.0)
        self.log.close()


class Probe:
    """The script's view of one run: ground truth integrated after the goal, the simulator's
    clearances and collisions."""

    def __init__(self, rospy):
        from nav_msgs.msg import Odometry
        from std_msgs.msg import Float64MultiArray, UInt32
        self.lock = threading.Lock()
        self.truth = None     # (t, x, y, yaw) of the last message
        self.active = False   # integrate distance / rotation
        self.distance = 0.0
        self.rotation = 0.0
        self.clearance = (math.inf, math.inf)
        self.collisions = 0
        self.subs = [rospy.Subscriber("/orchard_sim/ground_truth", Odometry, self._on_truth, queue_size=50),
                     rospy.Subscriber("/orchard_sim/min_clearance", Float64MultiArray, self._on_clear),
                     rospy.Subscriber("/orchard_sim/collisions", UInt32, self._on_coll)]

    def _on_truth(self, m):
        p, q = m.pose.pose.position, m.pose.pose.orientation
        yaw = 2.0 * math.atan2(q.z, q.w)
        cur = (m.header.stamp.to_sec(), p.x, p.y, yaw)
        with self.lock:
            if self.active and self.truth is not None:
                _, x0, y0, a0 = self.truth
                self.distance += math.hypot(p.x - x0, p.y - y0)
                self.rotation += abs(wrap_angle(yaw - a0))
            self.truth = cur

    def _on_clear(self, m):
        if len(m.data) >= 2:
            self.clearance = (m.data[0], m.data[1])

    def _on_coll(self, m):
        self.collisions = int(m.data)

    def close(self):
        for s in self.subs:
            s.unregister()


def _world_file(route: str, seed: int, out: pathlib.Path) -> pathlib.Path:
    extra, _, _ = ROUTES[route]
    params = {"world": dict(LATTICE_WORLD), "start": [1.0, 2.0, 0.0], "seed": seed}
    params["world"].update(extra.get("world", {}))
    if "obstacles" in extra:
        params["obstacles"] = extra["obstacles"]
    path = out / f"world_{route}.yaml"
    path.write_text(yaml.safe_dump(params, sort_keys=False))
    return path


def run_one(rospy, stack: str, route: str, out: pathlib.Path, rtf: float, noise: bool, seed: int,
            extra_args=()):
    """One roslaunch, one goal: the row of the table as a dict."""
    import actionlib
    from actionlib_msgs.msg import GoalStatus
    from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

    args, _, _ = STACKS[stack]
    _, goal_xyz, limit = ROUTES[route]
    world = _world_file(route, seed, out)
    log_path = out / f"{stack}_{route}.log"
    log = open(log_path, "wb")
    cmd = ["roslaunch", "--wait", "orchard_plugins", "move_base_sim.launch", f"world_file:={world}",
           f"real_time_factor:={rtf}", f"noise:={'true' if noise else 'false'}", *args, *extra_args]
    row = {"stack": stack, "route": route, "args": " ".join(args + list(extra_args))}
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                            start_new_session=True)
    probe = Probe(rospy)
    try:
        client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        deadline = time.monotonic() + 120.0
        while not client.wait_for_server(rospy.Duration(1.0)):
            if proc.poll() is not None or time.monotonic() > deadline:
                row.update(result="move_base did not come up", success=False)
                return row
        while probe.truth is None:
            if time.monotonic() > deadline:
                row.update(result="no ground truth", success=False)
                return row
            time.sleep(0.1)
        time.sleep(3.0)  # the planners' scan / odom subscriptions connect, costmaps fill
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = "map"
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = goal_xyz[0], goal_xyz[1]
        q = goal.target_pose.pose.orientation
        q.x, q.y, q.z, q.w = quaternion_from_yaw(goal_xyz[2])
        with probe.lock:
            t0 = probe.truth[0]
            probe.active = True
        client.send_goal(goal)
        state = GoalStatus.PENDING
        timed_out = False
        while True:
            state = client.get_state()
            if state not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                break
            with probe.lock:
                t = probe.truth[0]
            if t - t0 > limit or proc.poll() is not None:
                timed_out = True
                client.cancel_goal()
                break
            time.sleep(0.2)
        with probe.lock:
            t, x, y, _ = probe.truth
            probe.active = False
        text = client.get_goal_status_text()
        success = state == GoalStatus.SUCCEEDED
        if timed_out:
            result = "no result after %.0f s" % limit if proc.poll() is None else "launch ended"
        elif success:
            result = "Goal reached"
        else:
            result = "%s: %s" % (_STATES.get(state, str(state)), text)
        time.sleep(0.5)  # the last clearance / collision messages
        row.update(result=result, success=success, time=t - t0, distance=probe.distance,
                   rotation=probe.rotation, final=(x, y),
                   goal_error=math.hypot(x - goal_xyz[0], y - goal_xyz[1]),
                   trunk_clearance=probe.clearance[0], object_clearance=probe.clearance[1],
                   collisions=probe.collisions)
        return row
    finally:
        probe.close()
        stop_launch(proc)
        log.close()
        time.sleep(2.0)


def _fmt(v, spec):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, spec)


def markdown(rows) -> str:
    lines = ["| route | stack | result | time [s] | distance [m] | rotation [rad] | "
             "min trunk clearance [m] | min object clearance [m] | collisions |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["route"], r["stack"], r["result"], _fmt(r.get("time"), ".1f"),
            _fmt(r.get("distance"), ".1f"), _fmt(r.get("rotation"), ".1f"),
            _fmt(r.get("trunk_clearance"), ".2f"), _fmt(r.get("object_clearance"), ".2f"),
            r.get("collisions", "-")))
    return "\n".join(lines)


def run_all(stacks, routes, out: pathlib.Path, rtf: float, noise: bool, seed: int):
    import rospy
    home = pathlib.Path(tempfile.mkdtemp(prefix="compare_stock_"))
    core = Roscore(home)
    rows = []
    try:
        rospy.init_node("compare_stock", anonymous=True, disable_signals=True)
        for route in routes:
            for stack in stacks:
                if route not in STACKS[stack][1]:
                    continue
                print("[compare_stock] %s on %s ..." % (stack, route), flush=True)
                row = run_one(rospy, stack, route, out, rtf, noise, seed)
                print("[compare_stock]   %s" % json.dumps(row), flush=True)
                rows.append(row)
                (out / "results.json").write_text(json.dumps(rows, indent=1))
    finally:
        rospy.signal_shutdown("done")
        core.stop()
        shutil.rmtree(home, ignore_errors=True)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m orchard_plugins.ros.compare_stock",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--stacks", default="ours,stock,stock-r046",
                    help="comma-separated, of %s" % ", ".join(STACKS))
    ap.add_argument("--routes", default="lattice,crosser,parked",
                    help="comma-separated, of %s" % ", ".join(ROUTES))
    ap.add_argument("--out", default="compare_stock_out", help="folder for logs, worlds, results.json")
    ap.add_argument("--rtf", type=float, default=1.0, help="simulator real-time factor")
    ap.add_argument("--no-noise", action="store_true", help="simulator without noise")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    stacks = [s for s in a.stacks.split(",") if s]
    routes = [r for r in a.routes.split(",") if r]
    bad = [s for s in stacks if s not in STACKS] + [r for r in routes if r not in ROUTES]
    if bad:
        ap.error("unknown stack or route: %s" % ", ".join(bad))
    if not (math.isfinite(a.rtf) and 0.1 <= a.rtf <= 10.0):
        ap.error("--rtf must be in [0.1, 10]")
    if shutil.which("roslaunch") is None or shutil.which("roscore") is None:
        print("roslaunch / roscore not found", file=sys.stderr)
        return 2
    found = subprocess.run(["rospack", "find", "move_base"], capture_output=True, text=True)
    if found.returncode != 0:
        print("move_base is not on ROS_PACKAGE_PATH: source the navigation workspace (docs/ros.md)",
              file=sys.stderr)
        return 2
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = run_all(stacks, routes, out, a.rtf, not a.no_noise, a.seed)
    table = markdown(rows)
    (out / "table.md").write_text(table + "\n")
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
