"""`orchard-nav cover` on hostile input: every case is a one-line error (exit 2) found before the
route is planned, or a clean stop, never a traceback; two runs into one --out never mix their
files; a route whose passes cannot be driven is refused; a job that weeds less than its goal
does not exit 0."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from orchard_plugins.cli import main
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld

#: a small job: 3 rows of 4 trees, driven in a few seconds
JOB = {"world": {"rows": 3, "trees_per_row": 4}, "seed": 1, "start": [1.0, 1.0, 0.0],
       "tool": {"side": "left"}}
OUTPUTS = ("route.json", "route.yaml", "route.bag", "route.png", "coverage.yaml", "coverage.md", "sim.png")


def _job(tmp_path, name="job.yaml", **changes):
    doc = dict(JOB)
    doc.update(changes)
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc))
    return p


def _raw_job(tmp_path, text):
    p = tmp_path / "job.yaml"
    p.write_text(text)
    return p


def _one_line_error(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith("orchard-nav cover: ")
    return lines[0]


@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    d = tmp_path_factory.mktemp("map")
    world = OrchardWorld(OrchardSpec(rows=3, trees_per_row=5), np.random.default_rng(1))
    _, yml = world.write_map(str(d))
    return yml


# --------------------------------------------------------------------------- job files
BASE = "world: {rows: 3, trees_per_row: 4}\nseed: 1\nstart: [1.0, 1.0, 0.0]\n"


@pytest.mark.parametrize("text,field", [
    (BASE + "tool: left\n", "tool: expected a mapping"),
    (BASE + "tool: 5\n", "tool: expected a mapping"),
    (BASE + "tool: [1]\n", "tool: expected a mapping"),
    ("world: {rows: 3, trees_per_row: 4}\nstart: 5\n", "start: expected [x, y, yaw]"),
    (BASE + "obstacles: [5]\n", "obstacles[0]: expected a mapping"),
    (BASE + "bogus: 1\n", "bogus: unknown key"),
    (BASE + "tool: {sid: left}\n", "tool.sid: unknown key"),
    ("world: null\n", "world: expected a mapping"),
    ("world: x\n", "world: expected a mapping"),
    ("world: {rows: 3, trees_per_row: 4}\nseed: 1.5\n", "seed: expected an integer"),
    ("world: {rows: 3, trees_per_row: 4}\nseed: abc\n", "seed: expected an integer"),
    ("world: {rows: 3, trees_per_row: 4}\nseed: -1\n", "seed: must be >= 0"),
    (BASE + "tool: {reach: far}\n", "tool.reach: expected a number"),
    (BASE + "tool: {side: up}\n", "tool.side: expected one of"),
    (BASE + "obstacles: {kind: parked}\n", "obstacles: expected a list"),
    (BASE + "obstacles: [{kind: parked, radius: -1}]\n", "obstacles[0].radius: must be >= 0"),
    (BASE + "obstacles: [{kind: parked, alley: 5}]\n", "obstacles[0].alley: alley 5 does not exist"),
    (BASE + "obstacles: [{kind: parked, x: 500}]\n", "obstacles[0].x: 500 m is outside the world"),
    (BASE + "obstacles: [{kind: flying}]\n", "obstacles[0].kind: expected one of"),
    (BASE + "obstacles: [{kind: parked, colour: red}]\n", "obstacles[0].colour: unknown key"),
    ("world: {rows: 3, trees_per_row: 4, rowz: 2}\n", "world.rowz: unknown key"),
    ("world: {rows: 3, trees_per_row: 4}\nstart: [3.0, 2.0, 0.0]\n", "start: (3, 2) is inside the trunk"),
    ("world: {rows: 3, trees_per_row: 4}\nstart: [100.0, 2.0, 0.0]\n", "start: (100, 2) is outside the world"),
    (BASE + "end: [1, 1]\n", "end: expected [x, y, yaw]"),
    (BASE + "min_row_coverage: 2\n", "min_row_coverage: must be <= 1"),
])
def test_job_file_errors_name_the_field(tmp_path, capsys, text, field):
    job = _raw_job(tmp_path, text)
    out = tmp_path / "o"
    assert main(["cover", str(job), "--out", str(out), "--no-plot"]) == 2
    cap = capsys.readouterr()
    line = _one_line_error(cap.err)
    assert f"{job}: {field}" in line
    assert "rows " not in cap.out                # refused before the route was planned
    assert not out.exists()


@pytest.mark.parametrize("text,field", [
    (BASE + "obstacles: [{kind: parked, alley: 5}]\n", "obstacles[0].alley"),
    (BASE + "obstacles: [{kind: parked, radius: -1}]\n", "obstacles[0].radius"),
])
def test_sim_obstacle_errors_before_any_file_is_written(tmp_path, capsys, text, field):
    job = _raw_job(tmp_path, text)
    out = tmp_path / "o"
    assert main(["cover", str(job), "--out", str(out), "--sim", "--no-plot", "--no-progress"]) == 2
    assert field in _one_line_error(capsys.readouterr().err)
    assert not out.exists()


def test_the_shipped_job_still_loads(tmp_path, capsys):
    from orchard_plugins.cover.job import load_input
    kind, job = load_input("scenarios/cover/s1_block.yaml")
    assert kind == "job" and job.seed == 0 and job.tool == {"side": "right", "reach": 1.2, "width": 0.3}
    assert len(job.obstacles) == 2 and job.start == (1.0, 1.0, 0.0)


# --------------------------------------------------------------------------- command line
@pytest.mark.parametrize("argv,msg", [
    (["--seed", "-1"], "--seed must be >= 0"),
    (["--start", "3", "2", "0"], "--start: (3, 2) is inside the trunk"),
    (["--end", "3", "4", "0"], "--end: (3, 4) is inside the trunk"),
    (["--min-row-coverage", "1.5", "--sim"], "--min-row-coverage must be in [0, 1]"),
    (["--min-row-coverage", "0.5"], "--min-row-coverage needs --sim"),
])
def test_command_line_errors_before_planning(tmp_path, capsys, argv, msg):
    out = tmp_path / "o"
    assert main(["cover", str(_job(tmp_path)), "--out", str(out), "--no-plot", *argv]) == 2
    cap = capsys.readouterr()
    assert msg in _one_line_error(cap.err)
    assert "rows " not in cap.out and not out.exists()


def test_interrupt_at_without_sim_is_refused(tmp_path, capsys):
    job = _job(tmp_path)
    assert main(["cover", str(job), "--out", str(tmp_path / "o"), "--interrupt-at", "30"]) == 2
    assert "--interrupt-at needs --sim" in _one_line_error(capsys.readouterr().err)
    assert not (tmp_path / "o").exists()


def test_interrupt_at_beyond_the_end_of_the_job_is_refused(tmp_path, capsys):
    job = _job(tmp_path)
    out = tmp_path / "o"
    assert main(["cover", str(job), "--out", str(out), "--sim", "--no-progress", "--no-plot",
                 "--interrupt-at", "100000"]) == 2
    line = _one_line_error(capsys.readouterr().err)
    assert "--interrupt-at 100000 s" in line and "would never interrupt" in line
    assert not (out / "route.json").exists()


@pytest.mark.parametrize("what", ["file", "under_file", "devnull"])
def test_out_that_is_not_a_folder(tmp_path, capsys, what):
    f = tmp_path / "afile"
    f.write_text("keep me\n")
    out = {"file": f, "under_file": f / "sub", "devnull": "/dev/null"}[what]
    assert main(["cover", str(_job(tmp_path)), "--out", str(out), "--no-plot"]) == 2
    cap = capsys.readouterr()
    line = _one_line_error(cap.err)
    assert f"--out {out}" in line
    assert "rows " not in cap.out
    assert f.read_text() == "keep me\n"


@pytest.mark.parametrize("name", ["route.bag", "route.json", "coverage.yaml"])
def test_an_output_that_is_a_folder(tmp_path, capsys, name):
    out = tmp_path / "o"
    (out / name).mkdir(parents=True)
    assert main(["cover", str(_job(tmp_path)), "--out", str(out), "--no-plot"]) == 2
    cap = capsys.readouterr()
    assert f"{out / name} is a folder" in _one_line_error(cap.err)
    assert "rows " not in cap.out
    assert sorted(p.name for p in out.iterdir()) == [name]


def test_map_origin_far_out_is_refused(small_map, tmp_path, capfd):
    from pathlib import Path
    m = yaml.safe_load(Path(small_map).read_text())
    m["origin"] = [1e300, 0.0, 0.0]
    m["image"] = os.path.join(os.path.dirname(small_map), m["image"])
    p = tmp_path / "far.yaml"
    p.write_text(yaml.safe_dump(m))
    assert main(["cover", str(p), "--out", str(tmp_path / "o"), "--no-plot"]) == 2
    line = _one_line_error(capfd.readouterr().err)      # no LAPACK noise either
    assert "origin" in line and "1e+300" in line


# --------------------------------------------------------------------------- undrivable passes
@pytest.mark.parametrize("rows", [
    "rows: [[[3, 2], [9, 2]], [[3, 2], [9, 2]]]\n",          # two rows on one line
    "rows: [[[3, 2], [9, 2]], [[3, 2.3], [9, 2.3]]]\n",      # 0.3 m apart: the robot is 0.5 m wide
])
@pytest.mark.parametrize("source", ["job", "map"])
def test_rows_closer_than_the_robot_is_wide_are_refused(small_map, tmp_path, capsys, rows, source):
    rf = tmp_path / "rows.yaml"
    rf.write_text(rows)
    src = str(_job(tmp_path)) if source == "job" else small_map
    out = tmp_path / "o"
    assert main(["cover", src, "--rows", str(rf), "--out", str(out), "--no-plot", "--tool-side", "both"]) == 2
    line = _one_line_error(capsys.readouterr().err)
    assert "clearance" in line and "half width 0.25 m" in line
    assert not (out / "route.json").exists()


def test_rows_off_the_job_worlds_trunks_are_refused(tmp_path, capsys):
    """Rows given 1 m off the world's: the pass between them runs along the middle row's trunks."""
    rf = tmp_path / "rows.yaml"
    rf.write_text("rows: [[[3, 3], [9, 3]], [[3, 5], [9, 5]]]\n")
    assert main(["cover", str(_job(tmp_path)), "--rows", str(rf), "--out", str(tmp_path / "o"), "--no-plot"]) == 2
    line = _one_line_error(capsys.readouterr().err)
    assert "trunk at" in line and "half width 0.25 m" in line


def test_rows_of_the_job_world_still_plan(tmp_path, capsys):
    rf = tmp_path / "rows.yaml"
    rf.write_text("rows: [[[3, 2], [9, 2]], [[3, 4], [9, 4]], [[3, 6], [9, 6]]]\n")
    assert main(["cover", str(_job(tmp_path)), "--rows", str(rf), "--out", str(tmp_path / "o"), "--no-plot"]) == 0


@pytest.mark.slow
def test_a_job_that_weeds_less_than_its_goal_does_not_exit_0(tmp_path, capsys):
    """A bin beside row 1 (test_cover_cli's): without patches the row is weeded to < 90 %."""
    job = _raw_job(tmp_path, "world: {rows: 3, trees_per_row: 6}\nseed: 1\nstart: [1.0, 1.0, 0.0]\n"
                             "tool: {side: left}\nobstacles:\n  - {kind: parked, name: bin, alley: 0, "
                             "count: 1, radius: 0.2, x: 9.0, lateral: 0.3}\n")
    out = tmp_path / "o"
    assert main(["cover", str(job), "--out", str(out), "--sim", "--no-progress", "--no-plot", "--no-patches"]) == 1
    rep = yaml.safe_load((out / "coverage.yaml").read_text())
    assert rep["rows"][1] < 0.9
    assert rep["goal"] == {"min_row_coverage": 0.99, "met": False}
    assert "goal not met" in capsys.readouterr().err


# --------------------------------------------------------------------------- Ctrl-C
def test_ctrl_c_during_sim_writes_a_partial_report(tmp_path, capsys, monkeypatch):
    """Ctrl-C 70 s into the job (raised where SIGINT lands, in the simulator's cycle): exit 130
    and coverage.yaml/coverage.md of what was driven, as bench and sweep stop."""
    import orchard_plugins.sim.loop as loop
    real = loop.run_episode

    def interrupted(cfg, seed, planner_params=None, progress=None, **kw):
        def prog(t, pose, wi):
            if progress is not None:
                progress(t, pose, wi)
            if t >= 70.0:
                raise KeyboardInterrupt
        return real(cfg, seed, planner_params, progress=prog, **kw)

    monkeypatch.setattr(loop, "run_episode", interrupted)
    out = tmp_path / "o"
    try:
        rc = main(["cover", str(_job(tmp_path)), "--out", str(out), "--sim", "--no-progress", "--no-plot"])
    except KeyboardInterrupt:
        pytest.fail("KeyboardInterrupt escaped from cover --sim")
    assert rc == 130
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err and "PARTIAL: interrupted" in cap.err
    rep = yaml.safe_load((out / "coverage.yaml").read_text())
    assert rep["outcome"] == "interrupted" and 69.0 <= rep["time_s"] <= 71.0
    assert 0 < rep["passes_done"] < rep["passes_total"] and rep["distance_m"] > 3.0
    assert (out / "coverage.md").read_text().startswith("| row |")
    assert json.loads((out / "route.json").read_text())["passes"]


def test_sigint_during_sim_stops_cleanly(tmp_path):
    """A real SIGINT once the first pass's progress bar is up: exit 130, no traceback, the
    partial report written."""
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "orchard_plugins.cli", "cover", str(_job(tmp_path)), "--out", str(out), "--sim",
           "--no-plot"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    seen = b""
    try:
        while b"pass 1/" not in seen:
            chunk = os.read(proc.stderr.fileno(), 4096)
            assert chunk, (seen, proc.communicate())
            seen += chunk
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate()
    finally:
        if proc.poll() is None:
            proc.kill()
    err = (seen + err).decode()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "PARTIAL: interrupted" in err
    rep = yaml.safe_load((out / "coverage.yaml").read_text())
    assert rep["outcome"] == "interrupted" and rep["passes_done"] < rep["passes_total"]


# --------------------------------------------------------------------------- one --out, two runs
def _cover_cmd(job, out, *extra):
    return [sys.executable, "-m", "orchard_plugins.cli", "cover", str(job), "--out", str(out), "--sim",
            "--no-progress", "--no-plot", *extra]


def test_two_runs_into_one_out_the_second_is_refused_at_once(tmp_path):
    """The first run holds --out (stopped with SIGSTOP while it does, so the two surely overlap);
    the second is refused with one line, and the folder holds the first run's files only."""
    job = _job(tmp_path, world={"rows": 2, "trees_per_row": 3})
    out = tmp_path / "same"
    first = subprocess.Popen(_cover_cmd(job, out, "--tool-side", "right", "--seed", "1"),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        lock = out / ".cover.lock"
        while not (lock.exists() and lock.read_text().strip() == str(first.pid)):
            assert first.poll() is None, first.communicate()
            time.sleep(0.02)
        os.kill(first.pid, signal.SIGSTOP)
        second = subprocess.run(_cover_cmd(job, out, "--tool-side", "left", "--seed", "2"),
                                capture_output=True, text=True)
    finally:
        if first.poll() is None:
            os.kill(first.pid, signal.SIGCONT)
    o1, e1 = first.communicate()
    assert first.returncode == 0, e1.decode()
    assert second.returncode == 2
    line = _one_line_error(second.stderr)
    assert f"--out {out} is being written by another orchard-nav cover (pid {first.pid})" in line
    d = json.loads((out / "route.json").read_text())
    assert d["tool"]["side"] == "right"
    assert yaml.safe_load((out / "route.yaml").read_text()) == d
    assert (out / "coverage.yaml").exists() and (out / "route.bag").exists()
    assert not [p for p in out.iterdir() if p.name.startswith(".cover-tmp")]


def test_two_concurrent_runs_leave_one_runs_files(tmp_path):
    """Two runs started together: either one is refused or they ran one after the other; the
    folder never holds files of both."""
    job = _job(tmp_path, world={"rows": 2, "trees_per_row": 3})
    out = tmp_path / "same"
    procs = [subprocess.Popen(_cover_cmd(job, out, "--tool-side", side, "--seed", seed, "--run-out", run_out),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for side, seed, run_out in (("right", "1", "1.0"), ("left", "2", "1.5"))]
    res = [p.communicate() + (p.returncode,) for p in procs]
    for o, e, rc in res:
        assert "Traceback" not in e and rc in (0, 2), e
        if rc == 2:
            assert "is being written by another orchard-nav cover" in _one_line_error(e)
    assert any(rc == 0 for _, _, rc in res)
    d = json.loads((out / "route.json").read_text())
    assert yaml.safe_load((out / "route.yaml").read_text()) == d
    cov = yaml.safe_load((out / "coverage.yaml").read_text())
    assert cov["route_length_m"] == pytest.approx(d["length_m"], abs=1e-3)   # the two runs' lengths differ
    from rosbags.highlevel import AnyReader
    with AnyReader([out / "route.bag"]) as reader:
        conn = next(c for c in reader.connections if c.topic == "/cover/route")
        (msg,) = [reader.deserialize(raw, conn.msgtype) for _, _, raw in reader.messages(connections=[conn])]
    first_pass = next(s for s in d["segments"] if s["kind"] == "pass")["poses"]
    bag_xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses])
    assert np.hypot(*(bag_xy - np.array(first_pass[0][:2])).T).min() < 1e-3   # the bag is this route's


def test_a_later_run_removes_the_earlier_runs_sim_outputs(tmp_path):
    """A plan-only run into the folder of a --sim run: coverage.yaml, coverage.md and sim.png
    were about the earlier route and go, and so does a killed run's staging folder; files that
    are not cover's stay."""
    out = tmp_path / "o"
    (out / ".cover-tmp-killed").mkdir(parents=True)      # the staging folder of a run killed mid-way
    for name in ("coverage.yaml", "coverage.md", "sim.png", "notes.txt"):
        (out / name).write_text("old\n")
    assert main(["cover", str(_job(tmp_path)), "--out", str(out), "--no-plot"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        ".cover.lock", "notes.txt", "route.bag", "route.json", "route.yaml"]
