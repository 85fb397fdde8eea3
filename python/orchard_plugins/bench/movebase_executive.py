"""The scenario benchmark through the real move_base (``orchard-nav bench --executive move_base``).

An episode here is what a robot runs: the simulator node (``orchard_sim_node``) with the
episode's world, obstacles, sensor, noise and seed on ``/clock`` faster than real time, a real
move_base with the configuration's planners and the shipped costmap / move_base configuration
(launch/move_base_sim.launch, the safety node included), and the route's waypoints sent one by
one on the ``move_base`` action. The simulator's ground truth (``~ground_truth``,
``~collisions``, ``~min_clearance``) is the judge, turned into the same per-episode figures as
the stand-in loop's (:func:`~.metrics.episode_figures_from_series`).

Process layout, so that ``--jobs N`` runs N episodes at once: each episode is one child process
(``python -m orchard_plugins.bench.movebase_executive episode SPEC OUT``) in a session of its
own, with the navigation workspace's ROS environment. It starts its own master on a free port of
127.0.0.1 (rospy allows one master and one ``init_node`` per process, hence the child), the
launch file, sends the goals and writes the raw series as JSON; the worker turns them into the
figures. Every wait is bounded: a master or a move_base that does not come up, or an episode
that overruns, ends as an ``error:...`` episode, and the worker kills the child's process
groups (also on SIGTERM, which is how the benchmark's Ctrl-C stops its workers).

The navigation stack comes from ``ORCHARD_MOVEBASE_SETUP`` (the setup.bash of the catkin
workspace with this package over the stack, as scripts/test.sh builds it; scripts/navigation.sh
builds the stack itself).
"""
from __future__ import annotations

import functools
import json
import math
import os
import pathlib
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, Dict, List, Optional, Sequence

__all__ = ["MoveBaseUnavailable", "STACKS", "EQUAL_TERMS", "setup_path", "movebase_env",
           "stack_of", "with_stock", "runnable_configs", "prepare", "sim_params", "run_one", "episode_main",
           "DEFAULT_RTF"]

#: [sim s per wall s] the simulator's pace: move_base, the costmaps and the safety node must
#: keep up with it on the machine's cores (docs: the wall time per episode and what limits it)
DEFAULT_RTF = 4.0
MASTER_TIMEOUT_S = 30.0   #: [s wall] for the episode's master to answer
STACK_TIMEOUT_S = 90.0    #: [s wall] for move_base's action server and the first ground truth
SETTLE_S = 2.0            #: [s sim] costmaps fill, the plugins' subscriptions connect

#: The same robot and limits for both stacks (ours: config/improved_dwa.yaml's limits), as
#: python/orchard_plugins/ros/compare_stock.py runs them.
EQUAL_TERMS = ["max_vel_x:=0.5", "max_vel_theta:=1.0", "acc_lim_x:=0.5", "acc_lim_theta:=1.5",
               "planner_frequency:=0.0"]
#: executive_planners name -> the launch arguments of its planners
STACKS = {
    "ours": [],
    "stock": ["global_planner:=global_planner/GlobalPlanner",
              "local_planner:=dwa_local_planner/DWAPlannerROS"],
}
#: the global planner's plan topic (for the tracking error when the reference is the plan)
PLAN_TOPICS = {"ours": "/move_base/ImprovedAStarPlanner/plan",
               "stock": "/move_base/GlobalPlanner/plan"}
#: the name of the configuration the executive adds when the file has no stock one
STOCK_CONFIG = "stock"


class MoveBaseUnavailable(RuntimeError):
    """No navigation stack to run move_base with (one-line message)."""


def setup_path() -> pathlib.Path:
    """The workspace's setup.bash from ``ORCHARD_MOVEBASE_SETUP``."""
    value = os.environ.get("ORCHARD_MOVEBASE_SETUP", "").strip()
    if not value:
        raise MoveBaseUnavailable(
            "--executive move_base needs the navigation stack: set ORCHARD_MOVEBASE_SETUP to the "
            "devel/setup.bash of a catkin workspace with orchard_plugins over it (scripts/test.sh "
            "builds one over scripts/navigation.sh's stack)")
    path = pathlib.Path(value)
    if not path.is_file():
        raise MoveBaseUnavailable(f"ORCHARD_MOVEBASE_SETUP={value}: no such file (the "
                                  f"devel/setup.bash of the workspace scripts/test.sh builds)")
    return path


@functools.lru_cache(maxsize=4)
def _sourced(setup: str) -> Dict[str, str]:
    """The environment the workspace's setup.bash makes (once per process: a worker runs many
    episodes, and sourcing takes about a second)."""
    try:
        out = subprocess.run(["bash", "-c", 'source "$0" && env -0', setup],
                             capture_output=True, timeout=60,
                             env={"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin"})
    except subprocess.TimeoutExpired:
        raise MoveBaseUnavailable(f"sourcing {setup} took over 60 s") from None
    if out.returncode != 0:
        last = (out.stderr.decode(errors="replace").strip().splitlines() or ["?"])[-1]
        raise MoveBaseUnavailable(f"sourcing {setup} failed: {last}")
    return dict(kv.split("=", 1) for kv in out.stdout.decode().split("\0") if "=" in kv)


def movebase_env(setup: Optional[pathlib.Path] = None, base: Optional[Dict[str, str]] = None
                 ) -> Dict[str, str]:
    """``base`` (default this process's environment) with the workspace's ROS environment on
    top: its package path (plus Debian's /usr/share), libraries and CMake prefixes. This
    checkout's orchard_plugins stays first on PYTHONPATH."""
    import orchard_plugins

    setup = setup or setup_path()
    ws = _sourced(str(setup))
    env = dict(os.environ if base is None else base)
    for k in ("LD_LIBRARY_PATH", "CMAKE_PREFIX_PATH", "PKG_CONFIG_PATH", "ROS_DISTRO",
              "ROS_VERSION", "ROS_ETC_DIR", "ROS_ROOT", "ROS_PYTHON_VERSION"):
        if k in ws:
            env[k] = ws[k]
    # The workspace's path only: it holds this package (a link to the checkout), and the checkout
    # named once more would make roslaunch find every launch file twice (rospack's and catkin's).
    pkg_paths = ws.get("ROS_PACKAGE_PATH", "").split(os.pathsep) + ["/usr/share"]
    env["ROS_PACKAGE_PATH"] = os.pathsep.join(dict.fromkeys(p for p in pkg_paths if p))
    pkg_parent = str(pathlib.Path(orchard_plugins.__file__).resolve().parents[1])
    py = [pkg_parent] + ws.get("PYTHONPATH", "").split(os.pathsep)
    env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(p for p in py if p))
    env["PATH"] = os.pathsep.join([env.get("PATH", "/usr/bin:/bin")] + ws.get("PATH", "").split(os.pathsep))
    return env


# --------------------------------------------------------------------------- configurations
def stack_of(scenario, config: str) -> str:
    """The planners ``config`` runs in move_base ("ours" or "stock"); ValueError for a
    configuration move_base cannot run as the file means it (a preset or planner parameters
    the shipped YAML does not have, perfect perception)."""
    pc = scenario.configs[config]
    stack = getattr(pc, "executive_planners", None) or "ours"
    if stack == "stock":
        return stack
    why = []
    if pc.preset is not None:
        why.append(f"preset {pc.preset}")
    if any(pc.planners.get(s) for s in pc.planners):
        why.append("planner parameters")
    if pc.perception == "ground_truth":
        why.append("perception: ground_truth")
    if pc.safety_layer is False:
        why.append("safety_layer: false")
    if why:
        raise ValueError(f"{scenario.source}: configuration {config} sets {', '.join(why)}, which "
                         f"the move_base executive does not apply (it runs the shipped config/*.yaml)")
    return stack


def with_stock(scenario):
    """The scenario with a ``stock`` configuration (``executive_planners: stock``) added when
    the file has no configuration of the stock planners: each move_base table gets its stock
    row on the same seeds."""
    import dataclasses

    from .scenario import PlannerConfig

    if any(getattr(pc, "executive_planners", None) == "stock" for pc in scenario.configs.values()):
        return scenario
    name = STOCK_CONFIG
    while name in scenario.configs:
        name += "_"
    configs = dict(scenario.configs)
    configs[name] = PlannerConfig(name, executive_planners="stock")
    return dataclasses.replace(scenario, configs=configs)


def runnable_configs(scenario, names: Optional[Sequence[str]]):
    """(configurations to run, the ones left out): the named ones (each must be runnable), or
    every runnable one of the file (``scenario`` as :func:`with_stock` returns it)."""
    if names:
        for n in names:
            if n not in scenario.configs:
                raise ValueError(f"{scenario.source}: configs: no configuration named {n} (the "
                                 f"file has {', '.join(c for c in scenario.configs)})")
            stack_of(scenario, n)
        return list(dict.fromkeys(names)), []
    run, skipped = [], []
    for n in scenario.configs:
        try:
            stack_of(scenario, n)
            run.append(n)
        except ValueError:
            skipped.append(n)
    return run, skipped


def prepare(scenario, names: Optional[Sequence[str]]):
    """What ``bench --executive move_base`` runs: (scenario with its stock configuration,
    configuration names, the file's configurations left out); MoveBaseUnavailable without a
    navigation stack, ValueError for a configuration move_base cannot run."""
    setup_path()
    scenario = with_stock(scenario)
    run, skipped = runnable_configs(scenario, names)
    return scenario, run, skipped


# --------------------------------------------------------------------------- one episode
def sim_params(scenario, seed: int) -> Dict[str, Any]:
    """The simulator node's private parameters of one episode: the scenario's world, robot,
    lidar and obstacles, the route's start and the seed (its streams draw what the stand-in
    loop's draw from the same seed)."""
    # A null field (S5's meet_time) is the spec's default; the parameter server cannot hold None.
    obstacles = [{k: v for k, v in dict(o).items() if v is not None} for o in scenario.obstacles]
    return {"world": dict(scenario.world), "robot": dict(scenario.robot),
            "lidar": dict(scenario.sensor), "start": [float(v) for v in scenario.route.start],
            "seed": int(seed), "obstacles": obstacles,
            "noise": bool(scenario.sim.get("noise", True)) if isinstance(scenario.sim, dict) else True}


def _kill_tree(proc, grace: float = 10.0) -> None:
    """SIGINT to the child's process group (roscore and roslaunch shut their nodes down), then
    SIGKILL to it and to every process started under it."""
    if proc is None:
        return
    from ..ros.compare_stock import children

    def tree(pid):
        out = [pid]
        for c in children(pid):
            out += tree(c)
        return out

    pids = tree(proc.pid)
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGINT)
            proc.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            pass
        except ProcessLookupError:
            pass
    for pid in [proc.pid] + pids:
        try:
            os.killpg(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            os.kill(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        pass


def run_one(scenario, config: str, seed: int, *, rtf: Optional[float] = None,
            keep_dir: Optional[str] = None):
    """One episode through move_base: (figures, trace or None, decision_ms, None); an episode
    that could not be run raises (the runner keeps it as ``error:...``). ``rtf``: the
    simulator's pace (None: ``ORCHARD_MOVEBASE_RTF``, which ``bench --rtf`` sets for its
    workers, or :data:`DEFAULT_RTF`)."""
    import numpy as np

    if rtf is None:
        rtf = float(os.environ.get("ORCHARD_MOVEBASE_RTF") or DEFAULT_RTF)

    stack = stack_of(scenario, config)
    setup = setup_path()
    env = movebase_env(setup)
    work = pathlib.Path(keep_dir or tempfile.mkdtemp(prefix="orchard_movebase_"))
    work.mkdir(parents=True, exist_ok=True)
    spec = {"sim": sim_params(scenario, seed), "goals": [list(map(float, p)) for p in scenario.route.poses()],
            "launch_args": STACKS[stack] + EQUAL_TERMS, "plan_topic": PLAN_TOPICS[stack],
            "rtf": float(rtf), "sim_limit": float(scenario.time_limit()),
            "goal_tolerance_xy": float(scenario.goal_tolerance_xy)}
    (work / "spec.json").write_text(json.dumps(spec))
    out = work / "result.json"
    # the sim-time limit at the pace asked, the bring-up, and a margin for a slow machine
    wall_limit = MASTER_TIMEOUT_S + STACK_TIMEOUT_S + 3.0 * spec["sim_limit"] / spec["rtf"] + 60.0
    log = open(work / "episode.log", "wb")
    proc = subprocess.Popen([sys.executable, "-m", "orchard_plugins.bench.movebase_executive",
                             "episode", str(work / "spec.json"), str(out)],
                            env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                            start_new_session=True)
    old = None
    if threading.current_thread() is threading.main_thread():
        def on_term(signum, frame):  # the benchmark stops its workers with SIGTERM
            _kill_tree(proc, grace=3.0)
            raise SystemExit(143)
        old = signal.signal(signal.SIGTERM, on_term)
    try:
        try:
            proc.wait(timeout=wall_limit)
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"the episode overran {wall_limit:.0f} s wall (see {work}/episode.log)") from None
    finally:
        _kill_tree(proc)
        log.close()
        if old is not None:
            signal.signal(signal.SIGTERM, old)
    if not out.is_file():
        tail = (work / "episode.log").read_text(errors="replace").strip().splitlines()[-1:] or ["?"]
        raise RuntimeError(f"no result (exit {proc.returncode}): {tail[0][:300]} (see {work}/episode.log)")
    rec = json.loads(out.read_text())
    if rec.get("error"):
        raise RuntimeError(f"{rec['error']} (see {work})")
    figures, trace = figures_from_record(scenario, rec)
    if keep_dir is None and figures.get("outcome") == "success":
        import shutil

        shutil.rmtree(work, ignore_errors=True)
    else:
        figures["log_dir"] = str(work)
    return figures, trace, np.asarray(rec.get("decision_ms", []), dtype=float), None


def figures_from_record(scenario, rec):
    """The figures of one episode from its raw record (ground truth at the simulator's odom
    rate, cmd_vel, the simulator's running least clearances, the move_base results)."""
    import numpy as np

    from .metrics import episode_figures_from_series
    from .sim_adapter import reference_polyline
    from orchard_plugins.analysis.metrics import cumulative_distance

    tr = np.asarray(rec["truth"], dtype=float).reshape(-1, 6)   # t, x, y, yaw, v, w
    t = tr[:, 0]
    xy = tr[:, 1:3]
    cmd = np.asarray(rec["cmd"], dtype=float).reshape(-1, 3)     # t, v, w
    v_cmd = np.interp(t, cmd[:, 0], cmd[:, 1]) if len(cmd) else np.zeros_like(t)
    w_cmd = np.interp(t, cmd[:, 0], cmd[:, 2]) if len(cmd) else np.zeros_like(t)
    ref = reference_polyline(scenario)
    lateral = _distance_to(xy, ref) if ref is not None else np.full(len(t), np.nan)
    plans = [(float(pt), np.asarray(pts, dtype=float).reshape(-1, 2)) for pt, pts in rec.get("plans") or []]
    plans = [(pt, pts) for pt, pts in plans if len(pts) >= 2]
    plan = plans[-1][1] if plans else np.zeros((0, 2))
    if plans:   # to the plan in force at each sample (the first one before it came)
        path_d = np.full(len(t), np.nan)
        starts = [pt for pt, _ in plans]
        idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(plans) - 1)
        for i, (_, pts) in enumerate(plans):
            sel = idx == i
            if sel.any():
                path_d[sel] = _distance_to(xy[sel], pts)
    else:
        path_d = lateral if ref is not None else np.full(len(t), np.nan)
    if ref is None:
        lateral = path_d
    clear = np.asarray(rec["clearance"], dtype=float).reshape(-1, 3)   # t, trunk, object (running minima)
    trunk = np.interp(t, clear[:, 0], clear[:, 1]) if len(clear) else np.full(len(t), np.inf)
    obj = np.interp(t, clear[:, 0], clear[:, 2]) if len(clear) else np.full(len(t), np.inf)
    distance = float(cumulative_distance(xy)[-1]) if len(xy) > 1 else 0.0
    goal = scenario.route.poses()[-1]
    err = float(math.hypot(xy[-1, 0] - goal[0], xy[-1, 1] - goal[1])) if len(xy) else math.inf
    collisions = int(rec.get("collisions", 0))
    states = rec.get("states", [])
    reached = bool(states) and len(states) == len(scenario.route.poses()) and all(s == "SUCCEEDED" for s in states)
    elapsed = float(rec.get("elapsed", math.nan))
    if collisions:
        outcome = "collision"
        cause = "collision:trunk" if np.nanmin(trunk) <= 0.0 else "collision:obstacle"
    elif reached and elapsed <= scenario.time_limit():
        # move_base judges the goal on its pose estimate, as the stand-in loop does; the true
        # distance to the goal is the figure goal_error_m beside it
        outcome = cause = "success"
    elif states and states[-1] not in ("SUCCEEDED", "TIMEOUT"):
        outcome, cause = "move_base", f"move_base:{states[-1].lower()}: {rec.get('text', '')}".rstrip(": ")
    else:
        outcome = cause = "timeout"
    static_only = all(o.get("kind") == "parked" for o in scenario.obstacles) and scenario.obstacles
    safety = dict(step_t=t, trunk=trunk, static=obj if static_only else None, person=None, approach=None)
    figs = episode_figures_from_series(
        t=t, lateral_distance=lateral, path_distance=path_d, w_cmd=w_cmd, w_actual=tr[:, 5],
        v_cmd=v_cmd, decision_ms=[], clearance=trunk, obstacle_clearance=obj,
        distance_m=distance, outcome=outcome, cause=cause,
        time_to_goal_s=elapsed if outcome == "success" else None, replans=int(rec.get("replans", 0)),
        success=outcome == "success", safety=safety, floors=getattr(scenario, "safety", None))
    # The simulator node publishes running minima, not each step's clearance: the least values
    # and the floors are right, the time spent under a floor is not known here.
    for k in list(figs):
        if k.startswith("time_under_"):
            figs[k] = None
    figs.update(outcome=outcome, cause=cause, goal_error_m=err, wall_episode_s=rec.get("wall"),
                bringup_wall_s=(rec.get("timing") or {}).get("stack_up"),
                real_time_factor=(elapsed / rec["wall"]) if rec.get("wall") else None)
    trace = {"seed": int(rec.get("seed", 0)), "outcome": outcome, "cause": cause, "t": t,
             "x": xy[:, 0], "y": xy[:, 1], "s": cumulative_distance(xy) if len(xy) else np.zeros(0),
             "lateral": lateral, "v_cmd": v_cmd, "w_cmd": w_cmd, "v_act": tr[:, 4], "w_act": tr[:, 5],
             "plans": [plan] if len(plan) else [], "obstacles": np.zeros((0, 0, 2)), "obstacle_radii": [],
             "trunks": np.zeros((0, 3)), "boxes": [], "bounds": (0.0, 0.0, float(np.nanmax(xy[:, 0], initial=1.0)),
                                                             float(np.nanmax(xy[:, 1], initial=1.0)))}
    return figs, trace


def _distance_to(xy, poly):
    """Distance of each point to the polyline ``poly`` (N, 2)."""
    import numpy as np

    a, b = poly[:-1], poly[1:]
    ab = b - a
    L2 = np.maximum((ab ** 2).sum(axis=1), 1e-12)
    p = xy[:, None, :]
    u = np.clip(((p - a) * ab).sum(axis=2) / L2, 0.0, 1.0)
    q = a + u[..., None] * ab
    return np.sqrt(((p - q) ** 2).sum(axis=2)).min(axis=1)


# --------------------------------------------------------------------------- the child
def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


_STATE_NAMES = {0: "PENDING", 1: "ACTIVE", 2: "PREEMPTED", 3: "SUCCEEDED", 4: "ABORTED",
                5: "REJECTED", 6: "PREEMPTING", 7: "RECALLING", 8: "RECALLED", 9: "LOST"}


class Recorder:
    """The simulator's ground truth, clearances, collisions, the commands and the plan."""

    def __init__(self, rospy, plan_topic):
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry, Path
        from std_msgs.msg import Float64MultiArray, UInt32

        self.rospy = rospy
        self.lock = threading.Lock()
        self.truth: List[list] = []
        self.cmd: List[list] = []
        self.clear: List[list] = []
        self.collisions = 0
        self.plans: List[list] = []   # [t sim, [[x, y], ...]] each plan as it came
        self.recording = False
        self.subs = [rospy.Subscriber("/orchard_sim/ground_truth", Odometry, self._on_truth, queue_size=100),
                     rospy.Subscriber("/orchard_sim/collisions", UInt32, self._on_coll),
                     rospy.Subscriber("/orchard_sim/min_clearance", Float64MultiArray, self._on_clear, queue_size=100),
                     rospy.Subscriber("/cmd_vel", Twist, self._on_cmd, queue_size=100),
                     rospy.Subscriber(plan_topic, Path, self._on_plan, queue_size=5)]
        self.last = None

    def _on_truth(self, m):
        p, q = m.pose.pose.position, m.pose.pose.orientation
        row = [m.header.stamp.to_sec(), p.x, p.y, 2.0 * math.atan2(q.z, q.w),
               m.twist.twist.linear.x, m.twist.twist.angular.z]
        with self.lock:
            self.last = row
            if self.recording:
                self.truth.append(row)

    def _on_coll(self, m):
        self.collisions = int(m.data)

    def _on_clear(self, m):
        if len(m.data) >= 2 and self.last is not None:
            with self.lock:
                if self.recording:
                    self.clear.append([self.last[0], m.data[0], m.data[1]])

    def _on_cmd(self, m):
        with self.lock:
            if self.recording and self.last is not None:
                # stamped with the simulator's time: this node may have read /use_sim_time
                # before roslaunch set it, and its own clock is then the wall's
                self.cmd.append([self.last[0], m.linear.x, m.angular.z])

    def _on_plan(self, m):
        with self.lock:
            if self.recording and m.poses and self.last is not None:
                self.plans.append([self.last[0],
                                   [[ps.pose.position.x, ps.pose.position.y] for ps in m.poses]])


def episode_main(spec_path: str, out_path: str) -> int:
    """The child process of one episode: its master, the launch file, the goals, the record."""
    spec = json.loads(pathlib.Path(spec_path).read_text())
    work = pathlib.Path(spec_path).parent
    result: Dict[str, Any] = {"seed": spec["sim"]["seed"]}
    timing = {"start": time.monotonic()}   # [s wall] where an episode's wall time goes
    procs = []
    terminated = []

    def on_term(signum, frame):
        terminated.append(signum)
        raise SystemExit(143)

    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGINT, on_term)
    try:
        port = _free_port()
        uri = f"http://127.0.0.1:{port}"
        home = work / "ros_home"
        home.mkdir(exist_ok=True)
        os.environ.update(ROS_MASTER_URI=uri, ROS_IP="127.0.0.1", ROS_HOSTNAME="127.0.0.1",
                          ROS_HOME=str(home), ROS_LOG_DIR=str(home / "log"))
        import rosgraph

        core_log = open(work / "roscore.log", "wb")
        procs.append(subprocess.Popen(["roscore", "-p", str(port)], stdout=core_log, stderr=subprocess.STDOUT,
                                      stdin=subprocess.DEVNULL, start_new_session=True))
        master = rosgraph.Master("/orchard_bench_probe", master_uri=uri)
        deadline = time.monotonic() + MASTER_TIMEOUT_S
        while True:
            try:
                if master.is_online():
                    break
            except Exception:
                pass
            if procs[0].poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"the ROS master did not come up on {uri} within "
                                   f"{MASTER_TIMEOUT_S:g} s (roscore exit {procs[0].poll()})")
            time.sleep(0.1)
        import yaml

        world = work / "world.yaml"
        world.write_text(yaml.safe_dump(spec["sim"], sort_keys=False))
        launch_log = open(work / "roslaunch.log", "wb")
        procs.append(subprocess.Popen(
            ["roslaunch", "orchard_plugins", "move_base_sim.launch", f"world_file:={world}",
             f"real_time_factor:={spec['rtf']}"] + list(spec["launch_args"]),
            stdout=launch_log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True))
        timing["launch"] = time.monotonic()
        result.update(drive(spec, procs[-1], timing))
        timing["driven"] = time.monotonic()
    except SystemExit:
        result["error"] = "interrupted"
        raise
    except Exception as exc:
        result["error"] = f"{type(exc).__name__}: {exc}"
    finally:
        result["timing"] = {k: v - timing["start"] for k, v in timing.items()}
        tmp = pathlib.Path(out_path + ".tmp")
        tmp.write_text(json.dumps(result))
        os.replace(tmp, out_path)
        for p in reversed(procs):
            _kill_tree(p, grace=0.5)   # nothing of the episode is kept: no need to wait long
        timing["stopped"] = time.monotonic()
        (work / "timing.json").write_text(json.dumps({k: v - timing["start"] for k, v in timing.items()}))
    return 0


def drive(spec, launch, timing) -> Dict[str, Any]:
    """Send the route's goals one by one on move_base's action and record until the last one
    ends, the sim-time limit passes or the launch dies."""
    import rospy
    import actionlib
    from actionlib_msgs.msg import GoalStatus
    from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

    from orchard_plugins.se2 import quaternion_from_yaw

    rospy.init_node("orchard_bench_executive", anonymous=True, disable_signals=True)
    rec = Recorder(rospy, spec["plan_topic"])
    client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    deadline = time.monotonic() + STACK_TIMEOUT_S
    while not client.wait_for_server(rospy.Duration(1.0)) or rec.last is None:
        if launch.poll() is not None:
            raise RuntimeError(f"roslaunch exited ({launch.returncode}) before move_base came up")
        if time.monotonic() > deadline:
            raise RuntimeError(f"move_base or the simulator did not come up within {STACK_TIMEOUT_S:g} s")
        time.sleep(0.1)
    timing["stack_up"] = time.monotonic()
    t_ready = rec.last[0]
    wall_deadline = time.monotonic() + 60.0
    while rec.last[0] - t_ready < SETTLE_S:   # sim seconds
        if time.monotonic() > wall_deadline or launch.poll() is not None:
            raise RuntimeError("the simulator's clock stopped while the costmaps filled")
        time.sleep(0.05)
    with rec.lock:
        rec.recording = True
        t0 = rec.last[0]
        rec.truth.append(list(rec.last))
    wall0 = time.monotonic()
    states, text = [], ""
    limit = float(spec["sim_limit"])
    # bounded in wall time too: a simulator that stalls must not hang the episode
    wall_limit = 3.0 * limit / float(spec["rtf"]) + 30.0
    for gx, gy, gyaw in spec["goals"]:
        g = MoveBaseGoal()
        g.target_pose.header.frame_id = "map"
        g.target_pose.header.stamp = rospy.Time(0)   # the latest transform (see Recorder._on_cmd)
        g.target_pose.pose.position.x, g.target_pose.pose.position.y = gx, gy
        q = g.target_pose.pose.orientation
        q.x, q.y, q.z, q.w = quaternion_from_yaw(gyaw if math.isfinite(gyaw) else 0.0)
        client.send_goal(g)
        state = None
        while True:
            s = client.get_state()
            if s not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                state = _STATE_NAMES.get(s, str(s))
                break
            if (rec.last[0] - t0 > limit or launch.poll() is not None
                    or time.monotonic() - wall0 > wall_limit or rec.collisions):
                client.cancel_goal()
                state = "TIMEOUT" if launch.poll() is None else "LAUNCH_DIED"
                break
            time.sleep(0.05)
        states.append(state)
        text = client.get_goal_status_text()
        if state != "SUCCEEDED":
            break
    t_end = rec.last[0]
    time.sleep(0.3)   # the last collision / clearance messages
    with rec.lock:
        rec.recording = False
        return {"truth": rec.truth, "cmd": rec.cmd, "clearance": rec.clear,
                "collisions": rec.collisions, "plans": rec.plans,
                "replans": max(0, len(rec.plans) - len(states)),
                "states": states, "text": text, "elapsed": t_end - t0,
                "wall": time.monotonic() - wall0}


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if len(argv) == 3 and argv[0] == "episode":
        return episode_main(argv[1], argv[2])
    print("usage: python -m orchard_plugins.bench.movebase_executive episode SPEC.json OUT.json",
          file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
