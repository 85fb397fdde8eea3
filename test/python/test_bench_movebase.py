"""``orchard-nav bench --executive move_base``: the scenario benchmark through the real move_base
(bench/movebase_executive.py).

The first tests need no navigation stack (the options, the configurations move_base can run, the
one-line errors, a master that does not come up). The smoke test runs 2 seeds of S3 through a
real move_base with the plugins and needs the workspace of ORCHARD_MOVEBASE_SETUP (scripts/test.sh
builds it); it is skipped without it, as the other move_base tests are."""
import json
import os
import pathlib
import stat
import subprocess
import sys

import pytest
import yaml

from orchard_plugins.bench import movebase_executive as mbx
from orchard_plugins.bench.scenario import load_scenario

ROOT = pathlib.Path(__file__).resolve().parents[2]
S3 = ROOT / "scenarios" / "s3_lateral_cut_in.yaml"
SETUP = os.environ.get("ORCHARD_MOVEBASE_SETUP", "")


def bench(*args, env=None, timeout=600):
    return subprocess.run([sys.executable, "-m", "orchard_plugins.bench.cli", "bench", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=timeout, cwd=ROOT)


def test_without_a_navigation_stack_one_line_names_the_variable(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "ORCHARD_MOVEBASE_SETUP"}
    r = bench(S3, "--executive", "move_base", "--episodes", "1", "--out", tmp_path / "o", env=env)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "ORCHARD_MOVEBASE_SETUP" in lines[0] and "navigation" in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    env["ORCHARD_MOVEBASE_SETUP"] = str(tmp_path / "nothing" / "setup.bash")
    r = bench(S3, "--executive", "move_base", "--episodes", "1", "--out", tmp_path / "p", env=env)
    assert r.returncode == 2 and "no such file" in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_move_base_runs_a_scenario_not_a_suite_and_no_bags(tmp_path):
    env = dict(os.environ, ORCHARD_MOVEBASE_SETUP=str(tmp_path / "setup.bash"))
    (tmp_path / "setup.bash").write_text("")
    r = bench(S3, "--executive", "move_base", "--bags", "1", "--out", tmp_path / "o", env=env)
    assert r.returncode == 2 and "--bags" in r.stderr and "Traceback" not in r.stderr, r.stderr
    r = bench(S3, "--executive", "move_base", "--rtf", "0", env=env)
    assert r.returncode == 2 and "--rtf" in r.stderr, r.stderr


def test_the_stock_stack_is_a_configuration_on_the_same_seeds():
    sc = mbx.with_stock(load_scenario(S3))
    assert mbx.stack_of(sc, "stock") == "stock" and mbx.stack_of(sc, "improved") == "ours"
    run, skipped = mbx.runnable_configs(sc, None)
    # the traditional preset and perfect perception are the stand-in loop's only
    assert run == ["improved", "stock"] and skipped == ["traditional", "improved_gt"]
    with pytest.raises(ValueError, match="preset traditional"):
        mbx.runnable_configs(sc, ["traditional"])
    with pytest.raises(ValueError, match="no configuration named"):
        mbx.runnable_configs(sc, ["nope"])


def test_a_file_names_its_stock_configuration_and_the_stand_in_refuses_it(tmp_path):
    doc = yaml.safe_load(S3.read_text())
    doc["configs"]["stock_equal"] = {"executive_planners": "stock"}
    path = tmp_path / "s3_stock.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    sc = load_scenario(path)
    assert sc.configs["stock_equal"].executive_planners == "stock"
    assert "stock" not in mbx.with_stock(sc).configs   # the file's own is the stock row
    r = bench(path, "--configs", "stock_equal", "--episodes", "1", "--out", tmp_path / "o")
    assert r.returncode == 2 and "only --executive move_base" in r.stderr, r.stderr
    bad = tmp_path / "bad.yaml"
    doc["configs"]["x"] = {"executive_planners": "nav2"}
    bad.write_text(yaml.safe_dump(doc, sort_keys=False))
    r = bench(bad, "--episodes", "1", "--out", tmp_path / "b")
    assert r.returncode == 2 and "executive_planners" in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_a_master_that_does_not_come_up_is_an_error_episode_not_a_hang(tmp_path, monkeypatch):
    """A roscore that exits at once: the episode ends as error:... within seconds."""
    fake = tmp_path / "bin"
    fake.mkdir()
    roscore = fake / "roscore"
    roscore.write_text("#!/bin/sh\necho 'fake roscore: no master'\nexit 1\n")
    roscore.chmod(roscore.stat().st_mode | stat.S_IEXEC)
    setup = tmp_path / "setup.bash"
    setup.write_text("export PYTHONPATH=/usr/lib/python3/dist-packages\n")
    monkeypatch.setenv("ORCHARD_MOVEBASE_SETUP", str(setup))
    monkeypatch.setenv("PATH", f"{fake}{os.pathsep}{os.environ['PATH']}")
    from orchard_plugins.bench.task import Task, run_task

    sc = mbx.with_stock(load_scenario(S3))
    res = run_task(Task(sc, "improved", 3000, executive="move_base"))
    cause = res.figures["cause"]
    assert res.figures["outcome"] == "error" and cause.startswith("error:"), cause
    assert "master did not come up" in cause, cause
    assert res.wall_s < mbx.MASTER_TIMEOUT_S, res.wall_s


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.skipif(not SETUP, reason="no navigation stack: set ORCHARD_NAVIGATION_SRC "
                                      "(scripts/test.sh builds it and this package over it)")
def test_smoke_two_seeds_of_s3_through_move_base(tmp_path):
    out = tmp_path / "s3"
    # 2.5x real time, as the other move_base tests: the machine's other load must not decide
    r = bench(S3, "--executive", "move_base", "--configs", "improved", "--episodes", "2",
              "--jobs", "2", "--rtf", "2.5", "--out", out, "--quiet", "--no-plots")
    assert r.returncode == 0, r.stdout + r.stderr
    doc = json.loads((out / "results.json").read_text())
    eps = doc["configs"]["improved"]["episodes"]
    assert [e["seed"] for e in eps] == [3000, 3001]
    for e in eps:
        # every episode ran through move_base (none is an error) and drove down the alley; the
        # outcome itself is the benchmark's figure, not this test's (a ROS closed loop's course
        # varies with the machine's load)
        assert not str(e["cause"]).startswith("error"), e["cause"]
        assert e["outcome"] in ("success", "collision", "timeout", "move_base"), e["outcome"]
        assert e["trunk_collisions"] == 0, e
        assert e["distance_m"] > 5.0, e   # it drove: the goal is 20 m down the alley
        assert e["real_time_factor"] > 1.0, e
    assert "--executive move_base" in (out / "report.md").read_text()
    # resume: both episodes are in the store, nothing runs again
    r = bench(S3, "--executive", "move_base", "--configs", "improved", "--episodes", "2",
              "--resume", out, "--quiet", "--no-plots", timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr


def _record(states, collisions=0, stop=(30.0, 32.0)):
    """A move_base episode's raw record: 20 m down S3's alley at 0.3 m/s, standing for ``stop``."""
    import numpy as np

    t = np.arange(0.0, 70.0, 0.05)
    moving = ~((t >= stop[0]) & (t < stop[1]))
    v = np.where(moving, 0.3, 0.0)
    x = 4.0 + np.concatenate([[0.0], np.cumsum(v[:-1] * 0.05)])
    truth = [[ti, xi, 5.0, 0.0, vi, 0.0] for ti, xi, vi in zip(t, x, v)]
    cmd = [[ti, vi, 0.0] for ti, vi in zip(t[::2], v[::2])]
    clearance = [[ti, 0.6, 0.5] for ti in t[::2]]
    return {"seed": 3000, "truth": truth, "cmd": cmd, "clearance": clearance, "collisions": collisions,
            "plans": [], "replans": 0, "states": states, "text": "Robot is oscillating." if "ABORTED" in states else "",
            "elapsed": float(t[-1] - t[0]), "wall": 20.0, "timing": {"stack_up": 5.0}}


def test_figures_from_the_ground_truth_record():
    sc = load_scenario(S3)
    figs, trace = mbx.figures_from_record(sc, _record(["SUCCEEDED"]))
    assert figs["outcome"] == "success" and figs["success_rate"] == 1.0 and figs["safe_success_rate"] == 1.0
    assert figs["stops"] == 1                       # the 2 s stand in the alley, on the sim clock
    assert figs["time_to_goal_s"] == pytest.approx(69.95)
    assert figs["max_lateral_deviation_m"] == pytest.approx(0.0, abs=1e-9)   # on alley 1's centre line
    assert figs["min_trunk_clearance_m"] == pytest.approx(0.6)
    assert figs["real_time_factor"] == pytest.approx(69.95 / 20.0) and figs["bringup_wall_s"] == 5.0
    figs, _ = mbx.figures_from_record(sc, _record(["ABORTED"]))
    assert figs["success_rate"] == 0.0 and figs["cause"].startswith("move_base:aborted: Robot is oscillating")
    figs, _ = mbx.figures_from_record(sc, _record(["TIMEOUT"], collisions=1))
    assert figs["outcome"] == "collision" and figs["collision_rate"] == 1.0 and figs["trunk_collisions"] == 0
