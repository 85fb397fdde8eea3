"""`orchard_cover_node` covers a 4-row block through the real move_base with the package's
plugins (move_base_sim.launch + cover.launch), is killed in the middle of the job, is restarted
and finishes from its progress file, driving no pass twice except the interrupted one: the job of
test_ros_cover_sim.py, with move_base in place of the standalone navigation node. Needs the
navigation stack (ORCHARD_MOVEBASE_SETUP, set by scripts/test.sh)."""
import json
import pathlib
import subprocess
import time

import pytest

from test_ros_cover_sim import JOB, WORLD, CoverLaunch, _progress
from test_ros_movebase_sim import SETUP, movebase_env
from test_ros_nav_sim import Launch, Robot

pytestmark = [pytest.mark.ros, pytest.mark.slow,
              pytest.mark.skipif(not SETUP, reason="no navigation stack: set ORCHARD_NAVIGATION_SRC "
                                                   "(scripts/test.sh builds it and this package over it)")]


class MoveBaseSimLaunch(Launch):
    """`roslaunch orchard_plugins move_base_sim.launch ...` (the simulator at 2x real time, noise
    off as in the standalone test) in the package's workspace over the navigation stack."""

    def __init__(self, tmp, env, *args):
        self.log_path = pathlib.Path(tmp) / "move_base_sim.log"
        self.log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(
            ["roslaunch", "--wait", "orchard_plugins", "move_base_sim.launch", "noise:=false",
             "real_time_factor:=2.0", *args],
            env=env, stdout=self.log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            start_new_session=True)


@pytest.fixture
def env(roscore, tmp_path):
    e = movebase_env()
    e["ROS_HOME"] = str(tmp_path / "ros_home")
    return e


def test_cover_node_through_movebase_killed_and_resumed(env, rospy_node, tmp_path):
    from geometry_msgs.msg import PoseStamped
    from orchard_plugins.cli import main
    from std_msgs.msg import Bool

    job, world = tmp_path / "job.yaml", tmp_path / "world.yaml"
    job.write_text(JOB)
    world.write_text(WORLD)
    out = tmp_path / "route"
    assert main(["cover", str(job), "--out", str(out), "--no-plot"]) == 0
    route = json.loads((out / "route.json").read_text())
    passes = route["passes"]
    assert len(passes) == 4 and sorted(r for p in passes for r in p["rows"]) == [0, 1, 2, 3]
    entries = [tuple(p["entry"][:2]) for p in passes]
    exits = [tuple(p["exit"][:2]) for p in passes]
    progress = tmp_path / "progress.json"
    args = [f"route_file:={out / 'route.json'}", f"progress_file:={progress}"]

    goals = []     # (x, y) of every goal the navigation node accepted, from either cover node
    tool = []      # tool commands
    # The goals the navigation node accepted (its ~current_goal, one publisher connected from the
    # start): a restarted cover node's action client is a new publisher on /move_base/goal, and a
    # subscriber to that topic can miss its first goal while the connection is being made.
    subs = [rospy_node.Subscriber("/move_base/current_goal", PoseStamped,
                                  lambda m: goals.append((m.pose.position.x, m.pose.position.y))),
            rospy_node.Subscriber("/orchard_cover_node/tool", Bool, lambda m: tool.append(m.data))]

    def goal_of(kind, k):
        return (entries if kind == "entry" else exits)[k]

    def same(sent, expected):
        """The goals ``sent`` are the (kind, pass) goals ``expected``, in order (by position:
        a pass's exit may be the next pass's entry)."""
        return len(sent) == len(expected) and all(
            abs(g[0] - goal_of(*e)[0]) < 1e-3 and abs(g[1] - goal_of(*e)[1]) < 1e-3 for g, e in zip(sent, expected))

    # A stopped launch's parameters stay on the roscore: a world from before (here a tractor on
    # the first pass's entry, and 2 m headlands the route was not planned for) must not leak
    # into this simulator (the launch files clear their nodes' private parameters)
    rospy_node.set_param("/orchard_sim/world/extra_objects",
                         [{"name": "stale", "x": 2.0, "y": 3.0, "length": 1.0, "width": 1.0, "known": True}])
    rospy_node.set_param("/orchard_sim/world/headland_x", 2.0)
    sim = MoveBaseSimLaunch(tmp_path, env, f"world_file:={world}")
    robot, cover = None, None
    try:
        robot = Robot(rospy_node, sim)
        cover = CoverLaunch(tmp_path, "cover1", *args)
        # killed while it drives the second pass: pass 0 done, the second pass's exit goal sent
        deadline = time.monotonic() + 150
        while True:
            d = _progress(progress)
            if d and d["done"] == [0] and same(goals[:4], [("entry", 0), ("exit", 0), ("entry", 1), ("exit", 1)]):
                break
            assert cover.proc.poll() is None, f"cover node ended early: {d}, goals {goals}\n" + cover.tail()
            assert time.monotonic() < deadline, f"pass 1 never started: {d}, goals {goals}\n" + cover.tail()
            time.sleep(0.2)
        time.sleep(2.0)            # well into the pass
        cover.kill_node()
        cover.proc.wait(timeout=30)  # a required node died: roslaunch ends
        cover.stop()
        first = list(goals)
        assert _progress(progress)["done"] == [0]

        cover = CoverLaunch(tmp_path, "cover2", *args)
        deadline = time.monotonic() + 240
        while cover.proc.poll() is None:
            assert time.monotonic() < deadline, f"job not finished: {_progress(progress)}\n" + cover.tail()
            time.sleep(0.5)
        log = cover.tail()
        assert cover.proc.returncode == 0, log
        assert "resuming, passes done [0]" in log, log
        d = _progress(progress)
        assert sorted(d["done"]) == [0, 1, 2, 3] and d["failed"] == [] and d["skipped"] == [], \
            f"{d}\n{log}\nnavigation:\n{sim.tail()}"
        second = goals[len(first):]
        # first run: pass 0 entry and exit, pass 1 entry and exit (interrupted); the restart
        # drives pass 1 again (the interrupted pass), then passes 2 and 3, each once
        assert same(first, [("entry", 0), ("exit", 0), ("entry", 1), ("exit", 1)]), (first, entries, exits)
        assert same(second[:6], [("entry", 1), ("exit", 1), ("entry", 2), ("exit", 2), ("entry", 3), ("exit", 3)]), \
            (second, entries, exits)
        # then only patch passes, over spans the node found unweeded by its feedback poses (the
        # first metre of a pass entered up to move_base's 0.2 m goal tolerance off its lane, at
        # the edge of the tool's reach), all driven, nothing left missed
        rep = d["patch_report"]
        assert d["patched"] and rep["done"] == rep["planned"] and rep["still_missed"] == [], rep
        assert (len(second) > 6) == (rep["planned"] > 0), (second, rep)
        assert all(m["length_m"] < 3.0 for m in rep["missed"]), rep
        assert True in tool and tool[-1] is False
        assert robot.collisions == 0
    finally:
        for s in subs:
            s.unregister()
        if cover is not None:
            cover.stop()
        if robot is not None:
            robot.close()
        sim.stop()
