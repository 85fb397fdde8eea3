"""The cover node's goals and tool command from a route.json (no ROS needed)."""
import json

import numpy as np
import pytest

from orchard_plugins.cli import main
from orchard_plugins.ros.cover_node import pass_goals, tool_on
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld


def test_goals_per_pass_and_tool_on_exactly_over_the_active_span(tmp_path):
    world = OrchardWorld(OrchardSpec(rows=4, trees_per_row=6), np.random.default_rng(0))
    _, yml = world.write_map(str(tmp_path))
    assert main(["cover", yml, "--out", str(tmp_path / "o"), "--no-plot"]) == 0
    route = json.loads((tmp_path / "o" / "route.json").read_text())
    goals = pass_goals(route)
    assert len(goals) == len(route["passes"]) == 4
    for g, p in zip(goals, route["passes"]):
        assert np.allclose(g["entry"][:2], p["entry"], atol=1e-3) and np.allclose(g["exit"][:2], p["exit"], atol=1e-3)
        x0, x1 = world.tree_x(0), world.tree_x(5)
        y = g["entry"][1]
        assert tool_on(g, 0.5 * (x0 + x1), y)
        assert not tool_on(g, x0 - 0.5, y) and not tool_on(g, x1 + 0.5, y)     # run-in, run-out


def test_a_refused_goal_is_logged_with_the_servers_reason():
    """A pass that fails says why (the server's status text), not only "blocked"."""
    import pytest
    pytest.importorskip("actionlib_msgs")
    from actionlib_msgs.msg import GoalStatus
    from orchard_plugins.ros.cover_node import CoverNode

    class Client:
        def send_goal(self, goal, feedback_cb=None):
            self.goal = goal

        def wait_for_result(self, timeout):
            return True

        def get_state(self):
            return GoalStatus.ABORTED

        def get_goal_status_text(self):
            return "goal (2.00, 3.00) is inside an obstacle (cost 254): rejected"

    node = object.__new__(CoverNode)
    node.rospy, node.client, node.goal_timeout, node.frame = _FakeRospy(), Client(), 0.0, "map"
    node.tool_state, node.tool_pub = False, None
    node._pose_stamped = lambda pose: pose
    assert node._drive((2.0, 3.0, 0.0)) is False
    assert any("inside an obstacle" in w and "(2.00, 3.00)" in w for w in node.rospy.log), node.rospy.log


class _FakeRospy:
    """The parts of rospy the cover node's job loop uses."""

    def __init__(self):
        self.log = []

    class Duration:
        def __init__(self, s):
            self.s = s

    class Time:
        @staticmethod
        def now():
            return 0

    def is_shutdown(self):
        return False

    def loginfo(self, fmt, *args):
        self.log.append(fmt % args if args else fmt)

    logwarn = logerr = loginfo


class _DrivingClient:
    """A move_base action client whose robot drives straight to each goal, reporting its pose
    every ``step`` metres in the feedback (0.5 m: 1 Hz at 0.5 m/s, sparser than the tool's head
    is long); on ``detour`` (lane y, x0, x1, dy) it is reported ``dy`` off that lane between x0
    and x1 (round an object, beyond the tool's reach)."""

    def __init__(self, start, detour, step=0.5):
        self.pose = np.asarray(start, dtype=float)
        self.detour = detour
        self.step = step
        self.goals = []

    def send_goal(self, goal, feedback_cb=None):
        from types import SimpleNamespace as NS
        x, y, yaw = goal.target_pose
        self.goals.append((x, y))
        a, b = self.pose[:2], np.array([x, y])
        n = max(2, int(np.hypot(*(b - a)) / self.step) + 1)
        heading = np.arctan2(*(b - a)[::-1]) if np.hypot(*(b - a)) > 1e-9 else yaw
        for p in np.linspace(a, b, n):
            q = p.copy()
            ly, x0, x1, dy = self.detour
            if abs(q[1] - ly) < 0.05 and x0 <= q[0] <= x1:
                q[1] += dy
            fb = NS(base_position=NS(pose=NS(position=NS(x=q[0], y=q[1]),
                                             orientation=NS(x=0.0, y=0.0, z=np.sin(heading / 2), w=np.cos(heading / 2)))))
            if feedback_cb is not None:
                feedback_cb(fb)
        self.pose = np.array([x, y, yaw])

    def wait_for_result(self, timeout):
        return True

    def get_state(self):
        from actionlib_msgs.msg import GoalStatus
        return GoalStatus.SUCCEEDED


def _node(route, progress_path, client):
    from orchard_plugins.cover.progress import JobProgress, route_digest
    from orchard_plugins.cover.route import route_from_dict
    from orchard_plugins.ros.cover_node import CoverNode

    class Pub:
        def __init__(self):
            self.msgs = []

        def publish(self, m):
            self.msgs.append(m.data)

    node = object.__new__(CoverNode)
    node.rospy, node.client, node.goal_timeout, node.frame = _FakeRospy(), client, 0.0, "map"
    node.route, node.goals = route, pass_goals(route)
    node.progress = JobProgress(progress_path, len(node.goals), route_digest(route))
    node.tool_state, node.tool_pub, node._diag_pub = None, Pub(), None
    node._pose_stamped = lambda pose: pose
    node.patch_missed, node.patch_min_length = True, 0.2
    node.route_obj = route_from_dict(route)
    node.trace, node.last_pose, node.current = [], None, None
    return node


def _detour_job(tmp_path, rows, trees, seed, x0, x1):
    """The route of a generated block, and a client whose robot is reported 0.6 m off the
    second pass's lane, away from its row, between x0 and x1: (route dict, client, (lane y,
    row y))."""
    world = OrchardWorld(OrchardSpec(rows=rows, trees_per_row=trees), np.random.default_rng(seed))
    _, yml = world.write_map(str(tmp_path))
    assert main(["cover", yml, "--out", str(tmp_path / "o"), "--no-plot"]) == 0
    route = json.loads((tmp_path / "o" / "route.json").read_text())
    p1 = route["passes"][1]
    lane_y = p1["entry"][1]
    row_y = float(np.mean([q[1] for q in route["rows"][p1["rows"][0]]["points"]]))
    client = _DrivingClient(route["segments"][0]["poses"][0], (lane_y, x0, x1, 0.6 * np.sign(lane_y - row_y)))
    return route, client, (lane_y, row_y)


def test_the_node_patches_a_missed_span_from_the_rows_other_side_once(tmp_path):
    """A detour beyond the tool's reach on the second pass leaves 2 m of its row unweeded; after
    the route the node drives a patch along the row's other lane, entered at a block end, with
    the tool on over the span, records it, and a restart does not patch again."""
    import pytest
    pytest.importorskip("actionlib_msgs")
    pytest.importorskip("move_base_msgs")
    route, client, (lane_y, row_y) = _detour_job(tmp_path, 4, 8, 0, 7.0, 9.0)
    p1 = route["passes"][1]
    node = _node(route, tmp_path / "progress.json", client)
    assert node.run() == 0
    n_pass_goals = 2 * len(route["passes"])
    patch = client.goals[n_pass_goals:]
    assert patch, "no patch goals"
    d = json.loads((tmp_path / "progress.json").read_text())
    rep = d["patch_report"]
    assert d["patched"] and rep["planned"] == 1 and rep["done"] == 1 and rep["still_missed"] == []
    (missed,) = rep["missed"]
    assert missed["row"] == p1["rows"][0] and 6.5 < missed["from_m"] < 7.5 and 8.5 < missed["to_m"] < 9.5
    # the patch runs in the row's other lane: on the far side of the row from the detoured pass
    ex, ey = patch[-1]
    assert np.sign(ey - row_y) == -np.sign(lane_y - row_y) and abs(abs(ey - row_y) - abs(lane_y - row_y)) < 0.3
    assert ex > 9.0 or ex < 7.0
    # through the headland: every patch goal inside the block is on that lane or a block end
    s_lo = min(q[0] for r in route["rows"] for q in r["points"])
    s_hi = max(q[0] for r in route["rows"] for q in r["points"])
    for gx, gy in patch:
        assert gx <= s_lo or gx >= s_hi or abs(gy - ey) < 0.05, (gx, gy, patch)
    assert True in node.tool_pub.msgs and node.tool_pub.msgs[-1] is False
    # restarted: every pass done and the patches driven, nothing more to do
    client2 = _DrivingClient(client.pose, client.detour)
    node2 = _node(route, tmp_path / "progress.json", client2)
    assert node2.progress.resumed and node2.run() == 0
    assert client2.goals == []


def test_a_route_read_back_from_its_json_is_the_route(tmp_path):
    from orchard_plugins.cover.coverage import tool_command
    from orchard_plugins.cover.route import RouteError, ToolSpec, plan_route, route_from_dict
    from orchard_plugins.cover.rows import rows_from_occupancy
    import pytest
    world = OrchardWorld(OrchardSpec(rows=3, trees_per_row=6, position_jitter=0.05), np.random.default_rng(2))
    occ = world.occupancy()
    rows = rows_from_occupancy(occ, world.resolution, (0.0, 0.0, 0.0))
    route = plan_route(rows, (1.0, 1.0, 0.0), occ, world.resolution, (0.0, 0.0), tool=ToolSpec("left", 1.2, 0.3))
    back = route_from_dict(json.loads(json.dumps(route.to_dict())))
    assert len(back.rows) == len(route.rows) and len(back.items) == len(route.items)
    for a, b in zip(route.rows, back.rows):       # the same lines (the frame may turn a little)
        la, lb = a.line, b.line
        assert np.hypot(*(lb[:, None, :] - la[None, :, :]).transpose(2, 0, 1)).min(axis=1).max() < 0.13
        assert np.allclose(la[[0, -1]], lb[[0, -1]], atol=0.01)
    assert [(i.p, i.d, i.covers) for i in back.items] == [(i.p, i.d, i.covers) for i in route.items]
    assert abs(back.length - route.length) < 0.01
    poses = route.poses
    poc = np.concatenate([np.full(len(s.points), k) for k, s in enumerate(s for s in route.segments if s.kind == "pass")])
    pp = np.concatenate([s.points for s in route.segments if s.kind == "pass"])
    assert (tool_command(route, pp, poc) == tool_command(back, pp, poc)).all()
    with pytest.raises(RouteError, match="not a route"):
        route_from_dict({"rows": []})


def test_a_patch_that_cannot_be_planned_is_reported_not_a_crash(tmp_path, monkeypatch):
    import pytest
    pytest.importorskip("actionlib_msgs")
    pytest.importorskip("move_base_msgs")
    import orchard_plugins.cover.patch as patch
    from orchard_plugins.cover.route import RouteError
    route, client, _ = _detour_job(tmp_path, 3, 6, 1, 6.0, 8.0)

    def no_lane(*a, **k):
        raise RouteError("pass 3 runs 1.40 m from row 2: beyond the tool reach 1.20 m")
    monkeypatch.setattr(patch, "patch_route", no_lane)
    node = _node(route, tmp_path / "progress.json", client)
    assert node.run() == 0
    rep = json.loads((tmp_path / "progress.json").read_text())["patch_report"]
    assert "beyond the tool reach" in rep["error"] and rep["planned"] == 0 and rep["still_missed"]
    assert any("no patch passes" in m for m in node.rospy.log)


# --------------------------------------------------------------------------- a job it cannot trust
class _ParamRospy(_FakeRospy):
    """_FakeRospy with parameters (get_param) and the time the diagnostics stamp."""

    def __init__(self, params):
        super().__init__()
        self.params = params

    def get_param(self, name, default=None):
        if name not in self.params and default is None:
            raise KeyError(name)
        return self.params.get(name, default)


@pytest.fixture(scope="module")
def route_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("job")
    world = OrchardWorld(OrchardSpec(rows=3, trees_per_row=5), np.random.default_rng(3))
    _, yml = world.write_map(str(d))
    assert main(["cover", yml, "--out", str(d / "o"), "--no-plot"]) == 0
    return d / "o" / "route.json"


def _load(route_path, progress_path):
    from orchard_plugins.ros.cover_node import CoverNode
    node = object.__new__(CoverNode)
    node.rospy = _ParamRospy({"~route_file": str(route_path), "~progress_file": str(progress_path)})
    node._load_job()
    return node


def test_pass_goals_refuses_a_route_whose_passes_lack_segments(route_file):
    from orchard_plugins.cover.route import RouteError
    route = json.loads(route_file.read_text())
    k = max(i for i, s in enumerate(route["segments"]) if s["kind"] == "pass")
    del route["segments"][k]
    with pytest.raises(RouteError, match="3 passes but 2 pass segments"):
        pass_goals(route)
    route = json.loads(route_file.read_text())
    route["passes"][1]["rows"] = [99]
    with pytest.raises(RouteError, match="names row 99"):
        pass_goals(route)


def test_the_node_refuses_a_route_file_that_is_not_a_route_at_start(route_file, tmp_path):
    bad = tmp_path / "route.json"
    bad.write_text("not: json")
    with pytest.raises(ValueError, match="route.json is not JSON"):
        _load(bad, tmp_path / "p.json")
    route = json.loads(route_file.read_text())
    next(s for s in route["segments"] if s["kind"] == "pass")["poses"] = []
    bad.write_text(json.dumps(route))
    with pytest.raises(ValueError, match="has no poses"):
        _load(bad, tmp_path / "p.json")


def test_the_node_refuses_a_progress_file_that_is_a_directory_at_start(route_file, tmp_path):
    (tmp_path / "p.json").mkdir()
    with pytest.raises(ValueError, match="is a directory"):
        _load(route_file, tmp_path / "p.json")


def test_a_damaged_progress_file_is_logged_and_in_the_diagnostics(route_file, tmp_path):
    pytest.importorskip("diagnostic_msgs")
    from diagnostic_msgs.msg import DiagnosticStatus
    (tmp_path / "p.json").write_text('{"digest": "0123", "passes": 3, "done": [0, 1')      # cut mid-write
    node = _load(route_file, tmp_path / "p.json")
    assert not node.progress.resumed and node.progress.next_pass() == 0
    warned = [m for m in node.rospy.log if "not resumed" in m]
    assert len(warned) == 1 and "p.json.damaged-" in warned[0], node.rospy.log
    assert list(tmp_path.glob("p.json.damaged-*"))

    class Pub:
        def publish(self, m):
            self.msg = m
    node._diag_pub, node.current = Pub(), None
    node._diagnostics()
    (st,) = node._diag_pub.msg.status
    values = {kv.key: kv.value for kv in st.values}
    assert st.level == DiagnosticStatus.WARN and "not JSON" in values["damaged"] and "damaged-" in values["set_aside"]


def test_a_power_cut_during_the_nodes_passes_leaves_a_record_that_resumes(tmp_path):
    """50 times: the node (its job loop, on a robot that drives each goal at once) resumes the
    detoured job from the progress file and is SIGKILLed after a random delay, during a pass,
    a write or the patch. The record left is never damaged and never loses a pass it had; the
    job, resumed cut after cut, ends with every pass done and the missed span patched."""
    import os
    import signal
    import time
    pytest.importorskip("actionlib_msgs")
    pytest.importorskip("move_base_msgs")
    from orchard_plugins.cover.progress import JobProgress, route_digest
    route, client, _ = _detour_job(tmp_path, 3, 6, 1, 6.0, 8.0)
    n, digest = len(route["passes"]), route_digest(route)
    t0 = time.perf_counter()
    ref = _node(route, tmp_path / "ref.json", _DrivingClient(client.pose, client.detour))
    assert ref.run() == 0 and ref.progress.patch_report["planned"] == 1
    span = time.perf_counter() - t0
    f = tmp_path / "progress.json"
    rng = np.random.default_rng(11)
    before, finished, cut_mid_job = [], 0, 0
    for _ in range(50):
        pid = os.fork()
        if pid == 0:                                       # the child: never back into pytest
            try:
                node = _node(route, f, _DrivingClient(client.pose, client.detour))
                os._exit(0 if not node.progress.damaged and node.run() == 0 else 3)
            finally:
                os._exit(4)
        time.sleep(float(rng.uniform(0.0, span)))
        os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        assert not os.WIFEXITED(status) or os.WEXITSTATUS(status) == 0, "the child found a damaged record"
        said = []
        q = JobProgress(f, n, digest, log=said.append)
        assert not said and q.damaged is None
        assert set(before) <= set(q.done), (before, q.done)           # a pass once done stays done
        before = list(q.done)
        if q.patched:                                      # the job is over: its outcome, then afresh
            assert q.finished and sorted(q.done) == list(range(n)) and q.patch_report["still_missed"] == []
            finished += 1
            f.unlink()
            before = []
        else:
            cut_mid_job += 1
    assert cut_mid_job >= 10, (finished, cut_mid_job)           # the cuts fell inside the job
    node = _node(route, f, _DrivingClient(client.pose, client.detour))     # the last one, uncut
    assert not node.progress.damaged and node.run() == 0
    assert sorted(node.progress.done) == list(range(n)) and node.progress.patch_report["still_missed"] == []
