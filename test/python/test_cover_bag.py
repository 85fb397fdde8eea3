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
