"""A real run's coverage from its bag: `orchard-nav analyze RUN.bag --route route.json`
(orchard_plugins.cover.bag_coverage), from AMCL's pose and the cover node's tool topic."""
import json

import numpy as np
import pytest
import yaml

from orchard_plugins.bagio import BagWriter
from orchard_plugins.cli import main
from orchard_plugins.cover.bag_coverage import TOOL_TOPIC, tool_from_messages
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    d = tmp_path_factory.mktemp("job")
    world = OrchardWorld(OrchardSpec(rows=3, trees_per_row=8), np.random.default_rng(4))
    _, yml = world.write_map(str(d))
    assert main(["cover", yml, "--out", str(d / "route"), "--no-plot"]) == 0
    return d / "route" / "route.json"


def _drive(route, detour):
    """A run along every segment of the route at 0.3 m/s, 10 Hz: (t, poses (N, 3), tool on (N,));
    on pass ``detour[0]``, between x ``detour[1]`` and ``detour[2]``, 0.6 m off its lane, away
    from the row it weeds (beyond the tool's reach)."""
    k_det, x0, x1 = detour
    poses, on, k = [], [], -1
    for s in route["segments"]:
        p = np.asarray(s["poses"], dtype=float)
        a = np.asarray(s["tool_on"], dtype=bool)
        d = np.concatenate([[0.0], np.hypot(*np.diff(p[:, :2], axis=0).T).cumsum()])
        if d[-1] < 1e-6:
            continue
        g = np.arange(0.0, d[-1], 0.03)
        q = np.column_stack([np.interp(g, d, p[:, 0]), np.interp(g, d, p[:, 1]),
                             np.interp(g, d, np.unwrap(p[:, 2]))])
        act = a[np.clip(np.searchsorted(d, g), 0, len(a) - 1)]
        if s["kind"] == "pass":
            k += 1
            if k == k_det:
                row = route["passes"][k]["rows"][0]
                row_y = np.mean([pt[1] for pt in route["rows"][row]["points"]])
                sel = (q[:, 0] >= x0) & (q[:, 0] <= x1)
                q[sel, 1] += 0.6 * np.sign(q[sel, 1] - row_y)
        else:
            act[:] = False
        poses.append(q)
        on.append(act)
    poses, on = np.vstack(poses), np.concatenate(on)
    return 1.0 + 0.1 * np.arange(len(poses)), poses, on


def _bag(path, t, poses, on, tool=True):
    with BagWriter(str(path), overwrite=True) as b:
        for ti, p in zip(t, poses):
            b.pose_with_cov(float(ti), "/amcl_pose", float(p[0]), float(p[1]), float(p[2]))
        if tool:
            edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int)])))
            b.bool_msg(float(t[0]) - 0.05, TOOL_TOPIC, False)
            for i in edges:
                b.bool_msg(float(t[i]) - 0.05, TOOL_TOPIC, bool(on[i]))
    return path


def _analyze(bag, route_json, out, *extra):
    return main(["analyze", str(bag), "--pose-topic", "/amcl_pose", "--route", str(route_json),
                 "--out", str(out), "--no-plots", "--no-progress", *extra])


def test_each_rows_coverage_from_amcl_and_the_tool_topic(job, tmp_path, capsys):
    route = json.loads(job.read_text())
    t, poses, on = _drive(route, (1, 7.0, 9.0))
    bag = _bag(tmp_path / "run.bag", t, poses, on)
    assert _analyze(bag, job, tmp_path / "out") == 0
    cov = yaml.safe_load((tmp_path / "out" / "coverage.yaml").read_text())
    assert cov["tool_source"] == TOOL_TOPIC and cov["samples"] > 1000
    row = route["passes"][1]["rows"][0]
    for r, v in enumerate(cov["rows"]):
        if r == row:       # 2 m of 14 m beyond reach, give or take the head's width
            assert 0.82 <= v <= 0.88, cov
        else:
            assert v == 1.0, cov
    assert abs(cov["distance_over_route"] - 1.0) < 0.05
    assert "coverage:" in capsys.readouterr().out
    assert (tmp_path / "out" / "summary.md").is_file()        # the tracking report as well


def test_without_the_tool_topic_the_routes_command_gives_the_same_rows(job, tmp_path):
    route = json.loads(job.read_text())
    t, poses, on = _drive(route, (1, 7.0, 9.0))
    a = _bag(tmp_path / "a.bag", t, poses, on)
    b = _bag(tmp_path / "b.bag", t, poses, on, tool=False)
    assert _analyze(a, job, tmp_path / "a") == 0 and _analyze(b, job, tmp_path / "b") == 0
    ca = yaml.safe_load((tmp_path / "a" / "coverage.yaml").read_text())
    cb = yaml.safe_load((tmp_path / "b" / "coverage.yaml").read_text())
    assert cb["tool_source"] == "route" and any("no " + TOOL_TOPIC in p for p in cb["problems"])
    assert np.allclose(ca["rows"], cb["rows"], atol=0.01)


def test_a_route_in_a_frame_the_bag_does_not_have_is_a_clear_error(job, tmp_path, capsys):
    route = json.loads(job.read_text())
    t, poses, on = _drive(route, (1, 7.0, 9.0))
    bag = _bag(tmp_path / "run.bag", t, poses, on)
    assert _analyze(bag, job, tmp_path / "out", "--route-frame", "field") == 2
    assert "no trajectory in the route's frame" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text("{}")
    assert _analyze(bag, tmp_path / "bad.json", tmp_path / "out2") == 2
    assert "not a route" in capsys.readouterr().err


def test_the_tool_state_is_held_from_each_message_to_the_next():
    on = tool_from_messages(np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 0.0]), np.array([0.5, 1.5, 2.0, 2.9, 3.5]))
    assert on.tolist() == [False, False, True, True, False]
    assert tool_from_messages(np.zeros(0), np.zeros(0), np.array([1.0])).tolist() == [False]


def test_odometry_moved_into_the_map_by_tf_gives_the_same_rows(job, tmp_path):
    """Without a pose topic: odometry in 'odom', map -> odom on /tf (AMCL's correction, here a
    fixed 1.5 m, -0.7 m, 0.2 rad), moved into the route's map frame."""
    from orchard_plugins.se2 import invert, compose
    route = json.loads(job.read_text())
    t, poses, on = _drive(route, (1, 7.0, 9.0))
    m_o = np.array([1.5, -0.7, 0.2])
    o_m = np.asarray(invert(m_o), dtype=float)
    with BagWriter(str(tmp_path / "odom.bag"), overwrite=True) as b:
        for i, (ti, p) in enumerate(zip(t, poses)):
            q = np.asarray(compose(o_m, p), dtype=float)          # the pose in odom
            b.odom(float(ti), float(q[0]), float(q[1]), float(q[2]), 0.3, 0.0)
            if i % 10 == 0:
                b.tf(float(ti), [("map", "odom", *m_o)])
        edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int)])))
        for i in edges:
            b.bool_msg(float(t[i]) - 0.05, TOOL_TOPIC, bool(on[i]))
    a = _bag(tmp_path / "amcl.bag", t, poses, on)
    assert _analyze(a, job, tmp_path / "a") == 0
    assert main(["analyze", str(tmp_path / "odom.bag"), "--route", str(job), "--out", str(tmp_path / "o"),
                 "--no-plots", "--no-progress"]) == 0
    ca = yaml.safe_load((tmp_path / "a" / "coverage.yaml").read_text())
    co = yaml.safe_load((tmp_path / "o" / "coverage.yaml").read_text())
    assert "in map" in co["trajectory"]
    assert np.allclose(ca["rows"], co["rows"], atol=0.01) and min(co["rows"]) < 0.9


# --------------------------------------------------------------------------- routes that are not this run's
ROUTE_TOPIC = "/orchard_cover_node/route"


@pytest.fixture(scope="module")
def run_bag(job, tmp_path_factory):
    route = json.loads(job.read_text())
    t, poses, on = _drive(route, (1, 7.0, 9.0))
    return _bag(tmp_path_factory.mktemp("run") / "run.bag", t, poses, on)


def _refused(capfd, bag, route_json, out, *why):
    """exit 2, one line naming the route file and ``why``, no traceback, no LAPACK noise and
    no report at all (docs/analysis.md: exit 2 writes no report)."""
    assert _analyze(bag, route_json, out) == 2
    o, e = capfd.readouterr()
    assert "Traceback" not in e and "DLASCL" not in o + e, e
    lines = [ln for ln in e.splitlines() if ln.strip()]
    assert len(lines) == 1 and str(route_json.name) in lines[0], e
    for w in why:
        assert w in lines[0], lines[0]
    assert not (out / "summary.md").exists() and not (out / "coverage.yaml").exists()


def _edited(job, tmp_path, edit, name="route.json"):
    d = json.loads(job.read_text())
    edit(d)
    (tmp_path / "r").mkdir(exist_ok=True)
    p = tmp_path / "r" / name
    p.write_text(json.dumps(d))
    return p


def test_a_route_with_empty_poses_is_refused_in_one_line(job, run_bag, tmp_path, capfd):
    def edit(d):
        next(s for s in d["segments"] if s["kind"] == "pass")["poses"] = []
    _refused(capfd, run_bag, _edited(job, tmp_path, edit), tmp_path / "o", "has no poses")


def test_a_one_point_row_is_refused_without_lapack_noise(job, run_bag, tmp_path, capfd):
    def edit(d):
        d["rows"][0]["points"] = d["rows"][0]["points"][:1]
    _refused(capfd, run_bag, _edited(job, tmp_path, edit), tmp_path / "o", "row 0 has 1 point")


def test_fewer_pass_segments_than_passes_is_refused(job, run_bag, tmp_path, capfd):
    def edit(d):
        k = max(i for i, s in enumerate(d["segments"]) if s["kind"] == "pass")
        del d["segments"][k]
    _refused(capfd, run_bag, _edited(job, tmp_path, edit), tmp_path / "o", "pass segments")


def test_a_pass_naming_a_row_the_route_lacks_is_refused(job, run_bag, tmp_path, capfd):
    def edit(d):
        d["passes"][0]["rows"] = [99]
    _refused(capfd, run_bag, _edited(job, tmp_path, edit), tmp_path / "o", "row 99")


def test_a_route_json_that_is_not_json_is_said_so(run_bag, tmp_path, capfd):
    p = tmp_path / "route.json"
    p.write_text("rows: [1, 2]\n")
    _refused(capfd, run_bag, p, tmp_path / "o", "route.json is not JSON")


def test_another_jobs_route_is_refused_by_its_geometry(job, run_bag, tmp_path, capfd):
    """The route of another block (here: this one 40 m away): the run does not follow it."""
    def edit(d):
        for r in d["rows"]:
            r["points"] = [[x + 40.0, y] for x, y in r["points"]]
        for p in d["passes"]:
            p["entry"][0] += 40.0
            p["exit"][0] += 40.0
        for s in d["segments"]:
            s["poses"] = [[x + 40.0, y, a] for x, y, a in s["poses"]]
    _refused(capfd, run_bag, _edited(job, tmp_path, edit), tmp_path / "o", "does not follow this route")


def test_another_jobs_route_is_refused_by_the_route_the_node_published(job, tmp_path, capfd):
    """The cover node's latched ~route in the bag is the route it drove: a route.json of the
    same block with the tool on the other side (other passes, other order) is not it."""
    route = json.loads(job.read_text())
    t, poses, on = _drive(route, (1, 7.0, 9.0))
    bag = tmp_path / "run.bag"
    with BagWriter(str(bag), overwrite=True) as b:
        b.path(float(t[0]) - 0.5, ROUTE_TOPIC, np.concatenate([np.asarray(s["poses"]) for s in route["segments"]]),
               latching=True)
        for ti, p in zip(t, poses):
            b.pose_with_cov(float(ti), "/amcl_pose", float(p[0]), float(p[1]), float(p[2]))
    assert _analyze(bag, job, tmp_path / "same") == 0            # its own route: accepted
    capfd.readouterr()
    yml = next(job.parent.parent.glob("*.yaml"))
    assert main(["cover", str(yml), "--out", str(tmp_path / "left"), "--tool-side", "left", "--no-plot"]) == 0
    capfd.readouterr()
    _refused(capfd, bag, tmp_path / "left" / "route.json", tmp_path / "o", ROUTE_TOPIC, "not this route")


def test_a_route_in_another_frame_writes_no_report(job, run_bag, tmp_path, capfd):
    assert _analyze(run_bag, job, tmp_path / "o", "--route-frame", "field") == 2
    assert "no trajectory in the route's frame" in capfd.readouterr().err
    assert not (tmp_path / "o" / "summary.md").exists()


def test_the_same_blocks_route_for_another_side_is_warned_of_by_the_tool_command(job, run_bag, tmp_path):
    """Without the node's ~route in the bag, a route.json for the other tool side runs the same
    lanes: the run follows it, but the recorded tool command disagrees with the route's."""
    yml = next(job.parent.parent.glob("*.yaml"))
    assert main(["cover", str(yml), "--out", str(tmp_path / "left"), "--tool-side", "left", "--no-plot"]) == 0
    assert _analyze(run_bag, tmp_path / "left" / "route.json", tmp_path / "o") == 0
    cov = yaml.safe_load((tmp_path / "o" / "coverage.yaml").read_text())
    assert any("is this the route the run drove" in p for p in cov["problems"]), cov["problems"]
    assert _analyze(run_bag, job, tmp_path / "own") == 0
    own = yaml.safe_load((tmp_path / "own" / "coverage.yaml").read_text())
    assert not any("route the run drove" in p for p in own["problems"]), own["problems"]
